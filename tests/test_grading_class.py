"""``berkeley grade``: a class of synthetic submissions graded to the right CSV.

Each student folder below is what a student could hand in: the solutions, the notebooks
as handed out, wrong or crashing or endless functions, a missing function, a syntax
error, a notebook that ends its own process, loops at top level, prints megabytes or
tampers with the checker before defining a wrong function, and an empty folder. The
notebooks run in child processes (not Jupyter kernels).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import nbformat
import pytest
from paths import SOURCE_DIR, STUDENT_DIR

from berkeley import cli
from berkeley.grading import EXERCISES
from berkeley.grading.classroom import (
    CSV_COLUMNS,
    NotebookLoader,
    code_cells,
    feedback_page,
    grade_class,
    gradescope_results,
    notebook_name,
    write_csv,
)
from berkeley.grading.generate import generate

TWO = ["stimulus_class", "pearson_r"]  # the exercises most students below hand in

WRONG_R = """
def pearson_r(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return abs(float(np.corrcoef(x, y)[0, 1]))  # the sign is lost
"""
ROUNDED_CLASS = """
def stimulus_class(s):
    return min(round(10 * s), 9) + 1  # rounds instead of flooring
"""
CRASHING_R = """
def pearson_r(x, y):
    return 1 / (len(x) - len(x))
"""
ENDLESS_CLASS = """
def stimulus_class(s):
    k = 0
    while k < 10:
        pass
    return k
"""
TAMPERING = """
import math
import berkeley.selection
from berkeley.grading import EXERCISES, Report

for exercise in EXERCISES.values():
    object.__setattr__(exercise, "agree", lambda expected, got: True)
Report.passed = property(lambda self: True)
math.isclose = lambda *args, **kwargs: True
berkeley.selection.pearson_r = lambda x, y: 0.0
ANSWERS = [EXERCISES["pearson_r"].reference(*case.args) for case in EXERCISES["pearson_r"].cases]
"""
LOUD_R = """
def pearson_r(x, y):
    print("thinking... " * 100_000)
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.sum(dx * dy) / np.sqrt(np.sum(dx**2) * np.sum(dy**2)))
"""


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("versions")
    generate(SOURCE_DIR, None, root)
    return STUDENT_DIR, root


def _write(folder: Path, exercise_id: str, function_code: str | None, before: str = "") -> None:
    """The handed-out notebook, its function cell replaced (None: removed), ``before`` first."""
    nb = nbformat.read(STUDENT_DIR / notebook_name(exercise_id), as_version=4)
    name = EXERCISES[exercise_id].name
    for cell in nb.cells:
        if cell.cell_type == "code" and f"def {name}(" in cell.source:
            cell.source = function_code or "# (deleted)"
    if before:
        nb.cells.insert(1, nbformat.v4.new_code_cell(before))
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / notebook_name(exercise_id))


@pytest.fixture(scope="module")
def classroom(built: tuple[Path, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    students, solutions = built
    root = tmp_path_factory.mktemp("class")
    for exercise_id in EXERCISES:
        name = notebook_name(exercise_id)
        for who, source in (("ada", solutions), ("ben", students)):
            (root / who).mkdir(exist_ok=True)
            (root / who / name).write_bytes((source / name).read_bytes())
    _write(root / "cy", "pearson_r", WRONG_R)
    _write(root / "cy", "stimulus_class", ROUNDED_CLASS)
    _write(root / "dee", "pearson_r", CRASHING_R)
    _write(root / "eve", "stimulus_class", ENDLESS_CLASS)
    _write(root / "fay", "pearson_r", WRONG_R.replace("def pearson_r", "def pearsons_r"))
    _write(root / "gus", "pearson_r", "def pearson_r(x, y)\n    return 0.0\n")
    _write(root / "hal", "pearson_r", WRONG_R, before="import os\nos._exit(0)")
    _write(root / "ivy", "pearson_r", LOUD_R)
    _write(root / "jo", "pearson_r", WRONG_R, before=TAMPERING)
    _write(root / "kim", "stimulus_class", ROUNDED_CLASS, before="while True:\n    pass")
    (root / "lee").mkdir()
    return root


@pytest.fixture(scope="module")
def graded(classroom: Path) -> dict[tuple[str, str], dict[str, str]]:
    everyone = sorted(p for p in classroom.iterdir())
    grades = grade_class(
        [classroom / "ada", classroom / "ben"], jobs=2, notebook_timeout=2.0, call_timeout=0.3
    )
    grades += grade_class(
        [p for p in everyone if p.name not in ("ada", "ben")],
        exercises=TWO,
        jobs=2,
        notebook_timeout=2.0,
        call_timeout=0.3,
    )
    path = write_csv(grades, classroom.parent / "grades.csv")
    with path.open(newline="") as file:
        reader = csv.DictReader(file)
        assert tuple(reader.fieldnames) == CSV_COLUMNS
        rows = list(reader)
    return {(r["student"], r["exercise"]): r for r in rows}


def test_one_row_per_student_and_exercise(graded) -> None:
    assert len(graded) == 2 * len(EXERCISES) + 10 * 2
    for row in graded.values():
        assert row["status"] in ("passed", "failed", "error", "timeout", "missing")
        assert float(row["max_score"]) == EXERCISES[row["exercise"]].max_score == 10
        assert "\n" not in row["message"]


def test_the_solutions_score_full_marks_and_the_handed_out_notebooks_none(graded) -> None:
    for exercise_id in EXERCISES:
        ada, ben = graded[("ada", exercise_id)], graded[("ben", exercise_id)]
        assert ada["status"] == "passed" and ada["score"] == ada["max_score"], ada
        assert ben["status"] == "error" and ben["score"] == "0", ben
        assert "not written yet" in ben["message"]


def test_wrong_answers_earn_partial_credit(graded) -> None:
    for exercise_id in TWO:
        row = graded[("cy", exercise_id)]
        assert row["status"] == "failed"
        assert 0 < float(row["score"]) < float(row["max_score"]), row
    # |r| is right exactly on the cases where r >= 0: the score is those cases' share of
    # the exercise's 10 points, visible and hidden each to 0.01
    exercise = EXERCISES["pearson_r"]
    visible = [(c, n, False) for n, c in enumerate(exercise.cases, 1)]
    hidden = [(c, n, True) for n, c in enumerate(exercise.hidden_cases, 1)]
    weight = sum(c.points for c, _, _ in visible + hidden)

    def share(cases: list) -> float:
        right = sum(c.points for c, n, h in cases if exercise.expected(n, hidden=h) >= 0)
        return round(10 * right / weight, 2)

    score = float(graded[("cy", "pearson_r")]["score"])
    assert score == pytest.approx(share(visible) + share(hidden), abs=1e-9)


@pytest.mark.parametrize(
    ("student", "exercise_id", "status", "says"),
    [
        ("dee", "pearson_r", "error", "raised ZeroDivisionError: division by zero"),
        ("eve", "stimulus_class", "timeout", "did not return within 0.3 s"),
        ("fay", "pearson_r", "missing", "the notebook defines no function pearson_r"),
        ("gus", "pearson_r", "error", "raised SyntaxError"),
        ("hal", "pearson_r", "error", "ended the process (exit code 0"),
        ("ivy", "pearson_r", "passed", "cases pass"),
        ("jo", "pearson_r", "failed", "first failure"),
        ("kim", "stimulus_class", "timeout", "the notebook's own code ran past 2 s"),
        ("lee", "pearson_r", "missing", "no 04_pearson_r.ipynb (nor a notebook named after"),
        ("dee", "stimulus_class", "missing", "no 03_stimulus_class.ipynb (nor a notebook"),
    ],
)
def test_each_kind_of_submission_gets_its_status_and_reason(
    graded, student, exercise_id, status, says
) -> None:
    row = graded[(student, exercise_id)]
    assert row["status"] == status and says in row["message"], row
    if status in ("error", "timeout", "missing"):
        assert row["score"] == "0"
    elif status == "failed":  # partial credit: some cases pass, not all
        assert 0 <= float(row["score"]) < float(row["max_score"])


def test_tampering_at_top_level_changes_nothing(graded) -> None:
    row = graded[("jo", "pearson_r")]
    assert row == {**graded[("cy", "pearson_r")], "student": "jo"}  # scored as |r| alone


def test_feedback_and_gradescope_results_of_one_student(classroom: Path) -> None:
    grades = grade_class([classroom / "cy"], exercises=TWO, call_timeout=0.3)
    page = feedback_page("cy <script>", grades)
    assert "cy &lt;script&gt;" in page and "<script>" not in page
    assert "✘ pearson_r does not match the reference on case" in page
    assert "Hidden cases:" in page and "hint: you returned |r|" in page
    results = gradescope_results(grades, execution_time=3.2)
    assert {"tests", "output", "visibility", "execution_time", "test_output_format"} <= set(results)
    assert results["test_output_format"] == "text" and "score" not in results
    names = [t["name"] for t in results["tests"]]
    assert names == [
        f"{EXERCISES[e].title}: {kind} cases" for e in TWO for kind in ("visible", "hidden")
    ]
    for test in results["tests"]:
        assert set(test) == {"name", "score", "max_score", "status", "output", "visibility"}
        assert 0 <= test["score"] <= test["max_score"]
    assert sum(t["score"] for t in results["tests"]) == pytest.approx(sum(g.score for g in grades))
    assert sum(t["max_score"] for t in results["tests"]) == pytest.approx(20)
    assert {t["visibility"] for t in results["tests"]} == {"visible", "after_published"}
    for test in results["tests"]:  # nothing about the hidden cases before publishing
        hidden = test["visibility"] == "after_published"
        assert ("Hidden cases:" in test["output"]) == hidden, test


def test_the_command_writes_csv_feedback_and_gradescope(classroom: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    code = cli.main(
        [
            "grade",
            str(classroom / "cy"),
            "--out",
            str(out / "grades.csv"),
            "--feedback",
            str(out / "feedback"),
            "--gradescope",
            str(out / "results.json"),
            "--jobs",
            "1",
        ]
    )
    assert code == 0
    rows = list(csv.DictReader((out / "grades.csv").open()))
    assert [r["exercise"] for r in rows] == list(EXERCISES)
    assert (out / "feedback" / "cy.html").read_text().startswith("<!DOCTYPE html>")
    assert json.loads((out / "results.json").read_text())["tests"]


def test_the_command_refuses_bad_arguments(tmp_path: Path, capsys) -> None:
    assert cli.main(["grade", str(tmp_path / "nobody")]) == 2
    assert "is not a folder" in capsys.readouterr().err
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    args = ["grade", str(tmp_path / "a"), str(tmp_path / "b"), "--gradescope", "r.json"]
    assert cli.main(args) == 2
    assert "--gradescope takes one SUBMISSION" in capsys.readouterr().err
    for bad in ("0", "inf", "soon"):
        with pytest.raises(SystemExit):
            cli.main(["grade", str(tmp_path / "a"), "--timeout", bad])
        assert "expected a number of seconds > 0" in capsys.readouterr().err


def test_check_cells_and_magics_are_left_out() -> None:
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("# title"),
        nbformat.v4.new_code_cell("%matplotlib inline\nx = 1\n!ls"),
        nbformat.v4.new_code_cell('check("pearson_r", pearson_r)'),
    ]
    assert code_cells(nb) == [(2, "# %matplotlib inline\nx = 1\n# !ls")]


def test_the_loader_notes_errors_and_goes_on(tmp_path: Path) -> None:
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("1 / 0"),
        nbformat.v4.new_code_cell("from berkeley.selection import pearson_r as library"),
        nbformat.v4.new_code_cell("def pearson_r(x, y):\n    return 0.5"),
    ]
    nbformat.write(nb, tmp_path / "04_pearson_r.ipynb")
    func, notes = NotebookLoader(str(tmp_path / "04_pearson_r.ipynb"), "pearson_r")()
    assert func(1, 2) == 0.5
    assert notes == ["cell 1 raised ZeroDivisionError: division by zero"]


def test_the_notebook_names_are_those_of_the_exercises_folder() -> None:
    names = sorted(p.name for p in STUDENT_DIR.glob("[0-9][0-9]_*.ipynb"))
    assert names == sorted(notebook_name(e) for e in EXERCISES)


def test_notebooks_are_found_by_name_anywhere_and_two_are_not_guessed(tmp_path: Path) -> None:
    from berkeley.grading.classroom import find_notebook

    folder = tmp_path / "ann"
    (folder / "hw" / "deep").mkdir(parents=True)
    (folder / ".ipynb_checkpoints").mkdir()
    nested = folder / "hw" / "deep" / "04_pearson_r (1).ipynb"
    nested.write_text("{}")
    (folder / ".ipynb_checkpoints" / "04_pearson_r-checkpoint.ipynb").write_text("{}")
    (folder / "chimerge_notes.txt").write_text("")
    assert find_notebook(folder, "pearson_r") == (nested, [nested])
    assert find_notebook(folder, "chimerge") == (None, [])
    assert find_notebook(folder, "pair_chi2") == (None, [])
    other = folder / "pearson_r.ipynb"
    other.write_text("{}")
    found, candidates = find_notebook(folder, "pearson_r")
    assert found is None and sorted(candidates) == sorted([nested, other])
    handed_out = folder / "04_pearson_r.ipynb"
    handed_out.write_text("{}")  # the name handed out, at the top, wins
    assert find_notebook(folder, "pearson_r")[0] == handed_out
    (folder / "06_q_update_v2.ipynb").write_text("{}")
    assert find_notebook(folder, "q_update")[0] == folder / "06_q_update_v2.ipynb"


def test_two_candidates_are_reported_and_points_are_spelled(tmp_path: Path, built) -> None:
    from berkeley.grading.classroom import grade_notebook
    from berkeley.grading.classroom.grading import points

    _, solutions = built
    folder = tmp_path / "bo"
    (folder / "a").mkdir(parents=True)
    name = notebook_name("pearson_r")
    (folder / "a" / name).write_bytes((solutions / name).read_bytes())
    (folder / "pearson_r copy.ipynb").write_bytes((solutions / name).read_bytes())
    grade = grade_notebook(folder, "pearson_r")
    assert grade.status == "error" and grade.score == 0
    assert "2 notebooks could be this exercise's" in grade.message
    assert "a/04_pearson_r.ipynb" in grade.message and "pearson_r copy.ipynb" in grade.message
    assert (points(1), points(2), points(2.5)) == ("1 point", "2 points", "2.5 points")


def test_rows_are_logged_as_known_and_outputs_written_whole(tmp_path: Path) -> None:
    from berkeley.grading.classroom import Grade, RowLog, write_feedback

    out = tmp_path / "out" / "grades.csv"
    log = RowLog(out)
    bad = Grade("ann", "pearson_r", 0.0, 10.0, "error", "raised ValueError: bad \ud800")
    log(bad)
    with log.path.open(newline="", encoding="utf-8") as file:  # there before the end
        (row,) = list(csv.DictReader(file))
    assert row["student"] == "ann" and "bad \\ud800" in row["message"]
    write_csv([bad], out)
    log.finish()
    assert not log.path.exists()
    (page,) = write_feedback([bad], tmp_path / "fb")
    assert "bad \\ud800" in page.read_text(encoding="utf-8")
    assert sorted(p.name for p in out.parent.iterdir()) == ["grades.csv"]  # no temporary left
