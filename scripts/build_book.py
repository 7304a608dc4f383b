"""Build the static book: ``python scripts/build_book.py`` from anywhere in the repository.

The book must work offline and wherever it is published, so every script a page loads
is served from the built site itself. The steps:

1. ``npm ci`` in ``book/`` when ``book/node_modules`` is missing or was installed from
   another ``package-lock.json`` (MathJax 3, require.js, the ipywidgets HTML manager;
   fetched from the npm registry, never committed).
2. Copy what the pages need from ``node_modules`` into ``book/vendor/`` (git-ignored),
   which ``book/_config.yml`` lists in ``html_static_path``.
3. ``jupyter-book build -W --keep-going --all book``: every notebook executed, every
   warning an error, every page rebuilt (an incremental build would not repeat the
   warnings of pages it skips).

Exits non-zero when the build fails, after printing where the reports of failing
cells are (``book/_build/html/reports/``).
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BOOK = REPO / "book"
NODE_MODULES = BOOK / "node_modules"
VENDOR = BOOK / "vendor"
REPORTS = BOOK / "_build" / "html" / "reports"
# Written after a successful `npm ci`: the hash of the lock it installed.
LOCK_STAMP = NODE_MODULES / ".berkeley-lock-sha256"

# What each page may load: (package folder in node_modules, what to copy, vendor folder).
# MathJax is copied whole: its fonts and TeX extensions are fetched on demand. Each
# package keeps its licence (LICENSE, or the package.json that names it). Left out:
# source maps, and the manager's bundles the pages never load (embed-amd.js holds it all).
ASSETS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("mathjax", ("es5", "LICENSE"), "mathjax"),
    ("requirejs", ("require.js", "package.json"), "require"),
    ("@jupyter-widgets/html-manager", ("dist", "package.json"), "html-manager"),
)

UNUSED = shutil.ignore_patterns("*.map", "embed.js", "libembed-amd.js")


def lock_digest() -> str:
    """Return the SHA-256 of ``book/package-lock.json``."""
    return hashlib.sha256((BOOK / "package-lock.json").read_bytes()).hexdigest()


def ensure_node_modules() -> None:
    """Run ``npm ci`` unless ``node_modules`` was installed from the current lock."""
    digest = lock_digest()
    if LOCK_STAMP.is_file() and LOCK_STAMP.read_text().strip() == digest:
        return
    npm = shutil.which("npm")
    if npm is None:
        sys.exit("build_book: npm not found; install Node.js (Debian package npm)")
    print("build_book: npm ci in book/", flush=True)
    # --ignore-scripts: the assets are plain files; no package needs to run code.
    subprocess.run([npm, "ci", "--ignore-scripts", "--no-audit", "--no-fund"], cwd=BOOK, check=True)
    LOCK_STAMP.write_text(digest + "\n")


def copy_assets() -> None:
    """Fill ``book/vendor/`` afresh from ``node_modules`` (see ``ASSETS``)."""
    shutil.rmtree(VENDOR, ignore_errors=True)
    for package, items, target in ASSETS:
        for item in items:
            source = NODE_MODULES / package / item
            if source.is_dir():
                shutil.copytree(
                    source,
                    VENDOR / target,
                    dirs_exist_ok=True,
                    ignore=UNUSED,
                )
            else:
                (VENDOR / target).mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, VENDOR / target / source.name)


def jupyter_book() -> str:
    """Return the ``jupyter-book`` executable of this Python, else the one on PATH."""
    beside = Path(sys.executable).with_name("jupyter-book")
    found = str(beside) if beside.is_file() else shutil.which("jupyter-book")
    if found is None:
        sys.exit("build_book: jupyter-book not found; pip install -e '.[book]'")
    return found


def warm_matplotlib() -> None:
    """Build matplotlib's font cache now, outside the notebooks.

    On a fresh machine the first ``import matplotlib.pyplot`` says "Matplotlib is
    building the font cache" on stderr; inside a notebook cell that is stderr output,
    which ``book/_config.yml`` (``stderr_output: warn``) turns into a failed build.
    """
    subprocess.run([sys.executable, "-c", "import matplotlib.pyplot"], check=True)


def build() -> int:
    """Run the whole build; return the exit code of ``jupyter-book build``."""
    ensure_node_modules()
    copy_assets()
    warm_matplotlib()
    shutil.rmtree(REPORTS, ignore_errors=True)  # only this build's failures are listed
    command = [jupyter_book(), "build", "-W", "--keep-going", "--all", "book"]
    print("build_book:", " ".join(command[1:]), flush=True)
    code = subprocess.run(command, cwd=REPO).returncode
    if code != 0:
        reports = sorted(REPORTS.rglob("*.log")) if REPORTS.is_dir() else []
        print(f"build_book: FAILED (exit {code}); the warnings above say why")
        print(f"build_book: reports of failing cells go to {REPORTS}/", *reports, sep="\n  ")
    else:
        print(f"build_book: done, open {BOOK / '_build' / 'html' / 'index.html'}")
    return code


if __name__ == "__main__":
    sys.exit(build())
