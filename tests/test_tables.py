"""Markdown tables: every cell escaped, every row of every table as wide as its header.

Tables are read back two ways: with GitHub-flavoured Markdown's row split
(``read_markdown_tables``, tests/conftest.py) and, as an independent reader, with
markdown-it-py, the parser behind MyST and so behind the book.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from berkeley import paper
from berkeley.chimerge import chimerge
from berkeley.features import FEATURE_IDS, FEATURE_NAMES
from berkeley.selection import paper_scales, select_features, select_from_summary
from berkeley.stimulus import discounted_stimulus
from berkeley.tables import Table, escape_cell, html_table, interval_table, markdown_table

# --- the helper ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "cell"),
    [
        ("|r| = 0.44 >= 0.3", r"\|r\| = 0.44 >= 0.3"),
        ("two\nlines", "two lines"),
        ("windows\r\nline", "windows line"),
        (None, ""),
        (0.5, "0.5"),
        ("a\\|b", "a\\\\\\|b"),  # a backslash before a pipe stays a backslash: \\ then \|
        ("no pipe \\ here", "no pipe \\ here"),
    ],
)
def test_escape_cell(value: object, cell: str) -> None:
    assert escape_cell(value) == cell


def test_markdown_table_is_laid_out_as_written_by_hand() -> None:
    table = markdown_table(["id", "why", "n"], [["f3", "|r| >= 0.5", 7]], align="lcr")
    assert table == "| id | why | n |\n|---|:---:|---:|\n| f3 | \\|r\\| >= 0.5 | 7 |"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"header": [], "rows": []}, "header must name at least one column"),
        ({"header": ["a", "b"], "rows": [], "align": "l"}, "align must be a string"),
        ({"header": ["a"], "rows": [], "align": "x"}, "one letter l, r or c"),
        ({"header": ["a", "b"], "rows": [["1", "2"], ["3"]]}, r"rows\[1\] must have one cell"),
    ],
)
def test_markdown_table_names_what_is_wrong(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        markdown_table(**kwargs)


CELL = st.text(alphabet="ab |:-\n\\", max_size=12)


@given(rows=st.integers(1, 4).flatmap(lambda k: st.lists(st.lists(CELL, min_size=k, max_size=k))))
def test_any_cells_read_back_as_written(rows: list[list[str]], read_markdown_tables) -> None:
    k = len(rows[0]) if rows else 2
    header = [f"c{i}" for i in range(k)]
    # no backslash right before a pipe in this test: GFM's own inline escapes would then
    # turn "\\" into "\" (that case has its hand-made test above)
    rows = [[re.sub(r"\\+\|", "|", c) for c in row] for row in rows]
    [(read_header, read_rows)] = read_markdown_tables(markdown_table(header, rows))
    assert read_header == header
    assert read_rows == [[c.replace("\n", " ").strip() for c in row] for row in rows]


def test_markdown_it_reads_the_cells_the_table_was_given() -> None:
    markdown_it = pytest.importorskip("markdown_it")
    cells = ["|r| = 0.44 >= 0.3", "`a|b`", "$|r|$", "back\\slash", "a\\|b", "end \\"]
    table = markdown_table(["value"] * len(cells), [cells])
    tokens = markdown_it.MarkdownIt("commonmark").enable("table").parse(table)
    rows, row = [], None
    for token in tokens:
        if token.type == "tr_open":
            row = []
        elif token.type == "inline" and row is not None:
            row.append("".join(child.content for child in token.children or []))
        elif token.type == "tr_close":
            rows.append(row)
            row = None
    assert rows == [["value"] * len(cells), ["|r| = 0.44 >= 0.3", "a|b", "$|r|$", *cells[3:]]]


# --- every table the library renders ------------------------------------------------------


def _assert_well_formed(text: str, read_markdown_tables, n_tables: int = 1) -> list:
    tables = read_markdown_tables(text)
    assert len(tables) == n_tables, text
    for header, rows in tables:
        assert rows, f"a table without rows:\n{text}"
        widths = {len(row) for row in rows}
        assert widths == {len(header)}, f"rows of {widths} cells under a header of {len(header)}"
    return tables


@pytest.mark.parametrize("mode", ["signed", "absolute"])
@pytest.mark.parametrize("r_threshold", [0.3, 0.5])
def test_selection_table_keeps_every_reason_in_its_column(
    mode: str, r_threshold: float, read_markdown_tables
) -> None:
    result = select_from_summary(
        paper.TABLE3, paper.TABLE2, names=paper.FEATURE_NAMES, r_threshold=r_threshold, mode=mode
    )
    [(header, rows)] = _assert_well_formed(result.to_markdown(), read_markdown_tables)
    why = header.index("why")
    assert [row[why] for row in rows] == [row.reason for row in result.rows]
    assert all(row[why] for row in rows), "an empty 'why' cell"
    if mode == "absolute":
        assert rows[FEATURE_IDS.index("f3")][why].startswith("|r| = 0.60")


def test_selection_table_on_data_with_awkward_names(read_markdown_tables) -> None:
    rng = np.random.default_rng(0)
    stimulus = np.concatenate([discounted_stimulus(10) for _ in range(6)])
    series = np.repeat(np.arange(6), 10)
    features = np.c_[300 * stimulus + rng.normal(0, 5, 60), rng.normal(0, 10, 60)]
    names = ["red | area", "two\nlines"]
    result = select_features(features, stimulus, series, names=names, mode="absolute")
    [(header, rows)] = _assert_well_formed(result.to_markdown(), read_markdown_tables)
    assert [row[header.index("name")] for row in rows] == ["red | area", "two lines"]


def test_chimerge_table_is_table_4_with_its_classes(read_markdown_tables) -> None:
    values, labels = paper.table4_examples()
    result = chimerge(values, labels, paper.CHI2_THRESHOLD)
    [(header, rows)] = _assert_well_formed(result.to_markdown(), read_markdown_tables)
    assert header == ["lower bound", *map(str, range(1, 11)), "chi2 with next"]
    assert [float(row[0]) for row in rows] == list(paper.TABLE4.bounds)
    assert [[int(c) for c in row[1:-1]] for row in rows] == paper.TABLE4.counts.tolist()
    assert [float(row[-1]) for row in rows[:-1]] == pytest.approx(paper.TABLE4.chi2, abs=0.051)
    assert rows[-1][-1] == ""


def test_interval_table_with_labels_that_hold_pipes(read_markdown_tables) -> None:
    text = interval_table([0, 5], [[3, 1], [0, 4]], [4.8], ["near|far", "x"])
    [(header, rows)] = _assert_well_formed(text, read_markdown_tables)
    assert header == ["lower bound", "near|far", "x", "chi2 with next"]
    assert rows == [["0", "3", "1", "4.8"], ["5", "0", "4", ""]]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (([0, 5], [[3, 1]], [4.8], ["a", "b"]), r"counts must have shape"),
        (([0, 5], [[3, 1], [0, 4]], [], ["a", "b"]), r"chi2 must have len\(bounds\) - 1 = 1"),
    ],
)
def test_interval_table_names_what_is_wrong(args: tuple, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        interval_table(*args)


def test_feature_row_status_follows_the_rule() -> None:
    # Table 3 at 0.5, read with an 80 x 60 px image: f3 selected; f2 passes on r (0.62)
    # but moves sqrt(2.9) / 60 = 0.028 of the image height < 0.05; f1 fails on r
    scale = paper_scales((80, 60))
    result = select_from_summary(paper.TABLE3, paper.TABLE2, scale=scale)
    status = {row.id: row.status for row in result.rows}
    assert (status["f3"], status["f2"], status["f1"]) == ("selected", "low variation", "r too low")
    assert result.rows[1].variation == pytest.approx(np.sqrt(2.9) / 60)
    # |r| >= 0.45: green y (-0.48) passes on r, moves sqrt(3.3) / 60 = 0.030 < 0.05
    absolute = select_from_summary(
        paper.TABLE3, paper.TABLE2, r_threshold=0.45, mode="absolute", scale=scale
    )
    assert absolute.rows[FEATURE_IDS.index("f5")].status == "low variation"
    assert FEATURE_NAMES[FEATURE_IDS.index("f5")] == "green y"


def test_an_unknown_variation_is_said_so_and_does_not_reject(read_markdown_tables) -> None:
    # read as if its image were 80 x 60 px, the paper's green and white areas have no
    # known mean, so no scale: |r| = 0.39 and 0.47 pass at 0.3 and nothing rejects them
    result = select_from_summary(
        paper.TABLE3, paper.TABLE2, r_threshold=0.3, mode="absolute", scale=paper_scales((80, 60))
    )
    [(header, rows)] = read_markdown_tables(result.to_markdown())
    for f in ("f6", "f9"):
        row = rows[FEATURE_IDS.index(f)]
        assert row[header.index("variation")] == "unknown"
        assert row[header.index("selected")] == "yes" and "variation unknown" in row[-1]


# --- the same table as HTML (widget outputs, which no Markdown reader sees) --------------


class _Cells(HTMLParser):
    """The text of each row's cells, as a browser's parser reads an HTML table."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[list[str]] = []
        self.tables = 0
        self.in_cell = False

    def handle_endtag(self, tag: str) -> None:
        self.in_cell = self.in_cell and tag not in ("td", "th")

    def handle_starttag(self, tag: str, attrs: list) -> None:
        if tag == "table":
            self.tables += 1
        elif tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self.rows[-1].append("")
            self.in_cell = True

    def handle_data(self, data: str) -> None:
        if self.in_cell:
            self.rows[-1][-1] += data


def test_html_table_reads_back_as_the_same_cells_with_markup_as_text() -> None:
    header = ["feature", "why"]
    rows = [["f3", "|r| = 0.60 >= 0.5"], ["<b>x</b>", 'a & "b"'], [None, "x\ny"]]
    parser = _Cells()
    parser.feed(html_table(header, rows, align="lr"))
    assert parser.tables == 1
    assert parser.rows == [header, rows[0], rows[1], ["", "x\ny"]]


def test_html_table_checks_like_markdown_table() -> None:
    with pytest.raises(ValueError, match="rows\\[0\\] must have one cell per column"):
        html_table(["a", "b"], [["only one"]])
    with pytest.raises(ValueError, match="align must be"):
        html_table(["a"], [["x"]], align="q")


def test_table_displays_as_markdown_and_html_of_the_same_cells() -> None:
    table = Table(["a", "b"], [["1", "<2>"]], align="rl")
    assert table._repr_markdown_() == markdown_table(["a", "b"], [["1", "<2>"]], align="rl")
    parser = _Cells()
    parser.feed(table._repr_html_())
    assert parser.rows == [["a", "b"], ["1", "<2>"]]
    with pytest.raises(ValueError, match="header must name"):
        Table([], [])
