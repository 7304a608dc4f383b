"""The exercise notebooks: generated from their sources, solutions pass, stubs fail.

The solution and student versions are executed in a real python3 kernel (nbclient), as a
learner would run them in JupyterLab; the check cells' displayed verdicts (the returned
report's text and HTML) and anything they printed are read back from the outputs.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from paths import ROOT, SOURCE_DIR, STUDENT_DIR
from scipy import stats

from berkeley import paper
from berkeley.experiment import run_experiment
from berkeley.features import FEATURE_IDS
from berkeley.frames import table_frames
from berkeley.grading import EXERCISES
from berkeley.grading.generate import (
    BEGIN,
    END,
    STUB,
    generate,
    keep_solutions,
    stale,
    strip_solutions,
)

NAMES = sorted(p.name for p in SOURCE_DIR.glob("[0-9][0-9]_*.ipynb"))
COURSE = {p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")}  # the chapters


def _code(nb: dict) -> list[str]:
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]


def _solution_lines(name: str) -> list[str]:
    lines, inside = [], False
    for source in _code(json.loads((SOURCE_DIR / name).read_text())):
        for line in source.splitlines():
            if line.strip() == BEGIN:
                inside = True
            elif line.strip() == END:
                inside = False
            elif inside and line.strip():
                lines.append(line.strip())
    return lines


def test_at_least_six_exercises_cover_every_id() -> None:
    assert len(NAMES) >= 6
    checked = set()
    for name in NAMES:
        last = _code(json.loads((SOURCE_DIR / name).read_text()))[-1]
        assert last.startswith("check("), f"{name}: the last cell must be the check"
        checked.add(last.split('"')[1])
    assert checked == set(EXERCISES)


def test_committed_student_versions_equal_the_generator_output() -> None:
    assert stale(SOURCE_DIR, STUDENT_DIR) == [], "run: berkeley exercises"


@pytest.mark.parametrize("name", NAMES)
def test_no_solution_line_in_the_student_notebook(name: str) -> None:
    text = (STUDENT_DIR / name).read_text()
    student = "\n".join(_code(json.loads(text)))
    lines = _solution_lines(name)
    assert lines, f"{name} marks no solution"
    leaked = [line for line in lines if line in student or json.dumps(line)[1:-1] in text]
    assert not leaked, f"{name} shows solution lines: {leaked}"
    assert STUB in student and BEGIN not in text and END not in text


@pytest.mark.parametrize("name", NAMES)
def test_notebooks_are_clean_and_link_their_course_notebook(name: str) -> None:
    for path in (SOURCE_DIR / name, STUDENT_DIR / name):
        nb = json.loads(path.read_text())
        assert nb["metadata"]["kernelspec"]["name"] == "python3"
        for cell in nb["cells"]:
            if cell["cell_type"] == "code":
                assert cell["outputs"] == [] and cell["execution_count"] is None
    prose = "".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    links = {part.split(".ipynb")[0] for part in prose.split("../notebooks/")[1:]}
    assert links and links <= COURSE, links


def test_markers_become_a_stub_at_their_indentation() -> None:
    source = "def f(x):\n    y = 1\n    # BEGIN SOLUTION\n    return x + y\n    # END SOLUTION"
    assert strip_solutions(source) == f"def f(x):\n    y = 1\n    {STUB}"
    assert keep_solutions(source) == "def f(x):\n    y = 1\n    return x + y"
    for broken in ("# BEGIN SOLUTION\nx = 1", "x = 1\n# END SOLUTION", f"{BEGIN}\n{BEGIN}\n{END}"):
        with pytest.raises(ValueError, match="SOLUTION"):
            strip_solutions(broken)


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("exercises")
    generate(SOURCE_DIR, root / "student", root / "solutions")
    return root / "student", root / "solutions"


@functools.cache
def _run(path: Path) -> nbformat.NotebookNode:
    """The notebook at ``path`` run top to bottom (once per test run), with its outputs."""
    nb = nbformat.read(path, as_version=4)
    NotebookClient(
        nb,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(STUDENT_DIR)}},
    ).execute()
    return nb


def _execute(path: Path) -> list[tuple[str, str, str]]:
    """Run a notebook top to bottom; (printed, plain text, HTML) of each check cell."""
    nb = _run(path)
    results = []
    for cell in nb.cells:
        if cell.cell_type == "code" and cell.source.startswith("check("):
            printed = "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")
            shown = [o["data"] for o in cell.outputs if o.output_type == "execute_result"]
            assert len(shown) == 1, cell.outputs
            results.append((printed, shown[0]["text/plain"], shown[0]["text/html"]))
    return results


@pytest.mark.parametrize("name", NAMES)
def test_the_solution_passes_its_check(built: tuple[Path, Path], name: str) -> None:
    results = _execute(built[1] / name)
    assert results
    for printed, text, html in results:
        assert printed == "" and text.startswith("✔") and "Well done!" in text, text
        assert "✔" in html and "#2e7d32" in html  # the green block


@pytest.mark.parametrize("name", NAMES)
def test_the_student_version_runs_and_fails_its_check(built: tuple[Path, Path], name: str) -> None:
    assert (built[0] / name).read_text() == (STUDENT_DIR / name).read_text()
    results = _execute(built[0] / name)  # raises if any cell errors
    assert results
    for printed, text, html in results:
        assert printed == "" and text.startswith("✘"), text
        assert "is not written yet: it raises NotImplementedError" in text
        assert "#c62828" in html  # the red block


def _demo_tables(path: Path) -> tuple[list[dict[str, str]], list[str]]:
    """The Markdown table a notebook's demonstration displays (rows by header), and the
    other Markdown it displays (the verdict lines)."""
    shown = [
        o["data"]["text/markdown"]
        for cell in _run(path).cells
        if cell.cell_type == "code"
        for o in cell.outputs
        if o.output_type == "display_data" and "text/markdown" in o["data"]
    ]
    tables = [s for s in shown if s.startswith("| feature |")]
    assert len(tables) == 1, shown
    lines = [[c.strip() for c in line.strip("|").split("|")] for line in tables[0].splitlines()]
    rows = [dict(zip(lines[0], line, strict=True)) for line in lines[2:]]
    return rows, [s for s in shown if s not in tables]


def test_the_pearson_demo_reproduces_table_3_with_the_learners_r(built: tuple[Path, Path]) -> None:
    """Exercise 4: the solution's r of f1..f9 on notebook 03's table frames, beside the
    paper's Table 3 and the library's r, which scipy's pearsonr confirms."""
    rows, verdicts = _demo_tables(built[1] / "04_pearson_r.ipynb")
    tables = table_frames(run_experiment(paper.RANDOM_ACTIONS, seed=0))
    assert [row["feature"] for row in rows] == list(FEATURE_IDS)
    for f, row in zip(FEATURE_IDS, rows, strict=True):
        scipy_r = stats.pearsonr(tables.feature(f), tables.stimulus).statistic
        assert float(row["library's r"]) == pytest.approx(scipy_r, abs=5e-5), f
        assert row["your r"] == row["library's r"] and row["yours = library's"] == "yes"
        assert row["Table 3: paper r"] == f"{paper.TABLE3[f]:+.2f}"
    assert verdicts == [
        f"**Your r reproduces Table 3 as the library computes it, on {len(tables):,} frames.**"
    ]


def test_the_pearson_demo_says_the_stub_is_not_written_yet(built: tuple[Path, Path]) -> None:
    rows, verdicts = _demo_tables(built[0] / "04_pearson_r.ipynb")
    solved, _ = _demo_tables(built[1] / "04_pearson_r.ipynb")
    assert len(rows) == 9 and {row["your r"] for row in rows} == {"not written yet"}
    for column in ("Table 3: paper r", "library's r"):  # the other columns are shown
        assert [row[column] for row in rows] == [row[column] for row in solved]
    assert len(verdicts) == 1 and "not written yet" in verdicts[0]


def test_the_blob_demo_shows_the_default_cameras_frame(built: tuple[Path, Path]) -> None:
    """Exercise 1: on the default camera's frame (a ball ahead) the solution's f1..f9 are
    the library's; the stub's say it is not written yet."""
    solved, _ = _demo_tables(built[1] / "01_blob_features.ipynb")
    stub, _ = _demo_tables(built[0] / "01_blob_features.ipynb")
    assert [row["feature"] for row in solved] == list(FEATURE_IDS)
    assert all(row["yours"] == row["the library's"] for row in solved)
    assert float(solved[2]["the library's"]) > 0  # the ball is seen: f3, its area
    assert {row["yours"] for row in stub} == {"not written yet"}
