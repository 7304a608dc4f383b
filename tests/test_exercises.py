"""The exercise notebooks: generated from their sources, solutions pass, stubs fail.

The solution and student versions are executed in a real python3 kernel (nbclient), as a
learner would run them in JupyterLab; the check cells' displayed verdicts (the returned
report's text and HTML) and anything they printed are read back from the outputs.
"""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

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

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ROOT / "exercises" / "source"
NAMES = sorted(p.name for p in SOURCES.glob("[0-9][0-9]_*.ipynb"))
COURSE = {
    "00_idea",
    "01_world",
    "02_camera",
    "03_selection",
    "04_chimerge",
    "05_qlearning",
    "06_beyond",
}


def _code(nb: dict) -> list[str]:
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]


def _solution_lines(name: str) -> list[str]:
    lines, inside = [], False
    for source in _code(json.loads((SOURCES / name).read_text())):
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
        last = _code(json.loads((SOURCES / name).read_text()))[-1]
        assert last.startswith("check("), f"{name}: the last cell must be the check"
        checked.add(last.split('"')[1])
    assert checked == set(EXERCISES)


def test_committed_student_versions_equal_the_generator_output() -> None:
    assert stale(SOURCES, ROOT / "exercises") == [], "run: python -m berkeley.grading.generate"


@pytest.mark.parametrize("name", NAMES)
def test_no_solution_line_in_the_student_notebook(name: str) -> None:
    text = (ROOT / "exercises" / name).read_text()
    student = "\n".join(_code(json.loads(text)))
    lines = _solution_lines(name)
    assert lines, f"{name} marks no solution"
    leaked = [line for line in lines if line in student or json.dumps(line)[1:-1] in text]
    assert not leaked, f"{name} shows solution lines: {leaked}"
    assert STUB in student and BEGIN not in text and END not in text


@pytest.mark.parametrize("name", NAMES)
def test_notebooks_are_clean_and_link_their_course_notebook(name: str) -> None:
    for path in (SOURCES / name, ROOT / "exercises" / name):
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
    generate(SOURCES, root / "student", root / "solutions")
    return root / "student", root / "solutions"


def _execute(path: Path) -> list[tuple[str, str, str]]:
    """Run a notebook top to bottom; (printed, plain text, HTML) of each check cell."""
    nb = nbformat.read(path, as_version=4)
    NotebookClient(
        nb,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(ROOT / "exercises")}},
    ).execute()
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
    assert (built[0] / name).read_text() == (ROOT / "exercises" / name).read_text()
    results = _execute(built[0] / name)  # raises if any cell errors
    assert results
    for printed, text, html in results:
        assert printed == "" and text.startswith("✘"), text
        assert "is not written yet: it raises NotImplementedError" in text
        assert "#c62828" in html  # the red block
