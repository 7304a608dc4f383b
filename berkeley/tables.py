"""Markdown tables: one way to write them, with every cell escaped.

Every table the library prints (the feature selection of eq. 1, ChiMerge's intervals laid
out like the paper's Table 4, the report of ``berkeley reproduce``) and every table a
notebook shows is written by :func:`markdown_table`.

A Markdown table is text in which ``|`` separates the cells and a line break ends the
row. A cell whose text holds a ``|`` (a reason such as ``|r| = 0.44 >= 0.3``) would
otherwise be cut in two there, and every cell after it would move one column to the
right, past the header. So in each cell a ``|`` is written ``\\|``, the escape of
GitHub-flavoured Markdown that JupyterLab, MyST (the book) and GitHub all read (a
backslash already in front of a ``|`` is doubled, so it stays a backslash), and a line
break becomes a space.

:func:`html_table` writes the same table as HTML, for outputs that no Markdown reader
sees: a widget's ``Output`` on a page drawn by the ipywidgets HTML manager shows Markdown
as raw text in a code box, HTML as a table. :class:`Table` carries both, so JupyterLab,
the book and the widget manager each pick one they render.
"""

from __future__ import annotations

import html
import re
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike

# how a column is aligned -> its cell in the line under the header
ALIGNMENTS = {"l": "---", "r": "---:", "c": ":---:"}
_PIPE = re.compile(r"(\\*)\|")  # a pipe and the backslashes right before it
_LINE_BREAK = re.compile(r"\r\n|\r|\n")


def escape_cell(value: object) -> str:
    """The text of one table cell: ``str(value)`` with ``|`` escaped, line breaks as spaces.

    ``None`` gives an empty cell.

    >>> escape_cell("|r| = 0.44 >= 0.3")
    '\\\\|r\\\\| = 0.44 >= 0.3'
    """
    text = "" if value is None else str(value)
    text = _LINE_BREAK.sub(" ", text)
    return _PIPE.sub(lambda m: 2 * m.group(1) + "\\|", text)


def markdown_table(
    header: Sequence[object], rows: Iterable[Sequence[object]], *, align: str | None = None
) -> str:
    """A Markdown table with the given header and rows, every cell escaped.

    Parameters
    ----------
    header : sequence
        One entry per column (``str()`` of each is shown; ``None`` or ``""`` is empty).
    rows : iterable of sequences
        Each row as many cells as ``header``; cells are shown as ``str(cell)``, so format
        numbers before (``f"{r:+.2f}"``).
    align : str, optional
        One letter per column: ``"l"`` left (the default), ``"r"`` right, ``"c"`` centred,
        e.g. ``"llrr"``.

    Returns
    -------
    str
        The table, one line per row, no trailing newline (wrap it in
        ``IPython.display.Markdown`` to show it in a notebook).

    Raises
    ------
    ValueError
        If ``header`` is empty, ``align`` does not give one of ``l, r, c`` per column, or
        a row has another number of cells than ``header``.

    >>> print(markdown_table(["feature", "why"], [["f3", "|r| = 0.60 >= 0.5"]], align="ll"))
    | feature | why |
    |---|---|
    | f3 | \\|r\\| = 0.60 >= 0.5 |
    """
    header = list(header)
    if not header:
        raise ValueError("header must name at least one column, got none")
    align = "l" * len(header) if align is None else align
    if not isinstance(align, str) or len(align) != len(header) or set(align) - set(ALIGNMENTS):
        raise ValueError(
            f"align must be a string of one letter l, r or c per column ({len(header)}), "
            f"got {align!r}"
        )
    lines = [_line(header), "|" + "|".join(ALIGNMENTS[a] for a in align) + "|"]
    for i, row in enumerate(rows):
        cells = list(row)
        if len(cells) != len(header):
            raise ValueError(
                f"rows[{i}] must have one cell per column of the header ({len(header)}), "
                f"got {len(cells)}: {cells!r}"
            )
        lines.append(_line(cells))
    return "\n".join(lines)


_CSS_ALIGN = {"l": "left", "r": "right", "c": "center"}


def html_table(
    header: Sequence[object], rows: Iterable[Sequence[object]], *, align: str | None = None
) -> str:
    """The table of :func:`markdown_table` as HTML; every cell escaped.

    Same arguments and checks as :func:`markdown_table` (so both show one table). Cells
    are ``str(cell)`` with ``<``, ``>``, ``&`` and quotes escaped; ``None`` is empty.

    >>> print(html_table(["f", "why"], [["f3", "r < 0.5"]], align="lr"))
    <table class="table">
    <thead><tr><th style="text-align:left">f</th><th style="text-align:right">why</th></tr></thead>
    <tbody>
    <tr><td style="text-align:left">f3</td><td style="text-align:right">r &lt; 0.5</td></tr>
    </tbody>
    </table>
    """
    header = list(header)
    rows = [list(row) for row in rows]
    markdown_table(header, rows, align=align)  # the same checks, the same messages
    align = "l" * len(header) if align is None else align

    def line(tag: str, cells: Sequence[object]) -> str:
        return (
            "<tr>"
            + "".join(
                f'<{tag} style="text-align:{_CSS_ALIGN[a]}">'
                f"{html.escape('' if c is None else str(c))}</{tag}>"
                for a, c in zip(align, cells, strict=True)
            )
            + "</tr>"
        )

    body = [line("td", row) for row in rows]
    return "\n".join(
        ['<table class="table">', f"<thead>{line('th', header)}</thead>", "<tbody>", *body]
        + ["</tbody>", "</table>"]
    )


class Table:
    """A table to ``display()``: Markdown (:func:`markdown_table`) and HTML
    (:func:`html_table`) of the same cells, so every front end renders it as a table.

    >>> Table(["a"], [[1]])._repr_markdown_()
    '| a |\\n|---|\\n| 1 |'
    """

    def __init__(
        self,
        header: Sequence[object],
        rows: Iterable[Sequence[object]],
        *,
        align: str | None = None,
    ) -> None:
        self.header = list(header)
        self.rows = [list(row) for row in rows]
        self.align = align
        markdown_table(self.header, self.rows, align=align)  # bad input fails here

    def _repr_markdown_(self) -> str:
        return markdown_table(self.header, self.rows, align=self.align)

    def _repr_html_(self) -> str:
        return html_table(self.header, self.rows, align=self.align)


def _line(cells: Sequence[object]) -> str:
    return "| " + " | ".join(escape_cell(c) for c in cells) + " |"


def interval_table(
    bounds: ArrayLike, counts: ArrayLike, chi2: ArrayLike, classes: Sequence[object]
) -> str:
    """Intervals laid out like the paper's Table 4 (ChiMerge, eq. 2), as Markdown.

    One row per interval: its lower bound, its examples of each class, and the chi2 of
    the interval with the next one (empty on the last row).

    Parameters
    ----------
    bounds : array_like, shape (k,)
        Lower bound of each interval, ascending.
    counts : array_like, shape (k, n_classes)
        Examples of each class in each interval.
    chi2 : array_like, shape (k - 1,)
        chi2 of each adjacent pair of intervals.
    classes : sequence
        The class labels, in the column order of ``counts`` (the header).

    >>> print(interval_table([0, 5], [[3, 1], [0, 4]], [4.8], ["1", "2"]))
    | lower bound | 1 | 2 | chi2 with next |
    |---:|---:|---:|---:|
    | 0 | 3 | 1 | 4.8 |
    | 5 | 0 | 4 |  |
    """
    bounds = np.asarray(bounds, dtype=float).ravel()
    counts = np.asarray(counts)
    chi2 = np.asarray(chi2, dtype=float).ravel()
    classes = list(classes)
    if counts.shape != (len(bounds), len(classes)):
        raise ValueError(
            f"counts must have shape (len(bounds), len(classes)) = "
            f"({len(bounds)}, {len(classes)}), got {counts.shape}"
        )
    if len(chi2) != max(len(bounds) - 1, 0):
        raise ValueError(
            f"chi2 must have len(bounds) - 1 = {len(bounds) - 1} values, got {len(chi2)}"
        )
    header = ["lower bound", *classes, "chi2 with next"]
    rows = [
        [f"{bound:g}", *(str(int(n)) for n in counts[i]), f"{chi2[i]:.1f}" if i < len(chi2) else ""]
        for i, bound in enumerate(bounds)
    ]
    return markdown_table(header, rows, align="r" * len(header))
