"""The checkout's folders the tests read, found from this file: the one place they are
written down (the package never looks for a checkout; its tools take folders)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDENT_DIR = ROOT / "exercises"  # the student versions, as committed
SOURCE_DIR = STUDENT_DIR / "source"  # what `berkeley exercises` builds them from
