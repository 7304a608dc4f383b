"""Run a learner's function on an exercise's cases and say, kindly, how it went.

Every call of the learner's function runs in a worker thread with a time limit, on fresh
copies of the case's inputs. The thread is a daemon, so a call that never returns cannot
keep the kernel from exiting; on CPython the check also raises an exception inside it
(``PyThreadState_SetAsyncExc``), which stops an endless pure-Python loop at its next
bytecode. A loop stuck inside one long C call cannot be stopped that way: it finishes in
the background while the notebook goes on.
"""

from __future__ import annotations

import ctypes
import dataclasses
import linecache
import sys
import threading
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .spec import Case, Exercise, Hint, MalformedError, Outcome, fresh

_GRADING_DIR = str(Path(__file__).resolve().parent)


class _TimeUp(BaseException):
    """Raised inside a worker thread that ran past its time limit.

    A ``BaseException``, so that the learner's ``except Exception`` does not swallow it.
    """


def _stop(thread: threading.Thread) -> None:
    """Ask CPython to raise :class:`_TimeUp` in ``thread`` at its next bytecode."""
    set_async_exc = getattr(getattr(ctypes, "pythonapi", None), "PyThreadState_SetAsyncExc", None)
    if set_async_exc is not None and thread.ident is not None:
        set_async_exc(ctypes.c_ulong(thread.ident), ctypes.py_object(_TimeUp))


def _where(exc: BaseException, func: Callable[..., Any]) -> str:
    """The line of the learner's own code that the exception came from, if any."""
    own = getattr(getattr(func, "__code__", None), "co_filename", None)
    frames = traceback.extract_tb(exc.__traceback__)
    mine = [f for f in frames if f.filename == own] or [
        f for f in frames if not f.filename.startswith(_GRADING_DIR)
    ]
    if not mine:
        return ""
    frame = mine[-1]
    line = frame.line or linecache.getline(frame.filename, frame.lineno).strip()
    return f"line {frame.lineno} of {frame.name}: {line}" if line else f"line {frame.lineno}"


def run_timed(target: Callable[[], Any], time_limit: float) -> tuple[str, Any]:
    """Run ``target()`` in a daemon thread, at most ``time_limit`` seconds.

    Returns ``("value", result)``, ``("error", exception)`` or ``("timeout", stopped)``
    where ``stopped`` says whether the runaway call was stopped.
    """
    box: dict[str, Any] = {}

    def work() -> None:
        try:
            box["value"] = target()
        except _TimeUp:
            box["stopped"] = True
        except BaseException as exc:  # the learner's code may raise anything at all
            box["error"] = exc

    thread = threading.Thread(target=work, name="berkeley-grading-call", daemon=True)
    thread.start()
    try:
        thread.join(time_limit)
    except KeyboardInterrupt:  # the learner interrupted the kernel: stop the call too
        _stop(thread)
        raise
    if thread.is_alive():
        _stop(thread)
        thread.join(0.5)
        return "timeout", not thread.is_alive()
    if "error" in box:
        return "error", box["error"]
    return "value", box.get("value")


def attempt(exercise: Exercise, func: Callable[..., Any], case: Case) -> Outcome:
    """What ``func`` does on ``case``: its normalised answer, its exception, or a timeout."""
    args = fresh(case.args)
    kind, result = run_timed(lambda: exercise.call(func, args), exercise.time_limit)
    if kind == "timeout":
        return Outcome(timed_out=True, where="" if result else "still running")
    if kind == "error":
        return Outcome(error=result, where=_where(result, func))
    try:
        return Outcome(value=exercise.normalise(result, case), raw=result)
    except MalformedError as exc:
        return Outcome(raw=result, malformed=str(exc))


@dataclass(frozen=True)
class Failure:
    """One failing case, with what was expected and what the learner's function did."""

    number: int  # 1-based
    case: Case
    expected: Any
    outcome: Outcome
    hint: Hint | None


@dataclass(frozen=True)
class Report:
    """The result of a check: passed or not, and the one failure to show."""

    exercise: Exercise
    n_cases: int
    failure: Failure | None

    @property
    def passed(self) -> bool:
        return self.failure is None

    @property
    def hint_id(self) -> str | None:
        """The id of the hint shown, if any (what tests look at)."""
        hint = self.failure.hint if self.failure else None
        return hint.id if hint else None

    def text(self) -> str:
        """The feedback a learner reads."""
        ex = self.exercise
        if self.failure is None:
            return f"✔ {ex.name}: all {self.n_cases} cases pass ({ex.tolerance}). Well done!"
        return _failure_text(ex, self.failure, self.n_cases)


def _failure_text(ex: Exercise, failure: Failure, n_cases: int) -> str:
    out = failure.outcome
    head = f"case {failure.number} of {n_cases}"
    if failure.case.label:
        head += f", {failure.case.label}"
    lines: list[str]
    if out.timed_out:
        stopped = (
            "it keeps running in the background (restart the kernel if the notebook slows)"
            if out.where
            else "the check stopped it"
        )
        lines = [
            f"✘ {ex.name} did not return within {ex.time_limit:g} s on {head}; {stopped}.",
            "  Is there a loop that never ends? Check that each loop moves towards its end.",
            f"  input:    {ex.show_input(failure.case)}",
        ]
    elif isinstance(out.error, NotImplementedError):
        lines = [
            f"✘ {ex.name} is not written yet: it raises NotImplementedError.",
            "  Replace the line `raise NotImplementedError(...)` with your code, run that "
            "cell, then run this check again.",
        ]
        return "\n".join(lines)
    elif out.error is not None:
        lines = [
            f"✘ {ex.name} raised an exception on {head}:",
            f"  {type(out.error).__name__}: {out.error}",
        ]
        if out.where:
            lines.append(f"  at {out.where}")
        lines += [
            f"  input:    {ex.show_input(failure.case)}",
            f"  expected: {ex.show_answer(failure.expected)}",
        ]
    elif out.malformed:
        lines = [
            f"✘ {ex.name} gave an answer of the wrong form on {head}:",
            f"  {out.malformed}.",
            f"  input:    {ex.show_input(failure.case)}",
            f"  expected: {ex.show_answer(failure.expected)}",
        ]
    else:
        lines = [
            f"✘ {ex.name} does not match the reference on {head}:",
            f"  input:    {ex.show_input(failure.case)}",
            f"  expected: {ex.show_answer(failure.expected)}",
            f"  got:      {ex.show_answer(out.value)}",
            f"  (tolerance: {ex.tolerance})",
        ]
    advice = failure.hint.message if failure.hint else ex.advice
    if advice and not out.timed_out:
        lines.append(f"  hint: {advice}")
    lines.append(
        f"  (to try this case yourself: `EXERCISES[{ex.id!r}].inputs({failure.number})` "
        "gives its arguments)"
    )
    return "\n".join(lines)


def _explains(hint: Hint, case: Case, expected: Any, outcome: Outcome) -> bool:
    try:
        return bool(hint.detect(case, expected, outcome))
    except Exception:  # a detector that cannot judge this outcome does not fire
        return False


def _diagnose(exercise: Exercise, failures: list[Failure]) -> Failure:
    """The failure to show, with the hint that explains most failures (at least half).

    A hint that fits one failure by coincidence among many it does not fit is not shown;
    among equally good hints the more specific (earlier) one wins.
    """
    best: tuple[int, Hint, Failure] | None = None
    for hint in exercise.hints:
        fits = [f for f in failures if _explains(hint, f.case, f.expected, f.outcome)]
        if 2 * len(fits) >= len(failures) and fits and (best is None or len(fits) > best[0]):
            best = (len(fits), hint, fits[0])
    if best is None:
        return failures[0]
    _, hint, failure = best
    return dataclasses.replace(failure, hint=hint)


def grade(exercise: Exercise, func: Callable[..., Any]) -> Report:
    """Run every case and report one failure, with a hint when one explains the failures.

    A timeout or an exception ends the run: the remaining cases are not tried.
    """
    failures: list[Failure] = []
    cases = exercise.cases
    for number, case in enumerate(cases, start=1):
        expected = exercise.reference(*fresh(case.args))
        outcome = attempt(exercise, func, case)
        if outcome.answered and exercise.agree(expected, outcome.value):
            continue
        failures.append(Failure(number, case, expected, outcome, None))
        if not outcome.answered and not outcome.malformed:
            break
    if not failures:
        return Report(exercise, len(cases), None)
    return Report(exercise, len(cases), _diagnose(exercise, failures))


def check(
    exercise_id: str,
    func: Callable[..., Any],
    *,
    verbose: bool = True,
) -> bool:
    """Check the learner's ``func`` for exercise ``exercise_id``; print a verdict.

    Parameters
    ----------
    exercise_id : str
        A key of :data:`berkeley.grading.EXERCISES`, e.g. ``"pearson_r"``.
    func : callable
        The learner's function, with the exercise's signature.
    verbose : bool
        Print the verdict (and, on failure, one failing case and a hint).

    Returns
    -------
    bool
        True when every case agrees with the library's reference within the tolerance.
    """
    from . import EXERCISES

    if not isinstance(exercise_id, str) or exercise_id not in EXERCISES:
        raise ValueError(f"exercise_id must be one of {sorted(EXERCISES)}, got {exercise_id!r}")
    if not callable(func):
        raise TypeError(f"func must be the function you wrote, got {func!r}")
    report = grade(EXERCISES[exercise_id], func)
    if verbose:
        print(report.text(), file=sys.stdout, flush=True)
    return report.passed
