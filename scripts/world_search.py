"""Search the world's open parameters for the paper's pattern, its fingerprints and its
reaching behaviour (Optuna).

    python scripts/world_search.py screen [--trials 300] [--actions 20000] [--workers 2]
                                          [--storage URL] [--study NAME]
    python scripts/world_search.py final [--top 5] [--seeds 0 1 2 3 4] [--storage URL]
    python scripts/world_search.py table [--storage URL]

The paper leaves the world open (camera, field, what happens at walls and after a
touch, how far back a touch reaches). This script lets a real optimiser choose:

1. ``screen``: Optuna's TPE sampler (seeded, multi-objective, with constraints)
   proposes worlds (:data:`berkeley.world_search.SPACE`, a forward pinhole camera, only
   the frames with the ball in the tables). Each is run on two seeds at a small size
   (``--actions``) and scored by :meth:`berkeley.fidelity.Fidelity.shortfalls`, summed
   into two objectives: Table 3 and the fingerprints. The paper's claims are the
   constraints (each ``<= 0`` is met): the rule of eq. (1) selects f3 alone, f2 dropped
   for its small variation, on both seeds (:func:`berkeley.world_search.selection_shortfall`)
   and on the paper's own tables at the world's image size; a world that meets both is
   then screened for reaching at a small training budget (:data:`SCREEN_REACH`): the
   paper's state, f3's intervals alone, must reach the ball
   (:func:`berkeley.world_search.reach_shortfall`; a world never screened for reaching
   counts as infeasible).
2. ``final``: the best few feasible worlds at the paper's size (58,223 actions) on
   several seeds, every target's figure, and reaching at full size on three learning
   seeds.
3. ``table``: write the screen and the finals as package data,
   ``berkeley/data/world_search.csv`` and ``berkeley/data/world_finals.csv``.

Where the study lives: ``--storage`` takes any Optuna storage URL; the default is a
journal file under ``search/`` (one machine: its workers share it, and a killed search
resumes where it stopped). For several machines give one database, e.g.
``--storage postgresql+psycopg2://user@host/db``: every machine runs the same command,
and a worker that dies mid-trial stops sending its heartbeat, so the trial is failed and
queued again (Optuna's ``RetryHeartbeatStaleTrialCallback``).

Optuna is an optional extra (``pip install -e '.[search]'``). Nothing here runs in CI
but the test of a study shared by two workers (``tests/test_world_search_storage.py``).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import multiprocessing
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from berkeley import paper
from berkeley.chimerge import chimerge
from berkeley.experiment import Dataset, run_experiment
from berkeley.features import FEATURE_IDS
from berkeley.fidelity import NEAR_ZERO, STRONG, fidelity
from berkeley.frames import table_frames
from berkeley.reaching import ReachSettings, learn_to_reach, mean_actions, random_baseline
from berkeley.reproduce import table4_samples
from berkeley.scenario import DEFAULT, Scenario
from berkeley.selection import blob_scales, select_features
from berkeley.states import state_spaces
from berkeley.stimulus import N_CLASSES
from berkeley.world_search import (
    SPACE,
    paper_selection,
    point_of,
    reach_shortfall,
    selection_shortfall,
    width_shortfall,
    world_from_params,
)

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "search"  # the default study and the finals' raw results (git-ignored)
FINALS = WORK / "finals.jsonl"
DATA = ROOT / "berkeley" / "data"
STUDY = "world-search-claims"  # the paper's claims as constraints (the earlier: -pinhole)
SCREEN_SEEDS = (0, 1)
TABLE3_KEYS = [f for f in STRONG] + [f"{f} visible" for f in STRONG] + list(NEAR_ZERO)
SCREEN_REACH = ReachSettings(episodes=300, eval_starts=100)  # one learning seed
FINAL_REACH_SEEDS = (0, 1, 2)
CONSTRAINTS = ("reach", "selection", "paper_selection")
HEARTBEAT_S = 10  # s; a database study: a worker silent for 3 heartbeats has died


def propose(trial: Any) -> dict[str, Any]:
    """The parameters of one world, drawn from :data:`berkeley.world_search.SPACE`."""
    p: dict[str, Any] = {}
    for name, (kind, *spec) in SPACE.items():
        if kind == "float":
            p[name] = trial.suggest_float(name, *spec)
        else:
            p[name] = trial.suggest_categorical(name, list(spec[0]))
    return p


def tables_of(world: Scenario, actions: int, seed: int) -> Dataset:
    """The frames of one world's run that enter the tables (its frame rule)."""
    data = run_experiment(
        actions,
        seed=seed,
        config=world.world,
        n_jobs=1,
        use_cache=False,
        **world.rules.as_kwargs(),
    )
    tables = table_frames(data, world.frames)
    if len(tables) < paper.TABLE4_EXAMPLES:  # too few to draw Table 4 from
        raise ValueError(f"only {len(tables)} frames in the tables (Table 4 has 2,381)")
    return tables


def measure(world: Scenario, actions: int, seed: int) -> tuple[dict[str, Any], Dataset]:
    """Run one world on one seed: every figure (plain data) and the frames in the tables."""
    start = time.perf_counter()
    tables = tables_of(world, actions, seed)
    fit = fidelity(tables, table4_samples(tables, seed=0), frames=world.frames)
    short = fit.shortfalls()
    size = (world.world.camera.width_px, world.world.camera.height_px)
    selection = select_features(
        tables.features, tables.stimulus, tables.series, ids=FEATURE_IDS,
        scale=blob_scales(tables.features, size),
    )  # fmt: skip
    rows = {row.id: row for row in selection.rows}
    red_x_variance = float(tables.feature("f1").var())
    figures = {
        "seed": seed,
        "seconds": round(time.perf_counter() - start, 2),
        "table3_shortfall": sum(short[k] for k in TABLE3_KEYS),
        "fingerprint_shortfall": sum(v for k, v in short.items() if k not in TABLE3_KEYS)
        + width_shortfall(red_x_variance),
        "selected": " ".join(selection.selected) or "none",
        "selection_shortfall": round(selection_shortfall(selection), 4),
        "paper_selected": " ".join(paper_selection(size).selected) or "none",
        "paper_selection_shortfall": round(selection_shortfall(paper_selection(size)), 4),
        "variation f2": round(rows["f2"].variation, 4),
        "variation f3": round(rows["f3"].variation, 4),
        "variance f1": round(red_x_variance, 1),
        "targets_met": sum(t["met"] for t in fit.targets()),
        "targets": len(fit.targets()),
        "series": fit.series_per_paper_run,
        "tvd": fit.tvd,
        "first_interval_share": fit.first_interval_share,
        **{f"ratio {k}": v for k, v in fit.variance_ratios.items()},
        "interval_draws": list(fit.interval_draws),
        **{f"r {f}": _num(fit.r[f]) for f in FEATURE_IDS},
        **{f"rvis {f}": _num(fit.r_visible[f]) for f in FEATURE_IDS},
    }
    return figures, tables


def reach(
    world: Scenario, tables: Dataset, seeds: tuple[int, ...], settings: ReachSettings
) -> dict[str, Any]:
    """The paper's state (f3's intervals on Table 4's sample) learned on ``seeds``: greedy
    success per seed, mean actions, the random policy's, and the shortfall."""
    config = world.world
    sample = table4_samples(tables, seed=0, n=1)[0]
    table4 = chimerge(
        sample.feature("f3"),
        sample.classes,
        significance=paper.SIGNIFICANCE,
        classes=range(1, N_CLASSES + 1),
    )
    name, space = next(iter(state_spaces("f3", table4, config).items()))
    runs = [learn_to_reach(config, name, space, s, settings) for s in seeds]
    walk = random_baseline(config, space, settings)
    success = [r.success_rate for r in runs]
    actions = mean_actions(np.concatenate([r.eval_lengths for r in runs]))
    walk_actions = mean_actions(walk.lengths)
    return {
        "reach_success": success,
        "reach_mean": float(np.mean(success)),
        "reach_actions": round(actions, 2),
        "random_success": walk.success_rate,
        "random_actions": round(walk_actions, 2),
        "reach_shortfall": reach_shortfall(float(np.mean(success)), actions, walk_actions),
    }


def _num(x: float) -> float | None:
    return None if math.isnan(x) else round(x, 4)


# ----------------------------------------------------------------------------- screen


def storage(url: str | None, heartbeat: int = HEARTBEAT_S) -> Any:
    """The study's storage: a journal file under ``search/`` (``None``), a journal file
    (``journal:PATH``), or any database URL Optuna takes, with a heartbeat so that a
    dead worker's trial is queued again."""
    import optuna
    from optuna.storages.journal import JournalFileBackend

    if url is None or url.startswith("journal:"):
        path = WORK / "world_search.journal" if url is None else Path(url[len("journal:") :])
        path.parent.mkdir(parents=True, exist_ok=True)
        return optuna.storages.JournalStorage(JournalFileBackend(str(path)))
    return optuna.storages.RDBStorage(
        url,
        heartbeat_interval=heartbeat,
        grace_period=3 * heartbeat,
        heartbeat_stale_trial_callback=optuna.storages.RetryHeartbeatStaleTrialCallback(),
    )


def study(url: str | None, name: str, seed: int, heartbeat: int = HEARTBEAT_S) -> Any:
    """The study, created if missing; ``seed`` seeds this process's sampler."""
    import optuna

    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=30, multivariate=True)
    return optuna.create_study(
        study_name=name,
        storage=storage(url, heartbeat),
        directions=["minimize", "minimize"],
        sampler=sampler,
        load_if_exists=True,
    )


def objective(actions: int):
    """Two shortfalls to minimise, and the paper's claims as constraints (each ``<= 0``):
    reaching, the selection on our data, the selection on the paper's tables."""

    def run(trial: Any) -> tuple[float, float]:
        try:
            world = world_from_params(propose(trial), name=f"trial {trial.number}")
            measured = [measure(world, actions, seed) for seed in SCREEN_SEEDS]
        except ValueError as error:  # an impossible world (invalid geometry, too few rows)
            trial.set_user_attr("error", f"{type(error).__name__}: {error}")
            for key in CONSTRAINTS:
                trial.set_constraint(key, 1.0)
            return 100.0, 100.0
        for figures, _ in measured:
            trial.set_user_attr(f"seed{figures['seed']}", figures)
        t3 = float(np.mean([f["table3_shortfall"] for f, _ in measured]))
        fp = float(np.mean([f["fingerprint_shortfall"] for f, _ in measured]))
        # the paper's claims, worst seed: the selection on our data and on its own tables
        selection = max(f["selection_shortfall"] for f, _ in measured)
        trial.set_constraint("selection", selection)
        trial.set_constraint("paper_selection", measured[0][0]["paper_selection_shortfall"])
        shortfall = 1.0  # not screened for reaching: infeasible
        if selection <= 0:  # the claims come before the fingerprints: every such world
            reached = reach(world, measured[0][1], (0,), SCREEN_REACH)
            trial.set_user_attr("reach", reached)
            shortfall = reached["reach_shortfall"]
        trial.set_constraint("reach", shortfall)
        return t3, fp

    return run


def _worker(
    url: str | None, name: str, worker: int, trials: int, actions: int, heartbeat: int
) -> None:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    seed = 1000 + worker  # each worker's sampler has its own seed
    s = study(url, name, seed=seed, heartbeat=heartbeat)
    while _finished(s) < trials:  # each worker takes one trial at a time until all are done
        s.optimize(objective(actions), n_trials=1)


def _finished(s: Any) -> int:
    import optuna

    return sum(t.state == optuna.trial.TrialState.COMPLETE for t in s.get_trials(deepcopy=False))


# Where the screen started (enqueued as its first trials): the library's default world of
# the time and the earlier screen's (world-search-pinhole) three worlds with the highest
# r(f3) that reached, each moved to the smallest image the paper's selection allows (48 x 36).
KNOWN = [
    {"wall_height": 0.52, "camera_share": 0.33, "hfov_deg": 140.14, "tilt_deg": 4.45,
     "forward": 0.13, "res": "48x36", "field_length": 3.57, "field_aspect": 0.94,
     "ball_wall_margin": 0.9, "clearance_share": 0.26, "wall_policy": "keep", "memory": 50,
     "after_touch": "respawn"},
    {"wall_height": 0.69, "camera_share": 0.44, "hfov_deg": 141.72, "tilt_deg": -5.3,
     "forward": 0.14, "res": "48x36", "field_length": 3.35, "field_aspect": 0.87,
     "ball_wall_margin": 0.98, "clearance_share": 0.1, "wall_policy": "keep", "memory": 20,
     "after_touch": "respawn"},
    {"wall_height": 0.73, "camera_share": 0.4, "hfov_deg": 142.94, "tilt_deg": -6.03,
     "forward": 0.15, "res": "48x36", "field_length": 3.08, "field_aspect": 0.89,
     "ball_wall_margin": 0.96, "clearance_share": 0.04, "wall_policy": "keep", "memory": 20,
     "after_touch": "respawn"},
    {"wall_height": 0.81, "camera_share": 0.37, "hfov_deg": 140.07, "tilt_deg": -9.21,
     "forward": 0.15, "res": "48x36", "field_length": 3.14, "field_aspect": 0.92,
     "ball_wall_margin": 0.93, "clearance_share": 0.0, "wall_policy": "keep", "memory": 30,
     "after_touch": "respawn"},
]  # fmt: skip


def screen(
    url: str | None,
    name: str,
    trials: int,
    actions: int,
    workers: int,
    heartbeat: int = HEARTBEAT_S,
) -> None:
    """Run the screen until the study holds ``trials`` complete trials."""
    s = study(url, name, seed=0, heartbeat=heartbeat)
    _requeue_stale(s, url)
    if not s.trials:
        for point in KNOWN:
            s.enqueue_trial(point)
    procs = [
        multiprocessing.Process(
            target=_worker, args=(url, name, k, trials, actions, heartbeat), name=f"worker-{k}"
        )
        for k in range(workers)
    ]
    for proc in procs:
        proc.start()
    for proc in procs:
        proc.join()


def _requeue_stale(s: Any, url: str | None) -> None:
    """A journal study has no heartbeat: trials a killed ``screen`` left running are
    failed and queued again when the next ``screen`` starts (one ``screen`` owns a
    journal at a time). A database study does this itself through its heartbeat."""
    import optuna

    if url is not None and not url.startswith("journal:"):
        return
    for t in s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        s._storage.set_trial_state_values(t._trial_id, optuna.trial.TrialState.FAIL)
        s.enqueue_trial(t.params, skip_if_exists=False)


# ----------------------------------------------------------------------------- finals


def ranked(s: Any) -> list[Any]:
    """Complete trials, feasible first (reaching screened and met), then fewest
    shortfalls summed over both objectives."""
    done = [t for t in s.trials if t.values is not None and "error" not in t.user_attrs]
    return sorted(done, key=lambda t: (not _feasible(t), sum(t.values)))


def _feasible(t: Any) -> bool:
    """Every claim met: reaching screened and met, and both selections (our data, the
    paper's tables) as the paper's."""
    reached = t.user_attrs.get("reach", {}).get("reach_shortfall", 9.0) <= 0
    seeds = [t.user_attrs[f"seed{k}"] for k in SCREEN_SEEDS if f"seed{k}" in t.user_attrs]
    chosen = bool(seeds) and all(
        s.get("selection_shortfall", 9.0) <= 0 and s.get("paper_selection_shortfall", 9.0) <= 0
        for s in seeds
    )
    return reached and chosen


def rounded(params: dict[str, Any]) -> dict[str, Any]:
    """A screened world's parameters to two decimals: the finals, and the default world
    taken from them, are worlds a person can write down."""
    return {k: round(v, 2) if isinstance(v, float) else v for k, v in params.items()}


def final(
    url: str | None,
    name: str,
    top: int,
    seeds: list[int],
    default: bool,
    trials: list[int] | None = None,
) -> None:
    """The ``top`` best worlds (rounded) at the paper's size on ``seeds``, with reaching at
    full size (appended, resumable: a (trial, seed) already in the file is not run again);
    ``trials`` names the screened worlds instead of the ``top`` (e.g. to run several
    ``final`` processes side by side, each on its own worlds); with ``default``, the
    library's default scenario instead (:data:`berkeley.scenario.DEFAULT`, run as stored,
    recorded with its point, :func:`berkeley.world_search.point_of`), as trial ``-1``."""
    have = set()
    if FINALS.exists():
        have = {(r["trial"], r["seed"]) for r in map(json.loads, FINALS.read_text().splitlines())}
    if default:
        worlds = [(-1, point_of(DEFAULT), DEFAULT)]
    else:
        chosen = ranked(study(url, name, seed=0))
        chosen = [t for t in chosen if t.number in trials] if trials else chosen[:top]
        points = [(t.number, rounded(t.params)) for t in chosen]
        worlds = [(n, p, world_from_params(p, name=f"trial {n}")) for n, p in points]
    for number, params, world in worlds:
        for seed in seeds:
            if (number, seed) in have:
                continue
            figures, tables = measure(world, paper.RANDOM_ACTIONS, seed)
            figures |= reach(world, tables, FINAL_REACH_SEEDS, ReachSettings())
            WORK.mkdir(exist_ok=True)
            with FINALS.open("a") as out:
                out.write(json.dumps({"trial": number, "params": params, **figures}) + "\n")
            print(
                f"trial {number} seed {seed}: {figures['targets_met']}/"
                f"{figures['targets']} targets, reach {figures['reach_mean']:.0%} in "
                f"{figures['reach_actions']} actions (random {figures['random_actions']})"
            )


# ------------------------------------------------------------------------------ table


def table(url: str | None, name: str) -> None:
    """Write the screen (one row per trial) and the finals as package data."""
    s = study(url, name, seed=0)
    rows = []
    front = {t.number for t in s.best_trials}
    for t in s.trials:
        if t.values is None or "error" in t.user_attrs:
            continue
        runs = [t.user_attrs[f"seed{k}"] for k in SCREEN_SEEDS]
        row = {"trial": t.number, "pareto": int(t.number in front)}
        row |= {
            "table3_shortfall": round(t.values[0], 4),
            "fingerprint_shortfall": round(t.values[1], 4),
        }
        row |= {k: t.params.get(k, "") for k in SPACE}
        row |= _mean_figures(runs)
        reached = t.user_attrs.get("reach", {})
        row |= {k: _flat(reached.get(k, "")) for k in _REACH_KEYS}
        rows.append(row)
    _write(DATA / "world_search.csv", rows)
    if FINALS.exists():
        out = []
        for r in map(json.loads, FINALS.read_text().splitlines()):
            flat = {"trial": r["trial"], "seed": r["seed"]}
            flat |= {k: r["params"].get(k, "") for k in SPACE}
            flat |= {k: _flat(v) for k, v in r.items() if k not in ("trial", "seed", "params")}
            out.append(flat)
        _write(DATA / "world_finals.csv", out)
    print(f"{len(rows)} screened worlds, {len(front)} on the Pareto front")


_REACH_KEYS = ("reach_success", "reach_mean", "reach_actions", "random_actions", "reach_shortfall")


def _flat(value: Any) -> Any:
    return " ".join(map(str, value)) if isinstance(value, list) else value


def _mean_figures(runs: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {"seconds": round(sum(r["seconds"] for r in runs), 1)}
    keys = [
        "targets_met",
        "series",
        "tvd",
        "first_interval_share",
        "ratio f2/f1",
        "ratio f5/f4",
        "ratio f8/f7",
        "variation f2",
        "variation f3",
        "variance f1",
    ]
    keys += [f"r {f}" for f in FEATURE_IDS] + [f"rvis {f}" for f in FEATURE_IDS]
    for key in keys:
        values = [r[key] for r in runs if r.get(key) is not None]
        out[key] = round(float(np.mean(values)), 4) if values else ""
    out["intervals"] = " ".join(str(r["interval_draws"][0]) for r in runs)
    out["selected"] = " / ".join(r.get("selected", "") for r in runs)
    out["selection_shortfall"] = max(r.get("selection_shortfall", 9.0) for r in runs)
    out["paper_selected"] = runs[0].get("paper_selected", "")
    return out


def _write(path: Path, rows: list[dict[str, Any]]) -> None:
    """Write ``rows`` as CSV atomically: a crash mid-write never leaves half a table."""
    names: list[str] = []
    for row in rows:
        names += [k for k in row if k not in names]
    partial = path.with_suffix(".csv.partial")
    with partial.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=names)
        writer.writeheader()
        writer.writerows(rows)
    partial.replace(path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    commands = {name: sub.add_parser(name) for name in ("screen", "final", "table")}
    for command in commands.values():
        command.add_argument("--storage", default=None, help="Optuna storage URL (journal file)")
        command.add_argument("--study", default=STUDY, help=f"the study's name ({STUDY})")
    commands["screen"].add_argument("--trials", type=int, default=300)
    commands["screen"].add_argument("--actions", type=int, default=20_000)
    commands["screen"].add_argument("--workers", type=int, default=2)
    commands["screen"].add_argument(
        "--heartbeat", type=int, default=HEARTBEAT_S, help="s between a database worker's beats"
    )
    commands["final"].add_argument("--top", type=int, default=5)
    commands["final"].add_argument("--trials", type=int, nargs="+", default=None)
    commands["final"].add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    commands["final"].add_argument(
        "--default", action="store_true", help="the library's default scenario (as trial -1)"
    )
    args = parser.parse_args(argv)
    if args.command == "screen":
        screen(args.storage, args.study, args.trials, args.actions, args.workers, args.heartbeat)
    elif args.command == "final":
        final(args.storage, args.study, args.top, args.seeds, args.default, args.trials)
    else:
        table(args.storage, args.study)
    return 0


if __name__ == "__main__":
    sys.exit(main())
