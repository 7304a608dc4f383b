"""How fast, and how exact, ``berkeley.chimerge`` is, side by side with toad's ChiMerge.

Cases (10 classes, threshold chi2.ppf(0.95, 9) = 16.919, the paper's):

- ``integer``: a feature with 200 distinct integer values, n = 1e4, 1e5, 1e6;
- ``continuous``: a feature with n distinct values, n = 1e4, 1e5.

The label of an example is its value's decile blurred by Gaussian noise (sd 2 classes),
so the classes change gradually along the feature as the stimulus does along f3.

For each case it prints the best time of a few runs of ``berkeley.chimerge``, of
``toad.merge.ChiMerge(..., balance=False)`` (toad's default ``balance=True`` multiplies
chi2 by the pair size, which is not eq. (2)) when toad imports, else of a naive O(k^2)
float version, and whether each gives the same splits as an exact reference: a heap
of ``fractions.Fraction`` chi2 computed cell by cell from the definition, written here
independently of the library. Targets: <= 80 ms at 1e6 x 200 values, <= 0.3 s at 1e5
continuous, identical splits to the exact reference.

toad is not a dependency: ``pip install toad pandas scikit-learn`` to compare with it.

Run: ``python benchmarks/bench_chimerge.py [--quick]`` (``--quick``: n <= 1e5, no exact
reference beyond n = 1e4).
"""

from __future__ import annotations

import heapq
import sys
import time
from fractions import Fraction

import numpy as np
import scipy.stats

from berkeley.chimerge import chimerge

N_CLASSES = 10
THRESHOLD = float(scipy.stats.chi2.ppf(0.95, N_CLASSES - 1))
REPEATS = 5


def make_feature(kind: str, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``(values, labels)``: ``kind`` "integer" (200 values) or "continuous" (n values)."""
    rng = np.random.default_rng(seed)
    if kind == "integer":
        values = rng.integers(0, 200, n).astype(np.float64)
        decile = values / 20
    else:
        values = rng.permutation(n) * 0.01 + rng.random(n) * 0.001  # n distinct values
        decile = values / (n * 0.01) * 10
    labels = np.clip((decile + rng.normal(0, 2, n)).astype(int), 0, N_CLASSES - 1) + 1
    return values, labels


def exact_reference(values: np.ndarray, labels: np.ndarray, threshold: float) -> np.ndarray:
    """Split points of ChiMerge with exact Fraction chi2, leftmost-lowest pair first."""
    distinct, inverse = np.unique(values, return_inverse=True)
    classes = np.unique(labels, return_inverse=True)[1]
    table = np.zeros((len(distinct), classes.max() + 1), dtype=np.int64)
    np.add.at(table, (inverse, classes), 1)
    rows = [r.tolist() for r in table]

    def chi2(a: list[int], b: list[int]) -> Fraction:
        Ra, Rb = sum(a), sum(b)
        total = Fraction(0)
        for Aa, Ab in zip(a, b, strict=True):
            C = Aa + Ab
            if C:
                for A, R in ((Aa, Ra), (Ab, Rb)):
                    E = Fraction(R * C, Ra + Rb)
                    total += (A - E) ** 2 / E
        return total

    nxt = list(range(1, len(rows))) + [None]
    prv = [None, *range(len(rows) - 1)]
    alive = [True] * len(rows)
    current = [chi2(rows[i], rows[i + 1]) for i in range(len(rows) - 1)] + [None]
    heap = [(c, i) for i, c in enumerate(current[:-1])]
    heapq.heapify(heap)
    limit = Fraction(threshold)
    while heap:
        c, i = heapq.heappop(heap)
        if not alive[i] or nxt[i] is None or current[i] != c:
            continue
        if c >= limit:
            break
        j = nxt[i]
        rows[i] = [x + y for x, y in zip(rows[i], rows[j], strict=True)]
        alive[j], nxt[i] = False, nxt[j]
        if nxt[j] is not None:
            prv[nxt[j]] = i
        for s in (prv[i], i):
            if s is not None and nxt[s] is not None:
                current[s] = chi2(rows[s], rows[nxt[s]])
                heapq.heappush(heap, (current[s], s))
    return distinct[[i for i in range(1, len(rows)) if alive[i]]]


def naive_float(values: np.ndarray, labels: np.ndarray, threshold: float) -> np.ndarray:
    """Split points of a plain O(k^2) ChiMerge in floats (when toad is not installed)."""
    distinct, inverse = np.unique(values, return_inverse=True)
    classes = np.unique(labels, return_inverse=True)[1]
    table = np.zeros((len(distinct), classes.max() + 1))
    np.add.at(table, (inverse, classes), 1)
    bounds = list(distinct)
    while len(table) > 1:
        a, b = table[:-1], table[1:]
        R_a, R_b = a.sum(1, keepdims=True), b.sum(1, keepdims=True)
        C, N = a + b, R_a + R_b
        with np.errstate(divide="ignore", invalid="ignore"):
            terms = np.nan_to_num((a - R_a * C / N) ** 2 / (R_a * C / N)) + np.nan_to_num(
                (b - R_b * C / N) ** 2 / (R_b * C / N)
            )
        chi2 = terms.sum(1)
        i = int(np.argmin(chi2))
        if chi2[i] >= threshold:
            break
        table = np.vstack([table[:i], table[i : i + 2].sum(0, keepdims=True), table[i + 2 :]])
        del bounds[i + 1]
    return np.array(bounds[1:])


def best_time(function, repeats: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        out = function()
        best = min(best, time.perf_counter() - start)
    return best, out


def other_implementation():
    """``(name, function(values, labels) -> split points)``: toad, or the naive version."""
    try:
        from toad.merge import ChiMerge as ToadChiMerge
    except ImportError:
        return "naive O(k^2)", lambda x, y: naive_float(x, y, THRESHOLD)

    def run(x, y):
        return np.asarray(ToadChiMerge(x, y, min_threshold=THRESHOLD, balance=False))

    return "toad (balance=False)", run


def main(quick: bool) -> None:
    cases = [("integer", 10**4), ("integer", 10**5), ("integer", 10**6)]
    cases += [("continuous", 10**4), ("continuous", 10**5)]
    if quick:
        cases = [c for c in cases if c[1] <= 10**5]
    name, other = other_implementation()
    print(f"threshold {THRESHOLD:.3f}, best of {REPEATS} (others: of 1-3)")
    print(
        f"{'case':<22}{'k':>8}{'merges':>8}{'berkeley':>11}{name:>24}"
        f"{'same as exact':>15}{'other same':>12}"
    )
    for kind, n in cases:
        values, labels = make_feature(kind, n)
        ours_s, result = best_time(lambda v=values, y=labels: chimerge(v, y, THRESHOLD), REPEATS)
        slow = kind == "continuous" and n >= 10**5
        other_s, other_splits = best_time(lambda v=values, y=labels: other(v, y), 1 if slow else 3)
        if quick and n > 10**4 and kind == "continuous":
            same, other_same = "skipped", "skipped"
        else:
            exact = exact_reference(values, labels, THRESHOLD)
            same = str(np.array_equal(result.bounds[1:], exact))
            other_same = str(np.array_equal(other_splits, exact))
        label = f"{kind} n={n:.0e}"
        k = len(result.merges.initial_bounds)
        print(
            f"{label:<22}{k:>8}{len(result.merges):>8}{ours_s * 1e3:>9.1f}ms"
            f"{other_s * 1e3:>22.1f}ms{same:>15}{other_same:>12}"
        )


if __name__ == "__main__":
    main(quick="--quick" in sys.argv[1:])
