"""Exercise on building the state from intervals (section 4.2): no ball in view, a state."""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from functools import cache
from typing import Any

import numpy as np

from berkeley.features import FEATURE_IDS

from .spec import (
    Case,
    Detect,
    Exercise,
    Hint,
    MalformedError,
    as_number,
    matches_model,
    random_cases,
    show,
)

F3 = FEATURE_IDS.index("f3")  # f3, the red area, in the feature vector f1..f9


@cache
def _world() -> Any:
    """The course world (a stored scenario: a new default world leaves the cases)."""
    from berkeley.scenario import COURSE

    return COURSE.world


def _reference(value: float, bounds: list[float]) -> int:
    from berkeley.states import _space_code, state_spaces

    space = state_spaces("f3", bounds, _world())["f3 (paper)"]
    code, _ = _space_code(space)
    features = [0.0] * len(FEATURE_IDS)
    features[F3] = float(value)
    return int(code(features))


def _normalise(raw: Any, case: Case) -> int:
    value = as_number(raw, "a state, an int")
    if value != int(value):
        raise MalformedError(f"returned {show(raw)}, not a whole number; expected an int state")
    return int(value)


def _paper_cases() -> list[Case]:
    """Table 4's bounds (from 0: the paper's frames included those without the ball)."""
    from berkeley import paper

    bounds = [float(b) for b in paper.TABLE4.bounds]
    values = (0.0, 2.5, 3.0, 10.0, 74.0, 300.0)
    return [Case((v, bounds), f"Table 4's bounds (from 0), f3 = {v:g}") for v in values]


def _cases() -> list[Case]:
    above = [4.0, 9.0, 25.0, 60.0]  # only frames with the ball: the smallest ball's area first
    cases = [
        Case((0.0, above), "no ball in view (f3 = 0), bounds from 4"),
        Case((2.0, above), "a ball smaller than any seen, bounds from 4"),
        Case((12.5, above), "between two bounds"),
        Case((4.0, above), "exactly the first bound"),
        Case((25.0, above), "exactly a bound"),
        Case((500.0, above), "above the last bound"),
        *_paper_cases(),
    ]
    return cases + _random_cases(20010625, 12)


def _random_cases(seed: int, n_cases: int) -> list[Case]:
    return random_cases(seed, n_cases, _random_case)


def _random_case(rng: np.random.Generator, k: int) -> Case:
    n = int(rng.integers(1, 12))
    drawn = np.cumsum(rng.uniform(0.5, 30, n)).round(1)
    if k % 3 == 0:
        drawn = np.concatenate([[0.0], drawn[:-1]])  # from 0: no ball shares interval 0
    bounds = [float(b) for b in np.unique(drawn)]
    pick = int(rng.integers(0, 3))
    value = (
        0.0
        if pick == 0
        else float(rng.choice(bounds))
        if pick == 1
        else round(float(rng.uniform(0, bounds[-1] * 1.2)), 2)
    )
    return Case((value, bounds), "random bounds")


def _hidden() -> list[Case]:
    """Edge cases (2 points each), then another seed."""
    edges = [
        Case((0.0, [7.0]), "one bound above 0, no ball", 2),
        Case((7.0, [7.0]), "one bound above 0, a ball", 2),
        Case((0.0, [0.0]), "one bound at 0", 2),
        Case((0.5, [0.25, 0.5, 0.75]), "fractional bounds, exactly a bound", 2),
        Case((1e9, [3.0, 5.0, 6.0]), "a huge area", 2),
    ]
    return edges + _random_cases(20010626, 8)


def _models(value: float, bounds: list[float]) -> dict[str, list[int]]:
    right = bisect_right(bounds, value) - 1
    own = [0.0, *bounds] if bounds[0] > 0 else list(bounds)
    return {
        "no own state": [max(right, 0), right],
        "always its own state": [bisect_right([0.0, *bounds], value) - 1],
        "closed at the top": [max(bisect_left(own, value) - 1, 0)],
        "counted from 1": [bisect_right(own, value)],
    }


def _detect(name: str) -> Detect:
    return matches_model(_models, name)  # states are whole numbers: exact


HINTS = (
    Hint(
        "closed at the top",
        "a value equal to a bound opens that bound's interval: interval i holds "
        "bounds[i] <= v < bounds[i + 1] (`bisect_right`, or `np.searchsorted(..., "
        "side='right')`, minus 1).",
        _detect("closed at the top"),
    ),
    Hint(
        "no own state",
        "when the bounds start above 0 (only frames with the ball were cut into "
        "intervals), a frame without the ball (f3 = 0) would fall into the smallest "
        "balls' interval: give it a state of its own, state 0, by putting a bound at 0 "
        "in front of the others.",
        _detect("no own state"),
    ),
    Hint(
        "always its own state",
        "the extra state is only for bounds that start above 0: when the first bound is "
        "already 0, interval 0 holds the frames without the ball, and the states are the "
        "interval indices as they are.",
        _detect("always its own state"),
    ),
    Hint(
        "counted from 1",
        "states are counted from 0: the first interval is state 0.",
        _detect("counted from 1"),
    ),
)

INTERVAL_STATE = Exercise(
    id="interval_state",
    title="The state from intervals, with no ball in view",
    signature="interval_state(value, bounds) -> int",
    params=("value", "bounds"),
    notebook="../notebooks/05_qlearning.ipynb",
    tolerance="exactly",
    make_cases=_cases,
    reference=_reference,
    normalise=_normalise,
    agree=lambda exp, got: exp == got,
    hints=HINTS,
    make_hidden=_hidden,
    own=(
        "berkeley.states.state_spaces",
        "berkeley.states._space_code",
        "berkeley.states._StateCode",
    ),
    advice="if bounds[0] > 0, put 0 in front of the bounds; then the state is the index i "
    "with bounds[i] <= value < bounds[i + 1] (0 for a value below the first bound).",
)
