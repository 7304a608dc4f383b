# The static book of the course (jupyter-book 1.x; 2.x cannot build offline).
# Build it with `berkeley book` (or `python scripts/build_book.py`, the same code,
# berkeley/book.py): it fetches the JavaScript below from the npm registry (`npm ci`),
# copies it into book/vendor/, then runs `jupyter-book build -W --keep-going --all book`.
# `berkeley book --serve` serves the site, `berkeley book --zip` writes it as one archive
# that opens from disk.

title: "Touch teaches vision"
author: The berkeley authors
copyright: "2026"
logo: ""

# Only the pages the table of contents lists; never the exercise solutions.
only_build_toc_files: true
exclude_patterns:
  - _build
  - node_modules
  - vendor
  - extra
  - "exercises/source"
  - "exercises/source/**"
  - "exercises/_build"
  - "exercises/_build/**"
  - "**.ipynb_checkpoints"

execute:
  # Every notebook runs top to bottom at every build: a page never shows stale output.
  # This is the one execution of the course's notebooks in a test run: nbmake leaves
  # them to the book (conftest.py), and tests/test_book.py reads how each one went from
  # _build/execution.json (book/_ext/execution.py).
  # inline: each notebook runs in one kernel while its page is read, so the prose's
  # {eval}`name` roles show the run's own figures (berkeley.story); still every build.
  execute_notebooks: inline
  # Seconds one cell may take before the build fails.
  timeout: 300
  # A cell that raises fails the build (with -W); its traceback is written to
  # _build/html/reports/<page>.err.log.
  allow_errors: false
  # Output on stderr (a printed Python warning, for one) is a build warning, so with
  # -W it fails the build too; the output is still shown on the page.
  stderr_output: warn
  # The student exercises are published as students get them: unexecuted, with stubs
  # that a reader fills in. Their checks are tested elsewhere (tests of exercises/).
  exclude_patterns:
    - "exercises/*"

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - linkify
  myst_dmath_double_inline: true

html:
  # A favicon of our own, or every browser asks the site for a missing /favicon.ico.
  favicon: assets/favicon.svg
  use_multitoc_numbering: false
  home_page_in_navbar: true
  use_edit_page_button: false
  use_repository_button: false
  use_issues_button: false
  # The paper's one title (its abstract's words), as in README, ARCHITECTURE, 00 and
  # the references.
  extra_footer: >-
    <p>A course that rebuilds <em>An architecture for a cognitive robot based on
    tactile and visual information</em>, a RoboCup paper (see the references).</p>

# Where the book's notebooks live, for the launch buttons (OWNER is a placeholder until
# the course has its public home: pyproject.toml's Repository says the same). The book
# reaches notebooks/ and exercises/ through symlinks (book/notebooks -> ../notebooks), so
# a page's path in the book IS its notebook's path in the repository: path_to_book is the
# top, and every launch link names the real file (Colab cannot follow a symlink).
repository:
  url: https://github.com/OWNER/berkeley
  path_to_book: ""
  branch: main

# A launch menu on every notebook page: Binder (builds binder/ and opens the page's
# notebook in JupyterLab), a JupyterHub (nbgitpuller clones the course beside the user's
# files: the hub's image needs the course installed, `pip install .`; its URL is a
# placeholder an instructor replaces with their own hub's), Colab (opens the notebook from
# GitHub; its first cell needs the course installed there). tests/test_book.py checks every
# link of every page against this and the repository's files.
launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: "https://mybinder.org"
  jupyterhub_url: "https://jupyterhub.example.org"
  colab_url: "https://colab.research.google.com"
  deepnote_url: ""
  thebe: false

sphinx:
  # Merge the settings below into jupyter-book's (instead of replacing whole dicts).
  recursive_update: true
  local_extensions:
    offline: _ext
    execution: _ext
    live: _ext
  config:
    # jupyter-book's extensions without sphinx_thebe, whose pages name a CDN copy of
    # thebe (no launch button here uses it), plus `offline` (book/_ext/offline.py),
    # which keeps cell outputs from loading anything from another host, `execution`
    # (book/_ext/execution.py: how each notebook ran, _build/execution.json) and `live`
    # (book/_ext/live.py: a widget on a page without a kernel becomes one line saying
    # where its live version runs, next to the player that works without one), and
    # `berkeley.book` (its setup: wake_after_send, below).
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx_design
      - sphinx_book_theme
      - offline
      - execution
      - live
      # berkeley/book.py: kernel clients here read the shell socket's events after each
      # send, so a cell with an Output widget no longer waits the whole timeout for a
      # reply that came at once (benchmarks/bench_notebook_stalls.py)
      - berkeley.book
    # book/vendor/ (filled by scripts/build_book.py from node_modules) is copied into
    # _build/html/_static/, so the pages load every script from the site itself.
    # book/assets/ holds the book's own small scripts.
    html_static_path: [vendor, assets]
    # a code cell's long lines wrap on the page (book/assets/code.css)
    html_css_files: [code.css]
    # Copied as they are to the site's top folder: 404.html (GitHub Pages serves it for
    # a missing page; self-contained, so it works at any depth and offline).
    html_extra_path: [extra]
    # Cells print their tables as Markdown (IPython.display.Markdown); myst-nb's default
    # for such outputs is plain CommonMark, which has no tables: parse them as MyST.
    nb_render_markdown_format: myst
    # {eval}`said.r_f3` in the prose: a name or a dotted attribute, nothing else
    nb_eval_name_regex: "^[a-zA-Z_][a-zA-Z0-9_.]*$"
    html_theme_options:
      # No top navbar: with pydata-sphinx-theme 0.17 it would hold a second search
      # field above the one in the sidebar.
      navbar_persistent: []
    html_context:
      # Light by default (the figures are drawn on white); the theme's script rejects
      # its own empty default with a console error ("Got invalid theme mode").
      default_mode: light
    mathjax_path: mathjax/tex-mml-chtml.js
    # The widget manager, its loader and where the loader finds it (book/assets/), for
    # pages with ipywidgets (myst-nb adds these only to pages that carry widget state).
    nb_ipywidgets_js:
      require/require.js: {}
      widgets-paths.js: {}
      html-manager/embed-amd.js: {}
