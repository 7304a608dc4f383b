"""Build the static book: ``python scripts/build_book.py`` from anywhere in the repository.

A thin caller of :func:`berkeley.book.build`, the code behind ``berkeley book`` (which
also serves the site, ``--serve``, and zips it for a classroom without internet,
``--zip``). Exits with jupyter-book's exit code.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# this checkout's library, whichever Python runs the script
sys.path.insert(0, str(ROOT))

from berkeley.book import BookError, build  # noqa: E402

if __name__ == "__main__":
    try:
        sys.exit(build(ROOT / "book"))
    except BookError as exc:
        sys.exit(f"build_book: {exc}")
