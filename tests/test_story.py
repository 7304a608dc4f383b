"""berkeley.story (a run's figures for the prose) and berkeley.explorers (the sliders'
callbacks moved out of the notebooks)."""

from __future__ import annotations

import pkgutil

import matplotlib

matplotlib.use("Agg")


import berkeley  # noqa: E402
from berkeley import paper, story  # noqa: E402
from berkeley.chimerge import chimerge  # noqa: E402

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
