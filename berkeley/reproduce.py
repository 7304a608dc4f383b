"""Reproduce the paper end to end: ``berkeley reproduce``.

1. the experiment: 58,223 random actions, the touch-ended series (:mod:`experiment`);
2. Table 2 (variance) and Table 3 (r, eq. 1) beside the paper's, and the selection;
3. Table 4: ChiMerge (eq. 2) at 0.95 on a sample of the paper's size, Figure 4, and the
   number of intervals against the number of examples;
4. behaviour: Q-learning (eq. 3) on the paper's state (the selected feature's intervals)
   and on one that adds the ball's side, greedy success from fixed starts over several
   seeds beside a random policy; learning curves; Figure 5 (a learned reaching series).

Everything goes to ``out/``: PNG figures, ``report.md`` and ``results.json``. The same
seed gives the same ``results.json`` (apart from ``elapsed_s``).

How the Table 4 sample is drawn (the paper does not say): 2,381 rows uniformly at
random, without replacement, from all steps of all touch-ended series
(:func:`berkeley.fidelity.table4_sample`).
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from berkeley import paper, plotting
from berkeley._validate import check_instance, check_int, check_seed
from berkeley.cameras import make_camera
from berkeley.chimerge import ChiMergeResult, chimerge
from berkeley.config import WorldConfig
from berkeley.experiment import (
    AFTER_TOUCH,
    MEMORY,
    WALL_POLICY,
    Dataset,
    run_experiment,
)
from berkeley.features import FEATURE_IDS, FEATURE_NAMES
from berkeley.fidelity import Fidelity, fidelity, table4_sample
from berkeley.reaching import (
    ReachResult,
    ReachSettings,
    compare_state_spaces,
    greedy_episode,
    mean_actions,
    random_baseline,
    settings_dict,
)
from berkeley.selection import (
    SelectionResult,
    blob_scales,
    feature_variances,
    select_features,
)
from berkeley.states import state_spaces
from berkeley.stimulus import N_CLASSES
from berkeley.tables import markdown_table
from berkeley.topdown import render_topdown

__all__ = ["MIN_ACTIONS", "reproduce"]

# Fewer random actions than this can leave no touch-ended series to correlate (about one
# action in 70 touches the ball: 1,000 actions give some 14 series, 100 give one or none).
MIN_ACTIONS = 1000
Q_SEEDS = (0, 1, 2)
SAMPLE_SIZES = (250, 500, 1000, paper.TABLE4_EXAMPLES, 5000, 10_000, 20_000)


def reproduce(
    actions: int = paper.RANDOM_ACTIONS,
    *,
    seed: int = 0,
    out: Path | str = "results",
    config: WorldConfig | None = None,
    n_jobs: int | None = None,
    use_cache: bool = True,
    progress: bool = True,
    settings: ReachSettings | None = None,
    q_seeds: tuple[int, ...] = Q_SEEDS,
) -> dict:
    """Run the whole paper; write figures, ``report.md`` and ``results.json`` to ``out``.

    Returns the content of ``results.json``.
    """
    actions = check_int("actions", actions, minimum=MIN_ACTIONS)
    seed = check_seed("seed", seed)
    started = time.perf_counter()
    config = WorldConfig() if config is None else check_instance("config", config, WorldConfig)
    settings = (
        ReachSettings() if settings is None else check_instance("settings", settings, ReachSettings)
    )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)

    _say(progress, f"1/4 experiment: {actions} random actions (seed {seed})")
    data = run_experiment(
        actions, seed=seed, config=config, n_jobs=n_jobs, use_cache=use_cache, progress=progress
    )
    _say(progress, f"    {data.n_series} touch-ended series, {len(data)} steps")
    if len(data) == 0 or np.ptp(data.stimulus) == 0:
        raise ValueError(
            f"{actions} random actions (seed {seed}) gave {data.n_series} touch-ended series "
            f"of {len(data)} steps: too few to correlate; use more actions"
        )

    _say(progress, "2/4 feature selection (eq. 1): Tables 2 and 3")
    image_size = (config.camera.width_px, config.camera.height_px)
    selection = select_features(
        data.features,
        data.stimulus,
        data.series,
        names=FEATURE_NAMES,
        ids=FEATURE_IDS,
        scale=blob_scales(data.features, image_size),
    )
    chosen = _state_feature(selection)
    fit = fidelity(data, seed=seed)

    _say(progress, f"3/4 ChiMerge (eq. 2) on {chosen}: Table 4")
    sample = table4_sample(data, seed)
    table4 = _chimerge(sample, chosen)
    sizes = [n for n in SAMPLE_SIZES if n < len(data)] + [len(data)]
    growth = [[n, _chimerge(data.sample(n, seed), chosen).n_intervals] for n in sizes]

    _say(progress, "4/4 Q-learning (eq. 3) on the constructed states")
    spaces = state_spaces(chosen, table4, config)
    runs = compare_state_spaces(config, spaces, q_seeds, settings, n_jobs=n_jobs)
    random_run = random_baseline(config, next(iter(spaces.values())), settings)
    random_walk = {
        "success": random_run.success_rate,
        "mean_actions": round(mean_actions(random_run.lengths), 2),
    }

    results = _results(data, selection, table4, growth, runs, random_walk, fit, settings)
    results["state_feature"] = chosen
    results["targets"] = targets(results, selection, fit)
    _figures(out, results, sample, chosen, table4, runs, spaces, config, settings)
    results["elapsed_s"] = round(time.perf_counter() - started, 1)
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    report = _report(results, selection, table4)
    (out / "report.md").write_text(report)
    if progress:
        print(report)
    return results


def targets(results: dict, selection: SelectionResult, fit: Fidelity) -> list[dict]:
    """Every target of the paper's pattern with our figure and a verdict: the
    selection, the fingerprints and Table 3 (:meth:`berkeley.fidelity.Fidelity.targets`),
    and the reaching behaviour."""
    f2 = next(row for row in selection.rows if row.id == "f2")
    f2_r_passes = f2.r is not None and f2.r >= selection.r_threshold
    rows = [
        {
            "target": "the rule selects f3 alone and rejects f2 for its small variation",
            "met": selection.selected == ["f3"] and f2_r_passes and not f2.selected,
            "ours": f"selected {', '.join(selection.selected) or 'none'}; f2: {f2.reason}",
        }
    ]
    rows += fit.targets()
    q = {k: v for k, v in results["qlearning"].items() if k != "random"}
    best_name = max(q, key=lambda k: q[k]["mean"])
    best, walk = q[best_name], results["qlearning"]["random"]
    rows.append(
        {
            "target": "greedy success >= 95% for the best state space",
            "met": best["mean"] >= 0.95,
            "ours": f"{best['mean']:.0%} ({best_name})",
        }
    )
    rows.append(
        {
            "target": "its mean actions to the ball <= a third of the random policy's",
            "met": best["mean_actions"] <= walk["mean_actions"] / 3,
            "ours": f"{best['mean_actions']:.1f} against {walk['mean_actions']:.1f} "
            f"(random success {walk['success']:.0%})",
        }
    )
    return [{**row, "met": bool(row["met"])} for row in rows]


def _state_feature(selection: SelectionResult) -> str:
    """The feature the states are built on: f3, the paper's, when the rule selects it
    (in our world the rule may select f2 as well: our camera sees the ball move down the
    image as it nears, where the paper's f2 barely moved); otherwise the selected
    feature with the largest r, and f3 if the rule selects none."""
    rows = [row for row in selection.rows if row.selected]
    if not rows or "f3" in selection.selected:
        return "f3"
    return max(rows, key=lambda row: row.r).id


def _chimerge(data: Dataset, feature: str) -> ChiMergeResult:
    return chimerge(
        data.feature(feature),
        data.classes,
        significance=paper.SIGNIFICANCE,
        classes=range(1, N_CLASSES + 1),
    )


def _results(
    data: Dataset,
    selection: SelectionResult,
    table4: ChiMergeResult,
    growth: list[list[int]],
    runs: Mapping[str, list[ReachResult]],
    random_walk: dict,
    fit: Fidelity,
    settings: ReachSettings,
) -> dict:
    variances = feature_variances(data.features)
    qlearning: dict = {"random": random_walk}
    for name, results in runs.items():
        success = [r.success_rate for r in results]
        qlearning[name] = {
            "seeds": [r.seed for r in results],
            "success": success,
            "mean": float(np.mean(success)),
            "mean_actions": round(
                mean_actions(np.concatenate([r.eval_lengths for r in results])), 2
            ),
        }
    return {
        "series_rules": {"wall_policy": WALL_POLICY, "memory": MEMORY, "after_touch": AFTER_TOUCH},
        "actions": data.n_actions,
        "touch_series": data.n_series,
        "wall_series_discarded": data.n_wall_series,
        "steps": len(data),
        "table2": {f: _round(v) for f, v in zip(FEATURE_IDS, variances, strict=True)},
        "table3": {row.id: _round(row.r) for row in selection.rows},
        "table3_visible_only": {f: _round(v) for f, v in fit.r_visible.items()},
        "selected": selection.selected,
        "table4": {
            "examples": int(table4.counts.sum()),
            "bounds": [_round(b) for b in table4.bounds],
            "counts": table4.counts.tolist(),
            "chi2": [_round(c) for c in table4.chi2],
        },
        "intervals_vs_examples": growth,
        "qlearning": qlearning,
        "qlearning_settings": settings_dict(settings),
        "fidelity": {
            "signs_matched": int(fit.signs_matched),
            "signs_matched_visible_only": int(fit.signs_matched_visible),
            "series_per_paper_run": round(fit.series_per_paper_run, 1),
        },
        "fingerprints": fit.to_dict(),
        "interval_draws": list(fit.interval_draws),
    }


def _round(x: float | None, digits: int = 4) -> float | None:
    return None if x is None or not np.isfinite(x) else round(float(x), digits)


def _figures(out, results, sample, chosen, table4, runs, spaces, config, settings) -> None:
    name = dict(zip(FEATURE_IDS, FEATURE_NAMES, strict=True))
    fig = plotting.stimulus_histogram(
        sample.feature(chosen),
        sample.classes,
        table4.bounds,
        feature_name=f"{chosen} ({name[chosen]}, px)",
    )
    _save(fig, out / "figure4_histogram.png")
    ours = {f: (np.nan if r is None else r) for f, r in results["table3"].items()}
    fig = plotting.paper_beside_ours(
        ours, paper.TABLE3, names=name, title="Table 3: r with the stimulus"
    )
    _save(fig, out / "table3_correlation.png")
    fig, ax = plt.subplots(figsize=(6, 3.5), layout="constrained")
    ax.semilogx(*zip(*results["intervals_vs_examples"], strict=True), "o-", label="ours")
    ax.semilogx(
        [paper.TABLE4_EXAMPLES], [len(paper.TABLE4.bounds)], "s", color="0.4", label="paper"
    )
    ax.set(xlabel="examples", ylabel="intervals at 0.95", title="ChiMerge intervals vs sample size")
    ax.legend()
    _save(fig, out / "intervals_vs_examples.png")
    curves = {
        n: np.mean([r.successes_during_training for r in rs], axis=0) for n, rs in runs.items()
    }
    _save(plotting.learning_curves(curves), out / "learning_curves.png")
    best = max(runs, key=lambda n: np.mean([r.success_rate for r in runs[n]]))
    _save(
        _figure5(config, spaces[best], runs[best][0], settings, best), out / "figure5_reaching.png"
    )


def _figure5(config, space, run: ReachResult, settings: ReachSettings, name: str) -> plt.Figure:
    """One greedy reaching series from the first evaluation start, top-down with frames."""
    episode = greedy_episode(config, space, run.q, settings.starts()[0], settings.max_steps)
    poses, balls = episode.poses, episode.balls
    camera = make_camera(config)
    picks = np.unique(np.linspace(0, len(poses) - 1, 5).round().astype(int))
    frames = [camera.render(poses[i], balls[i])[..., ::-1] for i in picks]
    top = render_topdown(config, poses[-1], balls[0], trajectory=[p[:2] for p in poses])
    fig = plt.figure(figsize=(12, 4.2), layout="constrained")
    grid = fig.add_gridspec(2, len(frames) + 2)
    ax = fig.add_subplot(grid[:, :2])
    ax.imshow(top)
    ax.set_title("top view: the path to the ball", fontsize="small")
    ax.axis("off")
    fig.suptitle(
        f"Figure 5: the greedy policy on '{name}' reaches the ball in {len(poses) - 1} actions"
    )
    for k, (i, frame) in enumerate(zip(picks, frames, strict=True)):
        axk = fig.add_subplot(grid[:, k + 2])
        axk.imshow(frame)
        axk.set_title(f"camera, step {i}", fontsize="small")
        axk.axis("off")
    return fig


def _save(fig: plt.Figure, path: Path) -> None:
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _report(results: dict, selection: SelectionResult, table4: ChiMergeResult) -> str:
    t2, t3 = results["table2"], results["table3"]
    lines = [
        "# berkeley reproduce",
        "",
        f"{results['actions']} random actions gave {results['touch_series']} touch-ended series "
        f"(paper: {paper.RANDOM_ACTIONS} gave {paper.TOUCH_SERIES}); "
        f"Series rules: {_rules_text(results['series_rules'])}; "
        f"{results['wall_series_discarded']} wall touches.",
        "",
        "## Tables 2 and 3: variance and r, ours beside the paper's",
        "",
        markdown_table(
            ["feature", "name", "variance (ours, px)", "variance (paper)", "r (ours)", "r (paper)"],
            [
                [
                    f,
                    n,
                    f"{t2[f]:.1f}",
                    paper.TABLE2[f],
                    "undefined" if t3[f] is None else f"{t3[f]:+.2f}",
                    f"{paper.TABLE3[f]:+.2f}",
                ]
                for f, n in zip(FEATURE_IDS, FEATURE_NAMES, strict=True)
            ],
            align="llrrrr",
        ),
    ]
    lines += ["", "## Selection", "", selection.to_markdown(), ""]
    lines += [
        f"## Table 4: ChiMerge on {results['state_feature']} "
        f"({results['table4']['examples']} examples)",
        "",
        f"{table4.n_intervals} intervals at chi2 = {table4.threshold:.2f} "
        f"(paper: {len(paper.TABLE4.bounds)} on {paper.TABLE4_EXAMPLES}).",
        "",
        table4.to_markdown(),
        "",
        "Intervals against the number of examples: "
        + ", ".join(f"{n}: {k}" for n, k in results["intervals_vs_examples"]),
        "",
        "## Reaching the ball (Q-learning)",
        "",
    ]
    q_rows = [
        [
            name,
            ", ".join(f"{s:.0%}" for s in q["success"]),
            f"{q['mean']:.0%}",
            f"{q['mean_actions']:.1f}",
        ]
        for name, q in results["qlearning"].items()
        if name != "random"
    ]
    walk = results["qlearning"]["random"]
    q_rows.append(["random policy", "", f"{walk['success']:.0%}", f"{walk['mean_actions']:.1f}"])
    header = ["state space", "greedy success per seed", "mean", "mean actions to the ball"]
    lines.append(markdown_table(header, q_rows, align="llrr"))
    lines += [
        "",
        "## The paper's pattern: targets",
        "",
        "Where a target is missed, notebook 06 shows why (the world search and the mechanisms).",
        "",
        markdown_table(
            ["target", "met", "ours"],
            [[t["target"], "yes" if t["met"] else "no", t["ours"]] for t in results["targets"]],
            align="lcl",
        ),
    ]
    lines += ["", f"Elapsed: {results['elapsed_s']} s.", ""]
    return "\n".join(lines)


def _rules_text(rules: dict) -> str:
    wall = {"discard": "a wall touch drops the series", "keep": "series go on past walls"}
    memory = "the whole series" if rules["memory"] is None else f"the last {rules['memory']} frames"
    return f"{wall[rules['wall_policy']]}, a touch credits {memory}, ball {rules['after_touch']}"


def _say(enabled: bool, text: str) -> None:
    if enabled:
        print(text, flush=True)
