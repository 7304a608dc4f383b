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
  freedom (``scipy.stats.chi2.ppf``); neither given means significance 0.95, the paper's
  (``k = 10`` gives 16.919, the paper's 16.92).
- **Interval limits**: ``max_intervals`` keeps merging the lowest pair past the threshold
  until there are at most that many intervals; ``min_intervals`` stops merging when that
  many are left, even with pairs still below the threshold. ``max_intervals`` comes
  first, and both are checked before every merge.
- **Ties and exactness**: chi2 of a pair is a rational number of its counts, and is
  computed as one, in integers. Pairs are ordered by that exact value, and equal
  values by position: the leftmost pair merges first. Each chi2 is reported as the float
  nearest to it, so the result never depends on the order of a floating-point sum.
- **Speed**: the count table comes from one sort and one ``bincount`` (for whole numbers
  in a short range, from the ``bincount`` alone); pairs whose class mixes are exactly
  proportional (chi2 = 0, the lowest possible) are merged in one vectorised pass, in
  the order one-at-a-time merging would take them; the rest merge on a heap with
  linked neighbours and lazy invalidation, ``O(k log k)`` for ``k`` intervals.
"""

from __future__ import annotations

import heapq
import math
import operator
import struct
import sys
import types
from dataclasses import dataclass
from fractions import Fraction
from itertools import repeat
from typing import Any, NamedTuple

import numpy as np
import scipy.stats
from numpy.typing import ArrayLike

from berkeley._validate import (
    as_1d,
    as_finite_1d,
    check_choice,
    check_int,
    check_positive,
    check_same_length,
    check_unit_interval,
)

DEFAULT_SIGNIFICANCE = 0.95  # the paper's (section 4.1, Table 4)
EMPTY_CONVENTIONS = ("skip", "kerber", "floor")
NAN_POLICIES = ("raise", "drop")
KERBER_EXPECTED = Fraction(1, 10)  # Kerber's E_ij for an empty class
FLOOR_EXPECTED = Fraction(1, 2)  # the "floor" option's smallest E_ij
_INT_LABEL_SPAN = 1 << 20  # integer labels spanning fewer values are encoded by bincount
_EXACT_FLOAT = 2.0**53  # integers below this are exact in float64


class NotFittedError(ValueError, AttributeError):
    """:meth:`ChiMerge.transform` called before :meth:`ChiMerge.fit`."""


# --------------------------------------------------------------------------------------
# chi2 of one pair, exactly
# --------------------------------------------------------------------------------------
# A count row is a dict {class index: count > 0}: early intervals hold few classes, and
# every formula below only walks the classes present. A pair's chi2 is returned as an
# exact fraction P / Q of Python ints.


def _skip_chi2(a: dict, Ra: int, b: dict, Rb: int) -> tuple[int, int]:
    """Exact chi2 over the classes present in the pair (``empty="skip"``).

    With ``E_ij = R_i C_j / N``, ``sum (A - E)^2 / E = sum A^2 / E - N``, so
    ``chi2 = N * T / (Ra * Rb) - N`` with ``T = sum_j (a_j^2 Rb + b_j^2 Ra) / C_j``. A class
    in one row only adds ``a_j Rb`` (or ``b_j Ra``) to ``T``; only shared classes need a
    fraction, so the cost is the size of the smaller row.
    """
    if len(b) > len(a):
        a, Ra, b, Rb = b, Rb, a, Ra
    whole = Ra * Rb  # sum of a_j * Rb over a's classes, corrected for shared ones below
    F, L = 0, 1  # the shared classes' part of T is F / L
    for j, y in b.items():
        x = a.get(j)
        if x is None:
            whole += y * Ra
        else:
            whole -= x * Rb
            d = x + y
            g = math.gcd(L, d)
            F = F * (d // g) + (x * x * Rb + y * y * Ra) * (L // g)
            L *= d // g
    N = Ra + Rb
    Q = L * Ra * Rb
    return N * (whole * L + F) - N * Q, Q


def _kerber_chi2(a: dict, Ra: int, b: dict, Rb: int, n_classes: int) -> tuple[int, int]:
    """Exact chi2 with Kerber's ``E_ij = 0.1`` for a class empty in the pair.

    Each such cell adds ``(0 - 0.1)^2 / 0.1 = 0.1``; there are two per empty class.
    """
    P, Q = _skip_chi2(a, Ra, b, Rb)
    present = len(a) + sum(1 for j in b if j not in a)
    extra = 2 * KERBER_EXPECTED * (n_classes - present)
    return P * extra.denominator + extra.numerator * Q, Q * extra.denominator


def _floor_chi2(a: dict, Ra: int, b: dict, Rb: int, n_classes: int) -> tuple[int, int]:
    """Exact chi2 with every expected count floored at 0.5 (slow: ``Fraction`` arithmetic)."""
    N = Ra + Rb
    total = Fraction(0)
    for j in range(n_classes):
        C = a.get(j, 0) + b.get(j, 0)
        for A, R in ((a.get(j, 0), Ra), (b.get(j, 0), Rb)):
            E = max(Fraction(R * C, N), FLOOR_EXPECTED)
            total += (A - E) ** 2 / E
    return total.numerator, total.denominator


def _pair_function(empty: str, n_classes: int):
    """The exact chi2 of a pair under the ``empty`` convention, as ``f(a, Ra, b, Rb)``."""
    if empty == "skip":
        return _skip_chi2
    if empty == "kerber":
        return lambda a, Ra, b, Rb: _kerber_chi2(a, Ra, b, Rb, n_classes)
    return lambda a, Ra, b, Rb: _floor_chi2(a, Ra, b, Rb, n_classes)


def _as_row(counts: np.ndarray) -> dict[int, int]:
    return {int(j): int(counts[j]) for j in np.flatnonzero(counts)}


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
    a, b = (_as_row(r) for r in rows)
    P, Q = _pair_function(empty, len(rows[0]))(a, sum(a.values()), b, sum(b.values()))
    return P / Q


def _skip_chi2_vectorised(
    A: np.ndarray, B: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_skip_chi2` of many pairs at once in int64: rows ``A[i]``, ``B[i]``.

    Handles pairs sharing at most one class (then ``T``'s fractional part is one
    fraction); returns ``(P, Q, done)``, and rows not ``done`` (more shared classes, or
    numbers too large for int64 and an exactly rounded float division) are left to
    :func:`_skip_chi2`.
    """
    Ra, Rb = A.sum(axis=1), B.sum(axis=1)
    N = Ra + Rb
    both = (A > 0) & (B > 0)
    L = np.where(both, A + B, 0).sum(axis=1)  # the one shared class's C_j, or 0
    L[L == 0] = 1
    # T * L <= 2 Ra Rb L: then P and Q are below 2**53, exact as floats.
    done = (both.sum(axis=1) <= 1) & (2.0 * N * Ra * Rb * L < _EXACT_FLOAT)
    whole = np.where(A == 0, B, 0).sum(axis=1) * Ra + np.where(B == 0, A, 0).sum(axis=1) * Rb
    fractional = np.where(both, A * A * Rb[:, None] + B * B * Ra[:, None], 0).sum(axis=1)
    Q = L * Ra * Rb
    return N * (whole * L + fractional) - N * Q, Q, done


def _initial_keys(counts: np.ndarray, empty: str) -> tuple[list[int], list[int]]:
    """Exact chi2 ``P[i] / Q[i]`` of every adjacent pair ``(i, i + 1)`` of ``counts``."""
    if empty == "skip":
        P, Q, done = _skip_chi2_vectorised(counts[:-1], counts[1:])
        P, Q = P.tolist(), Q.tolist()
        todo = np.flatnonzero(~done).tolist()
    else:
        P, Q = [0] * (len(counts) - 1), [1] * (len(counts) - 1)
        todo = range(len(counts) - 1)
    pair = _pair_function(empty, counts.shape[1])
    for i in todo:
        a, b = _as_row(counts[i]), _as_row(counts[i + 1])
        P[i], Q[i] = pair(a, sum(a.values()), b, sum(b.values()))
    return P, Q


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

    def state(self, step: int) -> Snapshot:
        """The intervals after the first ``step`` merges (``0`` = one per distinct value)."""
        step = check_int("step", step, minimum=0)
        if step > len(self):
            raise ValueError(f"step must be <= {len(self)} (the number of merges), got {step}")
        keep = np.ones(len(self.initial_bounds), dtype=bool)
        keep[self.right[:step]] = False
        starts = np.flatnonzero(keep)
        counts = np.add.reduceat(self.initial_counts, starts, axis=0)
        return Snapshot(self.initial_bounds[starts], counts, _adjacent_chi2(counts, self.empty))


def _adjacent_chi2(counts: np.ndarray, empty: str) -> np.ndarray:
    if len(counts) < 2:
        return np.empty(0)
    P, Q = _initial_keys(counts, empty)
    return np.array([p / q for p, q in zip(P, Q, strict=True)])


class _CollisionError(Exception):
    """Two different exact chi2 values rounded to one float: order them by fractions."""


def _merge_zero_pairs(
    counts: np.ndarray, P: list[int], budget: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Merge pairs with chi2 exactly 0 (proportional class mixes), leftmost first.

    chi2 >= 0, so while such a pair exists it is the lowest, and the leftmost of them is
    merged first. Merging two proportional rows leaves a row proportional to both, so
    the chi2 = 0 pairs are then the same boundaries minus the merged one: one-at-a-time
    merging takes them in ascending order of position. At most ``budget`` are merged.

    Returns ``(starts, left, right)``: the first initial index of each interval left, and
    the merges as initial indices of the left and right interval.
    """
    zero = np.flatnonzero(np.asarray(P, dtype=object) == 0)[:budget]
    keep = np.ones(len(counts), dtype=bool)
    keep[zero + 1] = False
    starts = np.flatnonzero(keep)
    group_start = starts[np.cumsum(keep) - 1]  # first index of the group each row is in
    return starts, group_start[zero], zero + 1


class _Merger:
    """The heap of adjacent pairs with linked neighbours (``O(k log k)`` merging).

    Pair ``i`` joins interval ``i`` and the next one still alive. Its heap item orders it
    by exact chi2, then position. By default the item is one int, the bits of the float
    nearest the chi2 (monotone for floats >= 0) above the position: ints compare fastest.
    A heap item that is not ``self.item[i]`` any more is stale and skipped when popped.
    """

    def __init__(self, counts: np.ndarray, empty: str, exact_keys: bool) -> None:
        k = len(counts)
        self.rows: list[dict[int, int]] = [{} for _ in range(k)]
        r, c = np.nonzero(counts)
        for i, j, m in zip(r.tolist(), c.tolist(), counts[r, c].tolist(), strict=True):
            self.rows[i][j] = m
        self.R = counts.sum(axis=1).tolist()
        self.pair = _pair_function(empty, counts.shape[1])
        self.shift = max(k.bit_length(), 1)
        self.exact_keys = exact_keys
        self.seen: dict[float, tuple[int, int]] = {}

    def key(self, p: int, q: int, i: int) -> int | tuple[Fraction, int]:
        """The heap item of pair ``i`` with chi2 ``p / q``."""
        if self.exact_keys:
            return (Fraction(p, q), i)
        x = p / q  # int / int is correctly rounded: equal fractions give equal floats
        other = self.seen.setdefault(x, (p, q))
        if other[0] * q != p * other[1]:
            raise _CollisionError  # two different values, one float: floats cannot order them
        return (_float_bits(x) << self.shift) | i

    def initial_items(self, P: list[int], Q: list[int]) -> list[int | tuple[Fraction, int]]:
        """:meth:`key` of every pair ``(P[i], Q[i])``, i = 0, 1, ..., in bulk."""
        if self.exact_keys:
            return [(Fraction(p, q), i) for i, (p, q) in enumerate(zip(P, Q, strict=True))]
        x = [p / q for p, q in zip(P, Q, strict=True)]
        self.seen = dict(zip(x, zip(P, Q, strict=True), strict=True))
        for value, p, q in zip(x, P, Q, strict=True):
            other = self.seen[value]
            if other[0] * q != p * other[1]:
                raise _CollisionError
        bits = np.array(x).view(np.int64).tolist()
        return list(
            map(operator.or_, map(operator.lshift, bits, repeat(self.shift)), range(len(x)))
        )

    def position(self, item: int | tuple[Fraction, int]) -> int:
        return item[1] if self.exact_keys else item & ((1 << self.shift) - 1)

    def run(
        self, P: list[int], Q: list[int], threshold: float, min_intervals: int, max_intervals: float
    ) -> tuple[list[int], list[int], list[float], list[tuple[int, int]]]:
        """Merge until no pair may. Returns the merges (left, right, chi2) and the exact
        chi2 ``(P, Q)`` of the pairs left, left to right."""
        rows, R, pair, key = self.rows, self.R, self.pair, self.key
        k = len(rows)
        nxt, prv = list(range(1, k + 1)), list(range(-1, k - 1))
        nxt[-1] = -1
        pq = list(zip(P, Q, strict=True)) + [None]
        item = self.initial_items(P, Q) + [None]
        heap = item[:-1]
        heapq.heapify(heap)
        tn, td = threshold.as_integer_ratio()
        left, right, chi2 = [], [], []
        n = k
        while heap and n > min_intervals:
            top = heapq.heappop(heap)
            i = self.position(top)
            if top != item[i]:
                continue  # stale: the pair changed since this item was pushed
            p, q = pq[i]
            if n <= max_intervals and p * td >= tn * q:  # exact: chi2 >= threshold
                break
            j = nxt[i]
            a, b = rows[i], rows[j]
            if len(a) < len(b):
                a, b = b, a
            for c, m in b.items():
                a[c] = a.get(c, 0) + m
            rows[i], R[i], item[j] = a, R[i] + R[j], None
            nxt[i] = t = nxt[j]
            if t != -1:
                prv[t] = i
            n -= 1
            left.append(i)
            right.append(j)
            chi2.append(p / q)
            for s, u in ((prv[i], i), (i, t)):  # the pairs on both sides of the merge
                if s == -1:
                    continue
                if u == -1:
                    item[s] = None
                    continue
                pq[s] = p, q = pair(rows[s], R[s], rows[u], R[u])
                item[s] = key(p, q, s)
                heapq.heappush(heap, item[s])
        return left, right, chi2, [pq[i] for i in range(k) if item[i] is not None]


_DOUBLE = struct.Struct("<d")
_INT64 = struct.Struct("<q")


def _float_bits(x: float) -> int:
    """The IEEE-754 bits of ``x`` as an int: for ``x >= 0`` they order like ``x``."""
    return _INT64.unpack(_DOUBLE.pack(x))[0]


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
        raise ValueError(f"labels must hold at least 2 classes, got only {y[0]!r}")
    return cls_found, codes


def _resolve_threshold(
    threshold: float | None, significance: float | None, n_classes: int
) -> float:
    if threshold is not None and significance is not None:
        raise ValueError("give threshold or significance, not both")
    if threshold is not None:
        return check_positive("threshold", threshold)
    if significance is None:
        significance = DEFAULT_SIGNIFICANCE
    significance = check_unit_interval("significance", significance, open_=True)
    return float(scipy.stats.chi2.ppf(significance, df=n_classes - 1))


def _interval_limits(min_intervals: int | None, max_intervals: int | None) -> tuple[int, int]:
    low = 1 if min_intervals is None else check_int("min_intervals", min_intervals, minimum=1)
    high = (
        math.inf if max_intervals is None else check_int("max_intervals", max_intervals, minimum=1)
    )
    if low > high:
        raise ValueError(f"min_intervals ({low}) must be <= max_intervals ({high})")
    return low, high


def count_table(
    values: np.ndarray, codes: np.ndarray, n_classes: int
) -> tuple[np.ndarray, np.ndarray]:
    """Distinct values, ascending, and the ``(k, n_classes)`` class counts of each.

    One sort of ``values`` and one ``bincount``; ``codes`` are column indices. Whole
    numbers spanning few values (pixel counts, say) need no sort: one ``bincount`` over
    ``(value - min, class)`` gives the table, empty values dropped.
    """
    low = values.min()
    span = values.max() - low
    if span <= 4 * len(values) + 1024 and np.array_equal(values, np.floor(values)):
        offset = (values - low).astype(np.int64)
        flat = np.bincount(offset * n_classes + codes, minlength=(int(span) + 1) * n_classes)
        table = flat.reshape(-1, n_classes)
        present = table.any(axis=1)
        return np.flatnonzero(present) + low, table[present]
    order = np.argsort(values)
    ordered = values[order]
    first = np.empty(len(ordered), dtype=bool)
    first[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    group = np.cumsum(first) - 1
    k = int(group[-1]) + 1
    flat = np.bincount(group * n_classes + codes[order], minlength=k * n_classes)
    return ordered[first], flat.reshape(k, n_classes)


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
        Neither given: significance 0.95 (the paper's; 16.92 for 10 classes).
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
    min_intervals, max_intervals = _interval_limits(min_intervals, max_intervals)
    distinct, counts = count_table(x, codes, n_classes)
    history, bounds_index, chi2 = _merge(counts, threshold, min_intervals, max_intervals, empty)
    final_counts = np.add.reduceat(counts, bounds_index, axis=0)
    merges = MergeHistory(distinct, counts, *history, empty=empty)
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


def _run_merger(
    counts: np.ndarray,
    P: list[int],
    Q: list[int],
    threshold: float,
    min_intervals: int,
    max_intervals: float,
    empty: str,
    exact_keys: bool = False,
) -> tuple[list[int], list[int], list[float], list[tuple[int, int]]]:
    """:meth:`_Merger.run`, redone with fraction keys if floats cannot order the pairs."""
    args = (P, Q, float(threshold), min_intervals, max_intervals)
    try:
        return _Merger(counts, empty, exact_keys).run(*args)
    except _CollisionError:  # two different chi2 rounded to one float: never seen in practice
        return _Merger(counts, empty, exact_keys=True).run(*args)


def _merge(
    counts: np.ndarray, threshold: float, min_intervals: int, max_intervals: float, empty: str
) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
    """Run the merges; returns ``((left, right, chi2, n_intervals), starts, final chi2)``."""
    k = len(counts)
    if k == 1:
        nothing = np.empty(0, dtype=np.int64)
        return (nothing, nothing, np.empty(0), nothing), np.zeros(1, dtype=np.int64), np.empty(0)
    P, Q = _initial_keys(counts, empty)
    starts = np.arange(k)
    zero_left = zero_right = np.empty(0, dtype=np.int64)
    if empty == "skip":  # only there is chi2 = 0 exactly the proportional pairs
        starts, zero_left, zero_right = _merge_zero_pairs(counts, P, k - min_intervals)
        if len(zero_left):
            counts = np.add.reduceat(counts, starts, axis=0)
            P, Q = _initial_keys(counts, empty) if len(counts) > 1 else ([], [])
    left, right, chi2, pairs = _run_merger(
        counts, P, Q, threshold, min_intervals, max_intervals, empty
    )
    n_zero = len(zero_left)
    left_all = np.concatenate([zero_left, starts[np.asarray(left, dtype=np.int64)]])
    right_all = np.concatenate([zero_right, starts[np.asarray(right, dtype=np.int64)]])
    chi2_all = np.concatenate([np.zeros(n_zero), np.asarray(chi2, dtype=float)])
    n_after = k - 1 - np.arange(len(left_all))
    keep = np.ones(k, dtype=bool)
    keep[right_all] = False
    final_chi2 = np.array([p / q for p, q in pairs], dtype=float)
    history = (left_all, right_all, chi2_all, n_after)
    return history, np.flatnonzero(keep), final_chi2


# --------------------------------------------------------------------------------------
# scikit-learn-style transformer
# --------------------------------------------------------------------------------------


class ChiMerge:
    """ChiMerge as a scikit-learn-style discretiser: ``fit(x, y)``, then ``transform(x)``.

    The constructor only stores the parameters (the same as :func:`chimerge`'s);
    :meth:`fit` learns ``bounds_``, ``counts_``, ``chi2_``, ``classes_``, ``threshold_``,
    ``n_intervals_`` and the full ``result_``; :meth:`transform` maps values to interval
    indices (values below the first bound go to interval 0). ``x`` may be 1-D or one
    column, ``(n, 1)``; ``transform`` keeps its shape.

    Examples
    --------
    >>> from berkeley.paper import table4_examples
    >>> values, labels = table4_examples()
    >>> ChiMerge(16.92).fit(values, labels).transform([0, 4, 100])
    array([ 0,  1, 13])
    """

    _PARAMS = (
        "threshold",
        "significance",
        "classes",
        "min_intervals",
        "max_intervals",
        "empty",
        "nan",
    )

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

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The constructor's parameters, as scikit-learn's ``get_params``."""
        return {name: getattr(self, name) for name in self._PARAMS}

    def set_params(self, **params: Any) -> ChiMerge:
        """Change constructor parameters; they take effect at the next :meth:`fit`."""
        for name, value in params.items():
            check_choice("parameter name", name, self._PARAMS)
            setattr(self, name, value)
        return self

    def __repr__(self) -> str:
        changed = {k: v for k, v in self.get_params().items() if v != ChiMerge().get_params()[k]}
        return f"ChiMerge({', '.join(f'{k}={v!r}' for k, v in changed.items())})"

    def fit(self, x: ArrayLike, y: ArrayLike) -> ChiMerge:
        """Learn the intervals of feature ``x`` from the labels ``y``."""
        result = chimerge(_column("x", x), y, **self.get_params())
        self.result_ = result
        self.bounds_ = result.bounds
        self.counts_ = result.counts
        self.chi2_ = result.chi2
        self.classes_ = result.classes
        self.threshold_ = result.threshold
        self.n_intervals_ = result.n_intervals
        return self

    def transform(self, x: ArrayLike) -> np.ndarray:
        """Interval index of each value of ``x`` (same shape as ``x``)."""
        if not hasattr(self, "bounds_"):
            raise NotFittedError("this ChiMerge is not fitted yet: call fit(x, y) first")
        arr = np.asarray(x)
        index = _interval_index(self.bounds_, _column("x", arr))
        return index.reshape(arr.shape)

    def fit_transform(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """:meth:`fit`, then :meth:`transform` of the same ``x``."""
        return self.fit(x, y).transform(x)


def _column(name: str, x: ArrayLike) -> np.ndarray:
    """A 1-D feature from 1-D input or a single column ``(n, 1)``."""
    arr = np.asarray(x)
    if arr.ndim == 2 and arr.shape[1] == 1:
        return arr[:, 0]
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D or one column (n, 1), got shape {arr.shape}")
    return arr


class _CallableModule(types.ModuleType):
    """Lets ``berkeley.chimerge`` be both this module and its function.

    Importing the submodule makes ``berkeley.chimerge`` the module, so the module calls
    :func:`chimerge`: ``berkeley.chimerge(values, labels, 16.92)`` works as documented.
    """

    def __call__(self, *args: Any, **kwargs: Any) -> ChiMergeResult:
        return chimerge(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
