"""Exercise on Pearson's r, eq. (1): how a feature moves with the tactile stimulus."""

from __future__ import annotations

import numpy as np

from .spec import Case, Exercise, Hint, Outcome, as_number, close

REL, ABS = 1e-7, 1e-9


def _reference(x: np.ndarray, y: np.ndarray) -> float:
    from berkeley.selection import pearson_r

    return float(pearson_r(x, y))


def _series_case() -> Case:
    """A red area that grows as the robot nears the ball, against the stimulus."""
    s = 0.9 ** np.arange(7, -1, -1.0)
    area = np.array([120.0, 150, 140, 210, 260, 330, 480, 900])
    return Case((s, area), "stimulus and red area along one series")


def _cases() -> list[Case]:
    cases = [
        Case((np.array([1.0, 2, 3]), np.array([2.0, 4, 6])), "a perfect positive line"),
        Case((np.array([1.0, 2, 3, 4]), np.array([1.0, 3, 2, 4])), "a small example, r = 0.8"),
        Case((np.array([1.0, 2, 3, 4, 5]), np.array([5.0, 3, 4, 1, 2])), "a negative r"),
        Case((np.array([0.0, 1, 2, 3]), np.array([3.0, 2, 1, 0])), "a perfect negative line"),
        _series_case(),
    ]
    return cases + _random_pairs(20010603, 12)


def _random_pairs(seed: int, n_cases: int) -> list[Case]:
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(n_cases):
        n = int(rng.integers(5, 80))
        x = rng.normal(rng.uniform(-5, 50), rng.uniform(0.5, 20), n)
        slope = rng.choice([-1.0, 1.0]) * rng.uniform(0.0, 3.0)
        y = slope * x + rng.normal(0, rng.uniform(1, 30), n) + rng.uniform(-100, 100)
        cases.append(Case((x, y) if k % 2 else (y, x), "random, correlated"))
    return cases


def _hidden() -> list[Case]:
    """Edge cases (2 points each), then another seed."""
    rng = np.random.default_rng(20010613)
    long_x = rng.normal(0, 1, 2000)
    far = rng.normal(0, 1, 30)
    edges = [
        Case((np.array([1.0, 2.0]), np.array([3.0, 1.0])), "two points", 2),
        Case((long_x, 0.3 * long_x + rng.normal(0, 1, 2000)), "2,000 points", 2),
        Case((far + 1e6, 2 * far + rng.normal(0, 0.5, 30) - 1e6), "far from zero", 2),
        Case((np.arange(10.0), np.arange(10.0) ** 2), "a curve, not a line", 2),
    ]
    return edges + _random_pairs(20010614, 8)


def _cov(x: np.ndarray, y: np.ndarray, ddof: int) -> float:
    return float(np.sum((x - x.mean()) * (y - y.mean())) / (x.size - ddof))


def _wrong_models(x: np.ndarray, y: np.ndarray) -> dict[str, list[float]]:
    n = x.size
    r = float(np.corrcoef(x, y)[0, 1])
    sxy = float(np.sum((x - x.mean()) * (y - y.mean())))
    sxx, syy = float(np.sum((x - x.mean()) ** 2)), float(np.sum((y - y.mean()) ** 2))
    return {
        "covariance": [_cov(x, y, 0), _cov(x, y, 1), sxy],
        "abs": [abs(r)] if r < 0 else [],
        "squared": [r * r],
        "no square root": [sxy / (sxx * syy), _cov(x, y, 0) / (x.var() * y.var())],
        "not centred": [float(np.sum(x * y) / np.sqrt(np.sum(x * x) * np.sum(y * y)))],
        "mixed ddof": [r * n / (n - 1), r * (n - 1) / n],
    }


def _detect(name: str):
    def detect(case: Case, expected: float, got: Outcome) -> bool:
        models = _wrong_models(*case.args)[name]
        return got.answered and any(close(m, got.value, REL, ABS) for m in models)

    return detect


HINTS = (
    Hint(
        "abs",
        "you returned |r|. Keep the sign: eq. (1) is negative when the feature falls as "
        "the stimulus rises, and the paper selects on positive r.",
        _detect("abs"),
    ),
    Hint(
        "covariance",
        "that is the covariance, not the correlation: divide it by the product of the "
        "two standard deviations (the square root in eq. (1)'s denominator), so that r "
        "lies in [-1, 1] whatever the units.",
        _detect("covariance"),
    ),
    Hint("squared", "you returned r**2; eq. (1) is r itself, with its sign.", _detect("squared")),
    Hint(
        "no square root",
        "the denominator of eq. (1) is the SQUARE ROOT of the product of the two sums of squares.",
        _detect("no square root"),
    ),
    Hint(
        "not centred",
        "subtract the means first: eq. (1) uses f - mean(f) and s - mean(s).",
        _detect("not centred"),
    ),
    Hint(
        "mixed ddof",
        "numerator and denominator must use the same normalisation (both sums, or both "
        "divided by n, or both by n - 1) so that it cancels.",
        _detect("mixed ddof"),
    ),
)

PEARSON_R = Exercise(
    id="pearson_r",
    title="Pearson's r, eq. (1)",
    signature="pearson_r(x, y) -> float",
    params=("x", "y"),
    notebook="../notebooks/03_selection.ipynb",
    tolerance=f"within {REL:g} relative or {ABS:g} absolute",
    make_cases=_cases,
    reference=_reference,
    normalise=lambda raw, case: as_number(raw, "one number, r"),
    agree=lambda exp, got: close(exp, got, REL, ABS),
    hints=HINTS,
    make_hidden=_hidden,
    own=("berkeley.selection.pearson_r",),
    advice="eq. (1): the sum of (x - mean x)(y - mean y), divided by the square root of "
    "(sum of (x - mean x)**2) times (sum of (y - mean y)**2).",
)
