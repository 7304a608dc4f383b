"""Run a learner's function on an exercise's cases and say, kindly, how it went.

The learner's function runs in a child process (:mod:`.sandbox`) with a time limit per
call and one for the whole check; its answers come back as plain data. Here, in the
checking process, each answer is normalised to the exercise's form (its shape, size and
type checked against the exercise's own constants, never the child's), compared with
the library's reference, and a failing case explained (:func:`judge`); the answer is
then dropped, and only its short text kept. A check passes only when the function was
found and every case ran and agreed. :func:`check` returns the :class:`Report`, which a
notebook shows as the verdict and a script reads as a bool.
"""

from __future__ import annotations

import dataclasses
import html
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .registry.spec import Case, Exercise, Hint, MalformedError, Outcome, show
from .sandbox import MEMORY_MB, FunctionLoader, Job, Limits, Sandbox

REFERENCE_ERROR = "ReferenceUnavailableError"


def limits_for(exercise: Exercise, **changes: Any) -> Limits:
    """The sandbox's limits for ``exercise`` (its time limit and budget), with ``changes``."""
    return Limits(call=exercise.time_limit, budget=exercise.budget, **changes)


def job_for(exercise: Exercise, load: Callable[[], Any], cases: list[Case] | None = None) -> Job:
    """The child's job for ``exercise``: ``load`` gives the function; ``cases`` default visible."""
    cases = exercise.cases if cases is None else cases
    blocked = exercise.own + _dotted(exercise.reference)
    return Job(load, exercise.call, tuple(c.args for c in cases), blocked, exercise.name)


def _dotted(func: Callable[..., Any]) -> tuple[str, ...]:
    """``module.qualname`` of a module-level function (the exercise's reference), if it is one."""
    qualname = getattr(func, "__qualname__", "")
    if "<" in qualname or not getattr(func, "__module__", None):
        return ()
    return (f"{func.__module__}.{qualname}",)


def settle(exercise: Exercise, case: Case, expected: Any, outcome: Outcome) -> tuple[Outcome, bool]:
    """Normalise the child's plain answer and compare it: (outcome with ``value``, agrees).

    Everything here runs on plain data; an answer the normaliser cannot read is
    malformed, and a comparison that cannot be made is a disagreement.
    """
    if outcome.error or outcome.malformed or outcome.stopped or outcome.skipped:
        return outcome, False
    try:
        value = exercise.normalise(outcome.plain, case)
    except MalformedError as exc:
        return dataclasses.replace(outcome, malformed=str(exc)), False
    except Exception:
        malformed = f"returned {show(outcome.plain)}, which the check cannot read"
        return dataclasses.replace(outcome, malformed=malformed), False
    outcome = dataclasses.replace(outcome, value=value)
    try:
        return outcome, bool(exercise.agree(expected, value))
    except Exception:
        return outcome, False


@dataclass(frozen=True)
class Failure:
    """One failing case, with what was expected and what the learner's function did.

    ``outcome`` holds no answer (``value`` and ``plain`` dropped once compared): ``got``
    is its text, ``fits`` the ids of the hints that recognised it.
    """

    number: int  # 1-based
    case: Case
    expected: Any
    outcome: Outcome
    hint: Hint | None
    fits: tuple[str, ...] = ()
    got: str = ""


NOT_FOUND = "the check found no function to call"
NOT_ANSWERED = "the check's process ended before it answered this case"


def judge(
    exercise: Exercise, number: int, case: Case, expected: Any, outcome: Outcome
) -> Failure | None:
    """None when the case agrees; else its :class:`Failure`, the answer dropped.

    The hints are asked now, while the answer is there, and its text is kept
    (:attr:`Failure.got`): what the feedback shows, never the answer itself.
    """
    outcome, agrees = settle(exercise, case, expected, outcome)
    if agrees:
        return None
    fits = tuple(h.id for h in exercise.hints if _explains(h, case, expected, outcome))
    got = ""
    if outcome.answered:
        try:
            got = exercise.show_answer(outcome.value)
        except Exception as exc:  # a display function that cannot show this answer
            got = f"(an answer that cannot be shown: {type(exc).__name__})"
    dropped = dataclasses.replace(outcome, value=None, plain=None)
    return Failure(number, case, expected, dropped, None, fits, got[:2000])


@dataclass(frozen=True, repr=False)
class Report:
    """The result of a check: passed or not, the one failure to show, what was printed.

    In a notebook the report shows itself as the verdict; ``bool(report)`` and
    ``report.passed`` say whether every case ran and agreed (``n_agreed == n_cases``,
    and no failure).
    """

    exercise: Exercise
    n_cases: int
    failure: Failure | None
    printed: str = ""  # the start of what the learner's code printed
    printed_bytes: int = 0  # how much of what it printed was kept
    printed_kept: int | None = None  # the most kept: at that size, more was printed
    n_agreed: int = 0  # cases that ran and agreed with the reference

    @property
    def passed(self) -> bool:
        return self.failure is None and self.n_cases > 0 and self.n_agreed == self.n_cases

    def __bool__(self) -> bool:
        return self.passed

    @property
    def hint_id(self) -> str | None:
        """The id of the hint shown, if any (what tests look at)."""
        hint = self.failure.hint if self.failure else None
        return hint.id if hint else None

    def text(self) -> str:
        """The feedback a learner reads (printable, whatever the learner's code did)."""
        ex = self.exercise
        if self.failure is None and not self.passed:  # never for the registry's exercises
            return f"✘ {ex.name}: no case was checked, so nothing passed."
        if self.failure is None:
            return f"✔ {ex.name}: all {self.n_cases} cases pass ({ex.tolerance}). Well done!"
        try:
            text = failure_text(ex, self.failure, self.n_cases)
        except Exception as exc:  # a display function that cannot show this answer
            text = f"✘ {ex.name} fails on case {self.failure.number} of {self.n_cases} ({exc!r})"
        printed = printed_text(self.printed, self.printed_bytes, kept=self.printed_kept)
        return clean_text(text + printed)

    def __repr__(self) -> str:
        return self.text()

    __str__ = __repr__

    def _repr_html_(self) -> str:
        return verdict_html(self.text(), self.passed)


def clean_text(text: str) -> str:
    """``text`` with what UTF-8 cannot encode (lone surrogates) escaped: never fatal."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def verdict_html(text: str, passed: bool) -> str:
    """A verdict as a coloured block: green when passed, red otherwise."""
    colour, background = ("#2e7d32", "#edf7ed") if passed else ("#c62828", "#fdecea")
    head, newline, rest = html.escape(text).partition("\n")
    return (
        f'<div style="border-left: 4px solid {colour}; background: {background}; '
        'color: #1b1b1b; padding: 0.5em 0.9em; margin: 0.2em 0;">'
        '<pre style="margin: 0; white-space: pre-wrap; word-break: normal; '
        'overflow-wrap: anywhere; background: transparent; color: inherit;">'
        f"<b>{head}</b>{newline}{rest}</pre></div>"
    )


def printed_text(printed: str, size: int, room: int = 600, kept: int | None = None) -> str:
    """What the learner's code printed, cut short, as lines for the feedback.

    ``size`` is how many bytes reached the output file; when that is ``kept`` (the most
    the child keeps) or more, the rest was dropped unseen, and the text says "more".
    """
    if not size:
        return ""
    shown = printed[:room].rstrip("\n")
    lines = "\n".join("    " + line for line in shown.splitlines()[:12])
    if kept is not None and size >= kept:
        cut = f" (the first {len(shown)} bytes of at least {_bytes(kept)}; the rest was dropped)"
    else:
        cut = f" (the first {len(shown)} of {size} bytes)" if size > len(shown) else ""
    return f"\n  it printed{cut}:\n{lines}"


def _bytes(n: int) -> str:
    return f"{n >> 20} MB" if n >= 1 << 20 else f"{n >> 10} KB" if n >= 1 << 10 else f"{n} bytes"


def _head(failure: Failure, n_cases: int, hidden: bool = False) -> str:
    head = f"{'hidden ' if hidden else ''}case {failure.number} of {n_cases}"
    return f"{head}, {failure.case.label}" if failure.case.label else head


def failure_text(ex: Exercise, failure: Failure, n_cases: int, *, hidden: bool = False) -> str:
    """The feedback for one failing case (``hidden``: without its input and answers)."""
    out, head = failure.outcome, _head(failure, n_cases, hidden)
    shown = [] if hidden else [f"  input:    {ex.show_input(failure.case)}"]
    expected = [] if hidden else [f"  expected: {ex.show_answer(failure.expected)}"]
    advice = failure.hint.message if failure.hint else ex.advice
    if out.skipped:
        return f"✘ {ex.name} was not tried on {head}: {out.skipped}."
    if out.timed_out and out.over_budget:
        lines = [
            f"✘ {ex.name} ran past the check's time budget, {ex.budget:g} s for all its "
            f"calls, on {head}.",
            "  A correct answer must also come in time: is there work you repeat, or a "
            "loop over every element that NumPy could do at once?",
        ]
        return "\n".join(lines)
    if out.timed_out:
        lines = [
            f"✘ {ex.name} did not return within {ex.time_limit:g} s on {head}; the check "
            "stopped it.",
            "  Is there a loop that never ends? Check that each loop moves towards its end.",
            *shown,
        ]
        return "\n".join(lines)
    if out.ended:
        lines = [
            f"✘ {ex.name} {out.ended}, on {head}.",
            "  (It ran in a separate process: your notebook is fine.)",
            *shown,
        ]
        return "\n".join(lines)
    if out.error is not None and out.error.is_a(NotImplementedError):
        return "\n".join(
            [
                f"✘ {ex.name} is not written yet: it raises NotImplementedError.",
                "  Replace the line `raise NotImplementedError(...)` with your code, run that "
                "cell, then run this check again.",
            ]
        )
    if out.error is not None and out.error.name == REFERENCE_ERROR:
        return "\n".join(
            [f"✘ {ex.name} calls the library's own answer on {head}:", f"  {out.error.message}"]
        )
    if out.error is not None and out.error.is_a(MemoryError):
        lines = [
            f"✘ {ex.name} used more than {MEMORY_MB} MB of memory on {head} (MemoryError).",
            *shown,
        ]
    elif out.error is not None:
        lines = [
            f"✘ {ex.name} raised an exception on {head}:",
            f"  {out.error.name}: {out.error.message}",
        ]
        if out.error.where:
            lines.append(f"  at {out.error.where}")
        lines += shown + expected
    elif out.malformed:
        lines = [
            f"✘ {ex.name} gave an answer of the wrong form on {head}:",
            f"  {out.malformed}.",
            *shown,
            *expected,
        ]
    else:
        lines = [f"✘ {ex.name} does not match the reference on {head}:", *shown, *expected]
        if not hidden:
            lines.append(f"  got:      {failure.got}")
        lines.append(f"  (tolerance: {ex.tolerance})")
    if advice:
        lines.append(f"  hint: {advice}")
    if not hidden:
        lines.append(
            f"  (to try this case yourself: `EXERCISES[{ex.id!r}].inputs({failure.number})` "
            "gives its arguments)"
        )
    return "\n".join(lines)


def _explains(hint: Hint, case: Case, expected: Any, outcome: Outcome) -> bool:
    try:  # a mistake model may divide by a case's zero (gamma = 0): no warning for that
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return bool(hint.detect(case, expected, outcome))
    except Exception:  # a detector that cannot judge this outcome does not fire
        return False


def diagnose(exercise: Exercise, failures: list[Failure]) -> Failure:
    """The failure to show, with the hint that explains most failures (at least half).

    A hint that fits one failure by coincidence among many it does not fit is not shown;
    among equally good hints the more specific (earlier) one wins. What fits each
    failure was decided by :func:`judge`, while its answer was there.
    """
    best: tuple[int, Hint, Failure] | None = None
    for hint in exercise.hints:
        fits = [f for f in failures if hint.id in f.fits]
        if 2 * len(fits) >= len(failures) and fits and (best is None or len(fits) > best[0]):
            best = (len(fits), hint, fits[0])
    if best is None:
        return failures[0]
    _, hint, failure = best
    return dataclasses.replace(failure, hint=hint)


def grade(exercise: Exercise, func: Callable[..., Any]) -> Report:
    """Run every visible case in a child process; report one failure, with a hint.

    An exception, a timeout or an ended process ends the run: the remaining cases are
    not tried. Wrong answers do not: the hint is chosen from all of them. The report
    passes only when the function was found and every case ran and agreed.
    """
    failures: list[Failure] = []
    cases, agreed, answered = exercise.cases, 0, set()
    if not cases:
        return Report(exercise, 0, None)
    sandbox = Sandbox(job_for(exercise, FunctionLoader(func)), limits_for(exercise))
    runs = sandbox.outcomes()
    try:
        for index, outcome in runs:
            if index in answered or not 0 <= index < len(cases):
                raise RuntimeError("the sandbox answered a case twice")  # never: our own code
            answered.add(index)
            number = index + 1
            failure = judge(exercise, number, cases[index], exercise.expected(number), outcome)
            if failure is None:
                agreed += 1
                continue
            failures.append(failure)
            if not outcome.answered and not outcome.malformed:
                break
    finally:
        runs.close()  # kills the child, if it is still running
    if sandbox.load_failure is not None:  # the child did not even start its work
        failures = [Failure(1, cases[0], exercise.expected(1), sandbox.load_failure, None)]
    elif not sandbox.found:
        failures = [Failure(1, cases[0], exercise.expected(1), Outcome(skipped=NOT_FOUND), None)]
    elif not failures and agreed < len(cases):
        number = min(set(range(len(cases))) - answered) + 1
        outcome = Outcome(skipped=NOT_ANSWERED)
        failures = [Failure(number, cases[number - 1], exercise.expected(number), outcome, None)]
    failure = diagnose(exercise, failures) if failures else None
    kept = sandbox.limits.kept_bytes
    printed = sandbox.printed, sandbox.printed_bytes
    return Report(exercise, len(cases), failure, *printed, kept, agreed)


def check(exercise_id: str, func: Callable[..., Any]) -> Report:
    """Check the learner's ``func`` for exercise ``exercise_id``.

    Parameters
    ----------
    exercise_id : str
        A key of :data:`berkeley.grading.EXERCISES`, e.g. ``"pearson_r"``.
    func : callable
        The learner's function, with the exercise's signature.

    Returns
    -------
    Report
        Shown in a notebook as the verdict (and, on failure, one failing case and a
        hint); ``bool(report)`` is True when every case agrees with the library's
        reference within the tolerance.
    """
    from .registry import EXERCISES

    if not isinstance(exercise_id, str) or exercise_id not in EXERCISES:
        raise ValueError(f"exercise_id must be one of {sorted(EXERCISES)}, got {exercise_id!r}")
    if not callable(func):
        raise TypeError(f"func must be the function you wrote, got {func!r}")
    return grade(EXERCISES[exercise_id], func)
