"""Grade a whole class: each student's exercise notebooks, visible and hidden cases.

``berkeley grade SUBMISSION...`` takes one folder per student, named after the student,
holding any of the exercise notebooks under their names in ``exercises/`` (e.g.
``03_pearson_r.ipynb``). For each student and exercise:

1. the notebook's code cells run in a fresh child process with the limits of
   :mod:`.sandbox` (its check cells, ``check(...)``, are left out; so are IPython's
   ``%`` and ``!`` lines), with the library's own answer to that exercise switched off;
2. the exercise's function is found by name and called on the visible cases (those a
   student's check runs) and the hidden ones (other seeds and edge cases, defined in
   the package, never written into a notebook), in the same child, which is started
   again (running the notebook again) after a call that timed out or ended it;
3. each case that agrees with the reference earns its points.

The result is one :class:`Grade` per student and exercise, with a status (one of
:data:`STATUSES`), written as a CSV (:func:`~.outputs.write_csv`), a feedback page per student
(:func:`~.outputs.write_feedback`) and, for Gradescope, its ``results.json``
(:func:`~.outputs.write_gradescope`).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import multiprocessing
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..registry import EXERCISES
from ..registry.spec import Case, Exercise, Outcome
from ..runner import (
    REFERENCE_ERROR,
    Failure,
    diagnose,
    failure_text,
    job_for,
    limits_for,
    printed_text,
    settle,
)
from ..sandbox import START_METHOD, Sandbox, describe_exit
from .submissions import NotebookLoader, notebook_name

STATUSES = ("passed", "failed", "error", "timeout", "missing")
NOTEBOOK_TIMEOUT = 60.0  # seconds a notebook's own code may run


def _exercises() -> dict[str, Exercise]:
    return EXERCISES


@dataclass(frozen=True)
class CaseResult:
    """One case of a graded exercise: which, whether it passed, what the function did."""

    number: int  # 1-based, among the visible or among the hidden cases
    hidden: bool
    case: Case
    expected: Any
    outcome: Outcome
    passed: bool

    @property
    def points(self) -> float:
        return self.case.points if self.passed else 0.0


@dataclass(frozen=True)
class Grade:
    """One student's result on one exercise: a row of the CSV, and its feedback."""

    student: str
    exercise: str
    score: float
    max_score: float
    status: str  # one of STATUSES
    message: str  # one line
    feedback: str = ""  # the verdict on the visible cases, for the feedback page
    visible: tuple[float, float] = (0.0, 0.0)  # (score, max) on the visible cases
    hidden: tuple[float, float] = (0.0, 0.0)
    hidden_feedback: str = ""  # which hidden cases fail (by their label, not their input)

    @property
    def text(self) -> str:
        """All the feedback on this exercise: the visible cases' verdict, then the hidden."""
        parts = [self.feedback or "✘ " + self.message, self.hidden_feedback]
        return "\n".join(p for p in parts if p)

    def row(self) -> dict[str, Any]:
        """The CSV row."""
        return {
            "student": self.student,
            "exercise": self.exercise,
            "score": _number(self.score),
            "max_score": _number(self.max_score),
            "status": self.status,
            "message": self.message,
        }


def _number(x: float) -> int | float:
    return int(x) if float(x).is_integer() else round(x, 3)


def _max_score(exercise: Exercise) -> float:
    return float(sum(c.points for c in exercise.cases + exercise.hidden_cases))


def grade_notebook(
    folder: Path | str,
    exercise_id: str,
    *,
    notebook_timeout: float = NOTEBOOK_TIMEOUT,
    call_timeout: float | None = None,
) -> Grade:
    """Grade one student's notebook for one exercise (see the module's docstring).

    Parameters
    ----------
    folder : path
        The student's folder; its name is the student's.
    exercise_id : str
        A key of :data:`berkeley.grading.EXERCISES`.
    notebook_timeout : float
        Seconds the notebook's own code may run.
    call_timeout : float or None
        Seconds one call of the function may take (None: the exercise's own limit).
    """
    exercise = _exercises()[exercise_id]
    folder = Path(folder)
    student, most = folder.name, _max_score(exercise)
    path = folder / notebook_name(exercise_id)
    if not path.is_file():
        message = f"no {path.name} in the folder"
        return Grade(student, exercise_id, 0.0, most, "missing", message, "✘ " + message)
    if call_timeout is not None:
        exercise = _with_time_limit(exercise, call_timeout)
    cases = exercise.cases + exercise.hidden_cases
    limits = limits_for(exercise, load=notebook_timeout)
    sandbox = Sandbox(job_for(exercise, NotebookLoader(str(path), exercise.name), cases), limits)
    results = []
    n_visible = len(exercise.cases)
    for index, outcome in sandbox.outcomes(keep_going=True):
        hidden = index >= n_visible
        number = index - n_visible + 1 if hidden else index + 1
        expected = exercise.expected(number, hidden=hidden)
        outcome, passed = settle(exercise, cases[index], expected, outcome)
        results.append(CaseResult(number, hidden, cases[index], expected, outcome, passed))
    return _grade(student, exercise, most, sandbox, results, notebook_timeout)


def _with_time_limit(exercise: Exercise, seconds: float) -> Exercise:
    return dataclasses.replace(exercise, time_limit=seconds)  # the same cases and answers


def _grade(
    student: str,
    exercise: Exercise,
    most: float,
    sandbox: Sandbox,
    results: list[CaseResult],
    notebook_timeout: float,
) -> Grade:
    notes = "".join(f"\n  note: {note}" for note in sandbox.notes)
    printed = printed_text(sandbox.printed, sandbox.printed_bytes)
    failure = sandbox.load_failure
    if failure is not None:
        status = "timeout" if failure.timed_out else "error"
        message = _load_message(failure, notebook_timeout)
        return Grade(student, exercise.id, 0.0, most, status, message, "✘ " + message + printed)
    if not sandbox.found:
        message = f"the notebook defines no function {exercise.name}"
        status = "error" if sandbox.notes else "missing"  # a cell raised, or simply missing
        if sandbox.notes:
            message += f" ({sandbox.notes[0]})"
        return Grade(student, exercise.id, 0.0, most, status, message, "✘ " + message + notes)
    visible = [r for r in results if not r.hidden]
    hidden = [r for r in results if r.hidden]
    score = sum(r.points for r in results)
    status = _status(results)
    message = _summary(exercise, results, score, most)
    return Grade(
        student,
        exercise.id,
        score,
        most,
        status,
        message,
        _visible_feedback(exercise, visible) + notes + printed,
        (sum(r.points for r in visible), sum(r.case.points for r in visible)),
        (sum(r.points for r in hidden), sum(r.case.points for r in hidden)),
        _hidden_feedback(exercise, hidden),
    )


def _load_message(failure: Outcome, notebook_timeout: float) -> str:
    if failure.timed_out:
        return f"the notebook's own code ran past {notebook_timeout:g} s"
    if failure.error is not None:
        return f"the notebook could not be read ({failure.error.name}: {failure.error.message})"
    return f"the notebook's own code {failure.ended or describe_exit(None)}"


def _status(results: list[CaseResult]) -> str:
    failed = [r.outcome for r in results if not r.passed]
    if not failed:
        return "passed"
    if any(o.timed_out or o.over_budget for o in failed):
        return "timeout"
    if any(o.error is not None or o.ended for o in failed):
        return "error"
    return "failed"


def _what_happened(exercise: Exercise, outcome: Outcome) -> str:
    """One short phrase for what the function did on a failing case."""
    if outcome.skipped:
        return f"not tried ({outcome.skipped})"
    if outcome.over_budget:
        return f"ran past the check's budget of {exercise.budget:g} s"
    if outcome.timed_out:
        return f"did not return within {exercise.time_limit:g} s"
    if outcome.ended:
        return outcome.ended
    error = outcome.error
    if error is not None and error.is_a(NotImplementedError):
        return "not written yet (raises NotImplementedError)"
    if error is not None and error.name == REFERENCE_ERROR:
        return "calls the library's own answer"
    if error is not None:
        return f"raised {error.name}: {error.message[:120]}"
    if outcome.malformed:
        return f"an answer of the wrong form: {outcome.malformed[:120]}"
    return "does not match the reference"


def _summary(exercise: Exercise, results: list[CaseResult], score: float, most: float) -> str:
    passed = sum(r.passed for r in results)
    head = f"{passed} of {len(results)} cases pass ({_number(score)} of {_number(most)} points)"
    failing = [r for r in results if not r.passed]
    if not failing:
        return head
    first = failing[0]
    which = f"{'hidden' if first.hidden else 'visible'} case {first.number}"
    if first.case.label:
        which += f" ({first.case.label})"
    return f"{head}; first failure, {which}: {_what_happened(exercise, first.outcome)}"


def _visible_feedback(exercise: Exercise, visible: list[CaseResult]) -> str:
    """The verdict on the visible cases, as the student's check shows it."""
    failing = [r for r in visible if not r.passed]
    if failing:
        failures = [Failure(r.number, r.case, r.expected, r.outcome, None) for r in failing]
        shown = diagnose(exercise, failures)
        text = failure_text(exercise, shown, len(visible))
        text += f"\n  ({len(visible) - len(failing)} of {len(visible)} visible cases pass.)"
    else:
        text = f"✔ {exercise.name}: all {len(visible)} visible cases pass ({exercise.tolerance})."
    return text


def _hidden_feedback(exercise: Exercise, hidden: list[CaseResult]) -> str:
    """How many hidden cases pass, and what each failing one is about (not its input)."""
    missed = [r for r in hidden if not r.passed]
    text = f"Hidden cases: {len(hidden) - len(missed)} of {len(hidden)} pass."
    if hidden:
        for r in missed[:8]:
            label = f" ({r.case.label})" if r.case.label else ""
            text += (
                f"\n  - hidden case {r.number}{label}, {_number(r.case.points)} points: "
                f"{_what_happened(exercise, r.outcome)}"
            )
        if len(missed) > 8:
            text += f"\n  - and {len(missed) - 8} more"
    return text


# --------------------------------------------------------------------------------------
# a whole class
# --------------------------------------------------------------------------------------


def _warm_up() -> None:
    """Import what the notebooks import, and compute every reference answer, once.

    Done in the grading process before its workers and children are forked, so none of
    them repeats it (the children forget the answers before running student code).
    """
    import matplotlib

    matplotlib.use("Agg")
    import cv2  # noqa: F401
    import matplotlib.pyplot  # noqa: F401

    import berkeley.chimerge  # noqa: F401
    import berkeley.config  # noqa: F401
    import berkeley.paper  # noqa: F401
    import berkeley.qlearning  # noqa: F401

    for exercise in _exercises().values():
        for hidden, cases in ((False, exercise.cases), (True, exercise.hidden_cases)):
            for number in range(1, len(cases) + 1):
                exercise.expected(number, hidden=hidden)


def _grade_task(task: tuple[str, str, float, float | None]) -> Grade:
    folder, exercise_id, notebook_timeout, call_timeout = task
    try:
        return grade_notebook(
            folder, exercise_id, notebook_timeout=notebook_timeout, call_timeout=call_timeout
        )
    except Exception as exc:  # a fault of the grader itself: this row says so, the rest go on
        most = _max_score(_exercises()[exercise_id])
        message = f"the grader failed on this notebook: {type(exc).__name__}: {exc}"
        return Grade(Path(folder).name, exercise_id, 0.0, most, "error", message, message)


def grade_class(
    submissions: Sequence[Path | str],
    *,
    exercises: Sequence[str] | None = None,
    jobs: int = 1,
    notebook_timeout: float = NOTEBOOK_TIMEOUT,
    call_timeout: float | None = None,
    progress: Callable[[Grade], None] | None = None,
) -> list[Grade]:
    """Grade every student folder on every exercise; one :class:`Grade` per pair.

    Parameters
    ----------
    submissions : sequence of path
        One folder per student, named after the student.
    exercises : sequence of str or None
        The exercise ids to grade (None: all of them).
    jobs : int
        Worker processes grading notebooks side by side.
    notebook_timeout, call_timeout : float
        See :func:`grade_notebook`.
    progress : callable or None
        Called with each grade as it is ready (in no particular order).

    Returns
    -------
    list of Grade
        In the order of ``submissions``, then of the exercises.
    """
    folders = [Path(s) for s in submissions]
    _check_folders(folders)
    ids = list(_exercises()) if exercises is None else list(exercises)
    for exercise_id in ids:
        notebook_name(exercise_id)  # validates
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be an int >= 1, got {jobs!r}")
    if not notebook_timeout > 0:
        raise ValueError(f"notebook_timeout must be > 0 seconds, got {notebook_timeout!r}")
    if call_timeout is not None and not call_timeout > 0:
        raise ValueError(f"call_timeout must be > 0 seconds or None, got {call_timeout!r}")
    _warm_up()
    tasks = [(str(f), e, float(notebook_timeout), call_timeout) for f in folders for e in ids]
    grades = list(_run_tasks(tasks, jobs, progress))
    order = {(Path(t[0]).name, t[1]): i for i, t in enumerate(tasks)}
    return sorted(grades, key=lambda g: order[(g.student, g.exercise)])


def _check_folders(folders: list[Path]) -> None:
    if not folders:
        raise ValueError("submissions must name at least one student folder")
    seen: set[str] = set()
    for folder in folders:
        if not folder.is_dir():
            raise ValueError(f"submission {str(folder)!r} is not a folder")
        if folder.name in seen:
            raise ValueError(f"two submissions are named {folder.name!r}: rename one folder")
        seen.add(folder.name)


def _run_tasks(
    tasks: list[tuple[str, str, float, float | None]],
    jobs: int,
    progress: Callable[[Grade], None] | None,
) -> Iterable[Grade]:
    def done(grade: Grade) -> Grade:
        if progress is not None:
            progress(grade)
        return grade

    if jobs == 1:
        for task in tasks:
            yield done(_grade_task(task))
        return
    context = multiprocessing.get_context(START_METHOD)
    with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=context) as pool:
        futures = [pool.submit(_grade_task, task) for task in tasks]
        for future in concurrent.futures.as_completed(futures):
            yield done(future.result())
