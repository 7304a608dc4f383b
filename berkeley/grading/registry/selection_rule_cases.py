"""Exercise on the selection rule end to end: eq. (1)'s r and the variation together."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .spec import Case, Exercise, Hint, MalformedError, show


def _reference(
    r: dict[str, float], variation: dict[str, float], r_threshold: float, min_variation: float
) -> list[str]:
    """The library's rule (:func:`berkeley.selection.select_from_summary`), signed, on
    these r and variations: each variation given as the square root of a variance
    (exact), an unknown one (NaN) as an unknown scale."""
    from berkeley.selection import select_from_summary

    ids = list(r)
    unknown = {f: math.isnan(float(variation[f])) for f in ids}
    chosen = select_from_summary(
        {f: r[f] for f in ids},
        {f: 1.0 if unknown[f] else float(variation[f]) ** 2 for f in ids},
        scale={f: math.nan if unknown[f] else 1.0 for f in ids},
        r_threshold=r_threshold,
        min_variation=min_variation,
    )
    return chosen.selected


def _normalise(raw: Any, case: Case) -> list[str]:
    if isinstance(raw, str) or not isinstance(raw, (list, tuple)):
        raise MalformedError(f"returned {show(raw)}; expected a list of feature ids")
    if not all(isinstance(f, str) for f in raw):
        raise MalformedError(f"returned {show(raw)}; expected feature ids, strings like 'f3'")
    return list(raw)


def _table(width: int, height: int) -> tuple[dict[str, float], dict[str, float]]:
    """The paper's Table 3 (r) and Table 2 read as variations at an image of this size."""
    from berkeley import paper
    from berkeley.selection import paper_scales

    scales = paper_scales((width, height))
    variation = {f: math.sqrt(paper.TABLE2[f]) / scales[f] for f in paper.FEATURE_IDS}
    return dict(paper.TABLE3), variation


def _of(ids: tuple[str, ...], values: tuple[float, ...]) -> dict[str, float]:
    return dict(zip(ids, values, strict=True))


def _cases() -> list[Case]:
    small, tall = _table(32, 24), _table(64, 48)
    f = ("f1", "f2", "f3", "f4")
    return [
        Case((*small, 0.5, 0.05), "the paper's Tables 2-3 read at a 32 x 24 px image"),
        Case((*tall, 0.5, 0.05), "the paper's Tables 2-3 read at a 64 x 48 px image"),
        Case(
            (_of(f, (0.7, 0.6, -0.8, 0.1)), _of(f, (0.01, 0.3, 0.4, 0.2)), 0.5, 0.05),
            "a high r that barely moves, and a strong negative r",
        ),
        Case(
            (_of(f, (0.5, 0.49, 0.6, 0.6)), _of(f, (0.2, 0.2, 0.05, 0.049)), 0.5, 0.05),
            "exactly at the threshold and exactly at the minimum variation",
        ),
        Case(({"f1": 0.2, "f2": 0.3}, {"f1": 0.5, "f2": 0.5}, 0.5, 0.05), "nothing selected"),
        Case(
            (
                {"f1": math.nan, "f2": 0.9, "f3": 0.8},
                {"f1": 0.0, "f2": 0.1, "f3": math.nan},
                0.5,
                0.05,
            ),
            "an undefined r (a constant feature) and an unknown variation",
        ),  # fmt: skip
        *_random_cases(20011101, 10),
    ]


def _random_cases(seed: int, n_cases: int) -> list[Case]:
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(n_cases):
        k = int(rng.integers(3, 10))
        ids = [f"f{i + 1}" for i in range(k)]
        r = {f: round(float(rng.uniform(-1, 1)), 2) for f in ids}
        variation = {f: round(float(rng.uniform(0, 0.2)), 3) for f in ids}
        threshold = round(float(rng.uniform(0.1, 0.7)), 2)
        cases.append(Case((r, variation, threshold, 0.05), "random features"))
    return cases


def _hidden() -> list[Case]:
    f = ("f1", "f2", "f3")
    signs = (_of(f, (-0.6, 0.6, 0.3)), _of(f, (0.1, 0.1, 0.1)), 0.3, 0.05)
    bounds = (_of(f, (0.3, 0.3, 0.3)), _of(f, (0.05, 0.05, 0.0)), 0.3, 0.05)
    edges = [Case(signs, "|r| is not r", 2), Case(bounds, "every boundary", 2)]
    return edges + _random_cases(20011102, 8)


def _models(
    r: dict[str, float], variation: dict[str, float], t: float, m: float
) -> dict[str, list[list[str]]]:
    def moves(f: str) -> bool:
        return math.isnan(variation[f]) or variation[f] >= m

    def keep(test: Callable[[str], bool]) -> list[str]:
        return [f for f in r if test(f)]

    ok = {f: not math.isnan(r[f]) for f in r}

    def above(f: str) -> bool:
        return math.isnan(variation[f]) or variation[f] > m

    return {
        "absolute": [keep(lambda f: ok[f] and abs(r[f]) >= t and moves(f))],
        "strict": [keep(lambda f: ok[f] and r[f] > t and above(f))],
        "r only": [keep(lambda f: ok[f] and r[f] >= t)],
        "variation only": [keep(lambda f: moves(f))],
        "nan passes": [keep(lambda f: not r[f] < t and moves(f))],
        "by r": [sorted(keep(lambda f: ok[f] and r[f] >= t and moves(f)), key=lambda f: -r[f])],
    }  # fmt: skip


def _hint(name: str, message: str) -> Hint:
    def detect(case: Case, expected: Any, got: Any) -> bool:
        return got.answered and got.value != expected and got.value in _models(*case.args)[name]

    return Hint(name, message, detect)


HINTS = (
    _hint("absolute", "you compared |r| with the threshold. The paper's rule is signed: a "
          "feature that falls toward the touch (r < 0) is not selected."),
    _hint("strict", "you used > where the rule says >=: a feature exactly at the threshold, "
          "or exactly at the minimum variation, is selected."),
    _hint("r only", "you tested r alone. A feature must also move along a series: its "
          "variation must be at least min_variation (the paper's f2)."),
    _hint("variation only", "you tested the variation alone; r must pass the threshold too."),
    _hint("nan passes", "an undefined r (NaN, a constant feature) was selected: NaN is not "
          ">= any threshold, so test `r >= t`, not `not r < t`."),
    _hint("by r", "the ids are in the order of r; return them in the table's order."),
)  # fmt: skip


SELECTION_RULE = Exercise(
    id="selection_rule",
    title="The selection rule, end to end: r and variation",
    signature="select(r, variation, r_threshold, min_variation) -> list",
    params=("r", "variation", "r_threshold", "min_variation"),
    notebook="../notebooks/03_selection.ipynb",
    tolerance="the same ids, in the table's order",
    make_cases=_cases,
    reference=_reference,
    normalise=_normalise,
    agree=lambda expected, got: expected == got,
    hints=HINTS,
    make_hidden=_hidden,
    own=("berkeley.selection.select_from_summary", "berkeley.selection.select_features"),
    advice="keep, in the table's order, each feature whose r is at least r_threshold "
    "(signed; an undefined r never passes) and whose variation is at least min_variation "
    "(an unknown variation, NaN, does not reject).",
)
