"""The package never looks for a checkout around itself.

Independent fact used: the source of every module of ``berkeley/``, read with :mod:`ast`
(not by importing it). A path built from a module's ``__file__`` may climb to the
package's own folder, ``berkeley/``, and no further: each ``.parent``, ``parents[k]``
(k + 1 levels) and ``os.path.dirname`` counts one level up from the file, a name bound
to such a path carries its levels, and a ``".."`` joined to one is a climb out. The
one exception is ``berkeley/_package.py``, which names the folder the package is
imported from, as a child process's ``PYTHONPATH`` entry.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path

import pytest
from paths import ROOT, SOURCE_DIR

from berkeley import cli

PACKAGE = ROOT / "berkeley"
EXCEPTION = "_package.py"  # the import root, named once
UNBOUNDED = 10**6  # ``.parents`` without an index, or a ".." joined: out of the package


def _levels(node: ast.AST, names: dict[str, int]) -> int | None:
    """How many folders up from the file ``node``'s path is (None: not from __file__)."""
    if isinstance(node, ast.Name):
        return 0 if node.id == "__file__" else names.get(node.id)
    if isinstance(node, ast.Attribute):
        inner = _levels(node.value, names)
        if inner is None:
            return None
        if node.attr == "parents":  # a walk over every folder above: unbounded
            return UNBOUNDED
        return inner + 1 if node.attr == "parent" else inner
    if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Attribute):
        inner = _levels(node.value.value, names)
        if inner is None or node.value.attr != "parents":
            return None if inner is None else inner
        index = node.slice
        return inner + index.value + 1 if isinstance(index, ast.Constant) else UNBOUNDED
    if isinstance(node, ast.Call):
        args = [_levels(a, names) for a in node.args]
        func = node.func
        target = _levels(func.value, names) if isinstance(func, ast.Attribute) else None
        known = [level for level in [target, *args] if level is not None]
        if not known:
            return None
        name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
        dots = any(isinstance(a, ast.Constant) and ".." in str(a.value) for a in node.args)
        if dots:
            return UNBOUNDED
        return max(known) + 1 if name == "dirname" else max(known)
    if isinstance(node, ast.BinOp):
        sides = [_levels(node.left, names), _levels(node.right, names)]
        if all(level is None for level in sides):
            return None
        other = node.right if sides[0] is not None else node.left
        if isinstance(other, ast.Constant) and ".." in str(other.value):
            return UNBOUNDED
        return max(level for level in sides if level is not None)
    return None


def climbs_out(source: str, depth: int) -> list[str]:
    """The expressions of a module ``depth`` folders below ``berkeley/`` whose path,
    built from ``__file__``, lies above ``berkeley/`` (more than ``depth + 1`` levels)."""
    tree = ast.parse(source)
    names: dict[str, int] = {}
    for node in ast.walk(tree):  # names bound to a path built from __file__
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
            level = _levels(node.value, names)
            if isinstance(target, ast.Name) and level is not None:
                names[target.id] = level
    indexed = {  # ``.parents`` read at an index: the subscript counts, not the walk
        id(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Attribute)
    }
    found: dict[int, str] = {}  # line -> its widest such expression (the walk is breadth-first)
    for node in ast.walk(tree):
        stored = isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store)
        if id(node) in indexed or stored or not hasattr(node, "lineno"):
            continue
        level = _levels(node, names)
        if level is not None and level > depth + 1:
            found.setdefault(node.lineno, ast.unparse(node))
    return [f"line {line}: {text}" for line, text in sorted(found.items())]


def test_the_checker_sees_a_climb_out_of_the_package() -> None:
    """The line berkeley/grading/generate.py had, and ways around it, are caught; paths
    to the package's own folders pass."""
    out = [
        "REPO = Path(__file__).resolve().parents[2]",
        "HERE = Path(__file__).resolve().parents[1]\nREPO = HERE.parent",
        "ROOT = Path(__file__).parent.parent.parent / 'exercises'",
        "X = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))",
        "X = Path(__file__).parent / '..' / 'exercises'",
        "X = os.path.join(os.path.dirname(__file__), '..', 'exercises')",
        "X = [p for p in Path(__file__).parents if (p / '.git').exists()]",
    ]
    inside = [
        "PACKAGE = Path(__file__).resolve().parents[1]",
        "GRADING = Path(__file__).parent.parent / 'registry'",
        "X = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))",
        "COURSE = '../notebooks/05_qlearning.ipynb'",  # a link in a notebook, not a path
    ]
    for source in out:
        assert climbs_out(source, depth=1), source
    for source in inside:
        assert not climbs_out(source, depth=1), source


def test_no_module_reaches_outside_the_package() -> None:
    found = {}
    modules = sorted(PACKAGE.rglob("*.py"))
    assert len(modules) > 40  # the walk does see the package
    for path in modules:
        if path.relative_to(PACKAGE).as_posix() == EXCEPTION:
            continue
        depth = len(path.relative_to(PACKAGE).parts) - 1
        if out := climbs_out(path.read_text(encoding="utf-8"), depth):
            found[path.relative_to(ROOT).as_posix()] = out
    assert not found, f"paths built from __file__ that leave berkeley/: {found}"


def test_exercises_from_a_folder_without_sources_names_source(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["exercises"]) == 2
    error = capsys.readouterr().err
    assert "--source exercises/source holds no exercise sources" in error
    assert "give --source DIR" in error
    assert not any(tmp_path.iterdir())  # nothing written


def test_exercises_defaults_are_relative_to_the_working_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """From a copy of the course's folders, ``berkeley exercises`` reads and writes there;
    the solutions only where asked."""
    (tmp_path / "exercises").mkdir()
    os.symlink(SOURCE_DIR, tmp_path / "exercises" / "source")
    monkeypatch.chdir(tmp_path)
    assert cli.main(["exercises"]) == 0
    written = sorted(p.name for p in (tmp_path / "exercises").glob("*.ipynb"))
    sources = sorted(p.name for p in SOURCE_DIR.glob("[0-9][0-9]_*.ipynb"))
    assert written == sources and len(sources) >= 6
    assert list(tmp_path.iterdir()) == [tmp_path / "exercises"]  # no solutions folder
    assert cli.main(["exercises", "--check"]) == 0
    (tmp_path / "exercises" / sources[0]).write_text("{}", encoding="utf-8")
    assert cli.main(["exercises", "--check"]) == 1
