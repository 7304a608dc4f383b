"""What an exercise is: its cases, its reference answer, how to compare, what to hint.

An :class:`Exercise` is data, not code to read: the checks in :mod:`..runner` send its
cases to the learner's function in a child process (:mod:`..sandbox`), which answers
with plain data; the checking process computes the library's reference on the same
inputs, compares the two answers within the exercise's tolerance and, on a mismatch,
asks each :class:`Hint` whether it recognises the mistake.
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..sandbox.protocol import (  # noqa: F401 (Raised, fresh: for the exercise modules)
    DEFAULT_BUDGET,
    DEFAULT_TIME_LIMIT,
    Opaque,
    Outcome,
    Raised,
    fresh,
)

DEFAULT_MAX_SCORE = 10.0  # points an exercise is worth in ``berkeley grade``


class MalformedError(Exception):
    """The learner's answer has the wrong form; the message says what was expected."""


@dataclass(frozen=True)
class Case:
    """One input of an exercise: the positional arguments of the learner's function.

    ``points`` is the case's weight among its exercise's cases when a class is graded
    (``berkeley grade``): the cases share the exercise's :attr:`Exercise.max_score`.
    """

    args: tuple[Any, ...]
    label: str = ""  # what this case is about, e.g. "an empty class"
    points: float = 1.0


# detect(case, expected, outcome) -> True when the outcome shows this mistake
Detect = Callable[[Case, Any, Outcome], bool]


@dataclass(frozen=True)
class Hint:
    """A typical mistake: how to recognise it on a failing case, and what to say."""

    id: str
    message: str
    detect: Detect


def plain_call(func: Callable[..., Any], args: tuple[Any, ...]) -> Any:
    """Call ``func(*args)``: the way most exercises call the learner's function."""
    return func(*args)


def show(value: Any, room: int = 700) -> str:
    """A short, exact-enough text for a value: arrays and floats to 10 digits.

    Never raises and never takes long, whatever the learner's function returned: an
    integer too long to print is described by its size, a text or a sequence is cut
    after about ``room`` characters (the rest of it is never looked at), and what
    cannot be shown says so.
    """
    try:
        text = _show(value, room)
    except Exception:  # e.g. a structure nested too deep
        text = f"(a {type(value).__name__} that cannot be shown)"
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return text if len(text) <= room else text[:room] + " ..."


def _show(value: Any, room: int) -> str:
    if isinstance(value, np.ndarray):
        text = np.array2string(
            value,
            precision=10,
            floatmode="maxprec",
            threshold=30,
            edgeitems=4,
            separator=", ",
            max_line_width=10**6,
        )
        return f"array({text})".replace("\n", "")  # rows of a table on one line
    if type(value) is int and value.bit_length() > 2000:
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    if type(value) is str and len(value) > room:
        return repr(value[:room]) + " ..."
    if type(value) in (list, tuple):
        parts, used = [], 0
        for item in value:
            if used > room:
                parts.append(f"... ({len(value)} items)")
                break
            parts.append(show(item, room - used))
            used += len(parts[-1]) + 2
        inner = ", ".join(parts)
        if type(value) is list:
            return f"[{inner}]"
        return f"({inner},)" if len(value) == 1 else f"({inner})"
    if type(value) is dict:
        pairs = [f"{show(k, 100)}: {show(v, room)}" for k, v in list(value.items())[:20]]
        return "{" + ", ".join(pairs) + (", ..." if len(value) > 20 else "") + "}"
    return repr(value)


@dataclass(frozen=True)
class Exercise:
    """One exercise: a function to write, its cases and how to judge an answer.

    Attributes
    ----------
    id, title : str
        The registry key (what ``check`` is called with) and a title.
    signature : str
        The function the learner writes, as it must be spelled.
    params : tuple of str
        The names of its parameters, to show a case as a call.
    notebook : str
        The course notebook that teaches it (relative to ``exercises/``).
    tolerance : str
        How close an answer must be, stated once, in words.
    make_cases : callable
        ``() -> list[Case]``: the fixed cases, then the seeded random ones (the visible
        cases: a learner's check runs these).
    reference : callable
        ``(*args) -> expected``: the library's answer, normalised.
    normalise : callable
        ``(raw, case) -> answer`` in the form ``agree`` compares; raises :class:`MalformedError`.
    agree : callable
        ``(expected, answer) -> bool`` within the tolerance.
    hints : tuple of Hint
        Typical mistakes, most specific first.
    advice : str
        What to say when no hint recognises the mistake.
    call : callable
        ``(func, args) -> raw``: how the learner's function is called (fresh copies).
    describe : callable or None
        ``case -> str``: the input as text when a call with its values would be unreadable.
    show_answer : callable
        ``answer -> str``: an expected or given answer as text.
    time_limit : float
        Seconds one call may take.
    budget : float
        Seconds all the calls of one check may take together.
    make_hidden : callable or None
        ``() -> list[Case]``: more cases for grading a class (other seeds, edge cases);
        never shown in a notebook.
    own : tuple of str
        Dotted names of the library's answer to this exercise (e.g.
        ``"berkeley.selection.pearson_r"``): switched off while the learner's function
        runs. The functions of earlier exercises are not listed, and stay available.
    max_score : float
        What the exercise is worth when a class is graded; its visible and hidden cases
        share it in proportion to their ``points``.
    """

    id: str
    title: str
    signature: str
    params: tuple[str, ...]
    notebook: str
    tolerance: str
    make_cases: Callable[[], list[Case]]
    reference: Callable[..., Any]
    normalise: Callable[[Any, Case], Any]
    agree: Callable[[Any, Any], bool]
    hints: tuple[Hint, ...] = ()
    advice: str = ""
    call: Callable[[Callable[..., Any], tuple[Any, ...]], Any] = plain_call
    describe: Callable[[Case], str] | None = None
    show_answer: Callable[[Any], str] = show
    time_limit: float = DEFAULT_TIME_LIMIT
    budget: float = DEFAULT_BUDGET
    make_hidden: Callable[[], list[Case]] | None = None
    own: tuple[str, ...] = ()
    optional: bool = False
    max_score: float = DEFAULT_MAX_SCORE
    _cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def name(self) -> str:
        """The name of the function the learner writes."""
        return self.signature.split("(", 1)[0]

    @property
    def cases(self) -> list[Case]:
        """The cases, built once (the same seeds every time)."""
        if "cases" not in self._cache:
            self._cache["cases"] = list(self.make_cases())
        return self._cache["cases"]

    @property
    def hidden_cases(self) -> list[Case]:
        """The hidden cases (none when the exercise has no ``make_hidden``)."""
        if "hidden" not in self._cache:
            self._cache["hidden"] = list(self.make_hidden()) if self.make_hidden else []
        return self._cache["hidden"]

    def expected(self, number: int, *, hidden: bool = False) -> Any:
        """The reference's answer to case ``number`` (1-based), computed once per process."""
        key = (id(self._cache), hidden, number)
        if key not in _EXPECTED:
            case = (self.hidden_cases if hidden else self.cases)[number - 1]
            _EXPECTED[key] = (self._cache, self.reference(*fresh(case.args)))
        return _EXPECTED[key][1]

    def inputs(self, number: int) -> dict[str, Any]:
        """Fresh copies of case ``number``'s arguments (1-based, as feedback counts them)."""
        if not 1 <= number <= len(self.cases):
            raise ValueError(f"number must be in 1..{len(self.cases)}, got {number!r}")
        args = copy.deepcopy(self.cases[number - 1].args)
        return dict(zip(self.params, args, strict=True))

    def show_input(self, case: Case) -> str:
        """The case as the call the check made (or as a description)."""
        if self.describe is not None:
            return self.describe(case)
        shown = ", ".join(f"{p}={show(a)}" for p, a in zip(self.params, case.args, strict=False))
        return f"{self.name}({shown})"


# The reference's answers, by (id of the exercise's case cache, hidden, case number): they
# follow the cases, as ``dataclasses.replace`` does (it shares the cache unless given a
# new one). The cache is kept with each answer so that its id is never reused. A child
# process forgets them all (:func:`forget_expected`) before it runs any learner code.
_EXPECTED: dict[tuple[int, bool, int], tuple[dict[str, Any], Any]] = {}


def forget_expected() -> None:
    """Drop every cached reference answer (done in every forked child, at the fork)."""
    _EXPECTED.clear()


if hasattr(os, "register_at_fork"):  # the sandbox need not know of the registry
    os.register_at_fork(after_in_child=forget_expected)


# --- helpers shared by the exercise modules -------------------------------------------


def random_cases(
    seed: int,
    n: int,
    draw: Callable[[np.random.Generator, int], Case | None],
    *,
    until_n: bool = False,
) -> list[Case]:
    """Random cases of one shape from one generator seeded ``seed``.

    ``draw(rng, k)`` makes the case of the ``k``-th draw (0-based), or None for a draw
    that is no case. ``n`` draws are made, or with ``until_n`` as many as give ``n``
    cases (at most ``100 * n``: a drawer that rejects everything is a bug).
    """
    rng = np.random.default_rng(seed)
    cases: list[Case] = []
    for k in range(100 * n if until_n else n):
        if until_n and len(cases) == n:
            break
        case = draw(rng, k)
        if case is not None:
            cases.append(case)
    if until_n and len(cases) < n:
        raise RuntimeError(f"{draw.__name__} gave {len(cases)} cases in {100 * n} draws")
    return cases


def as_number(raw: Any, what: str = "a number") -> float:
    """``raw`` as a float (Python or NumPy scalars, 0-d arrays); else :class:`MalformedError`."""
    if isinstance(raw, (bool, np.bool_)):
        raise MalformedError(f"returned {raw!r}, a bool; expected {what}")
    if isinstance(raw, Opaque):
        raise MalformedError(f"returned {raw!r} (a {raw.type_name}); expected {what}")
    try:
        array = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise MalformedError(
            f"returned {show(raw)} ({type(raw).__name__}); expected {what}"
        ) from None
    if array.shape != ():
        raise MalformedError(f"returned {show(raw)} with shape {array.shape}; expected {what}")
    return float(array)


def as_vector(
    raw: Any, length: int | None = None, what: str = "a sequence of numbers"
) -> np.ndarray:
    """``raw`` (list, tuple or array) as a 1-D float array; else :class:`MalformedError`."""
    if raw is None or isinstance(raw, (str, bytes, dict, set, Opaque)):
        raise MalformedError(f"returned {show(raw)}; expected {what}")
    try:
        array = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise MalformedError(f"returned {show(raw)}; expected {what}") from None
    if array.ndim != 1:
        raise MalformedError(f"returned an array of shape {array.shape}; expected {what} (1-D)")
    if length is not None and array.size != length:
        raise MalformedError(f"returned {array.size} numbers, {show(raw)}; expected {length}")
    return array


def close(expected: float, got: float, rel: float, abs_: float) -> bool:
    """``math.isclose`` that also lets NaN equal NaN."""
    if math.isnan(expected) or math.isnan(got):
        return math.isnan(expected) and math.isnan(got)
    return math.isclose(got, expected, rel_tol=rel, abs_tol=abs_)


def matches_model(
    models: Callable[..., dict[str, list[Any]]],
    name: str,
    rel: float | None = None,
    abs_: float = 0.0,
) -> Detect:
    """A :class:`Hint`'s test: the learner answered one of mistake model ``name``'s
    values for the case's arguments (``models(*case.args)[name]``), within ``rel`` and
    ``abs_`` (:func:`close`), or exactly when ``rel`` is None."""

    def detect(case: Case, expected: Any, got: Outcome) -> bool:
        if not got.answered:
            return False
        wrong = models(*case.args)[name]
        if rel is None:
            return got.value in wrong
        return any(close(m, got.value, rel, abs_) for m in wrong)

    return detect


def all_close(expected: np.ndarray, got: np.ndarray, rel: float, abs_: float) -> bool:
    """Element-wise :func:`close` of two equally shaped arrays."""
    expected, got = np.asarray(expected, float), np.asarray(got, float)
    return expected.shape == got.shape and bool(
        np.allclose(got, expected, rtol=rel, atol=abs_, equal_nan=True)
    )
