# The tests, as a contributor's pull request sees them.
#
# - lint: ruff check and ruff format --check (tests/test_lint.py runs the same);
# - fast: the fast tier (`pytest -m "not slow"`: the library, its docstrings, the
#   packaging) on every Python the package supports (pyproject.toml's classifiers);
# - slow: the slow tier (`pytest -m slow`: the book built with every notebook executed,
#   the pages in headless Chromium, JupyterLab, the exercises, class grading in
#   bubblewrap, the world search's study in PostgreSQL) on one Python, with the system
#   packages .ci/run installs (.ci/run, the whole suite in one command on Debian as
#   root, stays the local gate).
#
# Actions are pinned to commits (the tag in the comment), as in book.yml. Checked in the
# tests by zizmor, the workflow linter (tests/test_book.py), since it cannot run here.
name: tests

on:
  push:
    branches: [main]
  pull_request:
  workflow_dispatch:

# Nothing by default; each job asks for what it needs.
permissions: {}

# A newer push to the same branch or pull request replaces a run still going.
concurrency:
  group: tests-${{ github.ref }}
  cancel-in-progress: true

jobs:
  lint:
    name: Lint (ruff)
    runs-on: ubuntu-24.04
    permissions:
      contents: read # to check out the course
    timeout-minutes: 10
    steps:
      - uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683 # v4.2.2
        with:
          persist-credentials: false
      - uses: actions/setup-python@a26af69be951a213d495a4c3e4e4022e16d87065 # v5.6.0
        with:
          python-version: "3.12"
      - name: Install ruff
        run: python -m pip install "ruff>=0.5"
      - name: ruff check
        run: ruff check --output-format github .
      - name: ruff format --check
        run: ruff format --check .

  fast:
    name: Fast tier, Python ${{ matrix.python-version }}
    runs-on: ubuntu-24.04
    permissions:
      contents: read # to check out the course
    timeout-minutes: 30
    strategy:
      fail-fast: false
      matrix:
        python-version: ["3.10", "3.11", "3.12", "3.13", "3.14"]
    steps:
      - uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683 # v4.2.2
        with:
          persist-credentials: false
      - uses: actions/setup-python@a26af69be951a213d495a4c3e4e4022e16d87065 # v5.6.0
        with:
          python-version: ${{ matrix.python-version }}
      # The grader's sandbox tests need bubblewrap under CI=true; Ubuntu 24.04 lets an
      # unprivileged user make a user namespace only with AppArmor's restriction lifted.
      - name: Install bubblewrap
        run: |
          sudo apt-get update -qq
          sudo apt-get install -y -qq bubblewrap
          sudo sysctl -w kernel.apparmor_restrict_unprivileged_userns=0
      - name: Install the course with the tests' tools (the README's command)
        run: python -m pip install -e '.[test,book]'
      - name: berkeley info (versions, compiled kernels, sandbox)
        run: berkeley info
      - name: The fast tier
        run: python -m pytest -n 2 -m "not slow"

  slow:
    name: Slow tier (book, browsers, notebooks, grading), Python 3.12
    runs-on: ubuntu-24.04
    permissions:
      contents: read # to check out the course
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683 # v4.2.2
        with:
          persist-credentials: false
      - uses: actions/setup-python@a26af69be951a213d495a4c3e4e4022e16d87065 # v5.6.0
        with:
          python-version: "3.12"
      - uses: actions/setup-node@49933ea5288caeca8642d1e84afbd3f7d6820020 # v4.4.0
        with:
          node-version: "20"
      # What .ci/run installs on Debian: bubblewrap (the grader's sandbox), PostgreSQL's
      # initdb (the world search's shared study), a Chromium at /usr/bin/chromium (the
      # browser tests; the runner's own Chromium or Chrome where apt's is a snap).
      - name: System packages (those of .ci/run)
        run: |
          sudo apt-get update -qq
          sudo apt-get install -y -qq bubblewrap postgresql
          sudo sysctl -w kernel.apparmor_restrict_unprivileged_userns=0
          if [ ! -x /usr/bin/chromium ]; then
            sudo ln -s "$(command -v chromium-browser || command -v google-chrome)" /usr/bin/chromium
          fi
          /usr/bin/chromium --version
      - name: Install the course with the tests' tools (the README's command)
        run: python -m pip install -e '.[test,book]'
      - name: berkeley info (versions, compiled kernels, sandbox)
        run: berkeley info
      - name: The slow tier
        run: python -m pytest -n 2 -m slow
