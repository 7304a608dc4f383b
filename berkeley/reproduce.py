"""Reproduce the paper end to end: the pipeline behind ``berkeley reproduce``.

1. the experiment: 58,223 random actions, the touch-ended series (:mod:`experiment`);
2. Table 2 (variance) and Table 3 (r, eq. 1) beside the paper's, and the selection;
3. Table 4: ChiMerge (eq. 2) at 0.95 on a sample of the paper's size, Figure 4, and the
   number of intervals against the number of examples;
4. behaviour: Q-learning (eq. 3) on the paper's state (the selected feature's intervals)
   and on one that adds the ball's side, greedy success from fixed starts over several
   seeds beside a random policy; learning curves; Figure 5 (a learned reaching series).

:func:`run` returns all of it as one :class:`Results`; :mod:`berkeley.report` writes
``results.json``, ``report.md`` and the figures (drawn by :mod:`berkeley.plotting`) from
it, and :func:`reproduce` does both. The same seed gives the same ``results.json``
(apart from ``elapsed_s``).

The world, the experiment's series rules and the frame rule, which frames enter
Tables 2-4 (:mod:`berkeley.frames`), are one scenario (:mod:`berkeley.scenario`; the
default's rule: only the frames with the ball in view). How the Table 4 sample is
drawn (the paper does not say): 2,381 rows uniformly at random, without replacement,
from those frames (:func:`table4_sample`); the further Table-4-sized samples that
count ChiMerge's intervals (:func:`table4_samples`) take seeds derived from the run's
seed by :class:`numpy.random.SeedSequence`, as the experiment's lives do.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from berkeley import paper, report
from berkeley._validate import check_instance, check_int, check_seed
from berkeley.chimerge import ChiMergeResult, chimerge
from berkeley.config import WorldConfig
from berkeley.experiment import Dataset, run_experiment
from berkeley.features import FEATURE_IDS, FEATURE_NAMES
from berkeley.fidelity import INTERVAL_DRAWS, fidelity
from berkeley.frames import table_frames
from berkeley.reaching import (
    ReachSettings,
    compare_state_spaces,
    greedy_episode,
    random_baseline,
)
from berkeley.results import Analysis, Behaviour, Results
from berkeley.scenario import DEFAULT, Scenario
from berkeley.scenario import scenario as stored_scenario
from berkeley.selection import PAPER_FEATURE, SelectionResult, blob_scales, select_features
from berkeley.states import state_spaces
from berkeley.stimulus import N_CLASSES

__all__ = [
    "MIN_ACTIONS",
    "Results",
    "intervals_against_examples",
    "reproduce",
    "run",
    "state_feature",
    "table4_sample",
    "table4_samples",
]

# Fewer random actions than this can leave no touch-ended series to correlate (about one
# action in 70 touches the ball: 1,000 actions give some 14 series, 100 give one or none).
MIN_ACTIONS = 1000
MIN_TABLE_FRAMES = 3  # fewer frames in the tables cannot be correlated
Q_SEEDS = (0, 1, 2)
SAMPLE_SIZES = (250, 500, 1000, paper.TABLE4_EXAMPLES, 5000, 10_000, 20_000)


def reproduce(
    actions: int = paper.RANDOM_ACTIONS,
    *,
    out: Path | str = "results",
    progress: bool = True,
    **options: Any,
) -> Results:
    """Run the whole paper (:func:`run`, which ``options`` go to: ``seed``,
    ``scenario``, ``n_jobs``, ``use_cache``, ``settings``, ``q_seeds``); write figures,
    ``report.md`` and ``results.json`` to ``out`` (:func:`berkeley.report.write`)."""
    results = run(actions, progress=progress, **options)
    text = report.write(results, out)
    if progress:
        print(text)
    return results


def run(
    actions: int = paper.RANDOM_ACTIONS,
    *,
    seed: int = 0,
    scenario: Scenario | str = DEFAULT,
    n_jobs: int | None = None,
    use_cache: bool = True,
    progress: bool = True,
    settings: ReachSettings | None = None,
    q_seeds: tuple[int, ...] = Q_SEEDS,
) -> Results:
    """The pipeline: experiment, selection (eq. 1), ChiMerge (eq. 2), Q-learning (eq. 3).

    ``scenario`` is the world every stage sees, the experiment's series rules and the
    frame rule, which frames enter Tables 2-4 (:mod:`berkeley.scenario`; a stored one by
    name, the library's default when not given); ``n_jobs`` the workers of the
    experiment and of the Q-learning runs.
    """
    actions = check_int("actions", actions, minimum=MIN_ACTIONS)
    seed = check_seed("seed", seed)
    started = time.perf_counter()
    if isinstance(scenario, str):
        scenario = stored_scenario(scenario)
    scenario = check_instance("scenario", scenario, Scenario)
    config, frames = scenario.world, scenario.frames
    settings = (
        ReachSettings() if settings is None else check_instance("settings", settings, ReachSettings)
    )

    _say(progress, f"1/4 experiment: {actions} random actions (seed {seed}, {scenario.name})")
    data = run_experiment(
        actions,
        seed=seed,
        config=config,
        n_jobs=n_jobs,
        use_cache=use_cache,
        progress=progress,
        **scenario.rules.as_kwargs(),
    )
    _say(progress, f"    {data.n_series} touch-ended series, {len(data)} steps")
    if len(data) == 0 or np.ptp(data.stimulus) == 0:
        raise ValueError(
            f"{actions} random actions (seed {seed}) gave {data.n_series} touch-ended series "
            f"of {len(data)} steps: too few to correlate; use more actions"
        )

    tables = _tables(data, frames)
    analysis = _analyse(tables, config, seed, progress, frames)
    _say(progress, "4/4 Q-learning (eq. 3) on the constructed states")
    behaviour = _behave(config, analysis.state_feature, analysis.table4, settings, q_seeds, n_jobs)
    return Results(
        scenario=scenario,
        settings=settings,
        seed=seed,
        data=data,
        tables=tables,
        selection=analysis.selection,
        fit=analysis.fit,
        state_feature=analysis.state_feature,
        sample=analysis.sample,
        table4=analysis.table4,
        growth=analysis.growth,
        spaces=behaviour.spaces,
        runs=behaviour.runs,
        random_run=behaviour.random_run,
        episode=behaviour.episode,
        episode_space=behaviour.episode_space,
        elapsed_s=round(time.perf_counter() - started, 1),
    )


def _tables(data: Dataset, frames: str) -> Dataset:
    """The frames the frame rule lets into Tables 2-4 (:func:`berkeley.frames.table_frames`)."""
    tables = table_frames(data, frames)
    if len(tables) < MIN_TABLE_FRAMES or np.ptp(tables.stimulus) == 0:
        raise ValueError(
            f"frames={frames!r} lets {len(tables)} of {len(data)} steps into the tables: "
            "too few to correlate; use more actions"
        )
    return tables


def _analyse(
    tables: Dataset, config: WorldConfig, seed: int, progress: bool, frames: str
) -> Analysis:
    """Steps 2 and 3 on the frames in the tables."""
    _say(progress, f"2/4 feature selection (eq. 1): Tables 2 and 3 on {len(tables)} frames")
    selection = _select(tables, config)
    chosen = state_feature(selection)
    samples = table4_samples(tables, seed)
    fit = fidelity(tables, samples, frames=frames)
    _say(progress, f"3/4 ChiMerge (eq. 2) on {chosen}: Table 4")
    table4 = _chimerge(samples[0], chosen)
    sizes = [n for n in SAMPLE_SIZES if n < len(tables)] + [len(tables)]
    counts = intervals_against_examples(tables, chosen, sizes, seeds=(seed,))
    growth = [(n, c[0]) for n, c in zip(sizes, counts, strict=True)]
    return Analysis(
        selection=selection,
        fit=fit,
        state_feature=chosen,
        sample=samples[0],
        table4=table4,
        growth=growth,
    )


def _behave(
    config: WorldConfig,
    feature: str,
    table4: ChiMergeResult,
    settings: ReachSettings,
    q_seeds: tuple[int, ...],
    n_jobs: int | None,
) -> Behaviour:
    """Step 4: the state spaces, the Q-learning runs, the random policy's run and
    Figure 5's episode."""
    spaces = state_spaces(feature, table4, config)
    runs = compare_state_spaces(config, spaces, q_seeds, settings, n_jobs=n_jobs)
    random_run = random_baseline(config, next(iter(spaces.values())), settings)
    best = max(runs, key=lambda n: np.mean([r.success_rate for r in runs[n]]))
    start = settings.starts()[0]
    episode = greedy_episode(config, spaces[best], runs[best][0].q, start, settings.max_steps)
    return Behaviour(
        spaces=spaces, runs=runs, random_run=random_run, episode=episode, episode_space=best
    )


def table4_sample(dataset: Dataset, seed: int = 0) -> Dataset:
    """The rows ChiMerge sees for Table 4: a uniform sample of the paper's size (2,381),
    or every row when there are fewer."""
    n = min(paper.TABLE4_EXAMPLES, len(dataset))
    return dataset.sample(n, seed)


def table4_samples(dataset: Dataset, seed: int = 0, n: int = INTERVAL_DRAWS) -> list[Dataset]:
    """``n`` Table-4-sized samples: Table 4's own (``seed``), then ``n - 1`` more from
    seeds that :class:`numpy.random.SeedSequence` derives from ``seed``."""
    seed = check_seed("seed", seed)
    n = check_int("n", n, minimum=1)
    children = np.random.SeedSequence(seed).spawn(n - 1)
    seeds = [seed] + [int(child.generate_state(1)[0]) for child in children]
    return [table4_sample(dataset, s) for s in seeds]


def intervals_against_examples(
    dataset: Dataset, feature: str, sizes: Sequence[int], seeds: Sequence[int] = (0,)
) -> list[list[int]]:
    """ChiMerge's interval count (eq. 2, significance 0.95) on ``feature`` in samples of
    each size: one count per seed (a single one where a size is the whole dataset)."""
    sizes = [check_int("sizes", n, minimum=1, maximum=len(dataset)) for n in sizes]
    seeds = [check_seed("seeds", s) for s in seeds]
    return [
        [
            _chimerge(dataset.sample(n, s), feature).n_intervals
            for s in _seeds_for(n, dataset, seeds)
        ]
        for n in sizes
    ]


def _seeds_for(n: int, dataset: Dataset, seeds: list[int]) -> list[int]:
    """Every seed, or one where a sample of ``n`` is the whole dataset (all draws equal)."""
    return seeds if n < len(dataset) else seeds[:1]


def state_feature(selection: SelectionResult) -> str:
    """The feature the states are cut from: always f3, the paper's
    (:data:`berkeley.selection.PAPER_FEATURE`), because the paper's state is what step 4
    tests. Whether our rule selects f3 (alone, with others, or nothing) is a finding the
    report states (:func:`berkeley.selection.verdict`), never a reason to cut another
    feature."""
    check_instance("selection", selection, SelectionResult)
    return PAPER_FEATURE


def _select(data: Dataset, config: WorldConfig) -> SelectionResult:
    image_size = (config.camera.width_px, config.camera.height_px)
    return select_features(
        data.features,
        data.stimulus,
        data.series,
        names=FEATURE_NAMES,
        ids=FEATURE_IDS,
        scale=blob_scales(data.features, image_size),
    )


def _chimerge(data: Dataset, feature: str) -> ChiMergeResult:
    return chimerge(
        data.feature(feature),
        data.classes,
        significance=paper.SIGNIFICANCE,
        classes=range(1, N_CLASSES + 1),
    )


def _say(enabled: bool, text: str) -> None:
    if enabled:
        print(text, flush=True)
