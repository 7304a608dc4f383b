"""Grade a whole class: each student's exercise notebooks, visible and hidden cases.

``berkeley grade SUBMISSION...`` takes one folder per student, named after the student,
holding any of the exercise notebooks, found by the exercise's name anywhere in it
(:func:`~.submissions.find_notebook`). Each student is graded in a bubblewrap sandbox
of their own (:mod:`..sandbox.bwrap`; where it cannot run, child processes only, see
:func:`sandbox_choice`), with Python's and NumPy's global generators seeded per case.
For each student and exercise:

1. the notebook's code cells run in a fresh child process with the limits of
   :mod:`..sandbox` (its check cells, ``check(...)``, are left out; so are IPython's
   ``%`` and ``!`` lines), with the library's own answer to that exercise switched off;
2. the exercise's function is found by name and called on the visible cases (those a
   student's check runs) and the hidden ones (other seeds and edge cases, defined in
   the package, never written into a notebook), in the same child, which is started
   again (running the notebook again) after a call that timed out or ended it;
3. each case that agrees with the reference earns its share of the exercise's maximum
   (:attr:`~..registry.spec.Exercise.max_score`, shared in proportion to the cases'
   ``points``).

The result is one :class:`Grade` per student and exercise, with a status (one of
:data:`STATUSES`), written as a CSV (:func:`~.outputs.write_csv`), a feedback page per student
(:func:`~.outputs.write_feedback`) and, for Gradescope, its ``results.json``
(:func:`~.outputs.write_gradescope`).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import multiprocessing
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..registry import EXERCISES
from ..registry.spec import Case, Exercise, Outcome
from ..runner import (
    NOT_ANSWERED,
    REFERENCE_ERROR,
    Failure,
    clean_text,
    diagnose,
    failure_text,
    job_for,
    judge,
    limits_for,
    printed_text,
)
from ..sandbox import START_METHOD, Sandbox, describe_exit, safe_text
from ..sandbox.bwrap import Jail
from ..sandbox.bwrap import status as bwrap_status
from ..sandbox.child import die_with_parent
from .submissions import NotebookLoader, find_notebook, notebook_name

STATUSES = ("passed", "failed", "error", "timeout", "missing")
NOTEBOOK_TIMEOUT = 60.0  # seconds a notebook's own code may run
MAX_FEEDBACK = 6000  # characters of feedback per exercise (visible and hidden each)
MAX_MESSAGE = 400  # characters of a CSV row's message
# a student's grading: (folder, exercise ids, notebook timeout, call timeout, in bubblewrap)
Task = tuple[str, tuple[str, ...], float, float | None, bool]


def _exercises() -> dict[str, Exercise]:
    return EXERCISES


@dataclass(frozen=True)
class CaseResult:
    """One case of a graded exercise: which, whether it passed, and if not what the
    function did (:class:`~..runner.Failure`, its answer dropped once compared)."""

    number: int  # 1-based, among the visible or among the hidden cases
    hidden: bool
    case: Case
    failure: Failure | None
    worth: float  # its share of the exercise's maximum

    @property
    def passed(self) -> bool:
        return self.failure is None

    @property
    def points(self) -> float:
        return self.worth if self.passed else 0.0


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
    notebook: str = ""  # the file graded, relative to the student's folder

    @property
    def text(self) -> str:
        """All the feedback on this exercise: the visible cases' verdict, then the hidden."""
        parts = [self.feedback or "✘ " + self.message, self.hidden_feedback]
        return clean_text("\n".join(p for p in parts if p))

    def row(self) -> dict[str, Any]:
        """The CSV row."""
        return {
            "student": self.student,
            "exercise": self.exercise,
            "score": _number(self.score),
            "max_score": _number(self.max_score),
            "status": self.status,
            "message": clean_text(self.message),
            "notebook": clean_text(self.notebook),
        }


def _number(x: float) -> int | float:
    return int(x) if float(x).is_integer() else round(x, 2)


def points(x: float) -> str:
    """``x`` points, in words: "1 point", "2.5 points"."""
    return f"{_number(x)} point" + ("" if x == 1 else "s")


def _max_score(exercise: Exercise) -> float:
    return float(exercise.max_score)


def _scale(exercise: Exercise) -> float:
    """Points of the exercise's maximum per point of case weight."""
    weight = sum(c.points for c in exercise.cases + exercise.hidden_cases)
    return exercise.max_score / weight if weight else 0.0


def grade_notebook(
    folder: Path | str,
    exercise_id: str,
    *,
    notebook_timeout: float = NOTEBOOK_TIMEOUT,
    call_timeout: float | None = None,
    jail: Jail | None = None,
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
    jail : Jail or None
        The student's bubblewrap sandbox (:mod:`..sandbox.bwrap`) to run the notebook
        in; None: a child process of this one.
    """
    exercise = _exercises()[exercise_id]
    folder = Path(folder)
    student, most = folder.name, _max_score(exercise)
    found, candidates = find_notebook(folder, exercise_id)
    if found is None:
        if candidates:
            names = ", ".join(str(c.relative_to(folder)) for c in candidates)
            message = f"{len(candidates)} notebooks could be this exercise's ({names}): keep one"
            return Grade(student, exercise_id, 0.0, most, "error", message, "✘ " + message)
        message = f"no {notebook_name(exercise_id)} (nor a notebook named after {exercise_id})"
        return Grade(student, exercise_id, 0.0, most, "missing", message, "✘ " + message)
    path, shown = found, str(found.relative_to(folder))
    if call_timeout is not None:
        exercise = _with_time_limit(exercise, call_timeout)
    cases = exercise.cases + exercise.hidden_cases
    limits = limits_for(exercise, load=notebook_timeout)
    where = jail.inside(path) if jail is not None else str(path)
    job = job_for(exercise, NotebookLoader(where, exercise.name), cases)
    sandbox = Sandbox(job, limits, jail)
    seen: set[int] = set()
    results = []
    for index, outcome in sandbox.outcomes(keep_going=True):
        if index in seen or not 0 <= index < len(cases):
            raise RuntimeError("the sandbox answered a case twice")  # never: our own code
        seen.add(index)
        results.append(_result(exercise, cases, index, outcome))
        del outcome  # the answer goes with it: only the judgement is kept
    answered = sandbox.found and sandbox.load_failure is None
    for index in sorted(set(range(len(cases))) - seen) if answered else ():
        results.append(_result(exercise, cases, index, Outcome(skipped=NOT_ANSWERED)))
    results.sort(key=lambda r: (r.hidden, r.number))
    grade = _grade(student, exercise, most, sandbox, results, notebook_timeout)
    return _capped(_graded_file(grade, shown, exercise_id))


def _result(exercise: Exercise, cases: list[Case], index: int, outcome: Outcome) -> CaseResult:
    """Case ``index`` judged in this process, its answer dropped (:func:`~..runner.judge`)."""
    n_visible = len(exercise.cases)
    hidden = index >= n_visible
    number = index - n_visible + 1 if hidden else index + 1
    expected = exercise.expected(number, hidden=hidden)
    failure = judge(exercise, number, cases[index], expected, outcome)
    return CaseResult(number, hidden, cases[index], failure, cases[index].points * _scale(exercise))


def _cut(text: str, room: int) -> str:
    return text if len(text) <= room else text[:room] + f" ... ({len(text) - room} more characters)"


def _capped(grade: Grade) -> Grade:
    """The grade with its message and each feedback cut to their budgets."""
    return dataclasses.replace(
        grade,
        message=_cut(grade.message, MAX_MESSAGE),
        feedback=_cut(grade.feedback, MAX_FEEDBACK),
        hidden_feedback=_cut(grade.hidden_feedback, MAX_FEEDBACK),
    )


def _graded_file(grade: Grade, shown: str, exercise_id: str) -> Grade:
    """The grade, saying which file was graded when it is not the one handed out."""
    if shown == notebook_name(exercise_id):
        return dataclasses.replace(grade, notebook=shown)
    note = f"graded {shown}: "
    return dataclasses.replace(
        grade, notebook=shown, message=note + grade.message, feedback=note + "\n" + grade.feedback
    )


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
    printed = printed_text(sandbox.printed, sandbox.printed_bytes, kept=sandbox.limits.kept_bytes)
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
    if len(visible) != len(exercise.cases) or len(hidden) != len(exercise.hidden_cases):
        raise RuntimeError("a case without a result")  # never: grade_notebook fills them in
    shown, unseen = _shares(exercise, visible, hidden)
    score = shown[0] + unseen[0]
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
        shown,
        unseen,
        _hidden_feedback(exercise, hidden),
    )


def _shares(
    exercise: Exercise, visible: list[CaseResult], hidden: list[CaseResult]
) -> tuple[tuple[float, float], tuple[float, float]]:
    """(score, max) on the visible and on the hidden cases, to 0.01 point, adding up.

    The two maxima add up to the exercise's, and the two scores to the student's.
    """
    weight = sum(r.case.points for r in visible + hidden) or 1.0
    most = exercise.max_score
    seen_max = round(most * sum(r.case.points for r in visible) / weight, 2)
    seen = round(most * sum(r.case.points for r in visible if r.passed) / weight, 2)
    unseen = round(most * sum(r.case.points for r in hidden if r.passed) / weight, 2)
    if all(r.passed for r in hidden):
        unseen = round(most - seen_max, 2)
    return (seen, seen_max), (unseen, round(most - seen_max, 2))


def _load_message(failure: Outcome, notebook_timeout: float) -> str:
    if failure.timed_out:
        return f"the notebook's own code ran past {notebook_timeout:g} s"
    if failure.error is not None:
        return f"the notebook could not be read ({failure.error.name}: {failure.error.message})"
    return f"the notebook's own code {failure.ended or describe_exit(None)}"


def _status(results: list[CaseResult]) -> str:
    failed = [r.failure.outcome for r in results if r.failure is not None]
    if not results:
        return "error"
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
    head = f"{passed} of {len(results)} cases pass ({_number(score)} of {points(most)})"
    failing = [r for r in results if not r.passed]
    if not failing:
        return head
    first = failing[0]
    which = f"{'hidden' if first.hidden else 'visible'} case {first.number}"
    if first.case.label:
        which += f" ({first.case.label})"
    assert first.failure is not None
    return f"{head}; first failure, {which}: {_what_happened(exercise, first.failure.outcome)}"


def _visible_feedback(exercise: Exercise, visible: list[CaseResult]) -> str:
    """The verdict on the visible cases, as the student's check shows it."""
    failing = [r for r in visible if not r.passed]
    if failing:
        failures = [r.failure for r in failing if r.failure is not None]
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
            what = _what_happened(exercise, r.failure.outcome) if r.failure else ""
            text += f"\n  - hidden case {r.number}{label}, {points(r.worth)}: {what}"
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


SANDBOXES = ("auto", "bwrap", "process")


def sandbox_choice(sandbox: str = "auto") -> tuple[bool, str]:
    """(whether to use bubblewrap, a line saying how submissions are isolated).

    ``sandbox`` is ``"auto"`` (bubblewrap where it can run), ``"bwrap"`` (bubblewrap or
    a ValueError) or ``"process"`` (child processes of the grader only).
    """
    if sandbox not in SANDBOXES:
        raise ValueError(f"sandbox must be one of {SANDBOXES}, got {sandbox!r}")
    ok, why = bwrap_status() if sandbox != "process" else (False, "--sandbox process")
    if ok:
        return True, "sandbox: bubblewrap (one per student: no network, no other files)"
    if sandbox == "bwrap":
        raise ValueError(f"sandbox bwrap cannot run here: {why}")
    return False, (
        f"sandbox: child processes only ({why}): a submission's code runs as this user, "
        "and could read other submissions, signal the grader or change its outputs"
    )


def _grade_student(task: Task) -> list[Grade]:
    """One student's grades on every exercise, in one sandbox (or none)."""
    folder, ids, notebook_timeout, call_timeout, jailed = task
    grades = []
    with Jail(folder) if jailed else contextlib.nullcontext() as jail:
        for exercise_id in ids:
            grades.append(_grade_one(folder, exercise_id, notebook_timeout, call_timeout, jail))
    return grades


def _grade_one(
    folder: str,
    exercise_id: str,
    notebook_timeout: float,
    call_timeout: float | None,
    jail: Jail | None,
) -> Grade:
    try:
        return grade_notebook(
            folder,
            exercise_id,
            notebook_timeout=notebook_timeout,
            call_timeout=call_timeout,
            jail=jail,
        )
    except Exception as exc:  # a fault of the grader itself: this row says so, the rest go on
        most = _max_score(_exercises()[exercise_id])
        message = f"the grader failed on this notebook: {type(exc).__name__}: {safe_text(exc)}"
        return Grade(Path(folder).name, exercise_id, 0.0, most, "error", message, message)


def grade_class(
    submissions: Sequence[Path | str],
    *,
    exercises: Sequence[str] | None = None,
    jobs: int = 1,
    notebook_timeout: float = NOTEBOOK_TIMEOUT,
    call_timeout: float | None = None,
    progress: Callable[[Grade], None] | None = None,
    sandbox: str = "auto",
) -> list[Grade]:
    """Grade every student folder on every exercise; one :class:`Grade` per pair.

    Parameters
    ----------
    submissions : sequence of path
        One folder per student, named after the student.
    exercises : sequence of str or None
        The exercise ids to grade (None: all of them).
    jobs : int
        Worker processes grading students side by side.
    notebook_timeout, call_timeout : float
        See :func:`grade_notebook`.
    progress : callable or None
        Called with each grade as it is ready (a student's grades together, students
        in no particular order).
    sandbox : str
        How each student's notebooks are isolated, see :func:`sandbox_choice`.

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
    jailed, _ = sandbox_choice(sandbox)
    _warm_up()
    tasks = [(str(f), tuple(ids), float(notebook_timeout), call_timeout, jailed) for f in folders]
    grades = [g for own in _run_tasks(tasks, jobs, progress) for g in own]
    order = {(f.name, e): i for i, (f, e) in enumerate((f, e) for f in folders for e in ids)}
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
    tasks: list[Task], jobs: int, progress: Callable[[Grade], None] | None
) -> Iterable[list[Grade]]:
    """Each task's grades, as they are ready; ``jobs`` worker processes side by side.

    A worker that dies (the OOM killer, a crash) breaks its pool: every task not done
    is graded again, each alone in a fresh worker, so that a death costs the rows of
    the student whose grading it was, and no one else's.
    """

    def done(grades: list[Grade]) -> list[Grade]:
        for grade in grades:
            if progress is not None:
                progress(grade)
        return grades

    if jobs == 1 or len(tasks) == 1:
        for task in tasks:
            yield done(_grade_student(task))
        return
    failed: list[Task] = []
    for task, grades in _in_pool(tasks, jobs):
        if grades is None:
            failed.append(task)
        else:
            yield done(grades)
    for task in failed:
        for _, grades in _in_pool([task], 1):
            yield done(grades if grades is not None else _lost(task))


def _in_pool(tasks: list[Task], jobs: int) -> Iterable[tuple[Task, list[Grade] | None]]:
    """(task, its grades, or None if its worker failed) for each task, as they finish."""
    context = multiprocessing.get_context(START_METHOD)
    pool = concurrent.futures.ProcessPoolExecutor(
        jobs, mp_context=context, initializer=die_with_parent, initargs=(os.getpid(),)
    )
    with pool:
        futures = {pool.submit(_grade_student, task): task for task in tasks}
        for future in concurrent.futures.as_completed(futures):
            try:
                yield futures[future], future.result()
            except Exception:  # a worker that died, or broke its pool
                yield futures[future], None


def _lost(task: Task) -> list[Grade]:
    folder, ids = task[0], task[1]
    message = "the grader's worker died on this student, twice (alone the second time)"
    return [
        Grade(Path(folder).name, e, 0.0, _max_score(_exercises()[e]), "error", message, message)
        for e in ids
    ]
