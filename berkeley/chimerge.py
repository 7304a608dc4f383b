"""ChiMerge (Kerber 1992): cut one feature into intervals by the classes of its examples, eq. (2).

The paper cuts f3 (red area) into the states of Q-learning this way (Table 4). Sort the
examples by value and start with one interval per distinct value; then, one pair at a
time, merge the adjacent pair of intervals whose class frequencies are the most alike,
that is whose chi2 is the lowest, while that chi2 is strictly below a threshold:

.. math::

    \\chi^2 = \\sum_{i=1}^{2} \\sum_{j=1}^{k} \\frac{(A_{ij} - E_{ij})^2}{E_{ij}},
    \\qquad E_{ij} = \\frac{R_i C_j}{N},

with ``A_ij`` the examples of class ``j`` in interval ``i`` of the pair, ``R_i`` the
examples in interval ``i``, ``C_j`` those of class ``j`` in the pair and ``N`` all of the
pair. The notebook ``04_chimerge`` replays the merges of Table 4 step by step.

Choices, all decided here and tested in ``tests/test_chimerge.py``:

- **Empty classes** (``C_j = 0``, so ``E_ij = 0``): by default (``empty="skip"``) they are
  left out of the sum. This reproduces the paper's chi2 column to 0.1. Kerber's
  ``E_ij = 0.1`` (``"kerber"``) and a floor ``E_ij = max(E_ij, 0.5)`` on every cell
  (``"floor"``) are explicit options.
- **Threshold**: given directly, or as a significance level with ``df = k - 1`` degrees of
  freedom (``scipy.stats.chi2.ppf``); neither given means the paper's significance,
  :data:`berkeley.paper.SIGNIFICANCE` = 0.95 (``k = 10`` gives 16.919, the paper's 16.92).
- **Interval limits**: ``max_intervals`` keeps merging the lowest pair past the threshold
  until there are at most that many intervals; ``min_intervals`` stops merging when that
  many are left, even with pairs still below the threshold. ``max_intervals`` comes
  first, and both are checked before every merge.
- **Ties and exactness**: chi2 of a pair is a rational number of its counts, and is
  computed as one, in integers. Pairs are ordered by that exact value, and equal
  values by position: the leftmost pair merges first. Each chi2 is reported as the float
  nearest to it, so the result never depends on the order of a floating-point sum.

The merging itself runs in a private engine, ``berkeley/_chimerge_engine.py`` (a heap
with exact keys, and a vectorised pass for the pairs with chi2 = 0); it gives exactly
the merges of the plain reference ``berkeley/_chimerge_reference.py`` (every chi2 a
``Fraction`` computed cell by cell), which the tests, the grading and the benchmark
compare with.

References
----------
Kerber's ChiMerge (1992) and the paper, eq. (2), Table 4 (both cited in
:mod:`berkeley.paper`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, overload

import numpy as np
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin
from sklearn.exceptions import NotFittedError
from sklearn.utils import Tags
from sklearn.utils.validation import check_is_fitted, validate_data

from berkeley import _chimerge_engine as engine
from berkeley._validate import (
    as_1d,
    as_finite_1d,
    check_choice,
    check_int,
    check_positive,
    check_same_length,
    check_unit_interval,
)
from berkeley.paper import SIGNIFICANCE

EMPTY_CONVENTIONS = ("skip", "kerber", "floor")
NAN_POLICIES = ("raise", "drop")
_INT_LABEL_SPAN = 1 << 20  # integer labels spanning fewer values are encoded by bincount

__all__ = [  # NotFittedError is scikit-learn's, raised by ChiMerge.transform before fit
    "EMPTY_CONVENTIONS",
    "NAN_POLICIES",
    "ChiMerge",
    "ChiMergeResult",
    "Merge",
    "MergeHistory",
    "NotFittedError",
    "Snapshot",
    "chimerge",
    "pair_chi2",
]


# --------------------------------------------------------------------------------------
# chi2 of one pair, eq. (2)
# --------------------------------------------------------------------------------------


def pair_chi2(counts_a: ArrayLike, counts_b: ArrayLike, empty: str = "skip") -> float:
    """chi2 of two adjacent intervals from their class counts, eq. (2).

    Parameters
    ----------
    counts_a, counts_b
        Examples of each class in the two intervals: non-negative integers, same length
        (the number of classes), each interval holding at least one example.
    empty
        What a class empty in both intervals contributes: ``"skip"`` nothing (the
        paper's Table 4), ``"kerber"`` 0.1 per cell (``E_ij = 0.1``), ``"floor"``
        expected counts below 0.5 raised to 0.5 in every cell.

    Returns
    -------
    float
        The exact value rounded to the nearest float. With ``"skip"`` and no empty
        class it equals ``scipy.stats.chi2_contingency(..., correction=False)``.

    Examples
    --------
    >>> round(pair_chi2([40, 13, 11, 4, 10, 0, 3, 2, 0, 2], [281, 81, 12, 8, 2, 2, 4, 0, 0, 3]), 1)
    73.1
    """
    check_choice("empty", empty, EMPTY_CONVENTIONS)
    rows = []
    for name, counts in (("counts_a", counts_a), ("counts_b", counts_b)):
        arr = as_finite_1d(name, counts)
        if (arr < 0).any() or (arr != np.round(arr)).any():
            raise ValueError(f"{name} must hold non-negative integer counts, got {arr}")
        if arr.sum() == 0:
            raise ValueError(f"{name} must hold at least one example, got all zeros")
        rows.append(arr.astype(np.int64))
    check_same_length(counts_a=rows[0], counts_b=rows[1])
    a, b = (engine.as_row(r) for r in rows)
    P, Q = engine.pair_function(empty, len(rows[0]))(a, sum(a.values()), b, sum(b.values()))
    return P / Q


# --------------------------------------------------------------------------------------
# the merge sequence
# --------------------------------------------------------------------------------------


class Merge(NamedTuple):
    """One merge: the interval starting at ``right_bound`` joins the one at ``left_bound``."""

    step: int  # 1 for the first merge
    left_bound: float  # lower bound of the left interval (it keeps it)
    right_bound: float  # lower bound of the right interval, which disappears
    chi2: float  # chi2 of the pair when merged
    n_intervals: int  # intervals left after this merge


class Snapshot(NamedTuple):
    """The intervals after some number of merges (see :meth:`MergeHistory.state`)."""

    bounds: np.ndarray
    counts: np.ndarray
    chi2: np.ndarray


@dataclass(frozen=True)
class MergeHistory:
    """Every merge ChiMerge made, in order, enough to replay it step by step.

    ``left[s]`` and ``right[s]`` index ``initial_bounds``: the merge ``s`` (0-based) joined
    the interval starting at ``initial_bounds[right[s]]`` into the one starting at
    ``initial_bounds[left[s]]``. ``chi2[s]`` is the pair's chi2 when merged and
    ``n_intervals[s]`` the intervals left after it.
    """

    initial_bounds: np.ndarray
    initial_counts: np.ndarray
    left: np.ndarray
    right: np.ndarray
    chi2: np.ndarray
    n_intervals: np.ndarray
    empty: str = "skip"

    def __len__(self) -> int:
        return len(self.left)

    @overload
    def __getitem__(self, s: int) -> Merge: ...
    @overload
    def __getitem__(self, s: slice) -> list[Merge]: ...
    def __getitem__(self, s: int | slice) -> Merge | list[Merge]:
        if isinstance(s, slice):
            return [self[i] for i in range(len(self))[s]]
        s = range(len(self))[s]
        return Merge(
            step=s + 1,
            left_bound=float(self.initial_bounds[self.left[s]]),
            right_bound=float(self.initial_bounds[self.right[s]]),
            chi2=float(self.chi2[s]),
            n_intervals=int(self.n_intervals[s]),
        )

    def merges_at(self, threshold: float) -> int:
        """How many of these merges ChiMerge makes at chi2 ``threshold``: those before the
        first whose chi2 is >= ``threshold`` (each merge joins the most alike pair, so
        the order does not depend on the threshold). On a history merged down to one
        interval, ``chimerge(x, y, t, max_intervals=1).merges``, ``state(merges_at(t'))``
        is ChiMerge's result at any threshold ``t'`` without interval limits; the last
        merge's chi2 is the threshold from which all is one interval.

        >>> from berkeley.paper import table4_examples
        >>> merges = chimerge(*table4_examples(), 16.92, max_intervals=1).merges
        >>> merges.merges_at(16.92), len(merges.state(merges.merges_at(100.0)).bounds)
        (0, 4)
        """
        threshold = check_positive("threshold", threshold)
        reached = np.flatnonzero(self.chi2 >= threshold)
        return int(reached[0]) if len(reached) else len(self)

    def state(self, step: int) -> Snapshot:
        """The intervals after the first ``step`` merges (``0`` = one per distinct value)."""
        step = check_int("step", step, minimum=0)
        if step > len(self):
            raise ValueError(f"step must be <= {len(self)} (the number of merges), got {step}")
        keep = np.ones(len(self.initial_bounds), dtype=bool)
        keep[self.right[:step]] = False
        starts = np.flatnonzero(keep)
        counts = np.add.reduceat(self.initial_counts, starts, axis=0)
        return Snapshot(
            self.initial_bounds[starts], counts, engine.adjacent_chi2(counts, self.empty)
        )


# --------------------------------------------------------------------------------------
# the public entry points
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChiMergeResult:
    """The intervals ChiMerge found (eq. 2) and how it got there.

    Attributes
    ----------
    bounds
        Lower bound of each interval, ascending; ``bounds[0]`` is the smallest value.
        Interval ``i`` holds ``bounds[i] <= x < bounds[i + 1]``.
    counts
        ``(len(bounds), len(classes))`` ints: examples of each class in each interval.
    chi2
        chi2 of each adjacent pair of intervals, ``len(bounds) - 1`` values.
    classes
        The class labels, in the order of the columns of ``counts``.
    threshold
        The chi2 threshold used.
    merges
        The merge sequence (:class:`MergeHistory`); ``merges.state(s)`` replays it.
    empty
        The empty-class convention of every chi2.
    n_dropped
        Examples dropped for a NaN (only with ``nan="drop"``).
    """

    bounds: np.ndarray
    counts: np.ndarray
    chi2: np.ndarray
    classes: np.ndarray
    threshold: float
    merges: MergeHistory
    empty: str = "skip"
    n_dropped: int = 0

    @property
    def n_intervals(self) -> int:
        return len(self.bounds)

    def interval_of(self, x: ArrayLike) -> np.ndarray | int:
        """Index of the interval holding each value of ``x``; values below ``bounds[0]``
        go to interval 0. A scalar gives an int."""
        return _interval_index(self.bounds, x)

    def to_markdown(self) -> str:
        """The intervals as a table laid out like the paper's Table 4."""
        from berkeley.tables import interval_table

        return interval_table(self.bounds, self.counts, self.chi2, list(map(str, self.classes)))

    def _repr_markdown_(self) -> str:
        return self.to_markdown()


def _interval_index(bounds: np.ndarray, x: ArrayLike) -> np.ndarray | int:
    arr = np.asarray(x)
    flat = as_finite_1d("x", arr.ravel(), min_length=0)
    index = np.maximum(np.searchsorted(bounds, flat, side="right") - 1, 0)
    return int(index[0]) if arr.ndim == 0 else index.reshape(arr.shape)


def _clean_inputs(
    values: ArrayLike, labels: ArrayLike, nan: str
) -> tuple[np.ndarray, np.ndarray, int]:
    """Validated ``(values, labels, n_dropped)``; NaN raises unless ``nan="drop"``."""
    check_choice("nan", nan, NAN_POLICIES)
    x = as_finite_1d("values", values, allow_nan=True)
    y = as_1d("labels", labels)
    check_same_length(values=x, labels=y)
    missing = np.isnan(x)
    if y.dtype.kind == "f":
        label_missing = np.isnan(y)
    elif y.dtype.kind == "O":
        label_missing = np.array([v is None or v != v for v in y], dtype=bool)
    else:
        label_missing = np.zeros(len(y), dtype=bool)
    for name, bad in (("values", missing), ("labels", label_missing)):
        if nan == "raise" and bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"{name} must not contain NaN (found at index {i}); pass nan='drop' to "
                "leave such examples out"
            )
    drop = missing | label_missing
    if drop.any():
        x, y = x[~drop], y[~drop]
        if len(x) == 0:
            raise ValueError("values and labels hold no example without NaN")
    return x, y, int(drop.sum())


def _encode_labels(y: np.ndarray, classes: ArrayLike | None) -> tuple[np.ndarray, np.ndarray]:
    """``(class_values, codes)``: the classes in column order and each label's column."""
    if classes is not None:
        cls = as_1d("classes", classes)
        if len(np.unique(cls)) != len(cls):
            raise ValueError(f"classes must not repeat a class, got {cls}")
        order = np.argsort(cls)
        pos = np.minimum(np.searchsorted(cls[order], y), len(cls) - 1)
        unknown = cls[order][pos] != y
        if unknown.any():
            raise ValueError(f"labels holds {y[np.flatnonzero(unknown)[0]]!r}, not in classes")
        cls_found, codes = cls, order[pos]
    elif y.dtype.kind in "iu" and int(y.max()) - int(y.min()) < _INT_LABEL_SPAN:
        low = int(y.min())
        codes = y - y.dtype.type(low)
        present = np.bincount(codes) > 0
        cls_found = (np.flatnonzero(present) + low).astype(y.dtype)
        if not present.all():  # gaps between the integer labels: renumber the columns
            codes = (np.cumsum(present) - 1)[codes]
    else:
        cls_found, codes = np.unique(y, return_inverse=True)
    if len(cls_found) < 2 or (classes is not None and len(np.unique(codes)) < 2):
        only = y[0].item() if isinstance(y[0], np.generic) else y[0]
        raise ValueError(f"labels must hold at least 2 classes, got one class only: {only!r}")
    return cls_found, codes


def _resolve_threshold(
    threshold: float | None, significance: float | None, n_classes: int
) -> float:
    if threshold is not None and significance is not None:
        raise ValueError("give threshold or significance, not both")
    if threshold is not None:
        return check_positive("threshold", threshold)
    if significance is None:
        significance = SIGNIFICANCE
    significance = check_unit_interval("significance", significance, open_=True)
    import scipy.stats  # here, not at the top: it takes a second to import

    return float(scipy.stats.chi2.ppf(significance, df=n_classes - 1))


def _interval_limits(min_intervals: int | None, max_intervals: int | None) -> tuple[int, float]:
    low = 1 if min_intervals is None else check_int("min_intervals", min_intervals, minimum=1)
    high = (
        math.inf if max_intervals is None else check_int("max_intervals", max_intervals, minimum=1)
    )
    if low > high:
        raise ValueError(f"min_intervals ({low}) must be <= max_intervals ({high})")
    return low, high


def chimerge(
    values: ArrayLike,
    labels: ArrayLike,
    threshold: float | None = None,
    *,
    significance: float | None = None,
    classes: ArrayLike | None = None,
    min_intervals: int | None = None,
    max_intervals: int | None = None,
    empty: str = "skip",
    nan: str = "raise",
) -> ChiMergeResult:
    """Cut ``values`` into intervals by the classes in ``labels``: ChiMerge, eq. (2).

    Parameters
    ----------
    values
        The feature, one number per example (e.g. f3 of every step).
    labels
        The class of each example (e.g. its stimulus class 1..10): ints, strings, ...
    threshold
        Merge while the lowest adjacent chi2 is strictly below this (> 0).
    significance
        Or: the threshold is ``chi2.ppf(significance, df=n_classes - 1)``, in (0, 1).
        Neither given: the paper's, :data:`berkeley.paper.SIGNIFICANCE` (0.95; 16.92
        for 10 classes).
    classes
        All class labels, in the column order of ``counts``; by default the distinct
        labels, sorted. Give it to keep a column for a class no example has.
    min_intervals, max_intervals
        Stop merging at ``min_intervals`` intervals even below the threshold; merge past
        the threshold until at most ``max_intervals`` are left.
    empty
        chi2's treatment of a class empty in both intervals of a pair: ``"skip"``
        (default, the paper's numbers), ``"kerber"`` (``E_ij = 0.1``) or ``"floor"``
        (every ``E_ij`` at least 0.5; slow, exact fractions throughout).
    nan
        ``"raise"`` (default) for a NaN in ``values`` or ``labels``, or ``"drop"`` to
        leave those examples out (counted in ``n_dropped``).

    Returns
    -------
    ChiMergeResult
        ``bounds``, ``counts``, ``chi2``, ``classes``, ``threshold``, ``merges``.

    Examples
    --------
    >>> from berkeley.paper import table4_examples
    >>> result = chimerge(*table4_examples(), 16.92)
    >>> result.n_intervals, round(float(result.chi2[0]), 1)
    (14, 73.1)
    """
    check_choice("empty", empty, EMPTY_CONVENTIONS)
    x, y, n_dropped = _clean_inputs(values, labels, nan)
    class_values, codes = _encode_labels(y, classes)
    n_classes = len(class_values)
    threshold = _resolve_threshold(threshold, significance, n_classes)
    low, high = _interval_limits(min_intervals, max_intervals)
    distinct, counts = engine.count_table(x, codes, n_classes)
    (left, right, merged_chi2, n_after), bounds_index, chi2 = engine.merge(
        counts, threshold, low, high, empty
    )
    final_counts = np.add.reduceat(counts, bounds_index, axis=0)
    merges = MergeHistory(
        initial_bounds=distinct,
        initial_counts=counts,
        left=left,
        right=right,
        chi2=merged_chi2,
        n_intervals=n_after,
        empty=empty,
    )
    return ChiMergeResult(
        bounds=distinct[bounds_index],
        counts=final_counts,
        chi2=chi2,
        classes=class_values,
        threshold=threshold,
        merges=merges,
        empty=empty,
        n_dropped=n_dropped,
    )


# --------------------------------------------------------------------------------------
# the scikit-learn transformer
# --------------------------------------------------------------------------------------


class ChiMerge(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """ChiMerge as a scikit-learn transformer: ``fit(X, y)``, then ``transform(X)``.

    Each column of ``X`` (``n`` examples by ``d`` features) is cut on its own by the
    classes ``y``, as Kerber cuts every numeric attribute, and as scikit-learn's
    ``KBinsDiscretizer`` cuts each column; the paper cuts one, f3 (Table 4), so there
    ``X`` is ``f3.reshape(-1, 1)`` (the function :func:`chimerge` takes the 1-D feature
    directly). The constructor only stores the parameters, those of :func:`chimerge`.
    :meth:`fit` learns, per column ``j``, ``results_[j]`` (a :class:`ChiMergeResult`:
    bounds, counts, chi2, classes, threshold, merges), ``bounds_[j]`` and
    ``n_intervals_[j]``, with scikit-learn's ``n_features_in_`` (and
    ``feature_names_in_`` for a DataFrame). :meth:`transform` maps each value to the
    index of its interval in its column, ints of ``X``'s shape (values below a column's
    first bound go to interval 0); the output columns keep the input's names
    (:meth:`get_feature_names_out`). It clones, sits in a ``Pipeline`` (before a
    ``OneHotEncoder``, say) and is tuned by ``GridSearchCV``.

    Examples
    --------
    >>> from berkeley.paper import table4_examples
    >>> values, labels = table4_examples()
    >>> model = ChiMerge(16.92).fit(values.reshape(-1, 1), labels)
    >>> model.n_intervals_, model.transform([[0], [4], [100]]).ravel()
    (array([14]), array([ 0,  1, 13]))
    >>> ChiMerge(classes=np.array([1, 2, 3]))
    ChiMerge(classes=array([1, 2, 3]))
    """

    def __init__(
        self,
        threshold: float | None = None,
        *,
        significance: float | None = None,
        classes: ArrayLike | None = None,
        min_intervals: int | None = None,
        max_intervals: int | None = None,
        empty: str = "skip",
        nan: str = "raise",
    ) -> None:
        self.threshold = threshold
        self.significance = significance
        self.classes = classes
        self.min_intervals = min_intervals
        self.max_intervals = max_intervals
        self.empty = empty
        self.nan = nan

    def __sklearn_tags__(self) -> Tags:
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True  # the classes y decide the intervals
        tags.transformer_tags.preserves_dtype = []  # the output is interval indices
        return tags

    def fit(self, X: ArrayLike, y: ArrayLike) -> ChiMerge:
        """Learn the intervals of each column of ``X``, ``(n, d)``, from the classes ``y``."""
        if y is None:
            raise ValueError(
                "ChiMerge requires y to be passed, but the target y is None: y must be "
                "the class of each example"
            )
        finite = "allow-nan" if self.nan == "drop" else True
        data = validate_data(self, X, dtype=np.float64, ensure_all_finite=finite)
        params = self.get_params()
        self.results_ = [chimerge(column, y, **params) for column in data.T]
        self.bounds_ = [result.bounds for result in self.results_]
        self.n_intervals_ = np.array([result.n_intervals for result in self.results_])
        return self

    def transform(self, X: ArrayLike) -> np.ndarray:
        """Interval index of each value in its column: ints, ``(n, d)``."""
        check_is_fitted(self)
        data = validate_data(self, X, dtype=np.float64, reset=False)
        index = np.empty(data.shape, dtype=np.intp)
        for j, bounds in enumerate(self.bounds_):
            index[:, j] = _interval_index(bounds, data[:, j])
        return index
