"""Store a new named scenario (``berkeley/data/scenarios.json``): the world of
``WorldConfig()`` with series rules and a frame rule.

A stored scenario never changes: exercises and tests that use it by name keep their
world when the default moves. To change the default world: edit the defaults in
``berkeley/config.py``, store them under a new name, then point
``berkeley.scenario.DEFAULT_NAME`` at it::

    python scripts/pin_scenario.py trial-212 --trial 212 --memory 80

The rules are the default scenario's unless an option changes one (the library's
defaults of ``run_experiment`` and ``table_frames`` are the default scenario's, so this
is the one place a new default's rules are given).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

from berkeley.config import WorldConfig
from berkeley.scenario import AFTER_TOUCH_CHOICES, DEFAULT, FRAME_RULES, WALL_POLICIES, Scenario

STORE = Path(__file__).resolve().parents[1] / "berkeley" / "data" / "scenarios.json"


def current(name: str, trial: int | None, **changes: object) -> Scenario:
    """``WorldConfig()`` as a scenario called ``name``, with the default scenario's rules
    and frame rule except where ``changes`` (``memory``, ``wall_policy``,
    ``after_touch``, ``frames``) say otherwise."""
    frames = changes.pop("frames", DEFAULT.frames)
    rules = dataclasses.replace(DEFAULT.rules, **changes)
    return Scenario(name=name, world=WorldConfig(), rules=rules, frames=frames, trial=trial)


def _memory(text: str) -> int | None:
    return None if text == "all" else int(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name", help="the new scenario's name, e.g. trial-212")
    parser.add_argument("--trial", type=int, default=None, help="the world search's trial")
    # a rule not given is absent from args (SUPPRESS): "--memory all" is None, not "unset"
    unset = argparse.SUPPRESS
    parser.add_argument(
        "--memory", type=_memory, default=unset, help="frames a touch credits, or 'all'"
    )
    parser.add_argument("--wall-policy", choices=WALL_POLICIES, default=unset)
    parser.add_argument("--after-touch", choices=AFTER_TOUCH_CHOICES, default=unset)
    parser.add_argument("--frames", choices=FRAME_RULES, default=unset, help="the frame rule")
    args = parser.parse_args()
    store = json.loads(STORE.read_text(encoding="utf-8")) if STORE.exists() else {}
    if args.name in store:
        raise SystemExit(f"{args.name!r} is stored already: a stored scenario is never changed")
    given = {k: v for k, v in vars(args).items() if k not in ("name", "trial")}
    store[args.name] = current(args.name, args.trial, **given).to_dict()
    STORE.write_text(json.dumps(store, indent=1) + "\n", encoding="utf-8")
    print(f"stored {args.name!r} in {STORE}")


if __name__ == "__main__":
    main()
