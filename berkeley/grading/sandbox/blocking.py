"""The library's own answer to an exercise, switched off in the child process.

:func:`block` replaces the code of each function an exercise names (:attr:`Job.blocked`)
by code that raises :class:`ReferenceUnavailableError`, so that the learner's function
cannot hand back the library's answer; the functions of earlier exercises still work.
"""

from __future__ import annotations

import dis
import importlib
import types
from collections.abc import Callable
from typing import Any


class ReferenceUnavailableError(RuntimeError):
    """Raised in the child by the library's own answer to the exercise being checked."""


def resolve(dotted: str) -> Any:
    """The object a dotted name ``package.module.Class.attribute`` names."""
    parts = dotted.split(".")
    for split in range(len(parts), 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        for attribute in parts[split:]:
            obj = getattr(obj, attribute)
        return obj
    raise ImportError(f"no module in {dotted!r}")


def block(names: tuple[str, ...], learner: str) -> None:
    """Make each function named in ``names`` raise :class:`ReferenceUnavailableError`.

    The function object itself changes (its code is replaced), so every name bound to
    it, ``from berkeley.chimerge import chimerge`` included, and every library function that
    calls it, raises. Only ever done in a child process.
    """
    for dotted in names:
        try:
            func = resolve(dotted)
        except (ImportError, AttributeError):
            continue
        func = getattr(func, "__func__", func)
        if isinstance(func, types.FunctionType):
            message = (
                f"{dotted} is the library's own answer to this exercise, so it is switched "
                f"off while {learner} is checked: write {learner} yourself (the functions "
                "of earlier exercises still work)."
            )
            func.__code__ = _blocker(func, message)


def _blocker(func: types.FunctionType, message: str) -> types.CodeType:
    """Code with the free variables of ``func`` that raises ReferenceUnavailableError(message)."""
    free = func.__code__.co_freevars
    lines = ["def outer():"]
    lines += [f"    {name} = None" for name in free]
    lines += ["    def blocked(*args, **kwargs):"]
    if free:
        lines += [f"        ({', '.join(free)},)"]
    lines += [
        "        raise __import__('berkeley.grading.sandbox.blocking', fromlist=['x'])"
        f".ReferenceUnavailableError({message!r})",
        "    return blocked",
    ]
    namespace: dict[str, Any] = {}
    exec("\n".join(lines), namespace)  # our own text, no learner input
    return namespace["outer"]().__code__


def imported_by(func: Callable[..., Any]) -> set[str]:
    """Dotted names ``module.name`` that ``func``'s body imports (``from module import name``)."""
    names, module = set(), None
    for instruction in dis.get_instructions(func):
        if instruction.opname == "IMPORT_NAME":
            module = instruction.argval
        elif instruction.opname == "IMPORT_FROM" and module:
            names.add(f"{module}.{instruction.argval}")
    return names
