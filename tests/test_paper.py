"""The paper's numbers load from the shipped CSVs and agree with each other."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.stats

from berkeley import paper


def test_tables_2_and_3_have_the_nine_features():
    assert paper.FEATURE_IDS == tuple(f"f{i}" for i in range(1, 10))
    assert paper.FEATURE_NAMES[:3] == ("red x", "red y", "red area")
    assert paper.TABLE2["f2"] == 2.9 and paper.TABLE2["f3"] == 25600.1
    assert paper.TABLE3["f2"] == 0.62 and paper.TABLE3["f3"] == 0.60
    assert list(paper.TABLE2) == list(paper.TABLE3) == list(paper.FEATURE_IDS)


def test_table4_shape_and_totals():
    table = paper.TABLE4
    assert table.counts.shape == (14, 10) and table.counts.dtype.kind == "i"
    assert table.counts.sum() == paper.TABLE4_EXAMPLES == 2381
    assert table.bounds[0] == 0 and np.all(np.diff(table.bounds) > 0)
    assert table.chi2.shape == (13,) and table.chi2[0] == 73.1
    with pytest.raises(ValueError):
        table.counts[0, 0] = 1  # read-only


def test_threshold_is_chi2_at_095_with_9_degrees_of_freedom():
    assert round(scipy.stats.chi2.ppf(paper.SIGNIFICANCE, 9), 2) == paper.CHI2_THRESHOLD


def test_table4_examples_rebuild_the_frequencies():
    values, labels = paper.table4_examples()
    assert len(values) == len(labels) == paper.TABLE4_EXAMPLES
    assert set(labels.tolist()) == set(range(1, 11))
    for i, bound in enumerate(paper.TABLE4.bounds):
        at = values == bound
        counts = np.bincount(labels[at], minlength=11)[1:]
        np.testing.assert_array_equal(counts, paper.TABLE4.counts[i])


def test_experiment_size():
    assert paper.RANDOM_ACTIONS == 58223 and paper.TOUCH_SERIES == 459


def test_each_source_is_cited_once_in_the_package():
    """The paper's, Kerber's and Watkins and Dayan's titles stand in berkeley/paper.py
    only; the other modules refer to it (a pasted citation drifts)."""
    package = Path(paper.__file__).parent
    titles = (
        "An architecture for a cognitive robot based on",
        "ChiMerge: Discretization of numeric attributes",
        '"Q-learning", *Machine Learning*',
    )
    for title in titles:
        found = [
            p.relative_to(package).as_posix()
            for p in sorted(package.rglob("*.py"))
            if title in " ".join(p.read_text(encoding="utf-8").split())
        ]
        assert found == ["paper.py"], (title, found)
