"""What the notebooks' live sliders do: each callback draws its figure and says what it
shows, so that a notebook cell holds only the call and its sliders.

- :func:`explore_selection` (notebook 03): the selection rule at a threshold, on the
  paper's Tables 2-3 and on our data (:func:`berkeley.selection.blob_verdict`);
- :func:`draw_paper_intervals` and :func:`threshold_explorer` (notebook 04): the
  paper's own Table 4 merged by ChiMerge (eq. 2) at a threshold, and the two sliders
  (significance or chi2) of which only the acting one shows.

The figures are drawn by :mod:`berkeley.plotting`'s style; the players of the static
book call the same drawing functions.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from html import escape

import matplotlib.pyplot as plt
import numpy as np

from berkeley import paper, plotting
from berkeley.chimerge import ChiMergeResult, chimerge
from berkeley.selection import TABLE_ALIGN, TABLE_HEADER, SelectionResult, Verdict
from berkeley.stimulus import N_CLASSES
from berkeley.tables import Table

__all__ = ["draw_paper_intervals", "explore_selection", "selection_table", "threshold_explorer"]

CLASSES = range(1, N_CLASSES + 1)


def selection_table(result: SelectionResult) -> Table:
    """The selection table (id, name, variance, r, variation, selected, why) to display."""
    return Table(TABLE_HEADER, [row.cells() for row in result.rows], align=TABLE_ALIGN)


def explore_selection(
    at: Callable[..., Verdict],
    r_threshold: float,
    min_variation: float,
    mode: str = "signed",
    data: str = "paper",
) -> None:
    """Draw the selection at one rule (``at(r_threshold=..., min_variation=...,
    mode=...)`` gives its :class:`~berkeley.selection.Verdict`), say what it selects on
    both tables, and show the table of ``data`` ("paper" or "ours") with the reasons."""
    from IPython.display import HTML, display

    found = at(r_threshold=r_threshold, min_variation=min_variation, mode=mode)
    fig, ax = plt.subplots(figsize=(10, 4), layout="constrained")
    plotting.selection_bars(found.paper, found.ours, names=paper.FEATURE_NAMES, ax=ax)
    plt.show()
    # HTML, not Markdown: a widget's output is drawn by the widget manager too, which
    # shows Markdown as raw text (Table carries both; every front end picks one).
    theirs, mine = (", ".join(r.selected) or "none" for r in (found.paper, found.ours))
    display(
        HTML(
            f"<p><b>Selected</b> at r-threshold {r_threshold:.2f} ({escape(mode)}, minimum "
            f"variation {min_variation:g}): on the paper's numbers {theirs}; on ours {mine}. "
            f"The table: {escape(data)}.</p>"
        )
    )
    display(selection_table(found.paper if data == "paper" else found.ours))


def draw_paper_intervals(ax: plt.Axes, threshold: float) -> ChiMergeResult:
    """The paper's Table 4 (its 14 intervals, rebuilt as examples) merged by ChiMerge
    (eq. 2) at ``threshold``: one stacked bar per interval, the chi2 with the next
    interval above each gap."""
    values, labels = paper.table4_examples()
    result = chimerge(values, labels, threshold, classes=CLASSES)
    k = result.n_intervals
    bottom = np.zeros(k)
    for j in range(N_CLASSES):
        ax.bar(np.arange(k), result.counts[:, j], bottom=bottom, color=plotting.CLASS_COLOURS[j])
        bottom += result.counts[:, j]
    for i, value in enumerate(result.chi2):
        ax.text(i + 0.5, bottom.max() * 1.02, f"{value:.1f}", ha="center", fontsize="x-small")
    ax.set_xticks(np.arange(k), [f"{b:g}" for b in result.bounds], fontsize="small")
    ax.set_ylim(0, bottom.max() * 1.12)
    ax.set_xlabel("interval of the paper's f3 (its lower bound, the paper's pixels)")
    ax.set_ylabel("examples")
    ax.set_title(
        f"the paper's Table 4: {k} of its {len(paper.TABLE4.bounds)} intervals left "
        "(numbers: chi2 with the next)",
        fontsize="medium",
    )
    return result


def threshold_explorer(
    explore: Callable[..., None], levels: Sequence[float], max_threshold: float = 60.0
):
    """``explore(by, significance, threshold)`` behind two sliders, a significance level
    (one of ``levels``) or a chi2 threshold (up to ``max_threshold``), and a switch
    between them: only the slider that acts is shown. Returns the widget to display."""
    import ipywidgets as widgets

    set_by = widgets.ToggleButtons(options=["significance", "threshold"], description="set by")
    significance = widgets.SelectionSlider(
        options=[(f"{level:g}", level) for level in levels],
        value=paper.SIGNIFICANCE,
        continuous_update=False,
        description="significance",
    )
    threshold = widgets.FloatSlider(
        value=paper.CHI2_THRESHOLD,
        min=1.0,
        max=max_threshold,
        step=0.5,
        readout_format=".2f",
        continuous_update=False,
        description="chi2",
    )

    def show_the_slider_that_acts(change: object = None) -> None:
        significance.layout.display = None if set_by.value == "significance" else "none"
        threshold.layout.display = None if set_by.value == "threshold" else "none"

    set_by.observe(show_the_slider_that_acts, names="value")
    show_the_slider_that_acts()
    return widgets.interactive(explore, by=set_by, significance=significance, threshold=threshold)
