"""The class's grades as a Canvas gradebook import (``berkeley grade --canvas FILE``).

Canvas imports a CSV whose first columns name the student (``Student``, ``ID``, ``SIS
User ID``, ``SIS Login ID``, ``Section``: one of the first three identifies the student,
``SIS Login ID`` and ``Section`` must be there) and whose other columns are assignments,
one score per cell; a column whose name carries no assignment id in parentheses
creates a new assignment, and a second row whose ``Student`` cell is
``Points Possible`` gives each assignment's maximum (the layout of Canvas's own
gradebook export). Here the student's folder name is the ``SIS Login ID`` (name the
folders by login), and each exercise is one assignment, ``berkeley: <title>``. Every
text cell goes through :func:`~.outputs.safe_cell`.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

from ..registry import EXERCISES
from .grading import Grade, _number
from .outputs import by_student, safe_cell, write_atomically

CANVAS_COLUMNS = ("Student", "ID", "SIS User ID", "SIS Login ID", "Section")
POINTS_POSSIBLE = "    Points Possible"  # as Canvas's export spells the row


def assignment(exercise_id: str) -> str:
    """The Canvas assignment column of an exercise, with no id: Canvas creates it.

    Canvas reads a name's last ``(...)`` as the assignment's id, and the titles end in an
    equation number, ``eq. (1)``: the parentheses are left out (``eq. 1``).
    """
    title = EXERCISES[exercise_id].title.replace("(", "").replace(")", "")
    return f"berkeley: {title}"


def canvas_text(grades: Sequence[Grade]) -> str:
    """The grades as a Canvas gradebook import: one row per student, one column per exercise."""
    exercises = list(dict.fromkeys(g.exercise for g in grades))
    columns = [*CANVAS_COLUMNS, *(assignment(e) for e in exercises)]
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(columns)
    most = {g.exercise: g.max_score for g in grades}
    writer.writerow([POINTS_POSSIBLE, "", "", "", "", *(_number(most[e]) for e in exercises)])
    for student, own in by_student(grades).items():
        scores = {g.exercise: _number(g.score) for g in own}
        row = [student, "", "", student, "", *(scores.get(e, "") for e in exercises)]
        writer.writerow([safe_cell(cell) for cell in row])
    return out.getvalue()


def write_canvas(grades: Sequence[Grade], path: Path | str) -> Path:
    """Write :func:`canvas_text` of ``grades`` to ``path``, atomically."""
    return write_atomically(path, canvas_text(grades))
