"""Answers as plain data, built in the child from the learner's objects.

Plain data is what the checking process may hold of a learner's answer: exact builtin
numbers, strings, lists, tuples and dicts, NumPy arrays of numbers or strings, and
:class:`~.protocol.Opaque` for anything else. :func:`to_plain` builds it in the child,
:mod:`.channel` carries it; the parent trusts neither (a notebook can replace both in
the child), and reads what arrives with the channel's bounds.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import Any

import numpy as np

from .protocol import Opaque

MAX_DEPTH = 32  # nesting of lists in an answer
MAX_ITEMS = 100_000  # items read from an iterator answer (the channel carries no more)
PLAIN_KINDS = frozenset("biufcU")  # NumPy dtype kinds an answer's array may have
MAX_TEXT = 2000  # characters kept of an exception's message or an answer's repr


class UnreadableError(Exception):
    """An answer that cannot be turned into plain data; the message says why."""


_EXACT = (type(None), bool, int, float, complex, str)
_BASE_VALUE: dict[type, Callable[[Any], Any]] = {
    int: int.__int__,
    float: float.__float__,
    str: str.__str__,
}


def to_plain(value: Any, depth: int = 0) -> Any:
    """``value`` as plain data: exact builtin numbers and strings, lists, tuples, dicts
    and NumPy arrays of numbers; anything else becomes an :class:`~.protocol.Opaque`.

    Runs in the child, on the learner's objects: their own methods are called only
    where an answer needs them (``__array__``, ``__index__``, ``__float__``, ``__iter__``,
    ``__repr__``), and the base classes' methods everywhere else, so that an ``int``
    subclass arrives as a plain int whatever its ``__eq__`` says.
    """
    kind = type(value)
    if kind in _EXACT:
        return value
    if depth > MAX_DEPTH:
        raise UnreadableError(f"it is nested more than {MAX_DEPTH} levels deep")
    if isinstance(value, np.ndarray):
        return _plain_array(np.ndarray.view(value, np.ndarray), depth)
    if isinstance(value, np.generic) and kind.__module__ == "numpy":
        item = value.item()
        return item if type(item) in _EXACT else Opaque(kind.__name__, _repr(value))
    for base, base_value in _BASE_VALUE.items():  # a subclass: its base value, not its methods
        if isinstance(value, base):
            return base_value(value)
    if isinstance(value, complex):
        return complex(complex.real.__get__(value), complex.imag.__get__(value))
    if isinstance(value, tuple):
        items = [tuple.__getitem__(value, i) for i in range(tuple.__len__(value))]
        return tuple(to_plain(v, depth + 1) for v in items)
    if isinstance(value, list):
        items = [list.__getitem__(value, i) for i in range(list.__len__(value))]
        return [to_plain(v, depth + 1) for v in items]
    if isinstance(value, dict):
        return {to_plain(k, depth + 1): to_plain(v, depth + 1) for k, v in dict.items(value)}
    return _plain_other(value, depth)


def _plain_array(array: np.ndarray, depth: int) -> Any:
    if array.dtype.fields is None and array.dtype.kind in PLAIN_KINDS:
        return np.array(array, copy=True, order="C")
    if array.dtype.kind == "O":
        flat = [to_plain(v, depth + 1) for v in array.ravel().tolist()]
        return _nest(flat, array.shape)
    return Opaque(f"array of {array.dtype}", _repr(array))


def _nest(flat: list[Any], shape: tuple[int, ...]) -> Any:
    """A flat list as nested lists of ``shape`` (an object array's elements)."""
    if not shape:
        return flat[0]
    if len(shape) == 1:
        return flat
    step = len(flat) // shape[0] if shape[0] else 0
    return [_nest(flat[i * step : (i + 1) * step], shape[1:]) for i in range(shape[0])]


def _plain_other(value: Any, depth: int) -> Any:
    """An answer of another type: through the protocols a number or an array offers."""
    kind = type(value)
    if hasattr(kind, "__array__") or hasattr(kind, "__array_interface__"):
        return to_plain(np.asarray(value), depth + 1)
    if hasattr(kind, "__index__"):
        return int.__int__(int(value.__index__()))
    if hasattr(kind, "__float__"):
        return float.__float__(float(value))
    if hasattr(kind, "__iter__") and not isinstance(value, (set, frozenset, bytes, bytearray)):
        items = list(itertools.islice(iter(value), MAX_ITEMS + 1))
        if len(items) > MAX_ITEMS:
            raise UnreadableError(f"it yields more than {MAX_ITEMS} items")
        return [to_plain(v, depth + 1) for v in items]
    return Opaque(kind.__name__ if isinstance(kind.__name__, str) else "object", _repr(value))


def _repr(value: Any) -> str:
    try:
        text = repr(value)
    except BaseException:  # even SystemExit: this is the learner's object
        return ""
    text = str.__str__(text) if isinstance(text, str) else ""
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT] + " ..."
