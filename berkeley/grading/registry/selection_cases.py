"""Exercises on feature selection: Pearson's r, eq. (1), and the variation criterion."""

from __future__ import annotations

import math

import numpy as np

from .spec import Case, Detect, Exercise, Hint, as_number, close, matches_model, random_cases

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
    return random_cases(seed, n_cases, _random_pair)


def _random_pair(rng: np.random.Generator, k: int) -> Case:
    n = int(rng.integers(5, 80))
    x = rng.normal(rng.uniform(-5, 50), rng.uniform(0.5, 20), n)
    slope = rng.choice([-1.0, 1.0]) * rng.uniform(0.0, 3.0)
    y = slope * x + rng.normal(0, rng.uniform(1, 30), n) + rng.uniform(-100, 100)
    return Case((x, y) if k % 2 else (y, x), "random, correlated")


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


def _detect(name: str) -> Detect:
    return matches_model(_wrong_models, name, REL, ABS)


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


# --- the variation criterion: why f2 is rejected ----------------------------------------

V_REL, V_ABS = 1e-7, 1e-12


def _variation_reference(feature: np.ndarray, series: np.ndarray, scale: float) -> float:
    from berkeley.selection import within_series_variation

    column = np.asarray(feature, dtype=float)[:, None]
    return float(within_series_variation(column, series, [scale])[0])


def _steps(rng: np.random.Generator, lengths: list[int], drift: float, noise: float) -> np.ndarray:
    """Series of the given lengths: each its own level, a drift along it, some noise."""
    parts = [rng.uniform(-50, 50) + drift * np.arange(n) + rng.normal(0, noise, n) for n in lengths]
    return np.concatenate(parts)


def _ids(lengths: list[int]) -> np.ndarray:
    return np.repeat(np.arange(len(lengths)), lengths)


def _variation_cases() -> list[Case]:
    rng = np.random.default_rng(20010621)
    lengths = [7, 4, 9, 5]
    red_y = np.concatenate([12 + rng.normal(0, 0.3, n) for n in lengths])
    area = np.concatenate([60 * 1.3 ** np.arange(n) + rng.normal(0, 5, n) for n in lengths])
    cases = [
        Case(
            (np.array([1.0, 3, 10, 14, 12]), np.array([0, 0, 1, 1, 1]), 10.0),
            "two series by hand: sqrt((2 + 8) / 5) / 10",
        ),
        Case((red_y, _ids(lengths), 24.0), "a red y that barely moves (as f2), image height 24"),
        Case((area, _ids(lengths), float(area.mean())), "a red area that grows (as f3)"),
        Case(
            (np.repeat([3.0, 40, -7], [4, 6, 3]), _ids([4, 6, 3]), 32.0),
            "each series constant: no movement, however far apart the series",
        ),
        Case((np.array([2.0, 5, 4, 9, 1, 6]), np.zeros(6, dtype=int), 4.0), "one series"),
    ]
    return cases + _random_variations(20010622, 10)


def _random_variations(seed: int, n_cases: int) -> list[Case]:
    return random_cases(seed, n_cases, _random_variation)


def _random_variation(rng: np.random.Generator, _: int) -> Case:
    lengths = [int(n) for n in rng.integers(2, 15, int(rng.integers(2, 7)))]
    feature = _steps(rng, lengths, rng.uniform(-3, 3), rng.uniform(0.1, 5))
    scale = round(float(rng.uniform(0.5, 100)), 2)
    return Case((feature, _ids(lengths), scale), "random series")


def _variation_hidden() -> list[Case]:
    """Edge cases (2 points each), then another seed."""
    rng = np.random.default_rng(20010623)
    lengths = [5, 8, 3, 6]
    feature, ids = _steps(rng, lengths, 2.0, 1.0), _ids(lengths)
    order = rng.permutation(feature.size)
    long_lengths = [int(n) for n in rng.integers(10, 60, 80)]
    edges = [
        Case((feature[order], ids[order], 20.0), "the steps of the series interleaved", 2),
        Case((feature, np.array([17, 3, 42, 8])[ids], 20.0), "series ids 17, 3, 42, 8", 2),
        Case((np.array([5.0, 1, 2, 9, 4]), np.array([0, 1, 1, 2, 3]), 3.0), "one-step series", 2),
        Case((1e6 + feature, ids, 20.0), "far from zero", 2),
        Case((_steps(rng, long_lengths, 0.5, 2), _ids(long_lengths), 24.0), "80 series", 2),
    ]
    return edges + _random_variations(20010624, 6)


def _by_series(feature: np.ndarray, series: np.ndarray) -> list[np.ndarray]:
    return [feature[series == k] for k in np.unique(series)]


def _variation_models(
    feature: np.ndarray, series: np.ndarray, scale: float
) -> dict[str, list[float]]:
    f, n = np.asarray(feature, float), feature.size
    parts = _by_series(f, np.asarray(series))
    within = float(sum(np.sum((p - p.mean()) ** 2) for p in parts))
    sd = math.sqrt(within / n)
    return {
        "overall": [f.std() / scale, f.std(ddof=1) / scale],
        "variance": [within / n / scale, within / n / scale**2],
        "scale": [sd, sd * scale, sd / scale**2],
        "not pooled": [
            float(np.mean([p.std() for p in parts])) / scale,
            math.sqrt(float(np.mean([p.var() for p in parts]))) / scale,
        ],
        "ddof": [
            math.sqrt(within / (n - 1)) / scale if n > 1 else math.nan,
            math.sqrt(within / (n - len(parts))) / scale if n > len(parts) else math.nan,
        ],
    }


def _variation_detect(name: str) -> Detect:
    return matches_model(_variation_models, name, V_REL, V_ABS)


VARIATION_HINTS = (
    Hint(
        "overall",
        "that is the overall standard deviation, over every step of every series: it "
        "also counts how far the series lie from each other. Subtract from each step the "
        "mean of ITS OWN series.",
        _variation_detect("overall"),
    ),
    Hint(
        "variance",
        "that is a variance; the variation is a standard deviation: take the square root "
        "of the pooled sum of squares over n, then divide by the scale.",
        _variation_detect("variance"),
    ),
    Hint(
        "scale",
        "divide the pooled standard deviation by `scale`, once: the variation is a share "
        "of the image's extent (or of the mean area), so that it carries between cameras.",
        _variation_detect("scale"),
    ),
    Hint(
        "not pooled",
        "pool the series: add up the squared deviations of all series and divide by the "
        "number of ALL steps, n, before the square root. Averaging one standard deviation "
        "per series weighs a short series as much as a long one.",
        _variation_detect("not pooled"),
    ),
    Hint(
        "ddof",
        "divide the pooled sum of squares by n, the number of steps (as NumPy's default "
        "`ddof=0`), not by n - 1 or n minus the number of series.",
        _variation_detect("ddof"),
    ),
)

VARIATION = Exercise(
    id="variation",
    title="The variation criterion: why f2 is rejected",
    signature="variation(feature, series, scale) -> float",
    params=("feature", "series", "scale"),
    notebook="../notebooks/03_selection.ipynb",
    tolerance=f"within {V_REL:g} relative or {V_ABS:g} absolute",
    make_cases=_variation_cases,
    reference=_variation_reference,
    normalise=lambda raw, case: as_number(raw, "one number, the variation"),
    agree=lambda exp, got: close(exp, got, V_REL, V_ABS),
    hints=VARIATION_HINTS,
    make_hidden=_variation_hidden,
    own=("berkeley.selection.within_series_variation",),
    advice="for each series, the squared deviations of its steps from the series' own "
    "mean; add them up over all series, divide by n (all steps), take the square root, "
    "and divide by the scale.",
)
