"""Fidelity: the paper's pattern and fingerprints, measured (berkeley.fidelity), and the
series rules they depend on (memory, what happens after a touch)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_series import series_dataset, series_steps

from berkeley import paper
from berkeley.experiment import Dataset, remember, run_experiment
from berkeley.fidelity import (
    PAPER_CLASS_SHARES,
    PAPER_RATIOS,
    class_distribution,
    fidelity,
    total_variation,
)
from berkeley.reproduce import table4_sample, table4_samples


def test_the_paper_fingerprints_by_hand() -> None:
    # the class shares the fingerprints issue worked out from Table 4's column sums
    expected = [0.389, 0.132, 0.111, 0.069, 0.077, 0.036, 0.038, 0.039, 0.040, 0.068]
    np.testing.assert_allclose(PAPER_CLASS_SHARES, expected, atol=6e-4)
    assert PAPER_CLASS_SHARES.sum() == pytest.approx(1.0)
    assert PAPER_RATIOS["f2/f1"] == pytest.approx(2.9 / 271.8)
    assert PAPER_RATIOS["f5/f4"] == pytest.approx(3.3 / 49.2)
    assert PAPER_RATIOS["f8/f7"] == pytest.approx(0.3 / 8.0)


def test_total_variation_and_class_distribution_by_hand() -> None:
    assert total_variation(np.array([0.2, 0.8]), np.array([0.5, 0.5])) == pytest.approx(0.3)
    assert total_variation(PAPER_CLASS_SHARES, PAPER_CLASS_SHARES) == 0.0
    shares = class_distribution(np.array([1, 1, 10, 3]))
    np.testing.assert_allclose(shares, [0.5, 0, 0.25, 0, 0, 0, 0, 0, 0, 0.25])


def _dataset(n_series: int = 60, length: int = 40, seed: int = 0) -> Dataset:
    """Series whose features follow the stimulus with known signs (a synthetic world)."""
    rng = np.random.default_rng(seed)
    _, s = series_steps(n_series, length)
    noise = rng.normal(size=(len(s), 9))
    features = np.column_stack(
        [
            30 + 5 * noise[:, 0],  # f1: no relation
            16 + 2 * s + 0.5 * noise[:, 1],  # f2: +
            5 + 60 * s + np.abs(3 * noise[:, 2]),  # f3: +, never 0
            30 + 5 * noise[:, 3],  # f4
            24 - 1 * s + 0.3 * noise[:, 4],  # f5: -
            850 - 200 * s + 20 * noise[:, 5],  # f6: -
            30 + 3 * noise[:, 6],  # f7
            14 + 0.5 * s + 0.2 * noise[:, 7],  # f8: +
            390 - 150 * s + 20 * noise[:, 8],  # f9: -
        ]
    )
    return series_dataset(features, n_series, length)


def test_a_world_with_the_papers_signs_meets_the_table3_targets() -> None:
    fit = _fit(_dataset())
    short = fit.shortfalls()
    for f in ("f2", "f3", "f5", "f6", "f8", "f9"):
        assert short[f] == 0 and short[f"{f} visible"] == 0, f
    assert short["f1"] == short["f4"] == short["f7"] == 0
    assert fit.signs_matched == fit.signs_matched_visible == 6
    assert fit.ball_visible == 1.0  # f3 is never 0 here
    # series of 40 steps: class 1 holds t = 22..39, 18 of 40 steps (in the Table-4
    # sample of 2,381 of the 2,400 rows, nearly exactly)
    assert fit.class_distribution[0] == pytest.approx(18 / 40, abs=0.005)
    by_hand = {
        name: np.var(fit_col(a)) / np.var(fit_col(b))
        for name, (a, b) in {"f2/f1": (1, 0), "f5/f4": (4, 3), "f8/f7": (7, 6)}.items()
    }
    for name, value in by_hand.items():
        assert fit.variance_ratios[name] == pytest.approx(value)


def fit_col(k: int) -> np.ndarray:
    return _dataset().features[:, k]


def test_an_opposite_sign_is_a_full_shortfall_and_a_missed_target() -> None:
    data = _dataset()
    flipped = data.features.copy()
    flipped[:, 5] = 1700 - flipped[:, 5]  # f6 now rises toward the touch
    data = Dataset(**{**data.__dict__, "features": flipped})
    fit = _fit(data)
    assert fit.r["f6"] > 0
    assert fit.shortfalls()["f6"] > 1  # below zero: more than the whole required strength
    f6 = next(t for t in fit.targets() if t["target"].startswith("f6"))
    assert not f6["met"]


def test_interval_draws_are_one_per_sample_and_the_first_is_table4s() -> None:
    data = _dataset()
    fit = _fit(data, seed=3)
    assert len(fit.interval_draws) == 6 and fit.intervals == fit.interval_draws[0]
    alone = fidelity(data, [table4_sample(data, 3)])
    assert alone.interval_draws == (fit.intervals,)
    assert alone.tvd == fit.tvd and alone.ball_visible == fit.ball_visible


def test_fidelity_rejects_what_is_not_a_dataset() -> None:
    with pytest.raises(TypeError, match="dataset must be a Dataset"):
        fidelity({"features": []}, [])
    data = _dataset()
    with pytest.raises(ValueError, match="samples must hold at least one sample"):
        fidelity(data, [])
    with pytest.raises(TypeError, match=r"samples\[1\] must be a Dataset"):
        fidelity(data, [data, "a sample"])


def _fit(data: Dataset, seed: int = 0):
    """The fidelity of ``data`` on the pipeline's six Table-4-sized samples."""
    return fidelity(data, table4_samples(data, seed))


def test_remember_keeps_the_last_frames() -> None:
    series = {"features": [1, 2, 3, 4], "actions": [0, 1, 2, 3], "sensors": "kept as is"}
    assert remember(series, 2) == {"features": [3, 4], "actions": [2, 3], "sensors": "kept as is"}
    assert remember(series, None) is series
    assert remember(series, 10) == series


def test_memory_cuts_the_series_without_changing_the_walk(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("BERKELEY_CACHE", str(tmp_path))
    whole = run_experiment(3000, seed=2, wall_policy="keep", n_jobs=1)
    short = run_experiment(3000, seed=2, wall_policy="keep", memory=5, n_jobs=1)
    assert short.n_series == whole.n_series  # the same touches
    assert short.steps_before_touch.max() <= 4
    # the remembered rows are the whole series' rows with t < 5, in the same order
    np.testing.assert_array_equal(short.features, whole.features[whole.steps_before_touch < 5])
    with pytest.raises(ValueError, match="memory must be None or an int >= 1"):
        run_experiment(3000, memory=0)


def test_a_ball_left_after_a_touch_does_not_jump(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("BERKELEY_CACHE", str(tmp_path))
    reach = 2 * 0.5 * 0.4  # at most twice the robot's travel in one action
    jumps = {}
    for rule in ("respawn", "leave"):
        data = run_experiment(
            6000, seed=1, wall_policy="keep", memory=None, after_touch=rule, n_jobs=1
        )
        starts = np.flatnonzero(np.diff(data.series)) + 1  # first row of each new series
        moved = np.hypot(*(data.balls[starts] - data.balls[starts - 1]).T)
        jumps[rule] = int((moved > reach).sum())
    # only where one life ends and the next begins (7), and now and then where a ball
    # pushed into a wall rebounds further than a push alone sends it
    assert jumps["leave"] <= 7 + 5
    assert jumps["respawn"] > 20
    with pytest.raises(ValueError, match="after_touch must be one of"):
        run_experiment(3000, after_touch="stop")


def test_series_scale_to_the_papers_run() -> None:
    data = _dataset(n_series=50, length=40)
    assert _fit(data).series_per_paper_run == pytest.approx(50 * paper.RANDOM_ACTIONS / 2000)
    assert math.isclose(PAPER_CLASS_SHARES[0], 927 / 2381, rel_tol=1e-9)


def test_steps_profile_by_hand() -> None:
    from berkeley.fidelity import steps_profile

    data = _dataset(n_series=3, length=4)
    t, mean, sem = steps_profile(data, "f3", max_steps=5)
    assert list(t) == [0, 1, 2, 3, 4, 5]
    f3 = data.features[:, 2]
    for step in range(4):
        rows = data.steps_before_touch == step
        assert mean[step] == pytest.approx(f3[rows].mean())
        assert sem[step] == pytest.approx(f3[rows].std(ddof=1) / np.sqrt(3))
    assert np.isnan(mean[4]) and np.isnan(mean[5])
    with pytest.raises(ValueError, match="max_steps must be an int >= 0"):
        steps_profile(data, "f3", max_steps=-1)
