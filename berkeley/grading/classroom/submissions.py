"""A student's submission: which notebook is an exercise's, and its code run in the child.

The notebooks are named as in ``exercises/`` (``04_pearson_r.ipynb``, see
:func:`notebook_name`). :class:`NotebookLoader`, run in the child process, runs a
notebook's code cells (its check cells, ``check(...)``, are left out; so are IPython's
``%`` and ``!`` lines) and returns the exercise's function.
"""

from __future__ import annotations

import json
import linecache
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..registry import EXERCISES
from ..runner import REFERENCE_ERROR
from ..sandbox import safe_text, type_name

_MAGIC = re.compile(r"^\s*[%!]")


def notebook_name(exercise_id: str) -> str:
    """The file name of an exercise's notebook, as in ``exercises/``: ``NN_<id>.ipynb``."""
    ids = list(EXERCISES)
    if exercise_id not in ids:
        raise ValueError(f"exercise_id must be one of {ids}, got {exercise_id!r}")
    return f"{ids.index(exercise_id) + 1:02d}_{exercise_id}.ipynb"


def find_notebook(folder: Path, exercise_id: str) -> tuple[Path | None, list[Path]]:
    """The notebook of ``exercise_id`` in a student's folder: (the one, or None; candidates).

    The notebook is found by the exercise's name anywhere in the folder (nested folders,
    ``04_pearson_r (1).ipynb``, ``pearson_r.ipynb``), hidden folders and Jupyter's
    checkpoints left out. The name handed out (``04_pearson_r.ipynb``) at the top wins;
    otherwise one candidate is the one, and two or more are returned, not guessed.
    """
    name = notebook_name(exercise_id)
    if (folder / name).is_file():
        return folder / name, [folder / name]
    word = re.compile(rf"(?<![a-z]){re.escape(exercise_id)}(?![a-z])")
    candidates = sorted(
        path
        for path in folder.rglob("*.ipynb")
        if path.is_file()
        and not any(part.startswith((".", "__")) for part in path.relative_to(folder).parts)
        and word.search(path.stem.lower())
    )
    return (candidates[0] if len(candidates) == 1 else None), candidates


def is_check_cell(source: str) -> bool:
    """Whether a code cell is an exercise's check, ``check("id", func)``."""
    return source.lstrip().startswith("check(")


def code_cells(notebook: dict[str, Any]) -> list[tuple[int, str]]:
    """(number, source) of each code cell to run: check cells left out, magics commented.

    ``number`` counts all of the notebook's cells from 1, as JupyterLab shows them.
    """
    cells = []
    for number, cell in enumerate(notebook.get("cells", []), start=1):
        if cell.get("cell_type") != "code":
            continue
        source = cell.get("source", "")
        source = "".join(source) if isinstance(source, list) else str(source)
        if is_check_cell(source):
            continue
        lines = ["# " + line if _MAGIC.match(line) else line for line in source.split("\n")]
        cells.append((number, "\n".join(lines)))
    return cells


class NotebookLoader:
    """The child's loader: run a notebook's code cells, return its function ``name``.

    A cell that raises is noted and the next cell runs, as when a student runs every
    cell of a notebook in turn.
    """

    def __init__(self, path: str, name: str) -> None:
        self.path, self.name = path, name

    def __call__(self) -> tuple[Callable[..., Any] | None, list[str]]:
        path = Path(self.path)
        notebook = json.loads(path.read_text(encoding="utf-8"))
        os.chdir(path.parent)
        namespace: dict[str, Any] = {"__name__": "__main__"}
        notes = []
        for number, source in code_cells(notebook):
            filename = f"<{path.name}, cell {number}>"
            linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
            try:
                exec(compile(source, filename, "exec"), namespace)
            except BaseException as exc:  # the student's code may raise anything at all
                if type_name(exc) != REFERENCE_ERROR:  # a demonstration cell calls the library
                    notes.append(_cell_note(number, exc))
        func = namespace.get(self.name)
        return (func if callable(func) else None), notes


def _cell_note(number: int, exc: BaseException) -> str:
    return f"cell {number} raised {type_name(exc)}: {safe_text(exc)}"
