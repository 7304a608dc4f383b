"""Feature selection, eq. (1): Pearson r against scipy, the variation rule on the paper's tables."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.stats
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from berkeley import paper, selection
from berkeley.paper import FEATURE_NAMES, TABLE2, TABLE3
from berkeley.selection import (
    R_THRESHOLD,
    SelectionResult,
    Verdict,
    alone_band,
    feature_variances,
    paper_scales,
    pearson_r,
    pearson_r_or_nan,
    select_features,
    select_from_summary,
    selected_text,
    table3_band,
    verdict,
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


def test_pearson_r_near_the_float_limits_is_still_right():
    # x = c (1, 1, -1), y = (1, 2, 3): sum dx dy = -c, sum dx^2 = 8c^2/3, sum dy^2 = 2, so
    # r = -1 / sqrt(4 / 3) = -sqrt(3) / 2 for every c; near 1.7e308 the sum behind the mean
    # overflows if taken first
    for c in (1.7e308, 1.0, 1e-300, 5e-324 * 8):
        assert pearson_r([c, c, -c], [1, 2, 3]) == pytest.approx(-np.sqrt(3) / 2, abs=1e-12)
    assert pearson_r([1, 2, 3], [1.7e308, 1.7e308, -1.7e308]) == pytest.approx(-np.sqrt(3) / 2)


@given(
    st.lists(st.floats(-1e3, 1e3).filter(lambda v: v == 0 or abs(v) > 1e-6), min_size=3),
    # (x * scale must stay a normal float for the scaled data to be the same data)
    st.sampled_from([1.5e305, 2.0**1000, 1e-290, 2.0**-1000, -1e290]),
)
def test_pearson_r_does_not_depend_on_the_scale(values, scale):
    x = np.array(values)
    assume(np.ptp(x) > 1e-3 * (1 + np.abs(x).max()))
    y = np.arange(len(x), dtype=float) ** 2
    expected = scipy.stats.pearsonr(x, y).statistic
    assert pearson_r(x * scale, y) == pytest.approx(np.sign(scale) * expected, abs=1e-9)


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


SCALE_64x48 = paper_scales((64, 48))


def test_paper_scales_by_hand():
    # f3's mean from Table 4: each interval's examples at its midpoint, the last at 74
    bounds = [0, 3, 5, 6, 9, 11, 16, 20, 23, 29, 42, 47, 59, 74]
    middles = [(a + b) / 2 for a, b in zip(bounds, bounds[1:], strict=False)] + [74]
    counts = [85, 393, 268, 395, 171, 310, 138, 96, 132, 142, 34, 109, 93, 15]
    assert sum(counts) == 2381
    mean_f3 = sum(m * c for m, c in zip(middles, counts, strict=True)) / 2381
    assert SCALE_64x48["f3"] == pytest.approx(mean_f3)
    assert (SCALE_64x48["f1"], SCALE_64x48["f2"]) == (64, 48)
    assert np.isnan(SCALE_64x48["f6"]) and np.isnan(SCALE_64x48["f9"])


def test_paper_tables_keep_f3_and_reject_f2_for_its_variation():
    result = select_from_summary(TABLE3, TABLE2, names=FEATURE_NAMES, scale=SCALE_64x48)
    assert result.selected == ["f3"]
    f2 = result.rows[1]
    assert f2.r == 0.62 and not f2.selected
    assert f2.variation == pytest.approx(np.sqrt(2.9) / 48)  # 3.5 % of the image's height
    assert "variation" in f2.reason and "almost no change" in f2.reason
    # without the variation criterion f2 would be selected: the criterion is what drops it
    no_variation = select_from_summary(TABLE3, TABLE2, min_variation=0, scale=SCALE_64x48)
    assert no_variation.selected == ["f2", "f3"]
    # on an image of 32 rows the same 1.7 px are 5.3 % of the height: f2 would stay
    assert select_from_summary(TABLE3, TABLE2, scale=paper_scales((64, 32))).selected == [
        "f2",
        "f3",
    ]


def test_absolute_mode_on_the_paper_tables():
    # |r| >= 0.45 adds green y (-0.48, but sd 1.8 px: 3.8 % of 48 rows, too little) and
    # white area (-0.47; its mean is unknown, so its variation is not judged)
    result = select_from_summary(
        TABLE3, TABLE2, r_threshold=0.45, mode="absolute", scale=SCALE_64x48
    )
    assert result.selected == ["f3", "f9"]
    assert "variation unknown" in result.rows[8].reason
    assert select_from_summary(TABLE3, TABLE2, r_threshold=0.45, scale=SCALE_64x48).selected == [
        "f3"
    ]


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
        "passes_r": True,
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
    scale = [100.0] * 4  # e.g. an image 100 px wide
    result = select_features(features, stimulus, series, names=["a", "b", "c", "d"], scale=scale)
    assert result.selected == ["f1"]
    f2 = result.rows[1]
    assert f2.r > 0.9 and f2.variation < 0.01  # follows the stimulus, but barely moves
    assert "almost no change" in f2.reason
    f4 = result.rows[3]
    assert f4.variance > 100 and f4.variation < 0.01  # the overall variance would mislead
    raw = select_features(features, stimulus, series)  # in pixels: 0.4 px counts as 40 %
    np.testing.assert_allclose(
        [row.variation for row in raw.rows], 100 * np.array([row.variation for row in result.rows])
    )
    for n, row in enumerate(result.rows):
        assert row.r == pytest.approx(scipy.stats.pearsonr(features[:, n], stimulus).statistic)
    np.testing.assert_allclose([row.variance for row in result.rows], features.var(axis=0))
    assert select_features(features, stimulus, series, min_variation=0, scale=scale).selected == [
        "f1",
        "f2",
    ]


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
    assert math.isnan(result.rows[2].r) and not result.rows[2].selected
    assert "undefined" in result.rows[2].reason and "undefined" in result.to_markdown()


def test_an_undefined_r_is_nan_everywhere():
    # the one convention (selection, fidelity, the notebooks): NaN, never None
    assert math.isnan(pearson_r_or_nan([2.0, 2.0, 2.0], [0.1, 0.5, 0.9]))
    assert math.isnan(pearson_r_or_nan([1.0, 2.0, 3.0], [0.5, 0.5, 0.5]))
    assert math.isnan(pearson_r_or_nan([1.0], [0.5]))
    x, y = [1.0, 2.0, 4.0, 3.0], [0.2, 0.1, 0.9, 0.4]
    assert pearson_r_or_nan(x, y) == pytest.approx(scipy.stats.pearsonr(x, y).statistic)
    given = select_from_summary({"f1": math.nan, "f2": 0.7}, {"f1": 1.0, "f2": 4.0})
    assert math.isnan(given.rows[0].r) and given.rows[0].reason == "constant: r undefined"
    with pytest.raises(TypeError, match=r"r\['f1'\] must be a real number"):
        select_from_summary({"f1": None, "f2": 0.7}, {"f1": 1.0, "f2": 4.0})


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
    """Two kinds of series: in A the feature rises with the stimulus, in B it falls. A
    resample of whole series is k copies of A-series and n - k of B-series, so its r is
    one of n + 1 values r(k) computed here by hand; resampling single steps would mix the
    rows of a series and give r values outside that set."""
    n_a = n_b = 4
    s = 0.9 ** np.arange(4, -1, -1)  # one series of 5 steps
    series = np.repeat(np.arange(n_a + n_b), 5)
    stimulus = np.tile(s, n_a + n_b)
    feature = np.concatenate([np.tile(s, n_a), np.tile(-s, n_b)])
    noise = np.random.default_rng(0).normal(size=len(series))
    features = np.column_stack([feature, noise])
    boot = selection.bootstrap_r(features, stimulus, series, n_resamples=200, seed=1)
    n = n_a + n_b
    possible = [
        scipy.stats.pearsonr(np.concatenate([np.tile(s, k), np.tile(-s, n - k)]), np.tile(s, n))
        for k in range(1, n)
    ]
    possible = np.array([p.statistic for p in possible] + [1.0, -1.0])  # k = n, k = 0
    distance = np.abs(boot[:, 0, None] - possible[None, :]).min(axis=1)
    assert distance.max() < 1e-9  # every resample is some k whole A-series
    assert len(np.unique(boot[:, 0].round(9))) >= 5  # and k varies across resamples
    # the draw counts k follow Binomial(8, 1/2): r(k) is increasing in k, so a median near 0
    assert abs(np.median(boot[:, 0])) < 0.35
    np.testing.assert_array_equal(boot, selection.bootstrap_r(features, stimulus, series, 200, 1))
    assert boot[:, 1].std() > 0.01  # a noise feature's r spreads over the resamples
    with pytest.raises(ValueError, match="n_resamples"):
        selection.bootstrap_r(features, stimulus, series, n_resamples=0, seed=1)
    with pytest.raises(ValueError, match="seed must be an int >= 0"):
        selection.bootstrap_r(features, stimulus, series, n_resamples=2, seed=-1)


# --- the verdict and the bands of thresholds (issue 25) ----------------------------------


def _summary(r: dict, variance: dict, **rule) -> SelectionResult:
    return select_from_summary(r, variance, **rule)


def test_alone_band_by_hand() -> None:
    # f3 +0.6 passes; f2 +0.7 fails on variation (0.01 < 0.05); f8 +0.3 passes: f3 alone
    # for 0.3 < t <= 0.6; f2 never counts
    r = {"f2": 0.7, "f3": 0.6, "f8": 0.3}
    variance = {"f2": 0.0001, "f3": 1.0, "f8": 1.0}
    result = _summary(r, variance)
    assert alone_band(result) == (0.3, 0.6)
    # at 0.31 and 0.6 the rule selects f3 alone, at 0.3 f8 joins, above 0.6 nothing
    for t, want in ((0.31, ["f3"]), (0.6, ["f3"]), (0.3, ["f3", "f8"]), (0.61, [])):
        assert _summary(r, variance, r_threshold=t).selected == want, t


def test_alone_band_none_when_a_passing_feature_scores_higher() -> None:
    result = _summary({"f2": 0.7, "f3": 0.6}, {"f2": 1.0, "f3": 1.0})
    assert alone_band(result) is None
    assert alone_band(_summary({"f3": 0.6}, {"f3": 1.0})) == (-1.0, 0.6)


def test_absolute_band_counts_negative_r() -> None:
    result = _summary({"f3": 0.6, "f5": -0.48}, {"f3": 1.0, "f5": 1.0}, mode="absolute")
    assert alone_band(result) == (0.48, 0.6)


def test_table3_bands_hold_the_library_threshold() -> None:
    # the decision's argument: from Table 3 alone, f2 rejected as the paper rejects it
    assert table3_band() == (paper.TABLE3["f8"], paper.TABLE3["f3"]) == (0.3, 0.6)
    assert table3_band("absolute") == (abs(paper.TABLE3["f5"]), paper.TABLE3["f3"])
    for low, high in (table3_band(), table3_band("absolute")):
        assert low < R_THRESHOLD <= high


def test_verdict_on_the_papers_tables_depends_on_the_image_height() -> None:
    # the paper's f2 moves by sqrt(2.9) = 1.70 px: 7.1 % of 24 rows passes 5 %, 3.5 % of 48 fails
    ours = _summary(paper.TABLE3, paper.TABLE2)
    small, tall = verdict(ours, (32, 24)), verdict(ours, (64, 48))
    assert small.paper.selected == ["f2", "f3"] and alone_band(small.paper) is None
    assert tall.paper.selected == ["f3"]
    assert selected_text(tall.paper) == "f3 alone" and selected_text(small.paper) == "f2 and f3"
    assert "f3 alone on the paper's Tables 2-3 (read at our 64 x 48 px image)" in tall.sentence()


def test_verdict_says_nothing_when_nothing_is_selected() -> None:
    ours = _summary({"f2": 0.49, "f3": 0.47}, {"f2": 1.0, "f3": 1.0})
    found = Verdict(ours, ours, (32, 24))
    assert selected_text(ours) == "nothing" and not found.reproduced
    assert "nothing on our data" in found.sentence()
    assert "does not reproduce" in found.conclusion() and "cut from f3" in found.conclusion()
