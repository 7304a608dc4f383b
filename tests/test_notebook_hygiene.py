"""Committed notebooks are clean: no outputs, a kernelspec, and they use the library.

nbmake executes the course notebooks themselves (``notebooks/`` is in pytest's
testpaths); this file checks what a reader of the repository sees without running them.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
COURSE = sorted((ROOT / "notebooks").glob("*.ipynb"))
COMMITTED = COURSE + sorted((ROOT / "exercises").glob("**/*.ipynb"))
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
