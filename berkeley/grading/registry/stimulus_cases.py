"""Exercises on the discounted tactile stimulus and its ten classes (section 3.1, 4.1)."""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import numpy as np

from .spec import (
    Case,
    Exercise,
    Hint,
    MalformedError,
    Outcome,
    all_close,
    as_number,
    as_vector,
    random_cases,
)

COURSE = "../notebooks/03_selection.ipynb"
REL, ABS = 1e-9, 1e-12

# --- discounted_stimulus --------------------------------------------------------------


def _stimulus_reference(length: int, gamma: float = 0.9) -> np.ndarray:
    from berkeley.stimulus import discounted_stimulus

    return np.asarray(discounted_stimulus(length, gamma), dtype=float)


def _stimulus_cases() -> list[Case]:
    cases = [
        Case((1,), "a touch at the first step"),
        Case((4,), "the default gamma"),
        Case((5, 0.5), "gamma = 0.5"),
        Case((3, 1.0), "no discount"),
        Case((12, 0.9), "a longer series"),
    ]
    return cases + _random_series(20010601, 10)


def _random_series(seed: int, n: int) -> list[Case]:
    return random_cases(seed, n, _random_one)


def _random_one(rng: np.random.Generator, _: int) -> Case:
    length = int(rng.integers(2, 40))
    return Case((length, round(float(rng.uniform(0.5, 0.99)), 3)), "a random series")


def _stimulus_hidden() -> list[Case]:
    """Edge cases (2 points each) and another seed's series."""
    edges = [
        Case((2, 0.5), "two steps", 2),
        Case((1, 0.3), "one step, another gamma", 2),
        Case((60,), "a long series, the default gamma", 2),
        Case((7, 0.0), "gamma = 0: only the touch counts", 2),
    ]
    return edges + _random_series(20010611, 8)


def _stimulus_normalise(raw: Any, case: Case) -> np.ndarray:
    return as_vector(raw, what=f"{case.args[0]} numbers, one per step")


def _gamma(case: Case) -> float:
    return case.args[1] if len(case.args) > 1 else 0.9


def _is(got: Outcome, model: np.ndarray) -> bool:
    return got.answered and all_close(model, got.value, REL, ABS)


STIMULUS_HINTS = (
    Hint(
        "default gamma",
        "give gamma its default: `def discounted_stimulus(length, gamma=0.9)`.",
        lambda case, exp, got: (
            len(case.args) == 1
            and got.error is not None
            and got.error.is_a(TypeError)
            and "gamma" in got.error.message
        ),
    ),
    Hint(
        "reversed",
        "your discount runs the wrong way. Element i is the i-th step of the series, so "
        "the LAST element, the touching step, is 1.0, and the stimulus shrinks towards "
        "the start: the step t steps before the touch gets gamma**t.",
        lambda case, exp, got: exp.size > 1 and _is(got, exp[::-1]),
    ),
    Hint(
        "off by one",
        "off by one: the touching step itself is t = 0 and gets gamma**0 = 1.0; the step "
        "before it gets gamma**1.",
        lambda case, exp, got: _is(got, exp * _gamma(case)) or _is(got, exp / _gamma(case)),
    ),
    Hint(
        "length",
        "return exactly `length` numbers, one per step of the series (touch included).",
        lambda case, exp, got: got.answered and got.value.size != exp.size,
    ),
)

DISCOUNTED_STIMULUS = Exercise(
    id="discounted_stimulus",
    title="The discounted tactile stimulus",
    signature="discounted_stimulus(length: int, gamma: float = 0.9) -> np.ndarray",
    params=("length", "gamma"),
    notebook=COURSE,
    tolerance=f"each element within {REL:g} relative",
    make_cases=_stimulus_cases,
    reference=_stimulus_reference,
    normalise=_stimulus_normalise,
    agree=lambda exp, got: all_close(exp, got, REL, ABS),
    hints=STIMULUS_HINTS,
    make_hidden=_stimulus_hidden,
    own=("berkeley.stimulus.discounted_stimulus",),
    advice="step i of `length` steps is t = length - 1 - i steps before the touch; "
    "its stimulus is gamma**t.",
)

# --- stimulus_class -------------------------------------------------------------------


def _class_reference(s: float) -> int:
    from berkeley.stimulus import stimulus_class

    return int(stimulus_class(s))


def _exact_class(s: float) -> int:
    """The class from exact arithmetic: [0, 0.1) -> 1, ..., [0.9, 1.0] -> 10."""
    return min(math.floor(Fraction(s) * 10), 9) + 1


def _unambiguous(s: float) -> bool:
    """Whether the usual float formulas all agree with the exact class on ``s``."""
    exact = _exact_class(s)
    floats = (math.floor(s * 10), math.floor(s / 0.1), int(10 * s))
    return all(min(k, 9) + 1 == exact for k in floats)


def _class_cases() -> list[Case]:
    fixed = [0.0, 0.05, 0.5, 0.55, 0.95, 0.9, 1.0, 0.999, 0.25, 0.45, 0.65, 0.15]
    cases = [Case((s,), "the touching step" if s == 1.0 else "") for s in fixed]
    cases += [Case((0.9**t,), f"0.9**{t}") for t in (1, 2, 3, 5, 8, 13, 21, 34)]
    cases += _random_stimuli(20010602, 40 - len(cases))
    return [c for c in cases if _unambiguous(c.args[0])]


def _random_stimuli(seed: int, n: int) -> list[Case]:
    return random_cases(seed, n, _random_stimulus, until_n=True)


def _random_stimulus(rng: np.random.Generator, _: int) -> Case | None:
    s = float(rng.uniform(0.0, 1.0))
    return Case((s,), "a random stimulus") if _unambiguous(s) else None


def _class_hidden() -> list[Case]:
    """Class boundaries, tiny and near-1 stimuli (2 points each), then another seed."""
    edges = {
        **{s: "a class boundary" for s in (0.1, 0.2, 0.3, 0.7, 0.8)},
        1e-12: "a tiny stimulus",
        0.9999999999: "just below 1",
        0.0999999: "just below 0.1",
    }
    cases = [Case((s,), label, 2) for s, label in edges.items()]
    cases += [Case((0.9**t,), f"0.9**{t}", 2) for t in (4, 6, 9, 12, 30)]
    cases = [c for c in cases if _unambiguous(c.args[0])]
    return cases + _random_stimuli(20010612, 12)


def _class_normalise(raw: Any, case: Case) -> int:
    value = as_number(raw, "an int class in 1..10")
    if not value.is_integer():
        raise MalformedError(
            f"returned {raw!r}, not a whole number; expected an int class in 1..10"
        )
    return int(value)


def _rounded(s: float) -> set[int]:
    k = round(10 * s)
    return {k + 1, min(k + 1, 10)}


CLASS_HINTS = (
    Hint(
        "class 10 misses 1.0",
        "class 10 is the closed interval [0.9, 1.0]: it holds s = 1.0, the touching step "
        "(there is no class 11).",
        lambda case, exp, got: (
            case.args[0] == 1.0 and (got.error is not None or (got.answered and got.value == 11))
        ),
    ),
    Hint(
        "zero-based",
        "the classes count from 1 (class1 = [0, 0.1)) up to 10, not from 0.",
        lambda case, exp, got: got.answered and got.value == exp - 1,
    ),
    Hint(
        "rounded",
        "you rounded; the classes need flooring: class k holds [(k-1)/10, k/10), so 0.55 "
        "is in class 6, not 7.",
        lambda case, exp, got: got.answered and got.value in _rounded(case.args[0]),
    ),
)

STIMULUS_CLASS = Exercise(
    id="stimulus_class",
    title="The ten classes of the stimulus",
    signature="stimulus_class(s: float) -> int",
    params=("s",),
    notebook=COURSE,
    tolerance="the class must be exact",
    make_cases=_class_cases,
    reference=_class_reference,
    normalise=_class_normalise,
    agree=lambda exp, got: exp == got,
    hints=CLASS_HINTS,
    make_hidden=_class_hidden,
    own=(
        "berkeley.stimulus.stimulus_class",
        "berkeley.stimulus.stimulus_classes",
        "berkeley.grading.registry.stimulus_cases._exact_class",
    ),
    advice="class k holds the stimuli in [(k-1)/10, k/10); class 10 also holds 1.0.",
)
