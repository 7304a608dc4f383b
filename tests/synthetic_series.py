"""Touch-ended series made by hand, for tests that need a dataset with known features."""

from __future__ import annotations

import numpy as np

from berkeley.experiment import Dataset
from berkeley.stimulus import stimulus_classes


def series_steps(n_series: int, length: int) -> tuple[np.ndarray, np.ndarray]:
    """``(t, s_t)`` for ``n_series`` series of ``length`` steps each, t counting down to
    the touch (s_t = 0.9^t, section 3.1)."""
    steps = np.tile(np.arange(length - 1, -1, -1), n_series)
    return steps, 0.9 ** steps.astype(float)


def series_dataset(features: np.ndarray, n_series: int, length: int) -> Dataset:
    """The dataset of those series with the given features (one row per step)."""
    steps, s = series_steps(n_series, length)
    n = len(s)
    return Dataset(
        features=features,
        series=np.repeat(np.arange(n_series), length),
        steps_before_touch=steps,
        stimulus=s,
        classes=stimulus_classes(s),
        actions=np.zeros(n, dtype=int),
        poses=np.zeros((n, 3)),
        balls=np.zeros((n, 2)),
        touch_sensors=np.zeros((n_series, 16), dtype=bool),
        n_actions=n_series * length,
        n_wall_series=0,
    )
