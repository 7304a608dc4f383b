"""How closely a simulated world earns the paper's pattern and its fingerprints.

The paper leaves the world open, so its raw numbers (variances in its own pixel units)
cannot carry over. Two kinds of numbers do:

- its **pattern**: which features correlate with the stimulus and with which sign
  (Table 3), how many touch-ended series 58,223 random actions give, how many intervals
  ChiMerge cuts on a sample the size of Table 4;
- its **fingerprints**, unit-free numbers worked out from its tables that say what kind
  of data it had: the share of each stimulus class in Table 4's sample (which says how
  long the series were: class 1 holds every step 22 or more actions before a touch),
  the share of that sample with the ball in view (only 85 of 2,381 rows have f3 < 3;
  where only the frames with the ball enter the tables, :mod:`berkeley.frames`, this
  becomes the share of Table 4's first interval), and three variance ratios from
  Table 2 (the y-centroids barely move next to the x-centroids).

:func:`fidelity` measures a dataset against both; :meth:`Fidelity.targets` lists each
target with its figure and verdict, and :meth:`Fidelity.shortfalls` how far each one is
missed (0 when met), which is what the world search (``scripts/world_search.py``)
minimises. ``berkeley reproduce`` reports them.

A sign that appears only because of how an absent colour is encoded (x, y at the image
centre, area 0; see :mod:`berkeley.features`) is not a reproduction, so every r is also
computed on the frames where that colour is visible, and both must hold.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from berkeley import paper
from berkeley._validate import check_choice, check_instance, check_int
from berkeley.chimerge import ChiMergeResult, chimerge
from berkeley.experiment import Dataset
from berkeley.features import AREA_OF, FEATURE_IDS
from berkeley.frames import FRAME_RULES, FRAMES
from berkeley.selection import pearson_r_or_nan
from berkeley.stimulus import N_CLASSES

# Table 3's strong entries (|r| >= 0.25): each must keep its sign and half its strength.
STRONG = {f: r for f, r in paper.TABLE3.items() if abs(r) >= 0.25}
SIGNED = {f: float(np.sign(r)) for f, r in STRONG.items()}
STRENGTH = 0.5  # of the paper's |r|
NEAR_ZERO = tuple(f for f, r in paper.TABLE3.items() if abs(r) < 0.25)
NEAR_ZERO_LIMIT = 0.2
SERIES_RANGE = (380, 540)  # touch-ended series per 58,223 actions (the paper: 459)
INTERVAL_RANGE = (10, 18)  # on a Table-4-sized sample (the paper: 14)
INTERVAL_DRAWS = 6  # Table-4-sized samples drawn to count intervals on
INTERVAL_DRAWS_NEEDED = 5  # of INTERVAL_DRAWS in INTERVAL_RANGE
MAX_TVD = 0.15  # from the paper's class shares
MIN_BALL_VISIBLE = 0.90  # share of the Table-4 sample with the ball in view
# Table 4's first interval, [0, 3), holds 85 of 2,381 rows: where only the frames with the
# ball enter the tables (frames="ball"), this share must come within FIRST_FACTOR of it.
PAPER_FIRST_SHARE = float(paper.TABLE4.counts[0].sum() / paper.TABLE4.counts.sum())
FIRST_FACTOR = 3.0
RATIO_FACTOR = 3.0  # each variance ratio within this factor of the paper's
RATIOS = (("f2", "f1"), ("f5", "f4"), ("f8", "f7"))

#: the paper's Table 4 class shares: [0.389, 0.132, 0.111, ...]
PAPER_CLASS_SHARES = paper.TABLE4.counts.sum(axis=0) / paper.TABLE4.counts.sum()
#: the paper's Table 2 ratios: {"f2/f1": 0.0107, "f5/f4": 0.0671, "f8/f7": 0.0375}
PAPER_RATIOS = {f"{a}/{b}": paper.TABLE2[a] / paper.TABLE2[b] for a, b in RATIOS}


@dataclass(frozen=True)
class Fidelity:
    """A dataset's distance from the paper's pattern and fingerprints.

    Attributes
    ----------
    r, r_visible : dict of str to float
        Pearson r (eq. 1) of each feature with the stimulus, on every frame and on the
        frames where that feature's colour is visible (NaN where undefined).
    series_per_paper_run : float
        Touch-ended series, scaled to the paper's 58,223 actions.
    class_distribution : ndarray, shape (10,)
        Share of each stimulus class in the Table-4-sized sample.
    tvd : float
        Total variation distance of ``class_distribution`` from the paper's.
    ball_visible : float
        Share of the Table-4-sized sample with the ball in view (f3 > 0).
    variance_ratios : dict of str to float
        ``var(f2)/var(f1)``, ``var(f5)/var(f4)``, ``var(f8)/var(f7)`` over all rows.
    interval_draws : tuple of int
        ChiMerge's interval count (0.95) on f3 in each of the Table-4-sized samples
        (six in ``berkeley reproduce``); the first is the sample of Table 4 itself.
    first_interval_share : float
        Share of the Table-4 sample in ChiMerge's first interval of f3 (the paper: 3.6 %).
    frames : {"all", "ball"}
        The frame rule the dataset was cut by (:mod:`berkeley.frames`): it decides which
        visibility target applies (:meth:`visibility_target`).
    """

    r: dict[str, float]
    r_visible: dict[str, float]
    series_per_paper_run: float
    class_distribution: np.ndarray
    tvd: float
    ball_visible: float
    variance_ratios: dict[str, float]
    interval_draws: tuple[int, ...]
    first_interval_share: float
    frames: str

    @property
    def intervals(self) -> int:
        """ChiMerge's interval count on the sample of Table 4 (the first draw)."""
        return self.interval_draws[0]

    @property
    def signs_matched(self) -> int:
        """Strong entries of Table 3 with the paper's sign, on every frame (of 6)."""
        return sum(_sign(self.r[f]) == s for f, s in SIGNED.items())

    @property
    def signs_matched_visible(self) -> int:
        """The same on the frames where the feature's colour is visible."""
        return sum(_sign(self.r_visible[f]) == s for f, s in SIGNED.items())

    def shortfalls(self) -> dict[str, float]:
        """How far each target is missed, in its own unit-free measure (0 = met)."""
        out = {}
        for f, r_paper in STRONG.items():
            need = STRENGTH * abs(r_paper)
            for key, r in (("", self.r[f]), (" visible", self.r_visible[f])):
                signed = -1.0 if math.isnan(r) else r * np.sign(r_paper)
                out[f"{f}{key}"] = max(0.0, need - signed) / need
        for f in NEAR_ZERO:
            r = self.r[f]
            out[f] = 1.0 if math.isnan(r) else max(0.0, abs(r) - NEAR_ZERO_LIMIT) / NEAR_ZERO_LIMIT
        lo, hi = SERIES_RANGE
        n = self.series_per_paper_run
        out["series"] = max(0.0, lo - n) / lo + max(0.0, n - hi) / hi
        out["tvd"] = max(0.0, self.tvd - MAX_TVD) / MAX_TVD
        out["visibility"] = self._visibility_shortfall()
        for name, ratio in self.variance_ratios.items():
            off = abs(math.log(ratio / PAPER_RATIOS[name])) if ratio > 0 else 10.0
            out[name] = max(0.0, off - math.log(RATIO_FACTOR)) / math.log(RATIO_FACTOR)
        lo, hi = INTERVAL_RANGE
        out["intervals"] = float(np.mean([_outside(n, lo, hi) for n in self.interval_draws]))
        return out

    def targets(self) -> list[dict[str, Any]]:
        """Every target: its description, our figure and whether it is met."""
        rows = []
        for f, r_paper in STRONG.items():
            need = STRENGTH * abs(r_paper)
            ours = (self.r[f], self.r_visible[f])
            met = all(not math.isnan(r) and r * np.sign(r_paper) >= need for r in ours)
            rows.append(
                (
                    f"{f}: the paper's sign and |r| >= {need:.2f} ({r_paper:+.2f}), "
                    "on all frames and where its colour is visible",
                    met,
                    f"{_fmt(ours[0])} / {_fmt(ours[1])}",
                )
            )
        loud = [f for f in NEAR_ZERO if math.isnan(self.r[f]) or abs(self.r[f]) >= NEAR_ZERO_LIMIT]
        rows.append(
            (
                f"{', '.join(NEAR_ZERO)} within |r| < {NEAR_ZERO_LIMIT}",
                not loud,
                ", ".join(f"{f} {_fmt(self.r[f])}" for f in NEAR_ZERO),
            )
        )
        lo, hi = SERIES_RANGE
        n = self.series_per_paper_run
        rows.append(
            (
                f"{lo}-{hi} touch series per {paper.RANDOM_ACTIONS} actions",
                lo <= n <= hi,
                f"{n:.0f}",
            )
        )
        rows.append(
            (
                f"class shares of the Table-4 sample within TVD {MAX_TVD} of the paper's",
                self.tvd <= MAX_TVD,
                f"TVD {self.tvd:.3f}",
            )
        )
        rows.append(self.visibility_target())
        for name, ratio in self.variance_ratios.items():
            want = PAPER_RATIOS[name]
            ok = ratio > 0 and abs(math.log(ratio / want)) <= math.log(RATIO_FACTOR)
            rows.append(
                (
                    f"var ratio {name} within x{RATIO_FACTOR:g} of the paper's {want:.3f}",
                    ok,
                    f"{ratio:.4f}",
                )
            )
        lo, hi = INTERVAL_RANGE
        inside = sum(lo <= k <= hi for k in self.interval_draws)
        rows.append(
            (
                f"{lo}-{hi} intervals at {paper.SIGNIFICANCE} on the Table-4 sample, and in >= "
                f"{INTERVAL_DRAWS_NEEDED} of {INTERVAL_DRAWS} draws",
                lo <= self.intervals <= hi and inside >= INTERVAL_DRAWS_NEEDED,
                f"{self.intervals}; draws {list(self.interval_draws)}",
            )
        )
        return [{"target": t, "met": bool(ok), "ours": ours} for t, ok, ours in rows]

    def visibility_target(self) -> tuple[str, bool, str]:
        """How often the paper's camera saw the ball, as the frame rule lets Table 4 say.

        ``frames="all"``: the ball in view in at least 90 % of the Table-4 sample (its
        first interval holds 3.6 % of the rows, f3 = 0 among them). ``frames="ball"``:
        every row sees the ball, so the share of the first interval itself must be within
        x3 of the paper's 3.6 % (a camera that sees far balls as a pixel or two).
        """
        if self.frames == "all":
            return (
                f"ball in view in >= {MIN_BALL_VISIBLE:.0%} of the Table-4 sample",
                self.ball_visible >= MIN_BALL_VISIBLE,
                f"{self.ball_visible:.1%}",
            )
        return (
            f"Table 4's first interval holds within x{FIRST_FACTOR:g} of the paper's share "
            f"({PAPER_FIRST_SHARE:.1%}; only frames with the ball enter the tables)",
            self._visibility_shortfall() == 0.0,
            f"{self.first_interval_share:.1%}",
        )

    def _visibility_shortfall(self) -> float:
        if self.frames == "all":
            return max(0.0, MIN_BALL_VISIBLE - self.ball_visible) / MIN_BALL_VISIBLE
        share = max(self.first_interval_share, 1e-9)
        off = abs(math.log(share / PAPER_FIRST_SHARE))
        return max(0.0, off - math.log(FIRST_FACTOR)) / math.log(FIRST_FACTOR)

    def to_dict(self) -> dict[str, Any]:
        """The fingerprints as plain data (``results.json``'s ``fingerprints``)."""
        return {
            "frames": self.frames,
            "class_distribution": [round(float(x), 4) for x in self.class_distribution],
            "tvd": round(self.tvd, 4),
            "ball_visible": round(self.ball_visible, 4),
            "first_interval_share": round(self.first_interval_share, 4),
            "variance_ratios": {k: round(v, 5) for k, v in self.variance_ratios.items()},
        }


def fidelity(dataset: Dataset, samples: Sequence[Dataset], *, frames: str = FRAMES) -> Fidelity:
    """Measure ``dataset`` against the paper's pattern and fingerprints.

    Parameters
    ----------
    dataset : Dataset
        The frames that enter the tables: the touch-ended series of a run
        (:func:`berkeley.experiment.run_experiment`) cut by the frame rule
        (:func:`berkeley.frames.table_frames`).
    samples : sequence of Dataset
        Table-4-sized samples of ``dataset``, Table 4's own first: the class shares and
        the ball's visibility are measured on the first, ChiMerge's interval count on
        each (:func:`berkeley.reproduce.table4_samples` draws them).
    frames : {"all", "ball"}
        The frame rule ``dataset`` was cut by; with ``"ball"`` every row must see the
        ball (f3 > 0).

    Returns
    -------
    Fidelity
    """
    dataset = check_instance("dataset", dataset, Dataset)
    if len(dataset) < 3:
        raise ValueError(f"dataset must hold at least 3 rows, got {len(dataset)}")
    if len(samples) == 0:
        raise ValueError("samples must hold at least one sample (Table 4's), got none")
    samples = [check_instance(f"samples[{k}]", x, Dataset) for k, x in enumerate(samples)]
    frames = check_choice("frames", frames, FRAME_RULES)
    if frames == "ball" and not np.all(dataset.feature("f3") > 0):
        raise ValueError(
            "dataset must hold only frames with the ball in view (f3 > 0) when "
            'frames="ball"; cut it with berkeley.frames.table_frames(dataset, "ball")'
        )
    first = _f3_chimerge(samples[0])
    r = {f: pearson_r_or_nan(dataset.feature(f), dataset.stimulus) for f in FEATURE_IDS}
    r_vis = {}
    for f in FEATURE_IDS:
        seen = dataset.feature(AREA_OF[f]) > 0
        r_vis[f] = pearson_r_or_nan(dataset.feature(f)[seen], dataset.stimulus[seen])
    shares = class_distribution(samples[0].classes)
    variances = dataset.features.var(axis=0)
    index = {f: k for k, f in enumerate(FEATURE_IDS)}
    ratios = {
        f"{a}/{b}": float(variances[index[a]] / variances[index[b]]) if variances[index[b]] else 0.0
        for a, b in RATIOS
    }
    return Fidelity(
        r=r,
        r_visible=r_vis,
        series_per_paper_run=dataset.n_series * paper.RANDOM_ACTIONS / dataset.n_actions,
        class_distribution=shares,
        tvd=total_variation(shares, PAPER_CLASS_SHARES),
        ball_visible=float(np.mean(samples[0].feature("f3") > 0)),
        variance_ratios=ratios,
        interval_draws=(len(first.bounds), *(f3_intervals(x) for x in samples[1:])),
        first_interval_share=float(first.counts[0].sum() / first.counts.sum()),
        frames=frames,
    )


def class_distribution(classes: np.ndarray) -> np.ndarray:
    """The share of each stimulus class 1..10 among ``classes``."""
    counts = np.bincount(np.asarray(classes, dtype=int), minlength=N_CLASSES + 1)[1:]
    return counts / max(1, counts.sum())


def total_variation(p: np.ndarray, q: np.ndarray) -> float:
    """Total variation distance ``sum |p - q| / 2`` of two distributions (0 to 1).

    Examples
    --------
    >>> total_variation(np.array([0.5, 0.5]), np.array([1.0, 0.0]))
    0.5
    """
    return float(np.abs(np.asarray(p, float) - np.asarray(q, float)).sum() / 2)


def f3_intervals(sample: Dataset) -> int:
    """How many intervals ChiMerge (eq. 2; 0.95, 16.92) cuts f3 into on ``sample``."""
    return len(_f3_chimerge(sample).bounds)


def _f3_chimerge(sample: Dataset) -> ChiMergeResult:
    return chimerge(
        sample.feature("f3"),
        sample.classes,
        significance=paper.SIGNIFICANCE,
        classes=range(1, N_CLASSES + 1),
    )


def _outside(n: int, lo: int, hi: int) -> float:
    return max(0, lo - n) / lo + max(0, n - hi) / hi


def _sign(r: float) -> float:
    return float("nan") if math.isnan(r) else float(np.sign(r))


def _fmt(r: float) -> str:
    return "n/a" if math.isnan(r) else f"{r:+.2f}"


def steps_profile(
    dataset: Dataset, feature_id: str, max_steps: int = 30, *, visible_only: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A feature's mean against the steps before the touch: the mechanism behind its r.

    Parameters
    ----------
    dataset : Dataset
        Touch-ended series.
    feature_id : str
        "f1" .. "f9" (or a feature's name).
    max_steps : int
        Steps t = 0 (the touching action's frame) .. ``max_steps``.
    visible_only : bool
        Only the frames where the feature's colour is visible (its area > 0), so that
        the absent-colour code (centre, area 0) cannot make the curve.

    Returns
    -------
    t, mean, sem : ndarray, shape (max_steps + 1,)
        The mean value at each t and its standard error (NaN where no row has that t).
    """
    max_steps = check_int("max_steps", max_steps, minimum=0)
    values = dataset.feature(feature_id)
    t = dataset.steps_before_touch
    keep = t <= max_steps
    if visible_only:
        f_id = (
            feature_id
            if feature_id in AREA_OF
            else FEATURE_IDS[dataset.feature_names.index(feature_id)]
        )
        keep &= dataset.feature(AREA_OF[f_id]) > 0
    count = np.bincount(t[keep], minlength=max_steps + 1).astype(float)
    total = np.bincount(t[keep], values[keep], minlength=max_steps + 1)
    square = np.bincount(t[keep], values[keep] ** 2, minlength=max_steps + 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / count
        var = square / count - mean**2
        sem = np.sqrt(np.maximum(var, 0) / np.maximum(count - 1, 1))
    mean[count == 0] = np.nan
    sem[count == 0] = np.nan
    return np.arange(max_steps + 1), mean, sem
