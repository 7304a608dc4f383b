"""Which visual feature matters? Correlation with the tactile stimulus, eq. (1).

For each feature ``f_n`` the paper computes Pearson's r with the discounted stimulus,
pooled over every step of every touch-ended series:

.. math::

    r_n = \\frac{\\sum_j (f_{n,j} - \\bar f_n)(s_j - \\bar s)}
               {\\sqrt{\\sum_j (f_{n,j} - \\bar f_n)^2 \\sum_j (s_j - \\bar s)^2}}

and keeps the features whose r passes a threshold (Table 3). It then drops f2 (red y)
although its r (0.62) is the highest: its variance is only 2.9 (Table 2), so it barely
changes along a series and cannot tell the steps of a series apart. That second,
implicit criterion is made explicit here as the **variation** of a feature:

- on a full dataset: the pooled within-series standard deviation,
  ``sqrt(sum over series of sum_j (f_j - mean of its series)^2 / n)``: how far the
  feature typically moves within one series;
- on summary numbers (the paper's tables give only the overall variance): the overall
  standard deviation ``sqrt(variance)``. It bounds the within-series one from above
  (total sum of squares = within + between), so a feature rejected on the tables would
  be rejected on the data too.

Either is divided by a **scale** so that the criterion carries from one camera to
another (:func:`blob_scales`): a centroid's by the image's extent along its axis
(width for x, height for y), an area's by its own mean (a coefficient of variation;
an area has a natural zero, a coordinate does not). Without a scale the variation is
in the feature's own units.

A feature is selected when its r passes ``r_threshold`` (signed, ``r >= r_threshold``,
as the paper selects on positive r; or ``mode="absolute"``, ``|r| >= r_threshold``) and
its variation is at least ``min_variation`` (default 0.05: a blob whose centre moves by
less than 5 % of the image over a series, or whose area changes by less than 5 % of its
mean, cannot order the steps of a series). The paper does not give its image size; read
as if its image were ours (the default camera), its Table 2 gives f2 a variation of
``sqrt(2.9) / H`` and f3 one of ``sqrt(25600.1) / mean(f3)`` (f3's mean from Table 4's
sample), and the notebook ``03_selection`` shows what the rule then keeps.

**The r-threshold** (:data:`R_THRESHOLD`, 0.5) is our reading: the paper says only that
the selected feature's r is "high". It is argued from the paper's Table 3 alone, never
fitted to our data (:func:`table3_band`). In the signed reading (the library's default)
any threshold in (0.30, 0.60] reproduces the paper's selection: f3's +0.60 is the r it
selects, f8's +0.30 the highest positive r it rejects (f2 it rejects for its variance,
not its r). In the absolute reading, ``|r|``, the band is (0.48, 0.60] (f5's -0.48).
0.5 lies in both bands, so the choice does not hang on the other open point (signed or
absolute), and it is a round value. :func:`verdict` then says what the rule selects at
that threshold on our data and on the paper's Tables 2-3 read at our image size, and
:func:`alone_band` the band of thresholds that select f3 alone on each.

References
----------
The paper, eq. (1), Tables 2 and 3 (cited in :mod:`berkeley.paper`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike

from berkeley._validate import (
    as_1d,
    as_finite_1d,
    as_finite_2d,
    check_choice,
    check_instance,
    check_int,
    check_range,
    check_real,
    check_same_length,
    check_seed,
)
from berkeley.features import AREAS, FEATURE_IDS, scales
from berkeley.tables import markdown_table

R_THRESHOLD = 0.5  # in both of Table 3's bands, (0.30, 0.60] signed, (0.48, 0.60] absolute
PAPER_FEATURE = "f3"  # the feature the paper selects (Table 3); its states are cut from it
MIN_VARIATION = 0.05  # of the image's extent (a centroid) or of the mean (an area)
MODES = ("signed", "absolute")


def pearson_r(x: ArrayLike, y: ArrayLike) -> float:
    """Pearson's correlation coefficient of ``x`` and ``y``, eq. (1).

    Parameters
    ----------
    x, y : array_like
        Finite numbers, the same length, at least 2 of them.

    Returns
    -------
    float
        r in [-1, 1]; equals ``scipy.stats.pearsonr(x, y).statistic``.

    Raises
    ------
    ValueError
        If ``x`` or ``y`` is constant: r is undefined then (0 / 0), and this says so
        rather than return NaN.
    """
    xs = as_finite_1d("x", x, min_length=2)
    ys = as_finite_1d("y", y, min_length=2)
    check_same_length(x=xs, y=ys)
    for name, raw in (("x", xs), ("y", ys)):
        if raw.max() == raw.min():
            raise ValueError(f"{name} is constant ({raw[0]!r}): Pearson r is undefined")
    # Scaled by powers of two (exact) before the mean, so that neither the sum behind the
    # mean nor the products can overflow (x near 1.7e308) or underflow; r is unchanged.
    dx, dy = _centred(_unit_scale(xs)), _centred(_unit_scale(ys))
    # sums, not np.dot: a threaded BLAS dot waits for its threads' cores on a busy machine
    r = float(np.sum(dx * dy) / math.sqrt(np.sum(dx * dx) * np.sum(dy * dy)))
    if not abs(r) <= 1 + 1e-12:  # rounding may overshoot by an ulp; anything else is a bug
        raise ArithmeticError(f"pearson_r computed r = {r}: not a correlation")
    return max(-1.0, min(1.0, r))


def pearson_r_or_nan(x: ArrayLike, y: ArrayLike) -> float:
    """Pearson r, eq. (1), or NaN where it is undefined (``x`` or ``y`` constant, or
    fewer than 2 values): the library's one convention for an undefined r.

    Examples
    --------
    >>> pearson_r_or_nan([1, 2, 3], [2, 4, 7]) > 0.99, pearson_r_or_nan([1, 1, 1], [1, 2, 3])
    (True, nan)
    """
    xs, ys = as_finite_1d("x", x), as_finite_1d("y", y)
    check_same_length(x=xs, y=ys)
    if len(xs) < 2 or np.ptp(xs) == 0 or np.ptp(ys) == 0:
        return math.nan
    return pearson_r(xs, ys)


def _unit_scale(v: np.ndarray) -> np.ndarray:
    """``v`` times a power of two that brings its largest magnitude into [0.5, 1)."""
    return np.ldexp(v, -int(np.frexp(np.abs(v).max())[1]))


def _centred(v: np.ndarray) -> np.ndarray:
    """``v`` minus its mean, scaled (by a power of two) to a largest magnitude near 1."""
    return _unit_scale(v - v.mean())


def feature_variances(features: ArrayLike) -> np.ndarray:
    """The variance of each column of ``features`` ``(n, k)`` (population, ``ddof=0``).

    Table 2's quantity: over every step of every series.
    """
    return as_finite_2d("features", features).var(axis=0)


def within_series_variation(
    features: ArrayLike, series: ArrayLike, scale: ArrayLike | None = None
) -> np.ndarray:
    """Pooled within-series standard deviation of each column of ``features``.

    ``sqrt(sum_series sum_j (f_j - mean_series)^2 / n) / scale``: how much the feature
    moves along one series, typically, in units of ``scale`` (one per column, e.g.
    :func:`blob_scales`; None: the feature's own units).
    """
    values = as_finite_2d("features", features)
    ids = as_1d("series", series)
    check_same_length(features=values, series=ids)
    _, group = np.unique(ids, return_inverse=True)
    sums = np.zeros((group.max() + 1, values.shape[1]))
    np.add.at(sums, group, values)
    means = sums / np.bincount(group)[:, None]
    return np.sqrt(((values - means[group]) ** 2).mean(axis=0)) / _scale(scale, values.shape[1])


def blob_scales(features: ArrayLike, image_size: tuple[int, int]) -> np.ndarray:
    """What the variation of each of the nine blob features is measured against.

    Parameters
    ----------
    features : array_like, shape (n, 9)
        f1..f9 (:mod:`berkeley.features`) of every step.
    image_size : (width_px, height_px)
        The camera image's size.

    Returns
    -------
    ndarray, shape (9,)
        ``W, H, mean(f3), W, H, mean(f6), W, H, mean(f9)``: a centroid against the
        image's extent on its axis, an area against its own mean.

    Examples
    --------
    >>> blob_scales([[1, 2, 10, 0, 0, 100, 0, 0, 50], [1, 2, 30, 0, 0, 300, 0, 0, 50]], (64, 32))
    array([ 64.,  32.,  20.,  64.,  32., 200.,  64.,  32.,  50.])
    """
    values = as_finite_2d("features", features)
    if values.shape[1] != len(FEATURE_IDS):
        raise ValueError(f"features must have the 9 columns f1..f9, got {values.shape[1]}")
    means = values[:, [FEATURE_IDS.index(f) for f in AREAS]].mean(axis=0)
    return scales(_image_size(image_size), dict(zip(AREAS, means.tolist(), strict=True)))


def paper_scales(image_size: tuple[int, int]) -> dict[str, float]:
    """:func:`blob_scales` for the paper's Table 2, read as if its image were ``image_size``.

    The paper gives neither its image size nor its mean areas. f3's mean is estimated
    from Table 4's sample (each interval's examples at the interval's midpoint, the
    last at its lower bound); the means of f6 and f9 are unknown (NaN), so their
    variation is not judged.
    """
    from berkeley import paper

    bounds = paper.TABLE4.bounds
    middles = np.append((bounds[:-1] + bounds[1:]) / 2, bounds[-1])
    counts = paper.TABLE4.counts.sum(axis=1)
    mean_f3 = float((middles * counts).sum() / counts.sum())
    areas = {"f3": mean_f3, "f6": math.nan, "f9": math.nan}
    return dict(zip(FEATURE_IDS, scales(_image_size(image_size), areas).tolist(), strict=True))


def _image_size(image_size: Sequence[int]) -> tuple[int, int]:
    """``image_size`` checked: ``(width_px, height_px)``, ints >= 1."""
    width, height = (check_int(f"image_size[{k}]", v, minimum=1) for k, v in enumerate(image_size))
    return width, height


def _scale(scale: ArrayLike | None, k: int) -> np.ndarray:
    if scale is None:
        return np.ones(k)
    out = as_1d("scale", scale).astype(float)
    if out.shape != (k,) or not (np.isnan(out) | (out > 0)).all():
        raise ValueError(f"scale must hold {k} numbers > 0 (or NaN: unknown), got {scale!r}")
    return out


@dataclass(frozen=True)
class FeatureRow:
    """One feature's line in the selection table.

    Attributes
    ----------
    id, name : str
        The feature's id (``"f3"``) and name (``"red area"``).
    variance : float
        Its variance over every step (Table 2's quantity).
    r : float
        Its Pearson r with the stimulus, eq. (1); NaN when undefined (constant).
    variation : float
        How far it moves within a series (see the module's docstring).
    passes_r : bool
        Whether r passes the r-threshold (signed or absolute, as the rule says).
    selected : bool
        Whether it passes both criteria.
    reason : str
        Why, in words, e.g. ``"r = +0.60 >= 0.5 and variation 0.623 >= 0.05"``.
    """

    id: str
    name: str
    variance: float
    r: float
    variation: float
    passes_r: bool
    selected: bool
    reason: str

    @property
    def status(self) -> str:
        """``"selected"``, ``"low variation"`` (r passes, variation does not) or
        ``"r too low"`` (also when r is undefined)."""
        if self.selected:
            return "selected"
        return "low variation" if self.passes_r else "r too low"

    def cells(self) -> list[str]:
        """The row's cells in the selection table (:data:`TABLE_HEADER`)."""
        r = "undefined" if math.isnan(self.r) else f"{self.r:+.2f}"
        variance = f"{self.variance:.1f}" if self.variance >= 0.1 else f"{self.variance:.3g}"
        variation = "unknown" if math.isnan(self.variation) else f"{self.variation:.3g}"
        mark = "yes" if self.selected else "no"
        return [self.id, self.name, variance, r, variation, mark, self.reason]


# The selection table's columns and their alignment (l, r, c) for markdown_table.
TABLE_HEADER = ("feature", "name", "variance", "r", "variation", "selected", "why")
TABLE_ALIGN = "llrrrcl"


@dataclass(frozen=True)
class SelectionResult:
    """The selection table: one :class:`FeatureRow` per feature, and the rule used."""

    rows: tuple[FeatureRow, ...]
    r_threshold: float
    mode: str
    min_variation: float

    @property
    def selected(self) -> list[str]:
        """Ids of the selected features, in table order."""
        return [row.id for row in self.rows if row.selected]

    def to_records(self) -> list[dict[str, object]]:
        """The table as a list of plain dicts (``pandas.DataFrame(result.to_records())``)."""
        return [asdict(row) for row in self.rows]

    def to_markdown(self) -> str:
        """The table in Markdown: id, name, variance, r, variation, selected, why."""
        return markdown_table(TABLE_HEADER, (row.cells() for row in self.rows), align=TABLE_ALIGN)

    def __str__(self) -> str:
        return self.to_markdown()

    def _repr_markdown_(self) -> str:
        return self.to_markdown()


def _decide(r: float, variation: float, rule: tuple[float, str, float]) -> tuple[bool, bool, str]:
    """``(passes_r, selected, reason)`` of one feature; ``rule = (r_threshold, mode,
    min_variation)``."""
    r_threshold, mode, min_variation = rule
    if math.isnan(r):
        return False, False, "constant: r undefined"
    score, shown = (r, f"r = {r:+.2f}") if mode == "signed" else (abs(r), f"|r| = {abs(r):.2f}")
    if score < r_threshold:
        return False, False, f"{shown} < {r_threshold:g}"
    if math.isnan(variation):
        return True, True, f"{shown} >= {r_threshold:g} (variation unknown: no scale)"
    if variation < min_variation:
        return (
            True,
            False,
            (
                f"{shown} passes, but variation {variation:.3g} < {min_variation:g}: "
                "almost no change along a series"
            ),
        )
    return (
        True,
        True,
        (f"{shown} >= {r_threshold:g} and variation {variation:.3g} >= {min_variation:g}"),
    )


def _rule(r_threshold: float, mode: str, min_variation: float) -> tuple[float, str, float]:
    check_choice("mode", mode, MODES)
    r_threshold = check_range("r_threshold", r_threshold, -1, 1)
    min_variation = check_range("min_variation", min_variation, 0)
    return r_threshold, mode, min_variation


def _ids_and_names(
    k: int, ids: Sequence[str] | None, names: Sequence[str] | None
) -> tuple[list[str], list[str]]:
    ids = [f"f{i + 1}" for i in range(k)] if ids is None else [str(i) for i in ids]
    names = list(ids) if names is None else [str(n) for n in names]
    for label, given in (("ids", ids), ("names", names)):
        if len(given) != k:
            raise ValueError(f"{label} must have one entry per feature ({k}), got {len(given)}")
    return ids, names


def select_features(
    features: ArrayLike,
    stimulus: ArrayLike,
    series: ArrayLike,
    *,
    names: Sequence[str] | None = None,
    ids: Sequence[str] | None = None,
    r_threshold: float = R_THRESHOLD,
    mode: str = "signed",
    min_variation: float = MIN_VARIATION,
    scale: ArrayLike | None = None,
) -> SelectionResult:
    """Select features by correlation with the stimulus (eq. 1) and by variation.

    Parameters
    ----------
    features : array_like, shape (n, k)
        Every step of every series (rows), one column per feature.
    stimulus : array_like, shape (n,)
        The discounted stimulus of each step (:func:`discounted_stimulus`).
    series : array_like, shape (n,)
        The id of the series each step belongs to; r is pooled over all.
    names, ids : sequence of str or None
        Feature names and ids for the table (default ids ``f1, f2, ...``).
    r_threshold : float in [-1, 1]
        Keep a feature when ``r >= r_threshold`` (``mode="signed"``, the paper's) or
        ``|r| >= r_threshold`` (``mode="absolute"``) ...
    mode : {"signed", "absolute"}
    min_variation : float >= 0
        ... and its pooled within-series standard deviation, divided by ``scale``,
        is at least this; see the module's docstring.
    scale : array_like, shape (k,), or None
        What each feature's variation is measured against (:func:`blob_scales` for
        f1..f9); None: the feature's own units.

    Returns
    -------
    SelectionResult
        ``.rows`` (id, name, variance, r, variation, selected, reason), ``.selected``.
    """
    rule = _rule(r_threshold, mode, min_variation)
    values = as_finite_2d("features", features)
    s = as_finite_1d("stimulus", stimulus)
    check_same_length(features=values, stimulus=s, series=as_1d("series", series))
    ids, names = _ids_and_names(values.shape[1], ids, names)
    variances = feature_variances(values)
    variation = within_series_variation(values, series, scale)
    if np.ptp(s) == 0:
        raise ValueError(f"stimulus is constant ({s[0]!r}): Pearson r is undefined")
    rows = []
    for n in range(values.shape[1]):
        column = values[:, n]
        r = pearson_r_or_nan(column, s)
        decision = _decide(r, float(variation[n]), rule)
        rows.append(
            FeatureRow(ids[n], names[n], float(variances[n]), r, float(variation[n]), *decision)
        )
    return SelectionResult(tuple(rows), *rule)


def select_from_summary(
    r: Mapping[str, float],
    variance: Mapping[str, float],
    *,
    names: Sequence[str] | None = None,
    r_threshold: float = R_THRESHOLD,
    mode: str = "signed",
    min_variation: float = MIN_VARIATION,
    scale: Mapping[str, float] | None = None,
) -> SelectionResult:
    """The same rule on summary numbers, e.g. the paper's Tables 3 (r) and 2 (variance).

    The variation is ``sqrt(variance) / scale``, an upper bound of the within-series
    one. ``r``, ``variance`` and ``scale`` map feature ids to numbers (NaN for an
    undefined r or an unknown scale), with the same ids; no ``scale``: the
    features' own units.

    >>> from berkeley.paper import TABLE2, TABLE3
    >>> select_from_summary(TABLE3, TABLE2, scale=paper_scales((64, 48))).selected
    ['f3']
    """
    rule = _rule(r_threshold, mode, min_variation)
    if set(r) != set(variance):
        raise ValueError(
            f"r and variance must have the same feature ids: {sorted(r)} vs {sorted(variance)}"
        )
    ids, names = _ids_and_names(len(r), list(r), names)
    rows = []
    if scale is not None and set(scale) != set(r):
        raise ValueError(f"scale must have the ids of r {sorted(r)}, got {sorted(scale)}")
    per_id = _scale(None if scale is None else [scale[i] for i in ids], len(ids))
    for i, name, unit in zip(ids, names, per_id, strict=True):
        v = check_range(f"variance[{i!r}]", variance[i], 0)
        ri = _r_or_nan(f"r[{i!r}]", r[i])
        variation = float(math.sqrt(v) / unit)
        rows.append(FeatureRow(i, name, v, ri, variation, *_decide(ri, variation, rule)))
    return SelectionResult(tuple(rows), *rule)


def _r_or_nan(name: str, r: object) -> float:
    """A given r: a finite number, or NaN (undefined)."""
    if isinstance(r, float | np.floating) and math.isnan(r):
        return math.nan
    return check_real(name, r)


def bootstrap_r(
    features: ArrayLike, stimulus: ArrayLike, series: ArrayLike, n_resamples: int, seed: int
) -> np.ndarray:
    """r of every feature (eq. 1) on bootstrap resamples of whole series.

    Series, not steps, are resampled with replacement: the steps of one series are not
    independent, so resampling them singly would understate the spread.

    Returns
    -------
    ndarray
        ``(n_resamples, k)``; an entry is NaN where that resample leaves the feature
        constant (r undefined), so summarise with ``np.nanpercentile``.
    """
    values = as_finite_2d("features", features)
    s = as_finite_1d("stimulus", stimulus)
    ids = as_1d("series", series)
    check_same_length(features=values, stimulus=s, series=ids)
    n_resamples = check_int("n_resamples", n_resamples, minimum=1)
    rng = np.random.default_rng(check_seed("seed", seed))
    _, group = np.unique(ids, return_inverse=True)
    order = np.argsort(group, kind="stable")
    rows_of = np.split(order, np.cumsum(np.bincount(group))[:-1])
    out = np.full((n_resamples, values.shape[1]), np.nan)
    for b in range(n_resamples):
        rows = np.concatenate([rows_of[i] for i in rng.integers(len(rows_of), size=len(rows_of))])
        for k in range(values.shape[1]):
            if np.ptp(values[rows, k]) > 0 and np.ptp(s[rows]) > 0:
                out[b, k] = pearson_r(values[rows, k], s[rows])
    return out


# --- the verdict: what the rule selects, on our data and on the paper's tables ----------


def _score(r: float, mode: str) -> float:
    return r if mode == "signed" else abs(r)


def _variation_passes(variation: float, min_variation: float) -> bool:
    """As :func:`select_features` judges it: an unknown variation (no scale) passes."""
    return math.isnan(variation) or variation >= min_variation


def alone_band(result: SelectionResult, feature: str = PAPER_FEATURE) -> tuple[float, float] | None:
    """The r-thresholds ``t`` at which ``result``'s rule (its mode and minimum variation
    kept) selects ``feature`` alone: ``(low, high)``, read ``low < t <= high``.

    A feature is selected at ``t`` when its score (r, or ``|r|`` in absolute mode) is at
    least ``t`` and its variation passes; so ``feature`` is selected alone when ``t`` is at
    most its score and above the score of every other feature whose variation passes.
    ``low`` is -1 when no other feature's variation passes. None: no threshold selects
    ``feature`` alone (its variation fails, its r is undefined, or another feature whose
    variation passes scores at least as high).

    >>> from berkeley.paper import TABLE2, TABLE3
    >>> alone_band(select_from_summary(TABLE3, TABLE2, scale=paper_scales((64, 48))))
    (0.03, 0.6)

    (f8's variation fails at 48 rows, so f1's +0.03 is the highest other r that counts.)
    """
    scores = {row.id: _score(row.r, result.mode) for row in result.rows}
    passing = {
        row.id
        for row in result.rows
        if not math.isnan(row.r) and _variation_passes(row.variation, result.min_variation)
    }
    if feature not in scores:
        raise ValueError(f"feature must be one of {sorted(scores)}, got {feature!r}")
    if feature not in passing:
        return None
    low = max((scores[f] for f in passing if f != feature), default=-1.0)
    high = scores[feature]
    return (low, high) if low < high else None


def table3_band(mode: str = "signed") -> tuple[float, float]:
    """The r-thresholds at which the rule reproduces the paper's selection from its Table
    3 alone, f2 taken as the paper rejects it (for its variance, not its r): ``(low,
    high)``, read ``low < t <= high``. The argument for :data:`R_THRESHOLD`.

    >>> table3_band(), table3_band("absolute")
    ((0.3, 0.6), (0.48, 0.6))
    """
    from berkeley import paper

    check_choice("mode", mode, MODES)
    scores = {f: _score(r, mode) for f, r in paper.TABLE3.items() if f != "f2"}
    return max(v for f, v in scores.items() if f != PAPER_FEATURE), scores[PAPER_FEATURE]


def band_text(band: tuple[float, float] | None) -> str:
    """``"(0.30, 0.60]"``, or ``"none"`` when no threshold selects the feature alone.

    >>> band_text((0.3, 0.6)), band_text(None)
    ('(0.30, 0.60]', 'none')
    """
    return "none" if band is None else f"({band[0]:.2f}, {band[1]:.2f}]"


def selected_text(result: SelectionResult) -> str:
    """What the rule selects, in words: ``"f3 alone"``, ``"nothing"``, ``"f2 and f3"``.

    >>> from berkeley.paper import TABLE2, TABLE3
    >>> selected_text(select_from_summary(TABLE3, TABLE2, scale=paper_scales((32, 24))))
    'f2 and f3'
    """
    chosen = result.selected
    if not chosen:
        return "nothing"
    if chosen == [PAPER_FEATURE]:
        return f"{PAPER_FEATURE} alone"
    return chosen[0] if len(chosen) == 1 else f"{', '.join(chosen[:-1])} and {chosen[-1]}"


@dataclass(frozen=True)
class Verdict:
    """What the rule selects at one threshold, on our data and on the paper's Tables 2-3
    read at our image size (:func:`verdict`): the one account of the selection step that
    the report and every page render.

    Attributes
    ----------
    ours, paper : SelectionResult
        The rule on our data and on the paper's Tables 2 and 3.
    image_size : (width_px, height_px)
        Our image, at which the paper's Table 2 is read (:func:`paper_scales`).
    """

    ours: SelectionResult
    paper: SelectionResult
    image_size: tuple[int, int]

    @property
    def rule_text(self) -> str:
        """The rule in words: threshold, signed or absolute, minimum variation."""
        r = "r" if self.ours.mode == "signed" else "|r|"
        return (
            f"{r} >= {self.ours.r_threshold:g} and a variation of at least "
            f"{self.ours.min_variation:g}"
        )

    @property
    def reproduced(self) -> bool:
        """Whether the rule selects the paper's feature alone on our data."""
        return self.ours.selected == [PAPER_FEATURE]

    def row(self, feature: str, which: str = "ours") -> FeatureRow:
        """One feature's row on ``which`` (``"ours"`` or ``"paper"``)."""
        result = {"ours": self.ours, "paper": self.paper}[
            check_choice("which", which, ("ours", "paper"))
        ]
        return next(row for row in result.rows if row.id == feature)

    def sentence(self) -> str:
        """The selection step's one story, with the reasons for f3 and f2 on our data."""
        width, height = self.image_size
        f3, f2 = self.row(PAPER_FEATURE), self.row("f2")
        return (
            f"At {self.rule_text}, the rule selects {selected_text(self.paper)} on the "
            f"paper's Tables 2-3 (read at our {width} x {height} px image) and "
            f"{selected_text(self.ours)} on our data (f3: {f3.reason}; f2: {f2.reason})."
        )

    def conclusion(self) -> str:
        """Whether our data reproduce the paper's selection, and what the states use."""
        if self.reproduced:
            head = "On our data the rule reproduces the paper's selection."
        else:
            head = (
                "On our data the rule does not reproduce the paper's selection: a finding "
                "of this world, not hidden."
            )
        return f"{head} The states are cut from {PAPER_FEATURE} either way, the paper's feature."

    def to_markdown(self) -> str:
        """Each feature on the paper's tables beside ours: r, variation, verdict."""
        header = (
            "feature", "name", "r (paper)", "r (ours)", "variation (paper)",
            "variation (ours)", "paper's tables", "our data",
        )  # fmt: skip
        rows = []
        for theirs, mine in zip(self.paper.rows, self.ours.rows, strict=True):
            a, b = theirs.cells(), mine.cells()
            rows.append([a[0], a[1], a[3], b[3], a[4], b[4], theirs.status, mine.status])
        return markdown_table(header, rows, align="llrrrrll")

    def bands_markdown(self) -> str:
        """The thresholds that select f3 alone: from Table 3 alone (both readings), on the
        paper's Tables 2-3 at our image size, and on our data; each against ours."""
        t = self.ours.r_threshold
        width, height = self.image_size
        rows = [
            ("the paper's Table 3 alone, signed r (f2 rejected, as the paper does)", table3_band()),
            ("the paper's Table 3 alone, |r|", table3_band("absolute")),
            (f"the paper's Tables 2-3 at our {width} x {height} px image", alone_band(self.paper)),
            ("our data, this rule", alone_band(self.ours)),
        ]  # fmt: skip
        cells = [
            [what, band_text(band), "yes" if band and band[0] < t <= band[1] else "no"]
            for what, band in rows
        ]
        header = ["read on", "thresholds that select f3 alone", f"holds {t:g}?"]
        return markdown_table(header, cells, align="llc")


def verdict(ours: SelectionResult, image_size: tuple[int, int]) -> Verdict:
    """:class:`Verdict`: ``ours`` beside the same rule on the paper's Tables 3 (r) and 2
    (variance), read as if its image were ``image_size`` (:func:`paper_scales`)."""
    from berkeley import paper

    theirs = select_from_summary(
        paper.TABLE3,
        paper.TABLE2,
        names=paper.FEATURE_NAMES,
        scale=paper_scales(image_size),
        r_threshold=ours.r_threshold,
        mode=ours.mode,
        min_variation=ours.min_variation,
    )
    return Verdict(check_instance("ours", ours, SelectionResult), theirs, _image_size(image_size))


def blob_verdict(
    features: ArrayLike,
    stimulus: ArrayLike,
    series: ArrayLike,
    image_size: tuple[int, int],
    *,
    r_threshold: float = R_THRESHOLD,
    mode: str = "signed",
    min_variation: float = MIN_VARIATION,
) -> Verdict:
    """:func:`verdict` of the rule (``r_threshold``, ``mode``, ``min_variation``, as in
    :func:`select_features`) on f1..f9 of every table frame, their variation measured
    against :func:`blob_scales` of ``image_size``."""
    from berkeley import paper

    ours = select_features(
        features,
        stimulus,
        series,
        names=paper.FEATURE_NAMES,
        ids=paper.FEATURE_IDS,
        scale=blob_scales(features, image_size),
        r_threshold=r_threshold,
        mode=mode,
        min_variation=min_variation,
    )
    return verdict(ours, image_size)
