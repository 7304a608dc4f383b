"""The class's grades written out: a CSV, a feedback page per student, Gradescope's file."""

from __future__ import annotations

import csv
import html
import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from ..registry import EXERCISES
from ..runner import verdict_html
from .grading import STATUSES, Grade, _number

CSV_COLUMNS = ("student", "exercise", "score", "max_score", "status", "message")


def write_csv(grades: Iterable[Grade], path: Path | str) -> Path:
    """The grades as a CSV: ``student, exercise, score, max_score, status, message``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as file:
        writer = csv.DictWriter(file, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        for grade in grades:
            writer.writerow(grade.row())
    return path


def by_student(grades: Iterable[Grade]) -> dict[str, list[Grade]]:
    """The grades grouped by student, in their order."""
    groups: dict[str, list[Grade]] = {}
    for grade in grades:
        groups.setdefault(grade.student, []).append(grade)
    return groups


_PAGE_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 60em; margin: 2em auto; color: #1b1b1b; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
td.score { text-align: right; white-space: nowrap; }
.passed { color: #2e7d32; } .failed, .error, .timeout, .missing { color: #c62828; }
h2 { margin-top: 1.6em; font-size: 1.15em; }
"""


def feedback_page(student: str, grades: Sequence[Grade]) -> str:
    """One student's feedback page, in HTML: a table of scores, then each verdict."""
    ex = EXERCISES
    total, most = sum(g.score for g in grades), sum(g.max_score for g in grades)
    rows = "".join(
        f'<tr><td><a href="#{g.exercise}">{html.escape(ex[g.exercise].title)}</a></td>'
        f'<td class="score">{_number(g.score)} / {_number(g.max_score)}</td>'
        f'<td class="{g.status}">{g.status}</td><td>{html.escape(g.message)}</td></tr>'
        for g in grades
    )
    sections = "".join(
        f'<h2 id="{g.exercise}">{html.escape(ex[g.exercise].title)}: '
        f"{_number(g.score)} of {_number(g.max_score)} points</h2>"
        + verdict_html(g.text, g.status == "passed")
        for g in grades
    )
    name = html.escape(student)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>Feedback for {name}</title><style>{_PAGE_STYLE}</style></head><body>"
        f"<h1>Feedback for {name}</h1>"
        f"<p>{_number(total)} of {_number(most)} points over {len(grades)} exercises. Each "
        "exercise runs your function on the cases your notebook's check runs (visible) "
        "and on more that it does not show (hidden: other random inputs and edge cases).</p>"
        "<table><tr><th>exercise</th><th>score</th><th>status</th><th>summary</th></tr>"
        f"{rows}</table>{sections}</body></html>\n"
    )


def write_feedback(grades: Iterable[Grade], folder: Path | str) -> list[Path]:
    """One HTML feedback page per student, ``<folder>/<student>.html``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for student, own in by_student(grades).items():
        path = folder / f"{student}.html"
        path.write_text(feedback_page(student, own), encoding="utf-8")
        written.append(path)
    return written


def gradescope_results(grades: Sequence[Grade], execution_time: float | None = None) -> dict:
    """Gradescope's ``results.json`` for one student's grades.

    Two tests per exercise: its visible cases (shown to the student at once) and its
    hidden ones (``after_published``: shown once the instructor publishes the grades).
    A missing or broken notebook is one test worth the exercise's points.
    """
    ex = EXERCISES
    tests = []
    for grade in grades:
        title = ex[grade.exercise].title
        if grade.visible[1] == 0:  # nothing ran: the notebook is missing or broken
            tests.append(_test(title, grade.score, grade.max_score, grade.message, "visible"))
            continue
        tests.append(_test(f"{title}: visible cases", *grade.visible, grade.feedback, "visible"))
        hidden_output = grade.hidden_feedback
        tests.append(
            _test(f"{title}: hidden cases", *grade.hidden, hidden_output, "after_published")
        )
    total, most = sum(g.score for g in grades), sum(g.max_score for g in grades)
    results: dict[str, Any] = {
        "output": f"{_number(total)} of {_number(most)} points (berkeley grade).",
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }
    if execution_time is not None:
        results["execution_time"] = round(execution_time)
    return results


def _test(name: str, score: float, most: float, output: str, visibility: str) -> dict[str, Any]:
    return {
        "name": name,
        "score": _number(score),
        "max_score": _number(most),
        "status": "passed" if score == most else "failed",
        "output": output,
        "visibility": visibility,
    }


def write_gradescope(
    grades: Sequence[Grade], path: Path | str, execution_time: float | None = None
) -> Path:
    """Write :func:`gradescope_results` of one student's grades to ``path``."""
    students = {g.student for g in grades}
    if len(students) != 1:
        raise ValueError(
            f"gradescope results are for one student at a time, got {len(students)}: "
            "give one SUBMISSION (Gradescope grades each submission on its own)"
        )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(gradescope_results(grades, execution_time), indent=2) + "\n")
    return path


def summary_line(grades: Sequence[Grade], seconds: float) -> str:
    """A line for the terminal: how many students, exercises and statuses, and the time."""
    counts = {s: sum(g.status == s for g in grades) for s in STATUSES}
    shown = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
    students = len(by_student(grades))
    per_student = len(grades) // max(students, 1)
    return f"graded {students} students x {per_student} exercises in {seconds:.1f} s: {shown}"
