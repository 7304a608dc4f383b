"""Regenerate the golden frames the cameras are tested against (tests/data/golden_scenes.npz).

    python scripts/freeze_scenes.py

Run it only for a deliberate change of what the cameras draw, and commit the new file
with the change that made it: tests/test_golden_scenes.py then holds the cameras to it.
It renders each world of ``tests/golden.py`` with today's cameras and prints, per world,
how many scenes' features and pictures differ from the file it replaces.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import golden  # noqa: E402


def main() -> None:
    before = golden.load() if golden.PATH.is_file() else {}
    arrays = golden.freeze()
    for w, name in enumerate(golden.WORLDS):
        old = before.get(name)
        new = {part: arrays[f"w{w}_{part}"] for part in ("features", "labels", "pictures")}
        if old is None or old.features.shape != new["features"].shape:
            print(f"{name}: new")
            continue
        changed = {
            part: int((getattr(old, part) != new[part]).reshape(len(new[part]), -1).any(1).sum())
            for part in new
        }
        print(f"{name}: scenes that differ {changed} of {len(new['features'])}")
    print(f"wrote {golden.PATH} ({golden.PATH.stat().st_size:,} bytes)")


if __name__ == "__main__":
    main()
