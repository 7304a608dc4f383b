"""The report of one ``berkeley reproduce`` run: ``results.json``, ``report.md`` and the
figures, all written from the pipeline's :class:`berkeley.results.Results`.

:func:`summary` is the content of ``results.json`` (plain data; the same seed gives the
same file apart from ``elapsed_s``), :func:`targets` every target of the paper's pattern
with our figure and a verdict, :func:`markdown` the report, :func:`write` all of it with
the figures, which :mod:`berkeley.plotting` draws.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from berkeley import _build_info, paper, plotting
from berkeley.cameras import make_camera
from berkeley.config import WorldConfig
from berkeley.features import FEATURE_IDS, FEATURE_NAMES
from berkeley.fidelity import Fidelity
from berkeley.qlearning import Evaluation
from berkeley.reaching import (
    MAX_ACTIONS_SHARE,
    MIN_SUCCESS,
    MIN_SUCCESS_EACH,
    Episode,
    ReachResult,
    mean_actions,
    settings_dict,
)
from berkeley.results import Results
from berkeley.selection import Verdict, feature_variances, selected_text, verdict
from berkeley.tables import markdown_table
from berkeley.topdown import extent, render_topdown

__all__ = [
    "FIGURES",
    "figure5",
    "figures",
    "markdown",
    "mechanism",
    "reaching_targets",
    "scorecard",
    "scorecard_markdown",
    "selection_verdict",
    "summary",
    "targets",
    "write",
]

#: the figures :func:`figures` writes, by file name
FIGURES = (
    "figure4_histogram.png",
    "table3_correlation.png",
    "intervals_vs_examples.png",
    "learning_curves.png",
    "figure5_reaching.png",
)
FIGURE5_FRAMES = 5  # camera frames beside the top view


def write(results: Results, out: Path | str) -> str:
    """Write ``results.json``, ``report.md`` and :data:`FIGURES` to ``out`` (made if
    missing); return the report's text."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(summary(results), indent=2) + "\n")
    text = markdown(results)
    (out / "report.md").write_text(text)
    figures(results, out)
    return text


def summary(results: Results) -> dict[str, Any]:
    """The content of ``results.json``: plain numbers, lists and strings."""
    data, selection, table4, fit = results.data, results.selection, results.table4, results.fit
    rules = results.scenario.rules
    return {
        "scenario": results.scenario.name,
        "series_rules": rules.as_kwargs(),
        "actions": data.n_actions,
        "touch_series": data.n_series,
        # every wall touch ends a series under "discard"; under "keep" none is dropped
        "wall_series_discarded": data.n_wall_series if rules.wall_policy == "discard" else 0,
        "wall_touches": data.n_wall_series,
        "steps": len(data),
        "frames": results.scenario.frames,
        "table_frames": len(results.tables),
        "table2": dict(
            zip(FEATURE_IDS, map(_round, feature_variances(results.tables.features)), strict=True)
        ),
        "table3": {row.id: _round(row.r) for row in selection.rows},
        "table3_visible_only": {f: _round(v) for f, v in fit.r_visible.items()},
        "selected": selection.selected,
        "table4": {
            "examples": int(table4.counts.sum()),
            "bounds": [_round(b) for b in table4.bounds],
            "counts": table4.counts.tolist(),
            "chi2": [_round(c) for c in table4.chi2],
        },
        "intervals_vs_examples": [list(pair) for pair in results.growth],
        "qlearning": _qlearning(results),
        "qlearning_settings": settings_dict(results.settings),
        "fidelity": {
            "signs_matched": int(fit.signs_matched),
            "signs_matched_visible_only": int(fit.signs_matched_visible),
            "series_per_paper_run": round(fit.series_per_paper_run, 1),
        },
        "fingerprints": fit.to_dict(),
        "interval_draws": list(fit.interval_draws),
        "state_feature": results.state_feature,
        "targets": targets(results),
        "elapsed_s": results.elapsed_s,
        "kernels": _build_info.kernels(),  # the compiled kernels this run had (berkeley info)
    }


def _qlearning(results: Results) -> dict[str, Any]:
    """Greedy success per seed and mean actions per state space, and the random policy's."""
    return _qlearning_of(results.runs, results.random_run)


def _qlearning_of(runs_of: Mapping[str, list[ReachResult]], walk: Evaluation) -> dict[str, Any]:
    out: dict[str, Any] = {
        "random": {
            "success": walk.success_rate,
            "mean_actions": round(mean_actions(walk.lengths), 2),
        }
    }
    for name, runs in runs_of.items():
        success = [r.success_rate for r in runs]
        lengths = np.concatenate([r.eval_lengths for r in runs])
        out[name] = {
            "seeds": [r.seed for r in runs],
            "success": success,
            "mean": float(np.mean(success)),
            "mean_actions": round(mean_actions(lengths), 2),
        }
    return out


def targets(results: Results) -> list[dict[str, Any]]:
    """Every target of the paper's pattern with our figure, a verdict and where its
    mechanism is shown (:func:`scorecard` of the run's parts)."""
    return scorecard(selection_verdict(results), results.fit, results.runs, results.random_run)


def scorecard(
    found: Verdict,
    fit: Fidelity,
    runs: Mapping[str, list[ReachResult]],
    random_run: Evaluation,
) -> list[dict[str, Any]]:
    """The one list of targets that the report and notebook 06 print: the paper's own
    state reaching the ball first (its last claim; ``runs`` holds it first, per learning
    seed, and ``random_run`` the random policy from the same starts), then the selection
    (``found``, :func:`berkeley.selection.verdict`), Table 3 and the fingerprints
    (:meth:`berkeley.fidelity.Fidelity.targets`)."""
    rows = reaching_targets(runs, random_run)
    f2 = found.row("f2")
    width, height = found.image_size
    rows.append(
        {
            "target": "the rule selects f3 alone and rejects f2 for its small variation",
            "met": found.reproduced and f2.status == "low variation",
            "ours": f"selected {selected_text(found.ours)}; f2: {f2.reason}",
        }
    )
    rows.append(
        {
            "target": f"the same rule on the paper's Tables 2-3, read at our {width} x "
            f"{height} px image, selects f3 alone",
            "met": found.paper.selected == ["f3"],
            "ours": f"selected {selected_text(found.paper)}",
        }
    )
    rows += [{"target": t["target"], "met": t["met"], "ours": t["ours"]} for t in fit.targets()]
    return [{**row, "met": bool(row["met"]), "mechanism": mechanism(row["target"])} for row in rows]


#: where each kind of target's mechanism is shown, by the target's first words
MECHANISMS = (
    ("the paper's state", "notebook 05 (sections 5-7)"),
    ("the rule selects", "notebook 03 (section 5)"),
    ("the same rule", "notebook 03 (section 5)"),
    ("Table 4's first interval", "notebook 04 (section 5), notebook 06 (section 3)"),
    ("ball in view", "notebook 06 (section 3)"),
    ("var ratio", "notebook 06 (section 2)"),
    ("class shares", "notebook 06 (section 2)"),
    ("touch series", "notebook 06 (section 2)"),
    ("intervals", "notebook 04 (section 7)"),
    ("f", "notebook 06 (section 4)"),
)


def mechanism(target: str) -> str:
    """Where the page shows the mechanism behind ``target`` (met or missed)."""
    for start, where in MECHANISMS:
        if target.startswith(start) or (start in target and start != "f"):
            return where
    return "notebook 06"


def selection_verdict(results: Results) -> Verdict:
    """What the rule selects on our data and on the paper's Tables 2-3 read at the run's
    image size (:func:`berkeley.selection.verdict`)."""
    camera = results.scenario.world.camera
    return verdict(results.selection, (camera.width_px, camera.height_px))


def reaching_targets(
    runs: Mapping[str, list[ReachResult]], random_run: Evaluation
) -> list[dict[str, Any]]:
    """The paper's claim of section 4.3 on the paper's own state (the selected feature's
    intervals alone, the first of :func:`berkeley.states.state_spaces`): greedy success
    of at least :data:`MIN_SUCCESS` averaged over the learning seeds and at least
    :data:`MIN_SUCCESS_EACH` on each, in at most a third of the random policy's actions
    from the same starts."""
    q = _qlearning_of(runs, random_run)
    walk = q.pop("random")
    name = next(iter(runs))  # the paper's state comes first
    own = q[name]
    each = ", ".join(f"{s:.0%}" for s in own["success"])
    return [
        {
            "target": f"the paper's state ({name}) reaches the ball: greedy success >= "
            f"{MIN_SUCCESS:.0%} on average over the learning seeds and >= "
            f"{MIN_SUCCESS_EACH:.0%} on each",
            "met": own["mean"] >= MIN_SUCCESS and min(own["success"]) >= MIN_SUCCESS_EACH,
            "ours": f"{own['mean']:.1%} (seeds: {each})",
        },
        {
            "target": "the paper's state: mean actions to the ball <= a third of the random "
            "policy's from the same starts",
            "met": own["mean_actions"] <= walk["mean_actions"] * MAX_ACTIONS_SHARE,
            "ours": f"{own['mean_actions']:.1f} against {walk['mean_actions']:.1f} "
            f"(random success {walk['success']:.0%})",
        },
    ]


def _round(x: float | None, digits: int = 4) -> float | None:
    """``x`` rounded for JSON; ``None`` (JSON's null) where it is undefined (NaN)."""
    return None if x is None or not np.isfinite(x) else round(float(x), digits)


# --- the figures ------------------------------------------------------------------------


def figures(results: Results, out: Path) -> None:
    """Draw :data:`FIGURES` (:mod:`berkeley.plotting`) into ``out``."""
    chosen, sample, table4 = results.state_feature, results.sample, results.table4
    name = dict(zip(FEATURE_IDS, FEATURE_NAMES, strict=True))
    fig = plotting.figure4(
        sample.feature(chosen),
        sample.classes,
        table4.bounds,
        title=f"Figure 4 on our data ({chosen}), significance {paper.SIGNIFICANCE}",
        feature_name=f"{chosen}, {name[chosen]}",
    )
    _save(fig, out / "figure4_histogram.png")
    ours = {row.id: row.r for row in results.selection.rows}
    fig = plotting.paper_beside_ours(
        ours, paper.TABLE3, names=name, title="Table 3: r with the stimulus"
    )
    _save(fig, out / "table3_correlation.png")
    sizes, counts = zip(*results.growth, strict=True)
    paper_point = (paper.TABLE4_EXAMPLES, len(paper.TABLE4.bounds))
    fig = plotting.intervals_vs_examples(sizes, [[c] for c in counts], paper_point)
    _save(fig, out / "intervals_vs_examples.png")
    curves = {
        n: np.mean([r.successes_during_training for r in rs], axis=0)
        for n, rs in results.runs.items()
    }
    _save(plotting.learning_curves(curves), out / "learning_curves.png")
    fig = figure5(results.scenario.world, results.episode, _figure5_title(results))
    _save(fig, out / "figure5_reaching.png")


def figure5(config: WorldConfig, episode: Episode, title: str) -> plt.Figure:
    """Figure 5: a greedy series (:func:`berkeley.reaching.greedy_episode`) from above
    and through the camera at :data:`FIGURE5_FRAMES` evenly spaced steps
    (:func:`berkeley.plotting.figure5` draws it)."""
    poses, balls = episode.poses, episode.balls
    steps = np.unique(np.linspace(0, len(poses) - 1, FIGURE5_FRAMES).round().astype(int))
    camera = make_camera(config)
    frames = [camera.render(poses[i], balls[i])[..., ::-1] for i in steps]
    top = render_topdown(config, poses[-1], balls[-1], trajectory=[p[:2] for p in poses])
    return plotting.figure5(top, extent(config), frames, [int(i) for i in steps], title)


def _figure5_title(results: Results) -> str:
    episode = results.episode
    verdict = "reaches the ball" if episode.touched else "does not reach the ball"
    return (
        f"Figure 5: the greedy policy on '{results.episode_space}' {verdict} "
        f"in {len(episode.actions)} actions"
    )


def _save(fig: plt.Figure, path: Path) -> None:
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --- report.md --------------------------------------------------------------------------


def markdown(results: Results) -> str:
    """``report.md``: the tables beside the paper's, the behaviour and the targets."""
    facts = summary(results)
    lines = ["# berkeley reproduce", "", _opening(facts), ""]
    lines += _tables_2_and_3(facts)
    found = selection_verdict(results)
    lines += ["", "## Selection", "", found.sentence(), "", found.conclusion(), ""]
    lines += [found.bands_markdown(), "", results.selection.to_markdown(), ""]
    lines += _table4(facts, results)
    lines += ["", "## Reaching the ball (Q-learning)", "", _qlearning_table(facts)]
    lines += [
        "",
        "## The paper's pattern: targets",
        "",
        "Where a target is missed, notebook 06 shows why (the world search and the mechanisms).",
        "",
        scorecard_markdown(facts["targets"]),
    ]
    lines += ["", f"Elapsed: {facts['elapsed_s']} s.", ""]
    return "\n".join(lines)


def scorecard_markdown(rows: list[dict[str, Any]]) -> str:
    """The targets (:func:`targets`) as one table, with the count met: what the report
    and notebook 06 both print."""
    met = sum(row["met"] for row in rows)
    table = markdown_table(
        ["target", "met", "ours", "mechanism"],
        [[t["target"], "yes" if t["met"] else "**no**", t["ours"], t["mechanism"]] for t in rows],
        align="lcll",
    )
    return f"{met} of {len(rows)} targets met.\n\n{table}"


def _opening(facts: dict[str, Any]) -> str:
    return (
        f"In scenario `{facts['scenario']}`, {facts['actions']} random actions gave "
        f"{facts['touch_series']} touch-ended series "
        f"(paper: {paper.RANDOM_ACTIONS} gave {paper.TOUCH_SERIES}); "
        f"series rules: {_rules_text(facts['series_rules'])}; "
        f"{facts['wall_touches']} wall touches. Frames in the tables: "
        f"{_FRAMES_TEXT[facts['frames']]} ({facts['table_frames']} of {facts['steps']} steps)."
    )


def _tables_2_and_3(facts: dict[str, Any]) -> list[str]:
    t2, t3 = facts["table2"], facts["table3"]
    header = ["feature", "name", "variance (ours, px)", "variance (paper)", "r (ours)", "r (paper)"]
    rows = [
        [
            f,
            n,
            f"{t2[f]:.1f}",
            paper.TABLE2[f],
            "undefined" if t3[f] is None else f"{t3[f]:+.2f}",
            f"{paper.TABLE3[f]:+.2f}",
        ]
        for f, n in zip(FEATURE_IDS, FEATURE_NAMES, strict=True)
    ]
    return [
        "## Tables 2 and 3: variance and r, ours beside the paper's",
        "",
        markdown_table(header, rows, align="llrrrr"),
    ]


def _table4(facts: dict[str, Any], results: Results) -> list[str]:
    table4 = results.table4
    return [
        f"## Table 4: ChiMerge on {facts['state_feature']} "
        f"({facts['table4']['examples']} examples)",
        "",
        f"{table4.n_intervals} intervals at chi2 = {table4.threshold:.2f} "
        f"(paper: {len(paper.TABLE4.bounds)} on {paper.TABLE4_EXAMPLES}).",
        "",
        table4.to_markdown(),
        "",
        "Intervals against the number of examples: "
        + ", ".join(f"{n}: {k}" for n, k in facts["intervals_vs_examples"]),
    ]


def _qlearning_table(facts: dict[str, Any]) -> str:
    q = dict(facts["qlearning"])
    walk = q.pop("random")
    rows = [
        [
            name,
            ", ".join(f"{s:.0%}" for s in row["success"]),
            f"{row['mean']:.0%}",
            f"{row['mean_actions']:.1f}",
        ]
        for name, row in q.items()
    ]
    rows.append(["random policy", "", f"{walk['success']:.0%}", f"{walk['mean_actions']:.1f}"])
    header = ["state space", "greedy success per seed", "mean", "mean actions to the ball"]
    return markdown_table(header, rows, align="llrr")


_FRAMES_TEXT = {"all": "every step", "ball": "the steps with the ball in view"}


def _rules_text(rules: dict[str, Any]) -> str:
    wall = {"discard": "a wall touch drops the series", "keep": "series go on past walls"}
    memory = "the whole series" if rules["memory"] is None else f"the last {rules['memory']} frames"
    return f"{wall[rules['wall_policy']]}, a touch credits {memory}, ball {rules['after_touch']}"
