"""Build the student and solution notebooks from the exercise sources.

Each source ``NN_name.ipynb`` marks its solutions in code cells::

    def pearson_r(x, y):
        # BEGIN SOLUTION
        ...
        # END SOLUTION

The student version replaces every marked region by a stub at the region's indentation,
``raise NotImplementedError("...")``; the solution version keeps the code and drops the
marker lines. Both lose all outputs and execution counts and carry a python3 kernelspec.

Every function takes its folders as arguments, as ``berkeley exercises`` does; its
defaults, ``exercises/source`` and ``exercises``, are relative to the working folder (run
it at the repository's root), and the solutions are written only where asked::

    berkeley exercises                         # exercises/source -> exercises/
    berkeley exercises --check                 # exit 1 if a student version is out of date
    berkeley exercises --source DIR --student DIR --solutions DIR

The package never looks for a checkout around itself: an installed package has no
sources next to it, and the course's sources are the repository's ``exercises/source``.
The command's options and messages live in :mod:`berkeley.cli`, which calls this module.

:func:`solution_functions` runs the solution versions' code in this process and returns
their functions (for tests and benchmarks of the checks).
"""

from __future__ import annotations

import contextlib
import copy
import io
from collections.abc import Callable
from pathlib import Path
from typing import Any

import nbformat

BEGIN = "# BEGIN SOLUTION"
END = "# END SOLUTION"
STUB = 'raise NotImplementedError("write your solution here, then run the check below")'
KERNELSPEC = {"display_name": "Python 3", "language": "python", "name": "python3"}

PATTERN = "[0-9][0-9]_*.ipynb"  # a source's name: NN_name.ipynb


def _regions(lines: list[str]) -> list[tuple[int, int]]:
    """(begin, end) line indices of each marked region; ValueError if unbalanced."""
    regions, start = [], None
    for i, line in enumerate(lines):
        mark = line.strip()
        if mark == BEGIN:
            if start is not None:
                raise ValueError(f"line {i + 1}: {BEGIN} inside another solution region")
            start = i
        elif mark == END:
            if start is None:
                raise ValueError(f"line {i + 1}: {END} without {BEGIN}")
            regions.append((start, i))
            start = None
    if start is not None:
        raise ValueError(f"line {start + 1}: {BEGIN} is never closed")
    return regions


def strip_solutions(source: str) -> str:
    """The student version of one cell's code: each region becomes a stub."""
    lines = source.split("\n")
    for begin, end in reversed(_regions(lines)):
        indent = lines[begin][: len(lines[begin]) - len(lines[begin].lstrip())]
        lines[begin : end + 1] = [indent + STUB]
    return "\n".join(lines)


def keep_solutions(source: str) -> str:
    """The solution version of one cell's code: the marker lines removed."""
    lines = source.split("\n")
    _regions(lines)  # validates
    return "\n".join(line for line in lines if line.strip() not in (BEGIN, END))


def _clean(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    nb = copy.deepcopy(nb)
    nb.metadata = {"kernelspec": dict(KERNELSPEC), "language_info": {"name": "python"}}
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
        cell.metadata = {}
    return nb


def version(nb: nbformat.NotebookNode, *, solutions: bool) -> nbformat.NotebookNode:
    """The student (``solutions=False``) or solution version of a source notebook."""
    out = _clean(nb)
    transform = keep_solutions if solutions else strip_solutions
    for cell in out.cells:
        if cell.cell_type == "code":
            cell.source = transform(cell.source)
        elif BEGIN in cell.source:
            raise ValueError("solution markers are only allowed in code cells")
    return out


def render(nb: nbformat.NotebookNode) -> str:
    """A notebook's text exactly as it is written to disk."""
    return nbformat.writes(nb) + "\n"


def sources(source_dir: Path | str) -> list[Path]:
    """The sources ``NN_name.ipynb`` in ``source_dir``, in order; ValueError if none."""
    found = sorted(Path(source_dir).glob(PATTERN))
    if not found:
        raise ValueError(
            "source_dir must be a folder of exercise sources NN_name.ipynb, "
            f"got {str(source_dir)!r}"
        )
    return found


def generate(
    source_dir: Path | str,
    student_dir: Path | str | None = None,
    solution_dir: Path | str | None = None,
) -> list[Path]:
    """Write the student and solution version of every source; return the paths written.

    Parameters
    ----------
    source_dir : path
        Where the sources ``NN_name.ipynb`` are.
    student_dir, solution_dir : path or None
        Where to write each version (None: skip that version).
    """
    written = []
    for path in sources(source_dir):
        nb = nbformat.read(path, as_version=4)
        for target, solutions in ((student_dir, False), (solution_dir, True)):
            if target is None:
                continue
            out = Path(target) / path.name
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(render(version(nb, solutions=solutions)), encoding="utf-8")
            written.append(out)
    return written


def stale(source_dir: Path | str, student_dir: Path | str) -> list[str]:
    """Names of the student notebooks that differ from what :func:`generate` writes."""
    names = []
    for path in sources(source_dir):
        wanted = render(version(nbformat.read(path, as_version=4), solutions=False))
        target = Path(student_dir) / path.name
        if not target.exists() or target.read_text(encoding="utf-8") != wanted:
            names.append(path.name)
    return names


def solution_functions(source_dir: Path | str) -> dict[str, Callable[..., Any]]:
    """Each exercise's solution function, by exercise id, from the sources' solutions.

    The code cells of each solution version (check cells left out) run in a fresh
    namespace of this process, as a notebook would run them.
    """
    from .classroom.submissions import code_cells
    from .registry import EXERCISES

    functions = {}
    for path in sources(source_dir):
        nb = version(nbformat.read(path, as_version=4), solutions=True)
        namespace: dict[str, Any] = {"__name__": "__main__"}
        with contextlib.redirect_stdout(io.StringIO()):  # the demonstration cells print
            for _, source in code_cells(nb):
                exec(compile(source, f"<solution {path.name}>", "exec"), namespace)
        exercise_id = path.stem.split("_", 1)[1]
        functions[exercise_id] = namespace[EXERCISES[exercise_id].name]
    return functions
