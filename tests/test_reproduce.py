"""``berkeley reproduce`` end to end at a small size: files, keys, determinism."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from berkeley import _build_info, paper
from berkeley.cli import main
from berkeley.experiment import run_experiment
from berkeley.reaching import ReachSettings
from berkeley.report import summary
from berkeley.reproduce import (
    intervals_against_examples,
    reproduce,
    state_feature,
    table4_sample,
    table4_samples,
)
from berkeley.selection import select_from_summary

SMALL = ReachSettings(episodes=15, eval_starts=6, max_steps=40)
KEYS = {
    "actions",
    "touch_series",
    "table2",
    "table3",
    "selected",
    "table4",
    "intervals_vs_examples",
    "qlearning",
    "elapsed_s",
}
# every key of results.json before the pipeline and the report were split
ALL_KEYS = KEYS | {
    "series_rules",
    "wall_series_discarded",
    "steps",
    "table3_visible_only",
    "qlearning_settings",
    "fidelity",
    "fingerprints",
    "interval_draws",
    "state_feature",
    "targets",
}
# added with the frame rule (berkeley.frames) and the wall touches' own name; every key
# above keeps its meaning (wall_series_discarded: 0 when series go on past walls)
NEW_KEYS = {"frames", "table_frames", "wall_touches", "kernels", "scenario"}
FIGURES = [
    "figure4_histogram.png",
    "figure5_reaching.png",
    "learning_curves.png",
    "table3_correlation.png",
    "intervals_vs_examples.png",
]


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict, dict]:
    out = tmp_path_factory.mktemp("reproduce")
    kwargs = {"seed": 5, "settings": SMALL, "q_seeds": (0, 1), "progress": False, "n_jobs": 2}
    first = summary(reproduce(4000, out=out / "a", **kwargs))
    second = summary(reproduce(4000, out=out / "b", **kwargs))
    return out, first, second


def test_writes_the_report_the_figures_and_the_results(runs) -> None:
    out, first, _ = runs
    saved = json.loads((out / "a" / "results.json").read_text())
    assert set(saved) == ALL_KEYS | NEW_KEYS  # the keys results.json has had, and four
    assert KEYS <= set(saved)
    assert saved["kernels"] == _build_info.kernels()  # the compiled kernels this run had
    assert saved == first  # the file holds what the results object says
    for name in FIGURES:
        assert (out / "a" / name).stat().st_size > 5_000, name
    report = (out / "a" / "report.md").read_text()
    assert "Table 4" in report and str(paper.TOUCH_SERIES) in report


def test_results_hold_what_their_names_say(runs) -> None:
    _, results, _ = runs
    assert results["actions"] == 4000
    assert set(results["table2"]) == set(results["table3"]) == set(paper.TABLE2)
    assert all(v >= 0 for v in results["table2"].values())
    table4 = results["table4"]
    assert len(table4["counts"]) == len(table4["bounds"]) == len(table4["chi2"]) + 1
    assert table4["bounds"] == sorted(table4["bounds"])
    assert sum(map(sum, table4["counts"])) == table4["examples"]
    sizes = [n for n, _ in results["intervals_vs_examples"]]
    assert sizes == sorted(sizes)
    q = results["qlearning"]
    assert set(q["random"]) == {"success", "mean_actions"}
    # every start that fails takes the full 40 actions, so the mean is bounded by them
    assert (1 - q["random"]["success"]) * 40 <= q["random"]["mean_actions"] <= 40
    spaces = [name for name in q if name != "random"]
    assert len(spaces) == 2
    for name in spaces:
        assert q[name]["seeds"] == [0, 1]
        assert q[name]["mean"] == pytest.approx(sum(q[name]["success"]) / 2)
        assert (1 - q[name]["mean"]) * 40 <= q[name]["mean_actions"] <= 40


def test_results_carry_the_fingerprints(runs) -> None:
    _, results, _ = runs
    prints = results["fingerprints"]
    assert len(prints["class_distribution"]) == 10
    assert sum(prints["class_distribution"]) == pytest.approx(1, abs=1e-3)
    # TVD from the paper's shares, recomputed from the stored shares
    paper_shares = paper.TABLE4.counts.sum(axis=0) / paper.TABLE4_EXAMPLES
    tvd = (
        sum(abs(a - b) for a, b in zip(prints["class_distribution"], paper_shares, strict=True)) / 2
    )
    assert prints["tvd"] == pytest.approx(tvd, abs=1e-3)
    assert 0 <= prints["ball_visible"] <= 1
    assert set(prints["variance_ratios"]) == {"f2/f1", "f5/f4", "f8/f7"}
    t2 = results["table2"]
    assert prints["variance_ratios"]["f2/f1"] == pytest.approx(t2["f2"] / t2["f1"], rel=1e-3)
    assert len(results["interval_draws"]) == 6
    assert results["interval_draws"][0] == len(results["table4"]["bounds"])


def test_every_target_has_a_verdict(runs) -> None:
    _, results, _ = runs
    # selection on ours and on the paper's tables at our image size, six strong r,
    # near-zero, series, TVD, ball in view, 3 ratios, intervals, greedy success, actions
    # against the random walk
    assert len(results["targets"]) == 18
    for row in results["targets"]:
        assert set(row) == {"target", "met", "ours", "mechanism"} and isinstance(row["met"], bool)
        assert row["mechanism"].startswith("notebook 0"), row
    series = next(t for t in results["targets"] if "touch series" in t["target"])
    assert series["met"] == (380 <= results["touch_series"] * paper.RANDOM_ACTIONS / 4000 <= 540)


def test_the_same_seed_gives_the_same_results(runs) -> None:
    _, first, second = runs
    first, second = dict(first), dict(second)
    first.pop("elapsed_s")
    second.pop("elapsed_s")
    assert first == second


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--actions", "8"],
            "--actions: expected an integer >= 1000 (the paper's run: 58223), got 8",
        ),
        (["--actions", "3"], "--actions: expected an integer >= 1000"),
        (["--actions", "999"], "--actions: expected an integer >= 1000"),
        (["--actions", "many"], "--actions: expected an integer >= 1000"),
        (["--seed", "-1"], "--seed: expected an integer >= 0, got -1"),
        (["--seed", "1.5"], "--seed: expected an integer >= 0, got 1.5"),
        (["--jobs", "0"], "--jobs: expected an integer >= 1, got 0"),
    ],
)
def test_the_command_line_rejects_bad_arguments(
    args: list[str], message: str, capsys: pytest.CaptureFixture
) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["reproduce", *args])
    assert exit_.value.code == 2  # argparse's usage error, not a traceback
    err = capsys.readouterr().err
    assert err.startswith("usage: berkeley reproduce") and message in err


def test_every_table_of_the_report_is_as_wide_as_its_header(runs, read_markdown_tables) -> None:
    out, _, _ = runs
    tables = read_markdown_tables((out / "a" / "report.md").read_text())
    assert len(tables) >= 5  # Tables 2 and 3, selection, Table 4, Q-learning, targets
    for header, rows in tables:
        assert rows and {len(row) for row in rows} == {len(header)}, header


def test_the_states_are_cut_from_f3_whatever_the_rule_selects() -> None:
    # no fallback by fiat: f3 is the paper's feature; what our rule selects is reported
    r = {"f2": 0.7, "f3": 0.2}
    for rule in ({}, {"r_threshold": 0.9}):
        chosen = select_from_summary(r, {"f2": 1.0, "f3": 1.0}, **rule)
        assert chosen.selected in (["f2"], []) and state_feature(chosen) == "f3"
    with pytest.raises(TypeError, match="selection must be"):
        state_feature(["f3"])


def test_table4_samples_start_with_table4_and_derive_the_rest() -> None:
    data = run_experiment(12_000, seed=5, n_jobs=1)
    assert len(data) > paper.TABLE4_EXAMPLES  # so that two samples can differ
    samples = table4_samples(data, seed=5, n=4)
    assert len(samples) == 4
    assert all(len(x) == paper.TABLE4_EXAMPLES for x in samples)
    np.testing.assert_array_equal(samples[0].features, table4_sample(data, 5).features)
    # the other draws are neither Table 4's nor seed + k's (SeedSequence, not seed + 1)
    others = [x.features for x in samples[1:]]
    assert not any(np.array_equal(o, samples[0].features) for o in others)
    assert not np.array_equal(others[0], table4_sample(data, 6).features)
    again = table4_samples(data, seed=5, n=4)
    for a, b in zip(samples, again, strict=True):
        np.testing.assert_array_equal(a.features, b.features)


def test_intervals_against_examples_counts_one_per_seed_and_one_for_everything() -> None:
    data = run_experiment(4000, seed=5, n_jobs=1)
    counts = intervals_against_examples(data, "f3", [300, len(data)], seeds=(0, 1, 2))
    assert [len(c) for c in counts] == [3, 1]  # every draw of all rows is the same
    assert all(k >= 1 for c in counts for k in c)
    with pytest.raises(ValueError, match="sizes must be"):
        intervals_against_examples(data, "f3", [len(data) + 1])
