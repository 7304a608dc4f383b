"""Repository-wide pytest set-up.

The tests, the notebooks nbmake executes, and the book build all share one dataset
cache inside the checkout (``.cache/berkeley``, git-ignored), so a test run never reads
a cache a user's own runs left in ``~/.cache`` and the notebooks reuse each other's
experiment. A ``BERKELEY_CACHE`` already set is respected.
"""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault(
    "BERKELEY_CACHE", str(Path(__file__).resolve().parent / ".cache" / "berkeley")
)
