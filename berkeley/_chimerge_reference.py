"""A slow, plain ChiMerge, eq. (2), to check the fast one against (private).

The tests, the exercise checks (``berkeley/grading/chimerge_cases.py``) and the benchmark
(``benchmarks/bench_chimerge.py``) share this one reference instead of writing their own.
It is written to be obviously right, not fast:

- every chi2 is a ``fractions.Fraction``, summed cell by cell straight from eq. (2);
- the merging rule is the paper's and Kerber's: merge the pair with the lowest chi2
  (the leftmost among equal ones) while it is below the threshold. A heap finds that
  pair (``heapq``, keys ``(chi2, position)``), and after a merge only the two pairs
  beside it are recomputed, since no other pair's counts changed.

It shares no code with :mod:`berkeley._chimerge_engine`. It is private: the exercises
ask learners to write this themselves.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from fractions import Fraction
from itertools import pairwise
from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    from numpy.typing import NDArray

KERBER_EXPECTED = Fraction(1, 10)  # Kerber's E_ij for a class empty in the pair
FLOOR_EXPECTED = Fraction(1, 2)  # the "floor" option's smallest E_ij


def chi2_exact(counts_a: Sequence[int], counts_b: Sequence[int], empty: str = "skip") -> Fraction:
    """Eq. (2) for two adjacent intervals, cell by cell, in exact fractions.

    ``empty`` is the treatment of a class empty in both (``E_ij = 0``): ``"skip"`` leaves
    its cells out, ``"kerber"`` uses ``E_ij = 0.1``, ``"floor"`` raises every ``E_ij``
    below 0.5 to 0.5.
    """
    Ra, Rb = sum(counts_a), sum(counts_b)
    N = Ra + Rb
    total = Fraction(0)
    for a_j, b_j in zip(counts_a, counts_b, strict=True):
        C_j = a_j + b_j
        for A, R in ((a_j, Ra), (b_j, Rb)):
            E = Fraction(R * C_j, N)
            if empty == "kerber" and E == 0:
                E = KERBER_EXPECTED
            if empty == "floor":
                E = max(E, FLOOR_EXPECTED)
            if E != 0:
                total += (A - E) ** 2 / E
    return total


def count_rows(
    values: Sequence[float] | NDArray[Any],
    labels: Sequence[Any] | NDArray[Any],
    classes: Sequence[Any] | None = None,
) -> tuple[list[float], list[list[int]], list[Any]]:
    """One interval per distinct value: ``(distinct values, counts per class, classes)``.

    ``classes`` gives the column order (by default the distinct labels, sorted).
    """
    values, labels = _as_list(values), _as_list(labels)
    classes = sorted(set(labels)) if classes is None else _as_list(classes)
    distinct = sorted(set(values))
    row_of = {v: i for i, v in enumerate(distinct)}
    counts = [[0] * len(classes) for _ in distinct]
    for v, y in zip(values, labels, strict=True):
        counts[row_of[v]][classes.index(y)] += 1
    return distinct, counts, classes


def _as_list(x: Sequence[Any] | NDArray[Any]) -> list[Any]:
    """A list of plain Python numbers (``tolist`` of a NumPy array, which is quicker)."""
    return x.tolist() if hasattr(x, "tolist") else list(x)


class ReferenceMerge(NamedTuple):
    """One merge: the interval starting at ``right_bound`` joins the one at ``left_bound``."""

    left_bound: float
    right_bound: float
    chi2: Fraction


class ReferenceResult(NamedTuple):
    """The intervals left (lower bounds, counts, exact chi2 of adjacent pairs) and the
    merges, in order."""

    bounds: list[float]
    counts: list[list[int]]
    chi2: list[Fraction]
    merges: list[ReferenceMerge]


def reference_chimerge(
    values: Sequence[float] | NDArray[Any],
    labels: Sequence[Any] | NDArray[Any],
    threshold: float,
    *,
    classes: Sequence[Any] | None = None,
    empty: str = "skip",
    min_intervals: int = 1,
    max_intervals: int | None = None,
) -> ReferenceResult:
    """ChiMerge, eq. (2), one merge at a time, every chi2 exact.

    Merge the lowest pair (leftmost among ties) while its chi2 is below ``threshold``,
    or while there are more than ``max_intervals`` intervals; stop at ``min_intervals``.
    """
    distinct, counts, _ = count_rows(values, labels, classes)
    alive = [True] * len(counts)
    nxt: list[int | None] = [*range(1, len(counts)), None]  # next interval still alive
    prv: list[int | None] = [None, *range(len(counts) - 1)]  # previous one
    version = [0] * len(counts)  # bumped when i's chi2 changes: older heap items are stale
    heap: list[tuple[Fraction, int, int]] = []

    def update(i: int | None) -> None:
        j = None if i is None else nxt[i]
        if i is None or j is None:
            return
        version[i] += 1
        heapq.heappush(heap, (chi2_exact(counts[i], counts[j], empty), i, version[i]))

    for i in range(len(counts) - 1):
        update(i)
    limit = Fraction(threshold)
    n, merges = len(counts), []
    while heap and n > min_intervals:
        c, i, v = heapq.heappop(heap)
        j = nxt[i]
        if not alive[i] or j is None or v != version[i]:
            continue  # stale
        too_many = max_intervals is not None and n > max_intervals
        if c >= limit and not too_many:
            break
        counts[i] = [x + y for x, y in zip(counts[i], counts[j], strict=True)]
        after = nxt[j]
        alive[j], nxt[i] = False, after
        if after is not None:
            prv[after] = i
        merges.append(ReferenceMerge(distinct[i], distinct[j], c))
        n -= 1
        update(prv[i])
        update(i)
    left = [i for i in range(len(counts)) if alive[i]]
    return ReferenceResult(
        bounds=[distinct[i] for i in left],
        counts=[counts[i] for i in left],
        chi2=[chi2_exact(counts[i], counts[j], empty) for i, j in pairwise(left)],
        merges=merges,
    )
