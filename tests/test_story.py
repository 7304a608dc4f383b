"""berkeley.story (a run's figures for the prose) and berkeley.explorers (the sliders'
callbacks moved out of the notebooks)."""

from __future__ import annotations

import pkgutil

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

import berkeley  # noqa: E402
from berkeley import paper, story  # noqa: E402
from berkeley.chimerge import chimerge  # noqa: E402
from berkeley.explorers import draw_paper_intervals, threshold_explorer  # noqa: E402

# the smallest chi2 between two of Table 4's intervals, as eq. (2) computes it
SMALLEST = float(chimerge(*paper.table4_examples(), paper.CHI2_THRESHOLD).chi2.min())


def test_text_shows_without_quotes() -> None:
    # {eval} puts the kernel's repr of the value in the sentence: a str would show quotes
    said = story.said(r=story.r_text(0.4712), n=10)
    assert repr(said.r) == "+0.47" and repr(said.n) == "10"
    assert repr(str(said.r)) == "'+0.47'"


def test_module_rows_cover_every_public_module_without_raw_roles() -> None:
    rows = story.module_rows()
    shown = {name.strip("`").removeprefix("berkeley.") for name, _ in rows}
    public = {m.name for m in pkgutil.iter_modules(berkeley.__path__) if not m.name.startswith("_")}
    assert public - shown == {"cli", "book", "grading"}
    for _, summary in rows:
        assert ":func:" not in summary and ":class:" not in summary and "``" not in summary
        assert summary.endswith("."), summary  # a whole sentence, not a cut line


@pytest.mark.parametrize(
    ("threshold", "fewest", "most"),
    [(paper.CHI2_THRESHOLD, 14, 14), (SMALLEST + 0.01, 2, 13), (1e6, 1, 1)],
)
def test_draw_paper_intervals_merges_the_papers_table(
    threshold: float, fewest: int, most: int
) -> None:
    # Table 4 keeps its 14 intervals at 16.92 (every printed chi2 is above it); past its
    # smallest chi2 merging starts; a huge threshold leaves one interval
    fig, ax = plt.subplots()
    result = draw_paper_intervals(ax, threshold)
    assert fewest <= result.n_intervals <= most
    assert result.n_intervals == len(ax.get_xticks())
    plt.close(fig)


def test_threshold_explorer_shows_only_the_acting_slider() -> None:
    calls = []
    box = threshold_explorer(lambda **kw: calls.append(kw), (0.9, 0.95), max_threshold=300.0)
    set_by, significance, threshold = box.children[:3]
    assert threshold.max == 300.0 and threshold.layout.display == "none"
    set_by.value = "threshold"
    assert significance.layout.display == "none" and threshold.layout.display is None
