"""``berkeley reproduce`` end to end at a small size: files, keys, determinism."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from berkeley import paper
from berkeley.cli import main
from berkeley.reaching import ReachSettings
from berkeley.reproduce import reproduce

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
    first = reproduce(4000, out=out / "a", **kwargs)
    second = reproduce(4000, out=out / "b", **kwargs)
    return out, first, second


def test_writes_the_report_the_figures_and_the_results(runs) -> None:
    out, first, _ = runs
    saved = json.loads((out / "a" / "results.json").read_text())
    assert KEYS <= set(saved)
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
    assert 0 <= q["random"] <= 1
    spaces = [name for name in q if name != "random"]
    assert len(spaces) == 2
    for name in spaces:
        assert q[name]["seeds"] == [0, 1]
        assert q[name]["mean"] == pytest.approx(sum(q[name]["success"]) / 2)


def test_every_target_has_a_verdict(runs) -> None:
    _, results, _ = runs
    assert len(results["targets"]) == 7
    for row in results["targets"]:
        assert set(row) == {"target", "met", "ours"} and isinstance(row["met"], bool)
    series = next(t for t in results["targets"] if "touch series" in t["target"])
    assert series["met"] == (results["touch_series"] * paper.ACTIONS / 4000 >= 400)


def test_the_same_seed_gives_the_same_results(runs) -> None:
    _, first, second = runs
    first, second = dict(first), dict(second)
    first.pop("elapsed_s")
    second.pop("elapsed_s")
    assert first == second


def test_the_command_line_rejects_bad_arguments(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit):
        main(["reproduce", "--actions", "0"])
    assert "expected an integer >= 1" in capsys.readouterr().err
