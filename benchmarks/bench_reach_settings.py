"""The figures behind :class:`berkeley.reaching.ReachSettings`' defaults, printed.

The paper gives no learning parameters. Ours are chosen on the paper's state (f3's
ChiMerge intervals, Table 4 of a run seed's dataset, :func:`berkeley.states.state_spaces`)
by what this script prints, each against the default settings in the same run:

1. **Exploration.** A constant epsilon of 0.1 against the default decay (0.3 to 0.01 over
   the episodes), in the default world and in the world search's neighbour of it (the
   same but a 0.78 m ball margin), run seed 0, learning seeds 0-4.
2. **Episodes.** 600 against the default 1,000, in the default world, run seeds 0-4,
   learning seeds 0-4 (25 tables each).

Each line gives the greedy success from the evaluation's 200 starts per table, its
lowest (with the seeds that gave it) and mean, and the mean actions to the ball, beside
the targets the report checks on them (``reaching.MIN_SUCCESS_EACH``, ``MIN_SUCCESS``).
Not a speed benchmark: a study, some minutes on two cores (the datasets are cached).

The run the defaults were chosen on (an earlier version of the library) printed:

- neighbour world, constant 0.1: learning seed 0 at 67.5 % (seeds 3 and 1: 99.5 % and
  100 %); with the decay all five at 100 %. Default world: both settings 100 % on all five.
- 600 episodes: one table of 25 at 88 % (run seed 4, learning seed 1; the others
  99.5-100 %); 1,000 episodes: none below 94.5 % (mean 99.7 %, 17.9 actions to the ball).

On 2026-12-23 (the default world of that day, 350 s on two shared cores, ``--jobs 1``):

- default world: constant 0.1 lowest 95.0 %, mean 98.2 %; the decay 100 % on all five.
- neighbour: constant 0.1 lowest 29.0 % (learning seed 0), mean 85.0 %; the decay
  lowest 99.0 %, mean 99.6 %. The decay's reason stands.
- 600 episodes: lowest 98.0 %, mean 99.7 %; 1,000: lowest 94.0 % (run 3, learning 3),
  mean 99.5 %. Both meet the targets: in that world 1,000 episodes are a margin, not
  a need.

Run: ``python benchmarks/bench_reach_settings.py [--quick] [--jobs N]`` (``--quick``:
run seeds 0-1 and learning seeds 0-2 only).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from berkeley import paper
from berkeley.chimerge import chimerge
from berkeley.config import WorldConfig
from berkeley.experiment import run_experiment
from berkeley.frames import FRAMES, table_frames
from berkeley.reaching import (
    MIN_SUCCESS,
    MIN_SUCCESS_EACH,
    ReachSettings,
    compare_state_spaces,
    mean_actions,
)
from berkeley.reproduce import table4_sample
from berkeley.states import state_spaces
from berkeley.stimulus import N_CLASSES

NEIGHBOUR_MARGIN = 0.78  # m: the world search's neighbour's ball margin (default 0.98)


def paper_state(config: WorldConfig, run_seed: int, n_jobs: int | None) -> tuple[str, object]:
    """(name, space) of the paper's state: f3's Table 4 on run ``run_seed``'s dataset."""
    data = run_experiment(paper.RANDOM_ACTIONS, seed=run_seed, config=config, n_jobs=n_jobs)
    sample = table4_sample(table_frames(data, FRAMES), run_seed)
    table4 = chimerge(
        sample.feature("f3"),
        sample.classes,
        significance=paper.SIGNIFICANCE,
        classes=range(1, N_CLASSES + 1),
    )
    return next(iter(state_spaces("f3", table4, config).items()))


def line(label: str, rows: list[tuple[int, int, float, float]]) -> str:
    """One setting's figures; ``rows`` holds (run seed, learning seed, success, actions)."""
    success = np.array([r[2] for r in rows])
    low = min(rows, key=lambda r: r[2])
    each = "ok" if success.min() >= MIN_SUCCESS_EACH else "MISSED"
    mean = "ok" if success.mean() >= MIN_SUCCESS else "MISSED"
    return (
        f"  {label:44s} {len(rows):2d} tables: lowest {low[2]:6.1%} (run {low[0]}, "
        f"learning {low[1]}; >= {MIN_SUCCESS_EACH:.0%} {each}), mean {success.mean():6.1%} "
        f"(>= {MIN_SUCCESS:.0%} {mean}), {np.mean([r[3] for r in rows]):5.1f} actions"
    )


def study(
    config: WorldConfig,
    run_seeds: list[int],
    seeds: list[int],
    settings: ReachSettings,
    n_jobs: int | None,
) -> list[tuple[int, int, float, float]]:
    rows = []
    for run_seed in run_seeds:
        name, space = paper_state(config, run_seed, n_jobs)
        runs = compare_state_spaces(config, {name: space}, seeds, settings, n_jobs=n_jobs)[name]
        rows += [(run_seed, r.seed, r.success_rate, mean_actions(r.eval_lengths)) for r in runs]
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer run and learning seeds")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (cores)")
    args = parser.parse_args()
    run_seeds, seeds = ([0, 1], [0, 1, 2]) if args.quick else ([0, 1, 2, 3, 4], [0, 1, 2, 3, 4])
    default = ReachSettings()
    constant = dataclasses.replace(default, epsilon=0.1, epsilon_final=None)
    fewer = dataclasses.replace(default, episodes=600)
    world = WorldConfig()
    neighbour = dataclasses.replace(
        world, ball=dataclasses.replace(world.ball, wall_margin=NEIGHBOUR_MARGIN)
    )
    started = time.perf_counter()
    print(f"defaults: {default}")
    print(f"1. exploration, run seed 0, learning seeds {seeds}")
    for name, config in (
        ("default world", world),
        (f"neighbour ({NEIGHBOUR_MARGIN} m)", neighbour),
    ):
        for label, settings in (("constant epsilon 0.1", constant), ("decay 0.3 -> 0.01", default)):
            rows = study(config, [0], seeds, settings, args.jobs)
            print(line(f"{name}, {label}", rows), flush=True)
    print(f"2. episodes, default world, run seeds {run_seeds}, learning seeds {seeds}")
    for label, settings in (("600 episodes", fewer), ("1,000 episodes", default)):
        print(line(label, study(world, run_seeds, seeds, settings, args.jobs)), flush=True)
    print(f"({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
