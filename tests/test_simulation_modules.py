"""The dataset's cache key holds the source of every module that decides what a frame holds.

Independent fact used: the import statements of the library's own source files, read
with :mod:`ast` (not by importing them). Starting at the module of ``run_life``, every
``berkeley`` module reached through imports must be in
:data:`berkeley.experiment.SIMULATION_MODULES`, or an edit to it would serve a stale
dataset from the cache.
"""

from __future__ import annotations

import ast
from pathlib import Path

from berkeley import experiment

ROOT = Path(experiment.__file__).parent
# reached by the walk but deciding nothing a frame holds: the cache only stores the result;
# _kernels only chooses between a kernel and its Python path, which agree bit for bit
NOT_SIMULATION = {"cache", "_kernels"}


def _path(module: str) -> Path:
    """The source file of ``berkeley.<module>``: a package's ``__init__.py``, a module's
    ``.py``, or a compiled kernel's ``.c`` (which imports no Python module)."""
    base = ROOT.joinpath(*module.split("."))
    for path in (base / "__init__.py", base.with_suffix(".py"), base.with_suffix(".c")):
        if path.exists():
            return path
    return base.with_suffix(".py")


def _is_module(module: str) -> bool:
    return _path(module).exists()


def _loads_a_kernel(node: ast.AST) -> bool:
    return (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and ast.unparse(node.func) == "_kernels.load"
        and bool(node.args)
        and isinstance(node.args[0], ast.Constant)
    )


def berkeley_imports(module: str) -> set[str]:
    """The ``berkeley`` modules one module's source imports, as names below ``berkeley``."""
    found: set[str] = set()
    if _path(module).suffix == ".c":
        return found
    for node in ast.walk(ast.parse(_path(module).read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            # from berkeley.x import y: module x, and y too if y is a module of x
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        elif _loads_a_kernel(node):  # _kernels.load("x"): a compiled kernel, berkeley.x
            names = [f"berkeley.{node.args[0].value}"]
        else:
            continue
        for name in names:
            inner = name.removeprefix("berkeley.")
            if name.startswith("berkeley.") and _is_module(inner):
                found.add(inner)
    return found


def reached_from(start: str) -> set[str]:
    """Every ``berkeley`` module ``start`` imports, directly or through another."""
    seen, todo = set(), [start]
    while todo:
        module = todo.pop()
        if module not in seen:
            seen.add(module)
            todo.extend(berkeley_imports(module))
    return seen


def test_the_walk_finds_imports_it_is_shown() -> None:
    # world.py imports bumper, config and robot (its own import lines say so)
    assert {"bumper", "config", "robot", "_validate"} <= berkeley_imports("world")
    assert {"cameras.panoramic", "cameras.pinhole"} <= berkeley_imports("cameras")
    # a compiled kernel is loaded through _kernels.load, and found by its C source
    assert "cameras._panorama_kernel" in berkeley_imports("cameras.panoramic")
    assert _path("cameras._panorama_kernel").suffix == ".c"


def test_every_module_on_run_lifes_path_is_in_the_cache_key() -> None:
    assert experiment.run_life.__module__ == "berkeley.experiment"
    reached = reached_from("experiment") - NOT_SIMULATION
    missing = reached - set(experiment.SIMULATION_MODULES)
    assert not missing, f"add {sorted(missing)} to experiment.SIMULATION_MODULES"


def test_every_module_in_the_key_exists_and_its_source_is_hashed() -> None:
    for module in experiment.SIMULATION_MODULES:
        assert _is_module(module), module
        assert experiment._source(module) == _path(module).read_bytes()


def test_editing_look_changes_the_key(monkeypatch) -> None:
    # look lives in the camera contract, which the task's core calls: editing it
    # changes the code hash
    from berkeley import task

    assert task.look.__module__ == "berkeley.cameras.base"
    before = experiment._code_hash(experiment.SIMULATION_MODULES)
    real = experiment._source
    monkeypatch.setattr(
        experiment,
        "_source",
        lambda m: real(m) + b"\nEDITED_LOOK = 1\n" if m == "cameras.base" else real(m),
    )
    experiment._code_hash.cache_clear()
    try:
        assert experiment._code_hash(experiment.SIMULATION_MODULES) != before
    finally:
        monkeypatch.undo()
        experiment._code_hash.cache_clear()
