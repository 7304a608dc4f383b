"""How closely a simulated world earns the paper's pattern.

The paper leaves the world open, so its raw numbers (variances in its own pixel units)
cannot carry over. Its *pattern* should: which features correlate with the stimulus and
with which sign, that f3 is selected, how many touch-ended series 58,223 random actions
give, and how many intervals ChiMerge cuts on a sample the size of Table 4.
:func:`fidelity` measures a dataset against those targets; the world sweep
(``scripts/sweep_world.py``) ranks worlds by it and ``berkeley reproduce`` reports it.

A sign that appears only because of how an absent colour is encoded (x, y at the image
centre, area 0; see :mod:`berkeley.features`) is not a reproduction, so every r is also
computed on the frames where that colour is visible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from berkeley import paper
from berkeley.chimerge import chimerge
from berkeley.experiment import PAPER_ACTIONS, Dataset
from berkeley.features import FEATURE_IDS
from berkeley.selection import pearson_r
from berkeley.stimulus import N_CLASSES

# the paper's Table 3 signs for |r| >= 0.25, and the features that should stay near zero
SIGNED = {f: np.sign(r) for f, r in paper.TABLE3.items() if abs(r) >= 0.25}
NEAR_ZERO = tuple(f for f, r in paper.TABLE3.items() if abs(r) < 0.25)
NEAR_ZERO_LIMIT = 0.2
MIN_SERIES = 400  # per 58,223 actions (the paper: 459)
INTERVAL_RANGE = (10, 18)  # on a Table-4-sized sample (the paper: 14)
AREA_OF = {"f1": "f3", "f2": "f3", "f3": "f3", "f4": "f6", "f5": "f6", "f6": "f6"}
AREA_OF |= {"f7": "f9", "f8": "f9", "f9": "f9"}


@dataclass(frozen=True)
class Fidelity:
    """A dataset's distance from the paper's pattern (each field a target)."""

    r: dict[str, float]  # every frame
    r_visible: dict[str, float]  # frames where the feature's colour is visible
    signs_matched: int  # of len(SIGNED), on every frame
    signs_matched_visible: int
    near_zero_ok: int  # of len(NEAR_ZERO)
    series_per_paper_run: float  # touch-ended series scaled to 58,223 actions
    intervals: int  # ChiMerge at 0.95 on a Table-4-sized sample of f3
    ball_visible: float  # fraction of frames with the ball in view

    @property
    def score(self) -> float:
        """Targets met, out of 4 (signs, near-zero, series, intervals), partial credit."""
        lo, hi = INTERVAL_RANGE
        return (
            self.signs_matched / len(SIGNED)
            + self.near_zero_ok / len(NEAR_ZERO)
            + min(1.0, self.series_per_paper_run / MIN_SERIES)
            + (1.0 if lo <= self.intervals <= hi else 0.0)
        )


def fidelity(dataset: Dataset, seed: int = 0) -> Fidelity:
    """Measure ``dataset`` against the paper's pattern (Table 3 signs, series, Table 4)."""
    r = {f: _r(dataset.feature(f), dataset.stimulus) for f in FEATURE_IDS}
    r_vis = {}
    for f in FEATURE_IDS:
        seen = dataset.feature(AREA_OF[f]) > 0
        r_vis[f] = _r(dataset.feature(f)[seen], dataset.stimulus[seen])
    return Fidelity(
        r=r,
        r_visible=r_vis,
        signs_matched=sum(np.sign(r[f]) == s for f, s in SIGNED.items()),
        signs_matched_visible=sum(np.sign(r_vis[f]) == s for f, s in SIGNED.items()),
        near_zero_ok=sum(abs(r[f]) < NEAR_ZERO_LIMIT for f in NEAR_ZERO),
        series_per_paper_run=dataset.n_series * PAPER_ACTIONS / dataset.n_actions,
        intervals=table4_intervals(dataset, seed),
        ball_visible=float(np.mean(dataset.feature("f3") > 0)),
    )


def table4_sample(dataset: Dataset, seed: int = 0) -> Dataset:
    """The rows ChiMerge sees for Table 4: a uniform sample of the paper's size (2,381),
    or every row when there are fewer."""
    n = min(paper.TABLE4_EXAMPLES, len(dataset))
    return dataset.sample(n, seed)


def table4_intervals(dataset: Dataset, seed: int = 0) -> int:
    """How many intervals ChiMerge (0.95, 16.92) cuts f3 into on the Table 4 sample."""
    sample = table4_sample(dataset, seed)
    result = chimerge(
        sample.feature("f3"), sample.classes, significance=0.95, classes=range(1, N_CLASSES + 1)
    )
    return len(result.bounds)


def _r(x: np.ndarray, s: np.ndarray) -> float:
    """Pearson r, or NaN where it is undefined (a constant or too short column)."""
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(s) == 0:
        return float("nan")
    return float(pearson_r(x, s))
