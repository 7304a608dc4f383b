"""The frame rule (berkeley.frames): which frames enter Tables 2-4, the visibility
fingerprint it restates, and the state it gives "no ball in view"."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_series import series_dataset, series_steps

from berkeley import paper
from berkeley.chimerge import chimerge
from berkeley.config import PINHOLE_CAMERA, WorldConfig
from berkeley.experiment import Dataset
from berkeley.fidelity import FIRST_FACTOR, PAPER_FIRST_SHARE, fidelity
from berkeley.frames import FRAME_RULES, table_frames
from berkeley.reproduce import table4_samples
from berkeley.states import state_spaces


def _dataset(absent_every: int = 0, n_series: int = 60, length: int = 40) -> Dataset:
    """Series in which f3 grows toward the touch; every ``absent_every``-th frame has no
    ball (f3 = 0, f1 and f2 at the image centre)."""
    rng = np.random.default_rng(0)
    _, s = series_steps(n_series, length)
    n = len(s)
    features = np.column_stack([rng.normal(40, 5, n) for _ in range(9)])
    features[:, 2] = np.round(1 + 80 * s + np.abs(rng.normal(0, 2, n)))  # f3 >= 1
    if absent_every:
        gone = np.arange(n) % absent_every == 0
        features[gone, 0], features[gone, 1], features[gone, 2] = 39.5, 29.5, 0.0
    return series_dataset(features, n_series, length)


def test_the_ball_rule_keeps_exactly_the_frames_with_the_ball() -> None:
    data = _dataset(absent_every=4)
    seen = table_frames(data, "ball")
    assert len(seen) == len(data) - len(data) // 4  # one frame in four has no ball
    assert np.all(seen.feature("f3") > 0)
    assert seen.n_series == data.n_series and seen.n_actions == data.n_actions
    assert table_frames(data, "all") is data
    assert FRAME_RULES == ("all", "ball")


def test_a_bad_rule_or_dataset_is_named() -> None:
    with pytest.raises(ValueError, match="frames must be one of 'all', 'ball'"):
        table_frames(_dataset(), "visible")
    with pytest.raises(TypeError, match="dataset must be a Dataset"):
        table_frames({"f3": [1.0]}, "ball")
    data = _dataset(absent_every=4)
    with pytest.raises(ValueError, match=r"only frames with the ball in view \(f3 > 0\)"):
        fidelity(data, table4_samples(data), frames="ball")


def test_the_papers_first_interval_share_by_hand() -> None:
    assert PAPER_FIRST_SHARE == pytest.approx(85 / 2381)  # Table 4's [0, 3)
    assert paper.TABLE4.counts[0].sum() == 85


def test_the_visibility_target_follows_the_frame_rule() -> None:
    data = _dataset(absent_every=4)
    every = fidelity(data, table4_samples(data), frames="all")
    target, met, ours = every.visibility_target()
    assert target.startswith("ball in view in >= 90%") and not met  # 75 % in view
    assert every.ball_visible == pytest.approx(0.75, abs=0.02)
    seen = table_frames(data, "ball")
    samples = table4_samples(seen)
    fit = fidelity(seen, samples, frames="ball")
    first = chimerge(
        samples[0].feature("f3"), samples[0].classes, significance=paper.SIGNIFICANCE,
        classes=range(1, 11),
    )  # fmt: skip
    share = first.counts[0].sum() / first.counts.sum()
    assert fit.first_interval_share == pytest.approx(share)
    target, met, ours = fit.visibility_target()
    assert target.startswith("Table 4's first interval")
    low, high = PAPER_FIRST_SHARE / FIRST_FACTOR, PAPER_FIRST_SHARE * FIRST_FACTOR
    assert met == (low <= share <= high)
    assert (fit.shortfalls()["visibility"] == 0) == met


def test_no_ball_in_view_is_a_state_of_its_own_when_the_intervals_start_above_zero() -> None:
    config = WorldConfig(camera=PINHOLE_CAMERA)
    seen = table_frames(_dataset(absent_every=4), "ball")
    sample = table4_samples(seen, n=1)[0]
    table4 = chimerge(sample.feature("f3"), sample.classes, classes=range(1, 11))
    assert table4.bounds[0] >= 1  # only frames with the ball: the smallest ball
    spaces = state_spaces("f3", table4, config)
    paper_state = spaces["f3 (paper)"]["f3"]
    assert paper_state == [0.0, *table4.bounds.tolist()]  # [0, smallest ball): no ball
    every = _dataset(absent_every=4)
    table4_all = chimerge(every.feature("f3"), every.classes, classes=range(1, 11))
    assert table4_all.bounds[0] == 0  # all frames: f3 = 0 is already the first bound
    assert state_spaces("f3", table4_all, config)["f3 (paper)"]["f3"] == table4_all.bounds.tolist()
