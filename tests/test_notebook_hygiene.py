"""Committed notebooks are clean: no outputs, a kernelspec, and they use the library.

nbmake executes the course notebooks themselves (``notebooks/`` is in pytest's
testpaths); this file checks what a reader of the repository sees without running them.
"""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path

import pytest
from paths import ROOT, STUDENT_DIR

COURSE = sorted((ROOT / "notebooks").glob("*.ipynb"))
COMMITTED = COURSE + sorted(STUDENT_DIR.glob("**/*.ipynb"))
COMMITTED = [
    p for p in COMMITTED if "_build" not in p.parts and ".ipynb_checkpoints" not in p.parts
]


def _load(path: Path) -> dict:
    return json.loads(path.read_text())


def _name(path: Path) -> str:
    return str(path.relative_to(ROOT))


def test_there_are_course_notebooks() -> None:
    assert len(COURSE) >= 7, [p.name for p in COURSE]


@pytest.mark.parametrize("path", COMMITTED, ids=_name)
def test_no_outputs_and_a_kernelspec(path: Path) -> None:
    nb = _load(path)
    dirty = [
        i
        for i, cell in enumerate(nb["cells"])
        if cell["cell_type"] == "code" and (cell.get("outputs") or cell.get("execution_count"))
    ]
    assert not dirty, f"{_name(path)}: cells {dirty} carry outputs; strip them before committing"
    kernel = nb.get("metadata", {}).get("kernelspec", {})
    assert kernel.get("name") == "python3", f"{_name(path)}: kernelspec is {kernel!r}"


# What JupyterLab writes into a notebook's metadata once its kernel is connected
# (kernelspec from the kernel's spec, language_info from its kernel_info reply): a
# notebook that holds less is marked modified the moment a student opens it.
LANGUAGE_INFO_KEYS = {
    "codemirror_mode", "file_extension", "mimetype", "name", "nbconvert_exporter",
    "pygments_lexer", "version",
}  # fmt: skip


@pytest.mark.parametrize("path", COURSE, ids=_name)
def test_metadata_is_what_jupyterlab_writes_so_opening_leaves_it_unmodified(path: Path) -> None:
    metadata = _load(path)["metadata"]
    assert set(metadata["language_info"]) == LANGUAGE_INFO_KEYS, metadata["language_info"]
    assert metadata["language_info"]["name"] == "python"
    assert metadata["kernelspec"] == {
        "display_name": "Python 3 (ipykernel)",  # ipykernel's spec, as JupyterLab reads it
        "language": "python",
        "name": "python3",
    }


@pytest.mark.parametrize("path", COURSE, ids=_name)
def test_course_notebook_uses_the_library_and_links_its_exercise(path: Path) -> None:
    nb = _load(path)
    code = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    prose = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    assert re.search(r"^\s*(from|import) berkeley", code, re.M), (
        f"{path.name} never imports berkeley"
    )
    if not path.name.startswith(("00", "06")):
        assert "../exercises/" in prose, f"{path.name} does not link to its exercise"


LINK = re.compile(r"\]\((?!https?:|#|mailto:)([^)#\s]+)")


# exercises/source/ holds templates whose links are written for the student versions'
# place, exercises/, so only the published notebooks are checked.
PUBLISHED = [p for p in COMMITTED if "source" not in p.parts]


@pytest.mark.parametrize("path", PUBLISHED, ids=_name)
def test_relative_links_point_to_files_that_exist(path: Path) -> None:
    nb = _load(path)
    prose = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    broken = [t for t in LINK.findall(prose) if not (path.parent / t).resolve().exists()]
    assert not broken, f"{_name(path)} links to missing files: {broken}"


# --- one house style for the course notebooks ---------------------------------------------

# 06 belongs to the lead and is not yet in the style (title "# 6 · ...", sections
# "## 1 · ...", the paper's claim in bold, tables written by hand). The marks are strict:
# once 06 follows the style the tests pass, and the mark must go.
NOT_YET: set[str] = set()


def _course_param(path: Path):
    marks = [pytest.mark.xfail(strict=True, reason="06 not yet in the style")]
    return pytest.param(path, id=_name(path), marks=marks if path.name in NOT_YET else [])


STYLED = [_course_param(p) for p in COURSE]
DELIMITER = re.compile(r"\|\s*:?-{3,}:?\s*\|")  # the |---| line under a table's header


def _headings(nb: dict) -> list[str]:
    prose = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    return [line.strip() for line in prose.splitlines() if line.startswith("#")]


@pytest.mark.parametrize("path", STYLED)
def test_titles_and_sections_follow_one_style(path: Path) -> None:
    headings = _headings(_load(path))
    assert re.fullmatch(rf"# {path.name[:2]} · \S.*", headings[0]), headings[0]
    assert "## The paper's claim" in headings, f"{path.name}: no '## The paper's claim' heading"
    numbers = [int(m[1]) for h in headings if (m := re.match(r"## (\d+)\. \S", h))]
    assert numbers == list(range(1, len(numbers) + 1)) and numbers, headings
    level2 = [h for h in headings if h.startswith("## ")]
    assert level2[-2:] == ["## What to try", "## Exercises"], level2[-2:]
    loose = [h for h in level2 if re.match(r"## \d", h) and not re.match(r"## \d+\. ", h)]
    assert not loose, f"numbered sections are written '## 1. Title': {loose}"


@pytest.mark.parametrize("path", STYLED)
def test_tables_are_printed_through_markdown_table(path: Path) -> None:
    # berkeley.tables.markdown_table escapes every cell; a table built by hand in a code
    # cell would not (a '|' in a reason split its cell and emptied a column).
    nb = _load(path)
    code = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    by_hand = [
        i for i, src in enumerate(code) if DELIMITER.search(src) or '"|---' in src or '"---|' in src
    ]
    assert not by_hand, f"{path.name}: code cells {by_hand} write a Markdown table by hand"


@pytest.mark.parametrize("path", PUBLISHED, ids=_name)
def test_tables_in_the_prose_are_as_wide_as_their_headers(path: Path, read_markdown_tables) -> None:
    nb = _load(path)
    for cell in nb["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        for header, rows in read_markdown_tables("".join(cell["source"])):
            widths = {len(row) for row in rows}
            assert widths <= {len(header)}, f"{_name(path)}: {header} has rows of {widths}"


# --- machinery belongs in the library --------------------------------------------------

# A function in a notebook cell longer than this (from its ``def`` to its last line) is
# machinery: it goes into the library, where it is tested and the notebook shows the call.
LONG_FUNCTION = 15
# Notebooks whose long function is not yet in the library (strict xfail): none now.
LONG_YET: dict[str, str] = {}


def long_functions(nb: dict, limit: int = LONG_FUNCTION) -> list[str]:
    """``"cell N: name (L lines)"`` for every function a code cell defines in more than
    ``limit`` lines (IPython's ``%`` and ``!`` lines are read as blank)."""
    found = []
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code":
            continue
        lines = "".join(cell["source"]).splitlines()
        code = "\n".join("" if s.lstrip().startswith(("%", "!")) else s for s in lines)
        for node in ast.walk(ast.parse(code)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                length = node.end_lineno - node.lineno + 1
                if length > limit:
                    found.append(f"cell {i}: {node.name} ({length} lines)")
    return found


def _machinery_param(path: Path):
    reason = LONG_YET.get(path.name)
    marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
    return pytest.param(path, id=_name(path), marks=marks)


@pytest.mark.parametrize("path", [_machinery_param(p) for p in COURSE])
def test_no_cell_defines_a_long_function(path: Path) -> None:
    long = long_functions(_load(path))
    assert not long, f"{path.name}: move these into the library and call them: {long}"


def test_a_long_function_is_found_and_a_short_one_is_not() -> None:
    def notebook(body_lines: int) -> dict:
        body = "".join(f"    x{k} = {k}\n" for k in range(body_lines))
        source = f"%matplotlib inline\nimport math\n\n\ndef f():\n{body}"
        return {"cells": [{"cell_type": "markdown", "source": "def g(): ..."},
                          {"cell_type": "code", "source": source.splitlines(True)}]}  # fmt: skip

    assert long_functions(notebook(LONG_FUNCTION - 1)) == []  # def + 19 lines = 20
    assert long_functions(notebook(LONG_FUNCTION)) == [f"cell 1: f ({LONG_FUNCTION + 1} lines)"]


# --- the filter that keeps a student's clone clean (README, "Keep your clone clean") ------

FILTER = re.compile(r'git config filter\.strip-notebook-output\.clean "(?P<command>[^"]+)"')


def test_the_documented_filter_gives_back_the_committed_notebook_from_a_run_one() -> None:
    import subprocess
    import sys

    readme = (ROOT / "README.md").read_text()
    command = FILTER.search(readme)["command"].split()
    assert command[0] == ".venv/bin/python", command  # run from the clone, as git does
    assert "*.ipynb filter=strip-notebook-output" in (ROOT / ".gitattributes").read_text()
    committed = (ROOT / "notebooks" / "01_world.ipynb").read_text()  # it has {eval} roles
    run = json.loads(committed)  # as JupyterLab saves it after Run All
    for k, cell in enumerate(c for c in run["cells"] if c["cell_type"] == "code"):
        cell["execution_count"] = k + 1
        cell["outputs"] = [{"output_type": "stream", "name": "stdout", "text": ["ran\n"]}]
    for cell in (c for c in run["cells"] if "{eval}" in "".join(c["source"])):
        # jupyterlab-myst keeps each {eval} role's value in the Markdown cell's metadata
        cell["metadata"]["user_expressions"] = [{"expression": "words.size", "result": {}}]
    assert any("user_expressions" in c["metadata"] for c in run["cells"])
    cleaned = subprocess.run(
        [sys.executable, *command[1:]],
        cwd=ROOT,  # git runs a filter from the clone's top
        input=json.dumps(run, indent=1),
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert cleaned == committed
