"""The exact engine behind :func:`berkeley.chimerge.chimerge` (private).

Readers who want the idea should read ``berkeley/chimerge.py`` (eq. (2) and the merging
rule) or the plain reference ``berkeley/_chimerge_reference.py``; this module only makes
the same merges fast. It computes exactly what the reference computes:

- **chi2 of a pair, exactly.** A pair's chi2 is a rational number of its counts and is
  computed as one, ``P / Q`` in Python ints (NumPy int64 for many pairs at once when
  the numbers fit). Pairs are ordered by that exact value, equal values by position
  (the leftmost pair first); each reported chi2 is the float nearest to it.
- **The zero-pair pass.** Pairs whose class mixes are exactly proportional have chi2 = 0,
  the lowest possible; they are merged in one vectorised pass, in the order one merge
  at a time would take them.
- **The heap.** The other pairs merge one at a time on a heap with linked neighbours
  and lazy invalidation (a stale item is skipped when popped), ``O(k log k)`` for ``k``
  intervals. A heap item is one int: the bits of the float nearest the chi2 (they order
  like the floats, for floats >= 0) above the position. Should two different exact
  values ever round to one float, the run is redone with ``Fraction`` keys.
- **The compiled loop** (``_chimerge_kernel.c``, built by ``pip install`` as an optional
  extension declared in ``pyproject.toml``; without a C compiler the install goes on
  without it) is the same heap in C with exact integer fractions; it hands back to the
  Python loop when a number passes 2**126 (``benchmarks/bench_chimerge.py`` times the
  two loops against each other).
- **Count table.** One sort and one ``bincount`` (for whole numbers in a short range,
  the ``bincount`` alone).

Why the loop takes one merge at a time: several low pairs may merge at once only when
no chi2 they change could come first, and a merge often lowers the chi2 of the pair
that merges next, so such batches stay small even with perfect foresight. A speculative
parallel scheme could exist (the merges' dependency graph is shallow); the compiled loop
is simpler. ``benchmarks/bench_chimerge.py`` keeps the figures.
"""

from __future__ import annotations

import heapq
import math
import struct
from collections.abc import Callable, Iterable
from fractions import Fraction
from typing import Any

import numpy as np

from berkeley import _kernels

# the compiled loop, where built (pip install, scripts/build_kernels.py) from
# today's C source; else None, and the Python path runs
kernel = _kernels.load("_chimerge_kernel")

KERBER_EXPECTED = Fraction(1, 10)  # Kerber's E_ij for a class empty in a pair
FLOOR_EXPECTED = Fraction(1, 2)  # the "floor" option's smallest E_ij
_EXACT_FLOAT = 2.0**53  # integers below this are exact in float64

Row = dict[int, int]  # {class index: count > 0}, the classes present in an interval
PairChi2 = Callable[[Row, int, Row, int], tuple[int, int]]

# --------------------------------------------------------------------------------------
# chi2 of one pair, exactly, as P / Q
# --------------------------------------------------------------------------------------
# A count row is a dict: early intervals hold few classes, and every formula below only
# walks the classes present.


def skip_chi2(a: Row, Ra: int, b: Row, Rb: int) -> tuple[int, int]:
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


def kerber_chi2(a: Row, Ra: int, b: Row, Rb: int, n_classes: int) -> tuple[int, int]:
    """Exact chi2 with Kerber's ``E_ij = 0.1`` for a class empty in the pair.

    Each such cell adds ``(0 - 0.1)^2 / 0.1 = 0.1``; there are two per empty class.
    """
    P, Q = skip_chi2(a, Ra, b, Rb)
    present = len(a) + sum(1 for j in b if j not in a)
    extra = 2 * KERBER_EXPECTED * (n_classes - present)
    return P * extra.denominator + extra.numerator * Q, Q * extra.denominator


def floor_chi2(a: Row, Ra: int, b: Row, Rb: int, n_classes: int) -> tuple[int, int]:
    """Exact chi2 with every expected count floored at 0.5 (slow: ``Fraction`` arithmetic)."""
    N = Ra + Rb
    total = Fraction(0)
    for j in range(n_classes):
        C = a.get(j, 0) + b.get(j, 0)
        for A, R in ((a.get(j, 0), Ra), (b.get(j, 0), Rb)):
            E = max(Fraction(R * C, N), FLOOR_EXPECTED)
            total += (A - E) ** 2 / E
    return total.numerator, total.denominator


def pair_function(empty: str, n_classes: int) -> PairChi2:
    """The exact chi2 of a pair under the ``empty`` convention, as ``f(a, Ra, b, Rb)``."""
    if empty == "skip":
        return skip_chi2
    if empty == "kerber":
        return lambda a, Ra, b, Rb: kerber_chi2(a, Ra, b, Rb, n_classes)
    return lambda a, Ra, b, Rb: floor_chi2(a, Ra, b, Rb, n_classes)


def as_row(counts: np.ndarray) -> Row:
    """A count vector as a :data:`Row`."""
    return {int(j): int(counts[j]) for j in np.flatnonzero(counts)}


def _skip_chi2_vectorised(
    A: np.ndarray, B: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`skip_chi2` of many pairs at once in int64: rows ``A[i]``, ``B[i]``.

    Handles pairs sharing at most one class (then ``T``'s fractional part is one
    fraction); returns ``(P, Q, done)``, and rows not ``done`` (more shared classes, or
    numbers too large for int64 and an exactly rounded float division) are left to
    :func:`skip_chi2`.
    """
    Ra, Rb = A.sum(axis=1), B.sum(axis=1)
    N = Ra + Rb
    both = (A > 0) & (B > 0)
    A_shared, B_shared = np.where(both, A, 0), np.where(both, B, 0)
    a_shared, b_shared = A_shared.sum(axis=1), B_shared.sum(axis=1)
    L = a_shared + b_shared  # the one shared class's C_j, or 0
    L[L == 0] = 1
    # T * L <= 2 Ra Rb L: then P and Q are below 2**53, exact as floats.
    done = (both.sum(axis=1) <= 1) & (2.0 * N * Ra * Rb * L < _EXACT_FLOAT)
    whole = (Rb - b_shared) * Ra + (Ra - a_shared) * Rb  # the classes in one row only
    fractional = (A_shared * A_shared).sum(axis=1) * Rb + (B_shared * B_shared).sum(axis=1) * Ra
    Q = L * Ra * Rb
    return N * (whole * L + fractional) - N * Q, Q, done


def pair_keys(A: np.ndarray, B: np.ndarray, empty: str) -> tuple[list[int], list[int]]:
    """Exact chi2 ``P[i] / Q[i]`` of the pairs of rows ``A[i]``, ``B[i]``."""
    P: list[int]
    Q: list[int]
    todo: Iterable[int]
    if empty == "skip":
        P_vec, Q_vec, done = _skip_chi2_vectorised(A, B)
        P, Q = P_vec.tolist(), Q_vec.tolist()
        todo = np.flatnonzero(~done).tolist()
    else:
        P, Q = [0] * len(A), [1] * len(A)
        todo = range(len(A))
    pair = pair_function(empty, A.shape[1])
    for i in todo:
        a, b = as_row(A[i]), as_row(B[i])
        P[i], Q[i] = pair(a, sum(a.values()), b, sum(b.values()))
    return P, Q


def adjacent_keys(counts: np.ndarray, empty: str) -> tuple[list[int], list[int]]:
    """Exact chi2 ``P[i] / Q[i]`` of every adjacent pair ``(i, i + 1)`` of ``counts``."""
    return pair_keys(counts[:-1], counts[1:], empty)


def adjacent_chi2(counts: np.ndarray, empty: str) -> np.ndarray:
    """chi2 of every adjacent pair of ``counts``, each the float nearest the exact value."""
    if len(counts) < 2:
        return np.empty(0)
    P, Q = adjacent_keys(counts, empty)
    return np.array([p / q for p, q in zip(P, Q, strict=True)])


# --------------------------------------------------------------------------------------
# the count table
# --------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------
# the zero-pair pass
# --------------------------------------------------------------------------------------


def merge_zero_pairs(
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
    try:
        is_zero = np.array(P, dtype=np.int64) == 0
    except OverflowError:  # a numerator past int64: compare the Python ints
        is_zero = np.array([p == 0 for p in P], dtype=bool)
    zero = np.flatnonzero(is_zero)[:budget]
    keep = np.ones(len(counts), dtype=bool)
    keep[zero + 1] = False
    starts = np.flatnonzero(keep)
    group_start = starts[np.cumsum(keep) - 1]  # first index of the group each row is in
    return starts, group_start[zero], zero + 1


# --------------------------------------------------------------------------------------
# the heap
# --------------------------------------------------------------------------------------

_DOUBLE = struct.Struct("<d")
_INT64 = struct.Struct("<q")


def float_bits(x: float) -> int:
    """The IEEE-754 bits of ``x`` as an int: for ``x >= 0`` they order like ``x``."""
    return _INT64.unpack(_DOUBLE.pack(x))[0]


class CollisionError(Exception):
    """Two different exact chi2 values rounded to one float: order them by fractions."""


class Merges:
    """What one run of the heap did: the merges, and the exact chi2 of the pairs left."""

    def __init__(self) -> None:
        self.left: list[int] = []  # interval kept (its start, an index into the counts)
        self.right: list[int] = []  # interval merged into it
        self.chi2: list[float] = []  # chi2 of the pair when merged
        self.remaining: list[tuple[int, int]] = []  # exact P, Q of the final pairs


def run_heap(
    counts: np.ndarray,
    P: list[int],
    Q: list[int],
    threshold: float,
    min_intervals: int,
    max_intervals: float,
    empty: str,
    exact_keys: bool = False,
) -> Merges:
    """Merge the lowest pair, one at a time, until no pair may; ``P / Q`` are the
    pairs' exact chi2. With ``exact_keys`` the heap orders ``Fraction`` keys (slow);
    by default float-bit keys, redone with fractions if two values share a float. The
    compiled loop, where built, does the same for ``empty="skip"`` when every number
    fits in 126 bits (nearly always), and gives the same merges."""
    if kernel is not None and empty == "skip" and not exact_keys:
        done = _run_kernel(counts, P, Q, threshold, min_intervals, max_intervals)
        if done is not None:
            return done
    args = (counts, P, Q, threshold, min_intervals, max_intervals, empty)
    if exact_keys:
        return _run(*args, _FractionKeys(len(counts)))
    try:
        return _run(*args, _FloatKeys(len(counts)))
    except CollisionError:  # two different chi2 rounded to one float: never seen in practice
        return _run(*args, _FractionKeys(len(counts)))


def _run_kernel(
    counts: np.ndarray,
    P: list[int],
    Q: list[int],
    threshold: float,
    min_intervals: int,
    max_intervals: float,
) -> Merges | None:
    """:func:`_run` in C (``berkeley/_chimerge_kernel.c``); None if it is not built or a
    number is too large."""
    tn, td = float(threshold).as_integer_ratio()
    if kernel is None or tn >= 2**63 or td >= 2**63:
        return None
    k = len(counts)
    try:
        P0, Q0 = np.array(P, dtype=np.int64), np.array(Q, dtype=np.int64)
    except OverflowError:
        return None
    left, right = np.empty(k - 1, dtype=np.int64), np.empty(k - 1, dtype=np.int64)
    merged, kept = np.empty((k - 1, 4), dtype=np.uint64), np.empty((k - 1, 4), dtype=np.uint64)
    limit = -1 if max_intervals >= k else int(max_intervals)
    table = np.ascontiguousarray(counts, dtype=np.int64)
    try:
        n_merges, n_left = kernel.run(
            table, P0, Q0, tn, td, min_intervals, limit, left, right, merged, kept
        )
    except OverflowError:  # a numerator or denominator past 2**126: Python ints instead
        return None
    done = Merges()
    done.left, done.right = left[:n_merges].tolist(), right[:n_merges].tolist()
    done.chi2 = _nearest_floats(merged[:n_merges])
    halves = kept[:n_left].tolist()
    done.remaining = [((a << 64) | b, (c << 64) | d) for a, b, c, d in halves]
    return done


def _nearest_floats(fractions: np.ndarray) -> list[float]:
    """The float nearest each ``p / q``, given as rows of 64-bit halves ``(p_hi, p_lo,
    q_hi, q_lo)``: in doubles where both are below 2**53 (then exact, and the division
    correctly rounded), else in Python ints."""
    p_hi, p_lo, q_hi, q_lo = fractions.T
    small = (p_hi == 0) & (q_hi == 0) & (p_lo < 2**53) & (q_lo < 2**53)
    out = p_lo.astype(np.float64) / np.maximum(q_lo, 1).astype(np.float64)
    for i in np.flatnonzero(~small).tolist():
        a, b, c, d = fractions[i].tolist()
        out[i] = ((a << 64) | b) / ((c << 64) | d)
    return out.tolist()


class _FloatKeys:
    """Heap items as ints: the bits of the float nearest the chi2, above the position."""

    def __init__(self, k: int) -> None:
        self.shift = max(k.bit_length(), 1)
        self.seen: dict[float, tuple[int, int]] = {}

    def key(self, p: int, q: int, i: int) -> int:
        x = p / q  # int / int is correctly rounded: equal fractions give equal floats
        other = self.seen.setdefault(x, (p, q))
        if other != (p, q) and other[0] * q != p * other[1]:
            raise CollisionError  # two different values, one float: floats cannot order them
        return (float_bits(x) << self.shift) | i

    def bulk(self, P: list[int], Q: list[int]) -> list[int]:
        x = [p / q for p, q in zip(P, Q, strict=True)]
        for value, p, q in zip(x, P, Q, strict=True):
            other = self.seen.setdefault(value, (p, q))
            if other != (p, q) and other[0] * q != p * other[1]:
                raise CollisionError
        shift = self.shift
        return [(b << shift) | i for i, b in enumerate(np.array(x).view(np.int64).tolist())]

    def position(self, item: int) -> int:
        return item & ((1 << self.shift) - 1)


class _FractionKeys:
    """Heap items as ``(Fraction, position)``: slow, and exact by construction."""

    def __init__(self, k: int) -> None:
        pass

    def key(self, p: int, q: int, i: int) -> tuple[Fraction, int]:
        return (Fraction(p, q), i)

    def bulk(self, P: list[int], Q: list[int]) -> list[tuple[Fraction, int]]:
        return [(Fraction(p, q), i) for i, (p, q) in enumerate(zip(P, Q, strict=True))]

    def position(self, item: tuple[Fraction, int]) -> int:
        return item[1]


def _run(
    counts: np.ndarray,
    P: list[int],
    Q: list[int],
    threshold: float,
    min_intervals: int,
    max_intervals: float,
    empty: str,
    keys: _FloatKeys | _FractionKeys,
) -> Merges:
    """The one-at-a-time loop. Pair ``i`` joins interval ``i`` and the next one alive.

    With no ``max_intervals`` a pair at or above the threshold can never merge, so it
    never enters the heap: the loop ends when the heap is empty.
    """
    k = len(counts)
    rows: list[Row] = [{} for _ in range(k)]
    r, c = np.nonzero(counts)
    for i, j, m in zip(r.tolist(), c.tolist(), counts[r, c].tolist(), strict=True):
        rows[i][j] = m
    R = counts.sum(axis=1).tolist()
    pair, key, position = pair_function(empty, counts.shape[1]), keys.key, keys.position
    tn, td = float(threshold).as_integer_ratio()  # chi2 = p / q is below it: p * td < tn * q
    unbounded = max_intervals >= k  # then merging stops at the threshold
    nxt, prv = list(range(1, k + 1)), list(range(-1, k - 1))
    nxt[-1] = -1
    pq = list(zip(P, Q, strict=True))  # of the pairs: the last interval has none
    item: list[Any] = keys.bulk(P, Q) + [None]
    heap = [item[i] for i in range(k - 1) if not unbounded or P[i] * td < tn * Q[i]]
    heapq.heapify(heap)
    pop, push = heapq.heappop, heapq.heappush
    done = Merges()
    left, right, chi2 = done.left, done.right, done.chi2
    n = k
    while heap and n > min_intervals:
        top = pop(heap)
        i = position(top)
        if top != item[i]:
            continue  # stale: the pair changed since this item was pushed
        p, q = pq[i]
        if n <= max_intervals and p * td >= tn * q:
            break
        j = nxt[i]
        a, b = rows[i], rows[j]
        if len(a) < len(b):
            a, b = b, a
        for cls, m in b.items():
            a[cls] = a.get(cls, 0) + m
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
            if not unbounded or p * td < tn * q:
                push(heap, item[s])
    i = 0
    while nxt[i] != -1:
        done.remaining.append(pq[i])
        i = nxt[i]
    return done


# --------------------------------------------------------------------------------------
# the whole run
# --------------------------------------------------------------------------------------


def _keys_after_merging(
    k: int, starts: np.ndarray, merged: np.ndarray, P: list[int], Q: list[int]
) -> tuple[list[int], list[int]]:
    """The exact chi2 of adjacent pairs once the ``k`` rows are merged into the intervals
    ``merged`` that begin at ``starts``: a pair of two unmerged rows keeps its ``P``, ``Q``."""
    sizes = np.diff(np.append(starts, k))
    if len(starts) < 2:
        return [], []
    kept = (sizes[:-1] == 1) & (sizes[1:] == 1)
    P_new = [P[i] for i in starts[:-1].tolist()]  # right where kept, overwritten elsewhere
    Q_new = [Q[i] for i in starts[:-1].tolist()]
    redo = np.flatnonzero(~kept)
    P_redo, Q_redo = pair_keys(merged[redo], merged[redo + 1], "skip")
    for g, p, q in zip(redo.tolist(), P_redo, Q_redo, strict=True):
        P_new[g], Q_new[g] = p, q
    return P_new, Q_new


def merge(
    counts: np.ndarray, threshold: float, min_intervals: int, max_intervals: float, empty: str
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray, np.ndarray]:
    """Run the merges; returns ``((left, right, chi2, n_intervals), starts, final chi2)``.

    ``left``, ``right`` index the rows of ``counts`` (the initial intervals); ``starts``
    are the first rows of the intervals left.
    """
    k = len(counts)
    if k == 1:
        nothing = np.empty(0, dtype=np.int64)
        return (nothing, nothing, np.empty(0), nothing), np.zeros(1, dtype=np.int64), np.empty(0)
    P, Q = adjacent_keys(counts, empty)
    starts = np.arange(k)
    zero_left = zero_right = np.empty(0, dtype=np.int64)
    if empty == "skip":  # only there is chi2 = 0 exactly the proportional pairs
        starts, zero_left, zero_right = merge_zero_pairs(counts, P, k - min_intervals)
        if len(zero_left):
            counts = np.add.reduceat(counts, starts, axis=0)
            P, Q = _keys_after_merging(k, starts, counts, P, Q)
    done = run_heap(counts, P, Q, threshold, min_intervals, max_intervals, empty)
    n_zero = len(zero_left)
    left_all = np.concatenate([zero_left, starts[np.asarray(done.left, dtype=np.int64)]])
    right_all = np.concatenate([zero_right, starts[np.asarray(done.right, dtype=np.int64)]])
    chi2_all = np.concatenate([np.zeros(n_zero), np.asarray(done.chi2, dtype=float)])
    n_after = k - 1 - np.arange(len(left_all))
    keep = np.ones(k, dtype=bool)
    keep[right_all] = False
    final_chi2 = np.array([p / q for p, q in done.remaining], dtype=float)
    history = (left_all, right_all, chi2_all, n_after)
    return history, np.flatnonzero(keep), final_chi2
