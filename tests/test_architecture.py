"""ARCHITECTURE.md's diagram draws imports the code has.

Independent fact used: the import statements of the library's source files, read with
:mod:`ast` (not by importing them). Each arrow ``a -> c`` of the diagram (``a, b -> c``:
c imports a and b; a chain ``a -> b -> c`` link by link) must be an import of ``a`` by
``c``, anywhere in c (a package, ``cameras`` or ``grading``, counts as one module), and
every public module of the library must stand in the diagram.
"""

from __future__ import annotations

import ast
import itertools
import re

from paths import ROOT

PACKAGE = ROOT / "berkeley"
PACKAGES = ("cameras", "grading")  # drawn as one module each


def _module(name: str) -> str:
    """The diagram's name of ``berkeley.<name>``: a package's modules are the package."""
    top = name.split(".")[0]
    return top if top in PACKAGES else name


def _is_module(name: str) -> bool:
    base = PACKAGE.joinpath(*name.split("."))
    return (base / "__init__.py").is_file() or base.with_suffix(".py").is_file()


def imports() -> dict[str, set[str]]:
    """Module -> the library's modules it imports (the diagram's names)."""
    found: dict[str, set[str]] = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        if not parts:
            continue
        here = _module(".".join(parts))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
            else:
                continue
            for name in names:
                inner = name.removeprefix("berkeley.")
                if name.startswith("berkeley.") and _is_module(inner):
                    found.setdefault(here, set()).add(_module(inner))
    return found


def diagram() -> str:
    """The first code block after "How the modules feed each other"."""
    text = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
    after = text[text.index("How the modules feed each other") :]
    return re.search(r"```\n(.*?)```", after, re.S).group(1)


def arrows(block: str) -> list[tuple[str, str]]:
    """``(source, target)`` of every arrow: each line less its label (on a line that does
    not start with a space, the words before the first run of two spaces), cut into
    clauses at ``;``, each clause a chain of ``->``."""
    out = []
    for line in block.splitlines():
        labelled = not line.startswith(" ")
        body = re.split(r"\s{2,}", line, maxsplit=1)[-1] if labelled else line.strip()
        for clause in filter(None, (c.strip() for c in body.split(";"))):
            links = [[m.strip() for m in part.split(",")] for part in clause.split("->")]
            for sources, targets in itertools.pairwise(links):
                out += [(s, t) for s in sources for t in targets]
    return out


def test_the_parser_reads_chains_lists_and_clauses() -> None:
    block = "the world       config -> robot, bumper -> world;  a -> c\n                b -> c\n"
    assert arrows(block) == [
        ("config", "robot"),
        ("config", "bumper"),
        ("robot", "world"),
        ("bumper", "world"),
        ("a", "c"),
        ("b", "c"),
    ]


def test_the_import_reader_finds_imports_it_is_shown() -> None:
    found = imports()
    assert {"bumper", "robot", "config"} <= found["world"]  # world.py's own import lines
    assert "features" in found["cameras"] and "cameras" in found["grading"]


def test_every_arrow_of_the_diagram_is_an_import() -> None:
    found, drawn = imports(), arrows(diagram())
    assert len(drawn) > 40
    missing = [f"{s} -> {t}" for s, t in drawn if s not in found.get(t, set())]
    assert not missing, f"ARCHITECTURE.md draws imports the code does not have: {missing}"


def test_every_public_module_is_in_the_diagram() -> None:
    named = {m for arrow in arrows(diagram()) for m in arrow}
    public = {
        _module(".".join(p.relative_to(PACKAGE).with_suffix("").parts))
        for p in PACKAGE.glob("*.py")
        if not p.name.startswith("_")
    } | set(PACKAGES)
    assert not public - named, f"modules the diagram leaves out: {sorted(public - named)}"
