"""How fast ``berkeley.chimerge`` is, as ratios to peers measured in the same run.

Cases (10 classes, threshold chi2.ppf(0.95, 9) = 16.919, the paper's):

- ``integer``: a feature with 200 distinct integer values, n = 1e4, 1e5, 1e6;
- ``continuous``: a feature with n distinct values, n = 1e4, 1e5.

The label of an example is its value's decile blurred by Gaussian noise (sd 2 classes),
so the classes change gradually along the feature as the stimulus does along f3.

Peers, each timed in this run (best of a few runs; the machine may be shared, so the
load average is printed too):

- ``python loop``: the library with its compiled loop switched off, that is the
  one-at-a-time Python heap (the engine before the compiled loop, plus small changes);
- ``reference``: the plain reference ``berkeley/_chimerge_reference.py`` (exact
  ``Fraction`` chi2 cell by cell), also the judge of "same": every merge, in order, and
  every chi2 must equal the reference's for ``berkeley`` and the Python loop; for toad,
  the split points;
- ``toad``: ``toad.merge.ChiMerge(..., balance=False)`` where toad imports (its default
  ``balance=True`` multiplies chi2 by the pair size, which is not eq. (2)). toad is not a
  dependency: ``pip install toad pandas scikit-learn``.

Targets: <= 0.3 s at 1e5 continuous with the compiled loop (which ``pip install -e .``
builds where there is a C compiler), identical merges to the reference.

Why the library merges one pair at a time (``berkeley/_chimerge_engine.py``), from an
analysis of the continuous case at n = 1e5 (77k merges after the zero pass), not
repeated by this script: even with perfect foresight, batches of merges that no other
could precede average 3.1 merges, because a third of all merges take a pair whose chi2
the merge just before had lowered; the merges' dependency graph has 58 levels.

Run: ``python benchmarks/bench_chimerge.py [--quick]`` (``--quick``: n <= 1e5 and the
reference only at n = 1e4, where it takes seconds, not minutes).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.stats

from berkeley import _chimerge_engine as engine
from berkeley._chimerge_reference import reference_chimerge
from berkeley.chimerge import ChiMergeResult, chimerge
from berkeley.paper import SIGNIFICANCE

N_CLASSES = 10
THRESHOLD = float(scipy.stats.chi2.ppf(SIGNIFICANCE, N_CLASSES - 1))
REPEATS = 7  # berkeley; the slower peers run fewer times (see main)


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


def timed(function: Callable[[], Any], repeats: int) -> tuple[float, float, Any]:
    """The shortest wall time and the shortest CPU time of ``repeats`` runs (seconds),
    and the result. This process's CPU time suffers less from a shared machine."""
    wall = cpu = float("inf")
    result = None
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = function()
        wall = min(wall, time.perf_counter() - start)
        cpu = min(cpu, time.process_time() - start_cpu)
    return wall, cpu, result


def python_loop(values: np.ndarray, labels: np.ndarray) -> ChiMergeResult:
    """``chimerge`` with the compiled loop switched off."""
    saved, engine.kernel = engine.kernel, None
    try:
        return chimerge(values, labels, THRESHOLD)
    finally:
        engine.kernel = saved


def toad_splits() -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
    """toad's ChiMerge as ``f(values, labels) -> split points``, or None without toad."""
    try:
        from toad.merge import ChiMerge as ToadChiMerge
    except ImportError:
        return None
    return lambda x, y: np.asarray(ToadChiMerge(x, y, min_threshold=THRESHOLD, balance=False))


def same_as_reference(result: ChiMergeResult, expected: Any) -> bool:
    """Bounds, final chi2 and every merge (bounds and chi2, in order) equal."""
    merges = [(m.left_bound, m.right_bound, m.chi2) for m in result.merges]
    return (
        result.bounds.tolist() == expected.bounds
        and result.chi2.tolist() == [float(c) for c in expected.chi2]
        and merges == [(m.left_bound, m.right_bound, float(m.chi2)) for m in expected.merges]
    )


def main(quick: bool) -> None:
    cases = [("integer", 10**4), ("integer", 10**5), ("integer", 10**6)]
    cases += [("continuous", 10**4), ("continuous", 10**5)]
    if quick:
        cases = [c for c in cases if c[1] <= 10**5]
    toad = toad_splits()
    compiled = "compiled loop" if engine.kernel is not None else "no compiled loop (Python)"
    print(f"threshold {THRESHOLD:.3f}; berkeley: {compiled}; best of {REPEATS} for berkeley")
    print("times are wall clock; berkeley's CPU time in brackets; ratios are peer / berkeley")
    print(f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    head = f"{'case':<18}{'k':>7}{'merges':>8}{'berkeley (cpu)':>19}{'python loop (cpu)':>27}"
    head += f"{'reference':>20}{'toad':>18}  same (berkeley, python, toad)"
    print(head)
    for kind, n in cases:
        values, labels = make_feature(kind, n)
        ours_s, ours_cpu, result = timed(
            lambda v=values, y=labels: chimerge(v, y, THRESHOLD), REPEATS
        )
        python_s, python_cpu, python_result = timed(lambda v=values, y=labels: python_loop(v, y), 3)
        line = f"{kind + f' n={n:.0e}':<18}{len(result.merges.initial_bounds):>7}"
        line += f"{len(result.merges):>8}{ours_s * 1e3:>8.1f}ms ({ours_cpu * 1e3:>5.1f}ms)"
        line += f"{python_s * 1e3:>9.1f}ms ({python_cpu * 1e3:>6.1f}ms, {python_s / ours_s:>4.1f}x)"
        if quick and n > 10**4 and kind == "continuous":
            line += f"{'skipped':>20}"
            same = ["-", "-"]
            expected = None
        else:
            ref_s, _, expected = timed(
                lambda v=values, y=labels: reference_chimerge(v, y, THRESHOLD), 1
            )
            line += f"{ref_s:>9.2f}s ({ref_s / ours_s:>6.0f}x)"
            same = [str(same_as_reference(r, expected)) for r in (result, python_result)]
        if toad is None:
            line += f"{'not installed':>18}"
            same.append("-")
        else:
            slow = kind == "continuous" and n >= 10**5
            toad_s, _, splits = timed(lambda v=values, y=labels: toad(v, y), 1 if slow else 3)
            line += f"{toad_s * 1e3:>7.0f}ms ({toad_s / ours_s:>5.1f}x)"
            if expected is None:
                same.append("-")
            else:
                same.append(str(np.array_equal(splits, expected.bounds[1:])))
        print(f"{line}  {', '.join(same)}")
    print(f"load average at end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv[1:])
