"""The class's grades written out: a CSV, a feedback page per student, Gradescope's file.

Every text cell of a CSV goes through :func:`safe_cell`: a folder named
``=HYPERLINK(...)`` is shown as text, never run, when the file is opened in a spreadsheet.

Nothing is lost: :class:`RowLog` appends each row to ``<csv>.partial`` as soon as it is
known, and the CSV, the pages and ``results.json`` are each written atomically at the
end (to a temporary file, then renamed). A student's text is escaped, never fatal.
"""

from __future__ import annotations

import contextlib
import csv
import html
import io
import json
import os
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from ..registry import EXERCISES
from ..runner import verdict_html
from .grading import STATUSES, Grade, _number

CSV_COLUMNS = ("student", "exercise", "score", "max_score", "status", "message", "notebook")
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")  # what a spreadsheet may run as a formula


def safe_cell(value: Any) -> Any:
    """A CSV cell a spreadsheet shows as text: a text that begins as a formula would
    (:data:`FORMULA_STARTS`) gets a leading ``'`` (OWASP's rule for CSV injection)."""
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value
    return value


def safe_row(row: dict[str, Any]) -> dict[str, Any]:
    """Every cell of ``row`` through :func:`safe_cell`."""
    return {key: safe_cell(value) for key, value in row.items()}


def write_atomically(path: Path | str, content: str | bytes) -> Path:
    """Write ``content`` (text as UTF-8, or bytes as they are) to ``path`` through a
    temporary file renamed over it: a reader never sees half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        if isinstance(content, bytes):
            with os.fdopen(handle, "wb") as binary:
                binary.write(content)
        else:
            with os.fdopen(
                handle, "w", encoding="utf-8", errors="backslashreplace", newline=""
            ) as text:
                text.write(content)
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise
    return path


def csv_text(grades: Iterable[Grade]) -> str:
    """The grades as CSV text: :data:`CSV_COLUMNS`, one row per grade."""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=CSV_COLUMNS)
    writer.writeheader()
    for grade in grades:
        writer.writerow(safe_row(grade.row()))
    return out.getvalue()


def write_csv(grades: Iterable[Grade], path: Path | str) -> Path:
    """The grades as a CSV (:data:`CSV_COLUMNS`), written atomically."""
    return write_atomically(path, csv_text(grades))


class RowLog:
    """``<csv>.partial``: each grade's row appended (and flushed) as soon as it is known.

    What a grader that is stopped half-way has done stays there; :meth:`finish` removes
    it once the final CSV is written.
    """

    def __init__(self, csv_path: Path | str) -> None:
        self.path = Path(str(csv_path) + ".partial")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.file = self.path.open("w", newline="", encoding="utf-8", errors="backslashreplace")
        self.writer = csv.DictWriter(self.file, fieldnames=CSV_COLUMNS)
        self.writer.writeheader()
        self.file.flush()

    def __call__(self, grade: Grade) -> None:
        self.writer.writerow(safe_row(grade.row()))
        self.file.flush()

    def finish(self) -> None:
        self.file.close()
        with contextlib.suppress(OSError):
            self.path.unlink()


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
        written.append(write_atomically(folder / f"{student}.html", feedback_page(student, own)))
    return written


def gradescope_results(
    grades: Sequence[Grade], execution_time: float | None = None
) -> dict[str, Any]:
    """Gradescope's ``results.json`` for one student's grades.

    Two tests per exercise: its visible cases (shown to the student at once) and its
    hidden ones (``after_published``: shown once the instructor publishes the grades).
    A missing or broken notebook is one test worth the exercise's points. Nothing shown
    before publication (the top-level output, the visible tests) tells the hidden
    points; there is no top-level ``score``, so Gradescope adds up the tests'.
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
    shown = [t for t in tests if t["visibility"] == "visible"]
    score, most = sum(t["score"] for t in shown), sum(t["max_score"] for t in shown)
    results: dict[str, Any] = {
        "output": (
            f"Visible cases: {_number(score)} of {_number(most)} points (berkeley grade). "
            "The hidden cases' points are shown once the grades are published."
        ),
        "output_format": "text",
        "test_output_format": "text",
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
    return write_atomically(
        path, json.dumps(gradescope_results(grades, execution_time), indent=2) + "\n"
    )


def summary_line(grades: Sequence[Grade], seconds: float) -> str:
    """A line for the terminal: how many students, exercises and statuses, and the time."""
    counts = {s: sum(g.status == s for g in grades) for s in STATUSES}
    shown = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
    students = len(by_student(grades))
    per_student = len(grades) // max(students, 1)
    return f"graded {students} students x {per_student} exercises in {seconds:.1f} s: {shown}"
