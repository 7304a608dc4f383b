"""Store the library's current defaults as a named scenario (``berkeley/data/scenarios.json``).

A stored scenario never changes: exercises and tests that use it by name keep their
world when the default moves. Run this once for each new default world, then point
``berkeley.scenario.DEFAULT_NAME`` at the new name::

    python scripts/pin_scenario.py claims-174 --trial 174

The world is ``WorldConfig()``; the series rules are ``run_experiment``'s defaults and
the frame rule ``table_frames``'s, read from their signatures, so the script stores what
the library does today even before ``DEFAULT_NAME`` names it.
"""

from __future__ import annotations

import argparse
import inspect
import json
from pathlib import Path

from berkeley.config import WorldConfig
from berkeley.experiment import run_experiment
from berkeley.frames import table_frames
from berkeley.scenario import Scenario, SeriesRules

STORE = Path(__file__).resolve().parents[1] / "berkeley" / "data" / "scenarios.json"


def current(name: str, trial: int | None) -> Scenario:
    """The library's defaults today, as a scenario called ``name``."""
    experiment = inspect.signature(run_experiment).parameters
    rules = SeriesRules(
        **{key: experiment[key].default for key in ("wall_policy", "memory", "after_touch")}
    )
    frames = inspect.signature(table_frames).parameters["frames"].default
    return Scenario(name=name, world=WorldConfig(), rules=rules, frames=frames, trial=trial)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name", help="the new scenario's name, e.g. claims-174")
    parser.add_argument("--trial", type=int, default=None, help="the world search's trial")
    args = parser.parse_args()
    store = json.loads(STORE.read_text(encoding="utf-8")) if STORE.exists() else {}
    if args.name in store:
        raise SystemExit(f"{args.name!r} is stored already: a stored scenario is never changed")
    store[args.name] = current(args.name, args.trial).to_dict()
    STORE.write_text(json.dumps(store, indent=1) + "\n", encoding="utf-8")
    print(f"stored {args.name!r} in {STORE}")


if __name__ == "__main__":
    main()
