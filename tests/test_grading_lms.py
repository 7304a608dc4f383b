"""Grades for a learning-management system: Canvas's gradebook import CSV (issue 29).

The columns are Canvas's documented ones (its gradebook export and import): ``Student``,
``ID``, ``SIS User ID``, ``SIS Login ID``, ``Section``, then one column per assignment
(a name without an id in parentheses creates the assignment), a ``Points Possible``
row, and one row per student.
"""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

from paths import SOURCE_DIR

from berkeley import cli
from berkeley.grading import EXERCISES
from berkeley.grading.classroom import Grade, notebook_name
from berkeley.grading.classroom.canvas import CANVAS_COLUMNS, assignment, canvas_text
from berkeley.grading.generate import generate

DOCUMENTED = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]


def _grades() -> list[Grade]:
    return [
        Grade("ada", "pearson_r", 10.0, 10.0, "passed", "all pass"),
        Grade("ada", "chimerge", 7.5, 10.0, "failed", "3 fail"),
        Grade("=cmd|'/C calc'!A0", "pearson_r", 0.0, 10.0, "missing", "none"),
        Grade("=cmd|'/C calc'!A0", "chimerge", 2.0, 10.0, "failed", "8 fail"),
        Grade("o'neil, bo", "pearson_r", 3.33, 10.0, "failed", "some"),
        Grade("o'neil, bo", "chimerge", 0.0, 10.0, "error", "crash"),
    ]


def test_canvas_csv_has_the_documented_columns_and_rows() -> None:
    rows = list(csv.reader(canvas_text(_grades()).splitlines()))
    assert list(CANVAS_COLUMNS) == DOCUMENTED and rows[0][:5] == DOCUMENTED
    titles = ["berkeley: Pearson's r, eq. 1", "berkeley: ChiMerge, eq. 2"]
    assert EXERCISES["pearson_r"].title == "Pearson's r, eq. (1)"  # Canvas would read "(1)"
    assert rows[0][5:] == titles  # as an assignment id: no parentheses
    assert rows[1][0].strip() == "Points Possible" and rows[1][5:] == ["10", "10"]
    assert rows[2] == ["ada", "", "", "ada", "", "10", "7.5"]
    assert rows[3] == ["'=cmd|'/C calc'!A0", "", "", "'=cmd|'/C calc'!A0", "", "0", "2"]
    assert rows[4] == ["o'neil, bo", "", "", "o'neil, bo", "", "3.33", "0"]
    assert len(rows) == 2 + 3


def test_the_command_writes_the_canvas_file(tmp_path: Path) -> None:
    solutions = tmp_path / "solutions"
    generate(SOURCE_DIR, None, solutions)
    for student in ("ada", "bob"):
        (tmp_path / "class" / student).mkdir(parents=True)
    shutil.copy(solutions / notebook_name("pearson_r"), tmp_path / "class" / "ada")
    out = tmp_path / "out"
    args = ["grade", str(tmp_path / "class" / "ada"), str(tmp_path / "class" / "bob")]
    args += ["--out", str(out / "g.csv"), "--feedback", str(out / "fb"), "--jobs", "1"]
    assert cli.main([*args, "--canvas", str(out / "canvas.csv"), "--sandbox", "process"]) == 0
    with (out / "canvas.csv").open(newline="", encoding="utf-8") as file:
        rows = list(csv.DictReader(file))
    assert rows[0]["Student"].strip() == "Points Possible"
    by = {r["SIS Login ID"]: r for r in rows[1:]}
    assert set(by) == {"ada", "bob"}
    assert by["ada"][assignment("pearson_r")] == "10" and by["bob"][assignment("pearson_r")] == "0"
    assert all(by["ada"][assignment(e)] == "0" for e in EXERCISES if e != "pearson_r")


def test_every_exercise_has_a_column_of_its_own() -> None:
    """Canvas matches a column by its name: two exercises of one title would be one."""
    names = [assignment(e) for e in EXERCISES]
    assert len(set(names)) == len(names) == len(EXERCISES) == 11
