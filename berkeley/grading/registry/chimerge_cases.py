"""Exercises on ChiMerge (Kerber 1992): chi2 of two adjacent intervals, eq. (2), and merging.

The wrong models here (an exact ChiMerge with switches for the typical mistakes) serve
two ends: they recognise a learner's mistake, and they vet the random cases, which are
kept only when no two different pairs come within 1e-9 of a tie (so a correct float
implementation cannot pick another pair than the reference by rounding).
"""

from __future__ import annotations

import math
from fractions import Fraction
from importlib import resources
from typing import Any, Literal, overload

import numpy as np

from berkeley._chimerge_reference import chi2_exact, count_rows

from .spec import (
    Case,
    Exercise,
    Hint,
    Outcome,
    all_close,
    as_number,
    as_vector,
    close,
    random_cases,
)

REL, ABS = 1e-9, 1e-9

# --- chi2 of a pair, eq. (2) ----------------------------------------------------------


def _table4() -> tuple[np.ndarray, np.ndarray]:
    """The paper's Table 4: lower bounds and class counts of the 14 intervals."""
    text = resources.files("berkeley").joinpath("paper/table4_chimerge.csv").read_text()
    rows = [line.split(",") for line in text.strip().splitlines()[1:]]
    bounds = np.array([float(r[0]) for r in rows])
    counts = np.array([[int(c) for c in r[1:11]] for r in rows])
    return bounds, counts


def _pair_reference(counts_a: np.ndarray, counts_b: np.ndarray) -> float:
    from berkeley.chimerge import pair_chi2

    return float(pair_chi2(counts_a, counts_b))


def chi2_model(a: Any, b: Any, *, empty: str = "skip", expected: str = "exact") -> float:
    """Eq. (2) on two rows of counts, exactly, with switches for typical mistakes.

    ``empty="kerber"`` replaces a zero expected count by 0.1; ``"nan"`` divides by it.
    ``expected`` is ``"exact"``, ``"floor"`` or ``"round"`` (the learner's E_ij).
    """
    rows = [[int(v) for v in a], [int(v) for v in b]]
    R = [sum(row) for row in rows]
    C = [x + y for x, y in zip(*rows, strict=True)]
    N = sum(R)
    total = Fraction(0)
    for i in range(2):
        for j, c in enumerate(C):
            E = Fraction(R[i] * c, N)
            if expected == "floor":
                E = Fraction(math.floor(E))
            elif expected == "round":
                E = Fraction(round(E))
            if E == 0:
                if empty == "skip" or (c > 0 and expected != "exact"):
                    continue
                if empty == "nan":
                    return math.nan
                E = Fraction(1, 10)
            total += (rows[i][j] - E) ** 2 / E
    return float(total) if isinstance(total, Fraction) else total


def _row_terms(a: Any, b: Any) -> tuple[float, float]:
    """Eq. (2)'s sum over one interval only (i = 1, then i = 2), empty classes skipped."""
    A = np.array([a, b], dtype=float)
    keep = A.sum(axis=0) > 0
    E = np.outer(A.sum(axis=1), A.sum(axis=0)[keep]) / A.sum()
    terms = (A[:, keep] - E) ** 2 / E
    return float(terms[0].sum()), float(terms[1].sum())


def _has_empty_class(case: Case) -> bool:
    a, b = case.args
    return bool(np.any((np.asarray(a) + np.asarray(b)) == 0))


def _pair_cases() -> list[Case]:
    _, counts = _table4()
    cases = [
        Case((counts[0], counts[1]), "Table 4, intervals 1 and 2 (class 9 empty in both)"),
        Case((np.array([2, 0]), np.array([0, 2])), "two pure intervals"),
        Case((np.array([3, 1, 0]), np.array([3, 1, 0])), "the same distribution"),
        Case((np.array([5, 0, 2, 0]), np.array([1, 0, 4, 0])), "two empty classes"),
    ]
    cases += [
        Case((counts[i], counts[i + 1]), f"Table 4, intervals {i + 1} and {i + 2}")
        for i in range(1, len(counts) - 1)
    ]
    return cases + _random_counts(20010604, 12)


def _random_counts(seed: int, n: int) -> list[Case]:
    return random_cases(seed, n, _random_count)


def _random_count(rng: np.random.Generator, _: int) -> Case | None:
    k = int(rng.integers(2, 11))
    a, b = rng.integers(0, 15, k), rng.integers(0, 15, k)
    empty = rng.random(k) < 0.25
    a[empty], b[empty] = 0, 0
    return Case((a, b), "random counts") if a.sum() and b.sum() else None


def _pair_hidden() -> list[Case]:
    """Edge cases (2 points each), then another seed."""
    edges = [
        Case((np.array([5]), np.array([3])), "a single class", 2),
        Case((np.array([1000, 2000, 3]), np.array([1500, 10, 700])), "large counts", 2),
        Case((np.array([0, 0, 7, 0]), np.array([0, 4, 0, 0])), "mostly empty classes", 2),
        Case((np.array([1, 1]), np.array([1, 1])), "two equal intervals", 2),
    ]
    return edges + _random_counts(20010614, 10)


def _is_model(got: Outcome, case: Case, **switches: str) -> bool:
    return got.answered and close(chi2_model(*case.args, **switches), got.value, REL, ABS)


def _summed_empty(case: Case, exp: float, got: Outcome) -> bool:
    if not _has_empty_class(case):
        return False
    if got.error is not None and got.error.is_a(ZeroDivisionError, FloatingPointError):
        return True
    return (got.answered and not math.isfinite(got.value)) or _is_model(got, case, empty="kerber")


def _floored(case: Case, exp: float, got: Outcome) -> bool:
    return _is_model(got, case, expected="floor") or _is_model(got, case, expected="round")


PAIR_HINTS = (
    Hint(
        "summed over empty classes",
        "a class that is empty in BOTH intervals has E_ij = 0: leave it out of the sum "
        "(it contributes nothing; the paper's Table 4 is reproduced that way), instead "
        "of dividing by zero or replacing E_ij by 0.1.",
        _summed_empty,
    ),
    Hint(
        "floored expected counts",
        "E_ij = R_i * C_j / N is a fraction: do not floor or round it (no `//`).",
        _floored,
    ),
    Hint(
        "one interval only",
        "eq. (2) sums over BOTH intervals of the pair (i = 1, 2), and over every class j.",
        lambda case, exp, got: (
            got.answered and any(close(p, got.value, REL, ABS) for p in _row_terms(*case.args))
        ),
    ),
)

PAIR_CHI2 = Exercise(
    id="pair_chi2",
    title="chi2 of two adjacent intervals, eq. (2)",
    signature="pair_chi2(counts_a, counts_b) -> float",
    params=("counts_a", "counts_b"),
    notebook="../notebooks/04_chimerge.ipynb",
    tolerance=f"within {REL:g} relative or {ABS:g} absolute",
    make_cases=_pair_cases,
    reference=_pair_reference,
    normalise=lambda raw, case: as_number(raw, "one number, chi2"),
    agree=lambda exp, got: close(exp, got, REL, ABS),
    hints=PAIR_HINTS,
    make_hidden=_pair_hidden,
    own=(
        "berkeley.chimerge.pair_chi2",
        "berkeley._chimerge_engine.skip_chi2",
        "berkeley._chimerge_engine.floor_chi2",
        "berkeley._chimerge_engine._skip_chi2_vectorised",
        "berkeley._chimerge_reference.chi2_exact",
        "berkeley.grading.registry.chimerge_cases.chi2_model",
        "berkeley.grading.registry.chimerge_cases._row_terms",
    ),
    advice="eq. (2): for each interval i and class j, (A_ij - E_ij)**2 / E_ij with "
    "E_ij = R_i * C_j / N, where R_i, C_j and N count the examples of the pair only.",
)

# --- ChiMerge -------------------------------------------------------------------------


@overload
def chimerge_model(
    values: Any,
    labels: Any,
    threshold: float,
    *,
    at_equality: bool = ...,
    batch: str = ...,
    tie: str = ...,
    empty: str = ...,
    vet: Literal[False] = ...,
) -> list[list[float]]: ...
@overload
def chimerge_model(
    values: Any,
    labels: Any,
    threshold: float,
    *,
    at_equality: bool = ...,
    batch: str = ...,
    tie: str = ...,
    empty: str = ...,
    vet: bool,
) -> list[list[float]] | None: ...
def chimerge_model(
    values: Any,
    labels: Any,
    threshold: float,
    *,
    at_equality: bool = False,
    batch: str = "one",
    tie: str = "left",
    empty: str = "skip",
    vet: bool = False,
) -> list[list[float]] | None:
    """ChiMerge in exact arithmetic, with switches for typical mistakes.

    The count table and each chi2 come from the library's plain reference
    (``berkeley/_chimerge_reference.py``); only the mistaken merging rules are here.

    Returns the intervals as lists of their distinct values. ``batch`` is ``"one"``
    (merge the lowest pair, then recompute: right), ``"ties"`` (merge every pair tied at
    the lowest chi2 at once) or ``"sweep"`` (merge every pair below the threshold at
    once); tied or low pairs that share an interval merge into one. With ``vet`` it
    returns None when two different pairs come within 1e-9 of a tie at some step.
    """
    distinct, counts, _ = count_rows(np.asarray(values), np.asarray(labels))
    groups = [[v] for v in distinct]
    limit = Fraction(threshold)

    def below(x: Fraction) -> bool:
        return x <= limit if at_equality else x < limit

    while len(groups) > 1:
        chi = [chi2_exact(counts[i], counts[i + 1], empty) for i in range(len(groups) - 1)]
        low = [i for i, x in enumerate(chi) if below(x)]
        if not low:
            break
        best = min(chi[i] for i in low)
        if vet and _near_tie(chi, counts, best):
            return None
        tied = [i for i in low if chi[i] == best]
        if batch == "one":
            chosen = [tied[0] if tie == "left" else tied[-1]]
        else:  # remove all those boundaries at once (chains become one interval)
            chosen = low if batch == "sweep" else tied
        for i in reversed(chosen):
            groups[i : i + 2] = [groups[i] + groups[i + 1]]
            counts[i : i + 2] = [[x + y for x, y in zip(counts[i], counts[i + 1], strict=True)]]
    return groups


def _near_tie(chi: list[Fraction], counts: list[list[int]], best: Fraction) -> bool:
    """Two pairs with different count tables within 1e-9 of the lowest chi2.

    A tie is harmless when every pair in it is computed exactly in floating point
    (all E_ij and all terms dyadic), whatever the order of the sums.
    """
    near = [i for i, x in enumerate(chi) if math.isclose(x, best, rel_tol=1e-9, abs_tol=1e-12)]
    tables = {(tuple(counts[i]), tuple(counts[i + 1])) for i in near}
    return len(tables) > 1 and not all(_float_exact(a, b) for a, b in tables)


def _dyadic(x: Fraction) -> bool:
    d = x.denominator
    return d & (d - 1) == 0 and d <= 2**20 and abs(x.numerator) < 2**40


def _float_exact(a: tuple[int, ...], b: tuple[int, ...]) -> bool:
    """Whether eq. (2) on rows ``a``, ``b`` is exact in floats (every step dyadic)."""
    R, N = (sum(a), sum(b)), sum(a) + sum(b)
    for row, r in zip((a, b), R, strict=True):
        for A, c in zip(row, (x + y for x, y in zip(a, b, strict=True)), strict=True):
            E = Fraction(r * c, N)
            if c and not (_dyadic(E) and _dyadic((A - E) ** 2 / E)):
                return False
    return True


def _chimerge_reference(values: np.ndarray, labels: np.ndarray, threshold: float) -> np.ndarray:
    from berkeley.chimerge import chimerge

    return np.asarray(chimerge(values, labels, threshold).bounds, dtype=float)


def _examples(bounds: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Examples rebuilt from a count table: value bounds[i] with label j + 1, counts[i, j] times."""
    values, labels = [], []
    for value, row in zip(bounds, counts, strict=True):
        for j, n in enumerate(row):
            values += [float(value)] * int(n)
            labels += [j + 1] * int(n)
    return np.array(values), np.array(labels)


def _random_case(rng: np.random.Generator, _: int) -> Case | None:
    n_values, k = int(rng.integers(6, 30)), int(rng.integers(2, 5))
    distinct = np.sort(rng.choice(np.arange(0, 200), n_values, replace=False)) / 4
    trend = np.linspace(0, k - 1, n_values)
    rows = []
    for t in trend:
        p = np.exp(-((np.arange(k) - t) ** 2) / rng.uniform(0.5, 3))
        rows.append(rng.multinomial(int(rng.integers(1, 12)), p / p.sum()))
    values, labels = _examples(distinct, np.array(rows))
    order = rng.permutation(values.size)
    threshold = float(rng.choice([1.5, 2.706, 4.605, 6.251, 9.0]))
    case = Case((values[order], labels[order], threshold), "random examples")
    if chimerge_model(*case.args, vet=True) is None:
        return None
    return case


def _chimerge_cases() -> list[Case]:
    bounds, counts = _table4()
    table4 = _examples(bounds, counts)
    cases = [
        Case((*table4, 16.92), "the paper's Table 4 at 16.92: stays 14 intervals"),
        Case((*table4, 40.0), "the paper's Table 4 at 40"),
        Case(
            (np.array([1.0, 1, 2, 2, 3, 3]), np.array([1, 1, 2, 2, 1, 1]), 4.0),
            "both chi2 equal the threshold",
        ),
        # the first pair has chi2 0.5, then the merged one 0.889: both below 1.0
        Case(
            (np.array([1.0, 1, 2, 3]), np.array([1, 2, 1, 1]), 1.0),
            "two pairs below the threshold",
        ),
        # both pairs tie at chi2 = 2; merging the left one gives chi2 = 3 >= 2.5
        Case((np.array([1.0, 2, 3]), np.array([1, 2, 3]), 2.5), "two pairs tied"),
        Case(
            (np.array([1.0, 2, 3, 3, 3]), np.array([1, 2, 2, 3, 3]), 1.5),
            "a class empty in a pair",
        ),
    ]
    return cases + _random_cases(20010605, 20 - len(cases))


def _random_cases(seed: int, n: int) -> list[Case]:
    return random_cases(seed, n, _random_case, until_n=True)


def _chimerge_hidden() -> list[Case]:
    """Edge cases (2 points each), then another seed."""
    alternating = (np.array([1.0, 2, 3, 4]), np.array([1, 2, 1, 2]))
    edges = [
        Case((*alternating, 1e9), "a huge threshold: one interval", 2),
        Case((*alternating, 1e-3), "a tiny threshold: no merge", 2),
        Case((np.array([2.0, 2, 2]), np.array([1, 2, 1]), 4.0), "a single distinct value", 2),
        Case(
            (np.array([3.0, 1, 2, 3, 1, 2]), np.array([2, 1, 1, 2, 1, 1]), 2.0),
            "unsorted values",
            2,
        ),
    ]
    return edges + _random_cases(20010615, 8)


def _bounds_model(case: Case, **switches: Any) -> np.ndarray:
    return np.array([g[0] for g in chimerge_model(*case.args, **switches)])


def _matches(got: Outcome, model: np.ndarray) -> bool:
    return got.answered and all_close(model, got.value, REL, ABS)


def _upper(case: Case, exp: np.ndarray, got: Outcome) -> bool:
    groups = chimerge_model(*case.args)
    uppers = np.array([g[-1] for g in groups])
    nexts = np.append(exp[1:], max(case.args[0]))
    return _matches(got, uppers) or _matches(got, nexts)


CHIMERGE_HINTS = (
    Hint(
        "not distinct",
        "start with one interval per DISTINCT value (equal values always share an "
        "interval), and return each lower bound once.",
        lambda case, exp, got: got.answered and len(set(got.value.tolist())) < got.value.size,
    ),
    Hint(
        "upper bounds",
        "return the LOWER bound of each interval (its smallest value), not its upper "
        "bound or the next interval's start.",
        _upper,
    ),
    Hint(
        "cut points only",
        "the first lower bound is the smallest value itself: return one bound per "
        "interval, starting with min(values).",
        lambda case, exp, got: exp.size > 1 and _matches(got, exp[1:]),
    ),
    Hint(
        "not ascending",
        "return the lower bounds in ascending order.",
        lambda case, exp, got: got.answered and bool(np.any(np.diff(got.value) < 0)),
    ),
    Hint(
        "merged at equality",
        "merge only while the lowest chi2 is strictly BELOW the threshold; a pair whose "
        "chi2 equals it stays apart.",
        lambda case, exp, got: _matches(got, _bounds_model(case, at_equality=True)),
    ),
    Hint(
        "merged all tied pairs at once",
        "merge ONE pair per step, the lowest (the leftmost among ties), then recompute "
        "chi2 for its new neighbours: merging changes them.",
        lambda case, exp, got: _matches(got, _bounds_model(case, batch="ties")),
    ),
    Hint(
        "merged in one sweep",
        "merge ONE pair per step (the lowest chi2), then recompute; do not merge every "
        "pair below the threshold in one pass.",
        lambda case, exp, got: _matches(got, _bounds_model(case, batch="sweep")),
    ),
    Hint(
        "rightmost tie",
        "among pairs tied at the lowest chi2, merge the leftmost.",
        lambda case, exp, got: _matches(got, _bounds_model(case, tie="right")),
    ),
    Hint(
        "summed over empty classes",
        "in each pair, leave out the classes that are empty in both intervals (see the "
        "pair_chi2 exercise).",
        lambda case, exp, got: _matches(got, _bounds_model(case, empty="kerber")),
    ),
)


def _describe_chimerge(case: Case) -> str:
    values, labels, threshold = case.args
    distinct = np.unique(values)
    return (
        f"chimerge(values, labels, threshold={threshold!r}) with {values.size} examples, "
        f"{distinct.size} distinct values from {distinct.min():g} to {distinct.max():g}, "
        f"classes {sorted(set(labels.tolist()))}"
    )


CHIMERGE = Exercise(
    id="chimerge",
    title="ChiMerge, eq. (2)",
    signature="chimerge(values, labels, threshold) -> list",
    params=("values", "labels", "threshold"),
    notebook="../notebooks/04_chimerge.ipynb",
    tolerance="the same lower bounds, each within 1e-9",
    make_cases=_chimerge_cases,
    reference=_chimerge_reference,
    normalise=lambda raw, case: as_vector(raw, what="a list of lower bounds"),
    agree=lambda exp, got: all_close(exp, got, REL, ABS),
    hints=CHIMERGE_HINTS,
    make_hidden=_chimerge_hidden,
    own=(
        "berkeley.chimerge.chimerge",
        "berkeley._chimerge_engine.merge",
        "berkeley._chimerge_engine.run_heap",
        "berkeley._chimerge_engine._run",
        "berkeley._chimerge_engine._run_kernel",
        "berkeley._chimerge_reference.reference_chimerge",
        "berkeley.grading.registry.chimerge_cases.chimerge_model",
    ),
    advice="one interval per distinct value; while the lowest chi2 of adjacent pairs is "
    "below the threshold, merge that one pair (leftmost among ties) and recompute.",
    describe=_describe_chimerge,
    time_limit=5.0,
)
