"""Sweep the world's open parameters and rank each world by how well it earns the paper's
pattern (:mod:`berkeley.fidelity`).

    python scripts/sweep_world.py [--actions 20000] [--seeds 0] [--jobs 2] [--grid coarse]

Each world runs the random-action experiment and is scored on the targets: the signs of
Table 3 (f2 +, f3 +, f5 -, f6 -, f8 +, f9 -), f1, f4, f7 near zero, >= 400 touch series
per 58,223 actions, 10-18 ChiMerge intervals on a Table-4-sized sample. Worlds run in
parallel through joblib. The table is printed (markdown) and written to
``berkeley/data/world_sweep.csv``, which notebook 06 shows.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import time
from dataclasses import replace
from pathlib import Path

from joblib import Parallel, delayed

from berkeley.config import WorldConfig
from berkeley.experiment import run_experiment
from berkeley.features import FEATURE_IDS
from berkeley.fidelity import fidelity

OUT = Path(__file__).resolve().parents[1] / "berkeley" / "data" / "world_sweep.csv"

GRIDS = {
    "coarse": {
        "camera.height": [0.12, 0.2, 0.3],
        "camera.tilt_deg": [0.0, 10.0, 25.0, 40.0],
        "field.wall_height": [0.4, 0.8],
        "camera.hfov_deg": [90.0],
    },
    "policy": {
        "wall_policy": ["discard", "keep"],
        "camera.height": [0.15, 0.25, 0.35],
        "camera.tilt_deg": [10.0, 30.0, 50.0],
        "field.length": [3.0, 4.5],
    },
    "final": {
        "wall_policy": ["discard", "keep"],
        "camera.height": [0.11, 0.25, 0.35],
        "camera.tilt_deg": [0.0, 10.0, 30.0],
    },
    "fine": {
        "camera.height": [0.14, 0.17, 0.2],
        "camera.tilt_deg": [5.0, 10.0, 15.0, 20.0],
        "camera.hfov_deg": [70.0, 90.0, 110.0],
        "field.length": [3.0, 4.0],
    },
}


def world(settings: dict[str, float]) -> WorldConfig:
    """The default world with ``{"part.field": value}`` settings applied."""
    config = WorldConfig()
    for key, value in settings.items():
        part, name = key.split(".")
        if part == "field" and name == "length":  # keep the field's aspect ratio
            config = config.replace(field=replace(config.field, length=value, width=value * 0.8))
            continue
        config = config.replace(**{part: replace(getattr(config, part), **{name: value})})
    return config


def score_world(settings: dict, actions: int, seed: int) -> dict:
    world_settings = {k: v for k, v in settings.items() if k != "wall_policy"}
    policy = settings.get("wall_policy", "discard")
    dataset = run_experiment(
        actions, seed=seed, config=world(world_settings), n_jobs=1, wall_policy=policy
    )
    fit = fidelity(dataset, seed=seed)
    row = dict(settings, seed=seed, score=round(fit.score, 3))
    row |= {
        "signs": fit.signs_matched,
        "signs_visible": fit.signs_matched_visible,
        "near_zero": fit.near_zero_ok,
        "series_58k": round(fit.series_per_paper_run),
        "intervals": fit.intervals,
        "ball_visible": round(fit.ball_visible, 2),
    }
    row |= {f"r_{f}": round(fit.r[f], 2) for f in FEATURE_IDS}
    row |= {f"rvis_{f}": round(fit.r_visible[f], 2) for f in FEATURE_IDS}
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--actions", type=int, default=20_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--grid", choices=sorted(GRIDS), default="coarse")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()

    grid = GRIDS[args.grid]
    combos = [dict(zip(grid, values, strict=True)) for values in itertools.product(*grid.values())]
    started = time.perf_counter()
    rows = Parallel(n_jobs=args.jobs, verbose=5)(
        delayed(score_world)(c, args.actions, s) for c in combos for s in args.seeds
    )
    rows.sort(key=lambda r: -r["score"])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    keys = [*grid, "seed", "score", "signs", "signs_visible", "near_zero", "series_58k"]
    keys += ["intervals", "ball_visible", *(f"r_{f}" for f in FEATURE_IDS)]
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for row in rows:
        print("| " + " | ".join(str(row[k]) for k in keys) + " |")
    print(f"\n{len(rows)} worlds x {args.actions} actions in {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
