"""Feature selection, eq. (1): Pearson r against scipy, the variation rule on the paper's tables."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.stats
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from berkeley import selection
from berkeley.paper import FEATURE_NAMES, TABLE2, TABLE3
from berkeley.selection import (
    feature_variances,
    pearson_r,
    select_features,
    select_from_summary,
    within_series_variation,
)
from berkeley.stimulus import discounted_stimulus

finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=200)
@given(
    st.integers(2, 40).flatmap(
        lambda n: st.tuples(arrays(float, n, elements=finite), arrays(float, n, elements=finite))
    )
)
def test_pearson_r_equals_scipy(xy):
    x, y = xy
    assume(np.ptp(x) > 1e-3 * (1 + np.abs(x).max()) and np.ptp(y) > 1e-3 * (1 + np.abs(y).max()))
    assert pearson_r(x, y) == pytest.approx(scipy.stats.pearsonr(x, y).statistic, abs=1e-9)


def test_pearson_r_by_hand():
    assert pearson_r([1, 2, 3], [2, 4, 6]) == pytest.approx(1.0)
    assert pearson_r([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    # x = (0, 1, 2, 3), y = (0, 1, 0, 1): sum dx dy = 1, sum dx^2 = 5, sum dy^2 = 1
    assert pearson_r([0, 1, 2, 3], [0, 1, 0, 1]) == pytest.approx(1 / np.sqrt(5))


def test_pearson_r_of_a_constant_is_undefined_not_nan():
    with pytest.raises(ValueError, match="x is constant.*undefined"):
        pearson_r([2.0, 2.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="y is constant"):
        pearson_r([1.0, 2.0, 3.0], [5, 5, 5])


@pytest.mark.parametrize(
    ("x", "y", "match"),
    [
        ([1.0, 2.0], [1.0, 2.0, 3.0], "same length"),
        ([1.0], [1.0], "x must hold at least 2"),
        ([1.0, np.nan], [1.0, 2.0], "x must be finite"),
        ([1.0, 2.0], [np.inf, 2.0], "y must be finite"),
    ],
)
def test_pearson_r_bad_input(x, y, match):
    with pytest.raises(ValueError, match=match):
        pearson_r(x, y)


# --------------------------------------------------------------------------------------
# the paper's own numbers
# --------------------------------------------------------------------------------------


def test_paper_tables_keep_f3_and_reject_f2_for_its_variation():
    result = select_from_summary(TABLE3, TABLE2, names=FEATURE_NAMES)
    assert result.selected == ["f3"]
    f2 = result.rows[1]
    assert f2.r == 0.62 and not f2.selected
    assert f2.variation == pytest.approx(np.sqrt(2.9))
    assert "variation" in f2.reason and "almost no change" in f2.reason
    # without the variation criterion f2 would be selected: the criterion is what drops it
    assert select_from_summary(TABLE3, TABLE2, min_variation=0).selected == ["f2", "f3"]


def test_absolute_mode_on_the_paper_tables():
    # |r| >= 0.45 adds green y (-0.48, but variance 3.3: sd 1.8, too little) and white area
    result = select_from_summary(TABLE3, TABLE2, r_threshold=0.45, mode="absolute")
    assert result.selected == ["f3", "f9"]
    assert select_from_summary(TABLE3, TABLE2, r_threshold=0.45).selected == ["f3"]


def test_table_renders_for_notebooks():
    result = select_from_summary(TABLE3, TABLE2, names=FEATURE_NAMES)
    text = result.to_markdown()
    assert text.splitlines()[0].startswith("| feature | name | variance | r |")
    assert "| f3 | red area | 25600.1 | +0.60 |" in text
    assert str(result) == text
    records = result.to_records()
    assert records[2] == {
        "id": "f3",
        "name": "red area",
        "variance": 25600.1,
        "r": 0.60,
        "variation": pytest.approx(np.sqrt(25600.1)),
        "selected": True,
        "reason": records[2]["reason"],
    }


# --------------------------------------------------------------------------------------
# on a dataset
# --------------------------------------------------------------------------------------


def synthetic_series(seed=0):
    """Four features over 40 series: f1 grows with the stimulus and moves a lot; f2
    follows the stimulus closely but moves under a pixel; f3 is noise; f4 sits at a
    different level in each series (large overall variance) but hardly moves within one."""
    rng = np.random.default_rng(seed)
    rows, stimulus, series = [], [], []
    for k in range(40):
        n = int(rng.integers(4, 25))
        s = discounted_stimulus(n)
        rows.append(
            np.c_[
                300 * s + rng.normal(0, 5, n),
                1.5 * s + rng.normal(0, 0.02, n),
                rng.normal(0, 10, n),
                rng.normal(0, 20) + rng.normal(0, 0.1, n),
            ]
        )
        stimulus.append(s)
        series.append(np.full(n, k))
    return np.vstack(rows), np.concatenate(stimulus), np.concatenate(series)


def test_dataset_selection_uses_within_series_variation():
    features, stimulus, series = synthetic_series()
    result = select_features(features, stimulus, series, names=["a", "b", "c", "d"])
    assert result.selected == ["f1"]
    f2 = result.rows[1]
    assert f2.r > 0.9 and f2.variation < 1  # follows the stimulus, but barely moves
    assert "almost no change" in f2.reason
    f4 = result.rows[3]
    assert f4.variance > 100 and f4.variation < 1  # the overall variance would mislead
    for n, row in enumerate(result.rows):
        assert row.r == pytest.approx(scipy.stats.pearsonr(features[:, n], stimulus).statistic)
    np.testing.assert_allclose([row.variance for row in result.rows], features.var(axis=0))
    assert select_features(features, stimulus, series, min_variation=0).selected == ["f1", "f2"]


def test_within_series_variation_by_hand():
    features = np.array([[0.0], [2.0], [10.0], [14.0]])
    # series 0: (0, 2), mean 1, squares 1 + 1; series 1: (10, 14), mean 12, 4 + 4
    np.testing.assert_allclose(within_series_variation(features, [0, 0, 1, 1]), [np.sqrt(10 / 4)])
    np.testing.assert_allclose(feature_variances(features), [features.var()])


def test_within_series_variation_is_below_the_overall_sd():
    features, _, series = synthetic_series(3)
    assert np.all(within_series_variation(features, series) <= np.sqrt(feature_variances(features)))


def test_constant_feature_is_marked_undefined():
    features, stimulus, series = synthetic_series()
    features[:, 2] = 7.0
    result = select_features(features, stimulus, series)
    assert result.rows[2].r is None and not result.rows[2].selected
    assert "undefined" in result.rows[2].reason and "undefined" in result.to_markdown()


@pytest.mark.parametrize(
    ("change", "error", "match"),
    [
        ({"stimulus": np.ones(5)}, ValueError, "stimulus is constant"),
        ({"series": np.zeros(4)}, ValueError, "same length"),
        ({"features": np.zeros(5)}, ValueError, "features must be 2-D"),
        ({"features": np.full((5, 2), np.nan)}, ValueError, "features must be finite"),
        ({"mode": "abs"}, ValueError, "mode must be one of"),
        ({"r_threshold": 1.5}, ValueError, r"r_threshold must be in \[-1, 1\]"),
        ({"min_variation": -1.0}, ValueError, "min_variation must be >= 0"),
        ({"names": ["a"]}, ValueError, "names must have one entry per feature"),
    ],
)
def test_select_features_bad_input(change, error, match):
    args = {
        "features": np.arange(10.0).reshape(5, 2),
        "stimulus": discounted_stimulus(5),
        "series": np.zeros(5),
    }
    args.update(change)
    with pytest.raises(error, match=match):
        select_features(**args)


def test_select_from_summary_bad_input():
    with pytest.raises(ValueError, match="same feature ids"):
        select_from_summary({"f1": 0.5}, {"f2": 3.0})
    with pytest.raises(ValueError, match=r"variance\['f1'\] must be >= 0"):
        select_from_summary({"f1": 0.5}, {"f1": -3.0})


def test_bootstrap_r_resamples_whole_series():
    rng = np.random.default_rng(0)
    series = np.repeat(np.arange(40), 5)
    stimulus = np.tile(0.9 ** np.arange(4, -1, -1), 40)
    features = np.column_stack([stimulus * 3 + rng.normal(0, 0.1, 200), rng.normal(size=200)])
    boot = selection.bootstrap_r(features, stimulus, series, n_resamples=50, seed=1)
    assert boot.shape == (50, 2)
    np.testing.assert_array_equal(boot, selection.bootstrap_r(features, stimulus, series, 50, 1))
    full = selection.pearson_r(features[:, 0], stimulus)
    assert np.all(np.abs(boot[:, 0] - full) < 0.05)  # a strong r stays strong
    assert boot[:, 1].std() > 0.01  # a noise feature's r spreads over the resamples
    with pytest.raises(ValueError, match="n_resamples"):
        selection.bootstrap_r(features, stimulus, series, n_resamples=0, seed=1)
