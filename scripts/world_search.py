"""Search the world's open parameters for the paper's pattern and fingerprints (Optuna).

    python scripts/world_search.py screen [--trials 400] [--actions 20000] [--workers 2]
    python scripts/world_search.py final [--top 5] [--seeds 0 1 2 3 4]
    python scripts/world_search.py table

The paper leaves the world open (camera, field, what happens at walls and after a
touch, how far back a touch reaches). This script lets a real optimiser choose:

1. ``screen``: Optuna's TPE sampler (seeded, multi-objective) proposes worlds; each is
   run on two seeds at a small size (20,000 actions) and scored by
   :meth:`berkeley.fidelity.Fidelity.shortfalls`, the distance from each target (0 when
   met), summed into two objectives: Table 3 (the six strong signs at half the paper's
   strength on every frame and on visible frames, f1, f4, f7 near zero) and the
   fingerprints (series count, class shares, ball in view, Table 2's ratios, interval
   counts). Their Pareto front is the trade-off notebook 06 shows. Workers are separate
   processes sharing one study on disk (Optuna's journal file), so both cores are busy
   and a killed search resumes where it stopped.
2. ``final``: the best few worlds at the paper's size (58,223 actions) on several
   seeds, with every target's figure.
3. ``table``: write the screen and the finals as package data,
   ``berkeley/data/world_search.csv`` and ``berkeley/data/world_finals.csv``.

Optuna is an optional extra (``pip install -e '.[search]'``). Nothing here runs in the
tests or in CI.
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
from berkeley.experiment import run_experiment
from berkeley.features import FEATURE_IDS
from berkeley.fidelity import NEAR_ZERO, STRONG, fidelity
from berkeley.reproduce import table4_samples
from berkeley.world_search import SPACE, parameters_for, world_from_params

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "search"  # the study and the finals' raw results (git-ignored)
JOURNAL = WORK / "world_search.journal"
FINALS = WORK / "finals.jsonl"
DATA = ROOT / "berkeley" / "data"
STUDY = "world-search-v2"
SCREEN_SEEDS = (0, 1)
TABLE3_KEYS = [f for f in STRONG] + [f"{f} visible" for f in STRONG] + list(NEAR_ZERO)


def propose(trial: Any) -> dict[str, Any]:
    """The parameters of one world, drawn from :data:`berkeley.world_search.SPACE`
    (define-by-run: each camera model has its own parameters)."""
    p: dict[str, Any] = {"model": trial.suggest_categorical("model", list(SPACE["model"][1]))}
    for name in parameters_for(p["model"]):
        if name == "model":
            continue
        kind, *spec = SPACE[name]
        if kind == "float":
            p[name] = trial.suggest_float(name, *spec)
        else:
            p[name] = trial.suggest_categorical(name, list(spec[0]))
    return p


def measure(p: dict[str, Any], actions: int, seed: int) -> dict[str, Any]:
    """Run one world on one seed and return every figure (plain data)."""
    config, options = world_from_params(p)
    start = time.perf_counter()
    data = run_experiment(actions, seed=seed, config=config, n_jobs=1, use_cache=False, **options)
    if len(data) < paper.TABLE4_EXAMPLES // 4:  # too few to sample Table 4 from
        raise ValueError(f"only {len(data)} rows (Table 4 has {paper.TABLE4_EXAMPLES})")
    fit = fidelity(data, table4_samples(data, seed=0))
    short = fit.shortfalls()
    return {
        "seed": seed,
        "seconds": round(time.perf_counter() - start, 2),
        "table3_shortfall": sum(short[k] for k in TABLE3_KEYS),
        "fingerprint_shortfall": sum(v for k, v in short.items() if k not in TABLE3_KEYS),
        "targets_met": sum(t["met"] for t in fit.targets()),
        "targets": len(fit.targets()),
        "series": fit.series_per_paper_run,
        "tvd": fit.tvd,
        "ball_visible": fit.ball_visible,
        **{f"ratio {k}": v for k, v in fit.variance_ratios.items()},
        "interval_draws": list(fit.interval_draws),
        **{f"r {f}": _num(fit.r[f]) for f in FEATURE_IDS},
        **{f"rvis {f}": _num(fit.r_visible[f]) for f in FEATURE_IDS},
    }


def _num(x: float) -> float | None:
    return None if math.isnan(x) else round(x, 4)


# ----------------------------------------------------------------------------- screen


def _storage() -> Any:
    import optuna
    from optuna.storages.journal import JournalFileBackend

    WORK.mkdir(exist_ok=True)
    return optuna.storages.JournalStorage(JournalFileBackend(str(JOURNAL)))


def _study(seed: int) -> Any:
    import optuna

    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=40, multivariate=True)
    return optuna.create_study(
        study_name=STUDY,
        storage=_storage(),
        directions=["minimize", "minimize"],
        sampler=sampler,
        load_if_exists=True,
    )


def _objective(actions: int):
    def objective(trial: Any) -> tuple[float, float]:
        p = propose(trial)
        try:
            runs = [measure(p, actions, seed) for seed in SCREEN_SEEDS]
        except Exception as error:  # an impossible world (invalid geometry, too few rows)
            trial.set_user_attr("error", f"{type(error).__name__}: {error}")
            return 100.0, 100.0
        for run in runs:
            trial.set_user_attr(f"seed{run['seed']}", run)
        t3 = float(np.mean([r["table3_shortfall"] for r in runs]))
        fp = float(np.mean([r["fingerprint_shortfall"] for r in runs]))
        return t3, fp

    return objective


def _worker(worker: int, trials: int, actions: int) -> None:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = _study(seed=1000 + worker)  # each worker's sampler has its own seed
    done = sum(t.state.is_finished() for t in study.trials)
    left = max(0, trials - done)
    study.optimize(_objective(actions), n_trials=left // 2 + (worker < left % 2))


# The world the fingerprints issue measured by hand (a 64 x 32 panorama, a 4.0 x 3.2 m
# field, series kept across walls, a memory of 40 frames): the search starts from it.
KNOWN = {
    "model": "panoramic",
    "wall_height": 0.4,
    "camera_share": 0.375,
    "width_px": 64,
    "height_px": 32,
    "vfov_deg": 90.0,
    "tilt_deg": 0.0,
    "forward": 0.1,
    "field_length": 4.0,
    "field_aspect": 0.8,
    "ball_wall_margin": 0.6,
    "clearance_share": 0.116,
    "wall_policy": "keep",
    "memory": 40,
    "after_touch": "respawn",
}


def screen(trials: int, actions: int, workers: int) -> None:
    """Run the screen until the study holds ``trials`` finished trials."""
    study = _study(seed=0)
    if not any(t.params == KNOWN for t in study.trials):
        study.enqueue_trial(KNOWN)
    procs = [
        multiprocessing.Process(target=_worker, args=(k, trials, actions)) for k in range(workers)
    ]
    for proc in procs:
        proc.start()
    for proc in procs:
        proc.join()


# ----------------------------------------------------------------------------- finals


def ranked(study: Any) -> list[Any]:
    """Finished trials, best first: fewest shortfalls summed over both objectives."""
    done = [t for t in study.trials if t.values is not None and "error" not in t.user_attrs]
    return sorted(done, key=lambda t: sum(t.values))


def rounded(params: dict[str, Any]) -> dict[str, Any]:
    """A screened world's parameters to two decimals: the finals, and the default world
    taken from them, are worlds a person can write down."""
    return {k: round(v, 2) if isinstance(v, float) else v for k, v in params.items()}


def final(top: int, seeds: list[int]) -> None:
    """The ``top`` best worlds (rounded) at the paper's size on ``seeds`` (appended,
    resumable: a (trial, seed) already in the file is not run again)."""
    study = _study(seed=0)
    have = set()
    if FINALS.exists():
        have = {(r["trial"], r["seed"]) for r in map(json.loads, FINALS.read_text().splitlines())}
    for trial in ranked(study)[:top]:
        params = rounded(trial.params)
        for seed in seeds:
            if (trial.number, seed) in have:
                continue
            run = measure(params, paper.RANDOM_ACTIONS, seed)
            with FINALS.open("a") as out:
                out.write(json.dumps({"trial": trial.number, "params": params, **run}) + "\n")
            print(
                f"trial {trial.number} seed {seed}: {run['targets_met']}/{run['targets']} targets"
            )


# ------------------------------------------------------------------------------ table


def table() -> None:
    """Write the screen (one row per trial) and the finals as package data."""
    study = _study(seed=0)
    rows = []
    front = {t.number for t in study.best_trials}
    for t in study.trials:
        if t.values is None or "error" in t.user_attrs:
            continue
        runs = [t.user_attrs[f"seed{s}"] for s in SCREEN_SEEDS]
        row = {"trial": t.number, "pareto": int(t.number in front)}
        row |= {
            "table3_shortfall": round(t.values[0], 4),
            "fingerprint_shortfall": round(t.values[1], 4),
        }
        row |= {k: t.params.get(k, "") for k in _param_names(study)}
        row |= _mean_figures(runs)
        rows.append(row)
    _write(DATA / "world_search.csv", rows)
    if FINALS.exists():
        finals = [json.loads(line) for line in FINALS.read_text().splitlines()]
        out = []
        for r in finals:
            flat = {"trial": r["trial"], "seed": r["seed"]}
            flat |= {k: r["params"].get(k, "") for k in _param_names(study)}
            flat |= {k: v for k, v in r.items() if k not in ("trial", "seed", "params")}
            flat["interval_draws"] = " ".join(map(str, r["interval_draws"]))
            out.append(flat)
        _write(DATA / "world_finals.csv", out)
    print(f"{len(rows)} screened worlds, {len(front)} on the Pareto front")


def _param_names(study: Any) -> list[str]:
    names: list[str] = []
    for t in study.trials:
        names += [k for k in t.params if k not in names]
    return names


def _mean_figures(runs: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {"seconds": round(sum(r["seconds"] for r in runs), 1)}
    keys = [
        "targets_met",
        "series",
        "tvd",
        "ball_visible",
        "ratio f2/f1",
        "ratio f5/f4",
        "ratio f8/f7",
    ]
    keys += [f"r {f}" for f in FEATURE_IDS] + [f"rvis {f}" for f in FEATURE_IDS]
    for key in keys:
        values = [r[key] for r in runs if r[key] is not None]
        out[key] = round(float(np.mean(values)), 4) if values else ""
    out["intervals"] = " ".join(str(r["interval_draws"][0]) for r in runs)
    return out


def _write(path: Path, rows: list[dict[str, Any]]) -> None:
    names: list[str] = []
    for row in rows:
        names += [k for k in row if k not in names]
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=names)
        writer.writeheader()
        writer.writerows(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("screen")
    s.add_argument("--trials", type=int, default=400)
    s.add_argument("--actions", type=int, default=20_000)
    s.add_argument("--workers", type=int, default=2)
    f = sub.add_parser("final")
    f.add_argument("--top", type=int, default=5)
    f.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    sub.add_parser("table")
    args = parser.parse_args(argv)
    if args.command == "screen":
        screen(args.trials, args.actions, args.workers)
    elif args.command == "final":
        final(args.top, args.seeds)
    else:
        table()
    return 0


if __name__ == "__main__":
    sys.exit(main())
