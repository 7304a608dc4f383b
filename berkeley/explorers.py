"""What the notebooks' live sliders do: each callback draws its figure and says what it
shows, so that a notebook cell holds only the call and its sliders.

- :func:`explore_selection` (notebook 03): the selection rule at a threshold, on the
  paper's Tables 2-3 and on our data (:func:`berkeley.selection.blob_verdict`).

Notebook 04's chi2 slider redraws from one ChiMerge merge history
(:meth:`berkeley.chimerge.MergeHistory.merges_at`) and :func:`berkeley.plotting.merge_step`.

The figures are drawn by :mod:`berkeley.plotting`'s style; the players of the static
book call the same drawing functions.
"""

from __future__ import annotations

from collections.abc import Callable
from html import escape

import matplotlib.pyplot as plt

from berkeley import paper, plotting
from berkeley.selection import TABLE_ALIGN, TABLE_HEADER, SelectionResult, Verdict
from berkeley.tables import Table

__all__ = ["explore_selection", "selection_table"]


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
