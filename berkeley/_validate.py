"""The argument checks every public function of the library shares.

One error style throughout, so a newcomer's mistake surfaces at the call they wrote, not
as a numpy traceback three frames deeper:

- ``TypeError`` when the argument is not the kind of object asked for (a string where a
  number is expected, a dict where a ``WorldConfig`` is);
- ``ValueError`` when it is, but its value is not allowed (out of range, NaN, the wrong
  length or shape);
- the message always reads ``"<name> must be <what is allowed>, got <the value>"``.

NumPy scalars count as the Python numbers they stand for (``np.int64(80)`` is an int,
``np.float32(0.5)`` a real number); a bool is never a number.

Examples
--------
>>> check_int("n_states", 3, minimum=1)
3
>>> check_int("n_states", 0, minimum=1)
Traceback (most recent call last):
    ...
ValueError: n_states must be an int >= 1, got 0
>>> check_range("gamma", "0.9", 0, 1)
Traceback (most recent call last):
    ...
TypeError: gamma must be a real number in [0, 1], got '0.9'
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Integral, Real
from typing import Any, Literal, NoReturn, TypeVar, overload

import numpy as np
from numpy.typing import ArrayLike

T = TypeVar("T")


def fail(name: str, expected: str, value: Any, error: type[Exception] = ValueError) -> NoReturn:
    """Raise ``error`` with the library's one message: ``"<name> must be <expected>, got ..."``."""
    raise error(f"{name} must be {expected}, got {value!r}")


def require(condition: bool, name: str, expected: str, value: Any) -> None:
    """A ``ValueError`` naming ``name`` unless ``condition`` holds (checks across arguments)."""
    if not condition:
        fail(name, expected, value)


# --- scalars --------------------------------------------------------------------------


def _is_int(x: Any) -> bool:
    return isinstance(x, Integral) and not isinstance(x, (bool, np.bool_))


def _is_real(x: Any) -> bool:
    return isinstance(x, Real) and not isinstance(x, (bool, np.bool_))


def _bounds_text(low: float, high: float, low_open: bool, high_open: bool) -> str:
    """``"in [0, 1]"``, ``">= 0"``, ``"> 0"``, ``"<= 9"`` or ``""`` (no bound)."""
    low_given, high_given = low != -math.inf, high != math.inf
    if low_given and high_given:
        return f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if low_given:
        return f"{'>' if low_open else '>='} {low:g}"
    if high_given:
        return f"{'<' if high_open else '<='} {high:g}"
    return ""


def check_range(
    name: str,
    x: Any,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``x`` as a finite float between ``low`` and ``high`` (closed ends unless ``*_open``)."""
    if _is_real(x):
        value = float(x)
        above = value > low if low_open else value >= low
        below = value < high if high_open else value <= high
        if above and below and math.isfinite(value):  # the common case first
            return value
    bounds = _bounds_text(low, high, low_open, high_open)
    if not _is_real(x):
        fail(name, f"a real number {bounds}".rstrip(), x, TypeError)
    if not math.isfinite(float(x)):
        fail(name, f"a finite number {bounds}".rstrip(), x)
    fail(name, bounds, x)


def check_real(name: str, x: Any) -> float:
    """``x`` as a finite float."""
    return check_range(name, x)


def check_positive(name: str, x: Any) -> float:
    """``x`` as a finite float > 0."""
    return check_range(name, x, 0.0, low_open=True)


def check_unit_interval(name: str, x: Any, *, open_: bool = False) -> float:
    """``x`` as a float in [0, 1] (or in (0, 1) with ``open_=True``)."""
    return check_range(name, x, 0.0, 1.0, low_open=open_, high_open=open_)


@overload
def check_int(
    name: str,
    x: Any,
    *,
    minimum: int | None = ...,
    maximum: int | None = ...,
    allow_none: Literal[False] = ...,
) -> int: ...
@overload
def check_int(
    name: str,
    x: Any,
    *,
    minimum: int | None = ...,
    maximum: int | None = ...,
    allow_none: bool,
) -> int | None: ...
def check_int(
    name: str,
    x: Any,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
    allow_none: bool = False,
) -> int | None:
    """``x`` as an int (a NumPy integer too; not a bool, not a float such as ``3.0``), or
    None if ``allow_none``."""
    low = -math.inf if minimum is None else minimum
    high = math.inf if maximum is None else maximum
    if _is_int(x) and low <= x <= high:  # the common case first: this runs per step
        return int(x)
    if x is None and allow_none:
        return None
    expected = f"an int {_bounds_text(low, high, False, False)}".rstrip()
    if allow_none:
        expected = "None or " + expected
    fail(name, expected, x, TypeError if not _is_int(x) else ValueError)


def check_bool(name: str, x: Any) -> bool:
    """``x`` as a bool (``True``/``False`` or a NumPy bool; not 0, 1 or a string)."""
    if not isinstance(x, (bool, np.bool_)):
        fail(name, "True or False", x, TypeError)
    return bool(x)


def check_choice(name: str, x: Any, choices: Sequence[str]) -> str:
    """``x`` if it is one of ``choices``."""
    if not isinstance(x, str) or x not in choices:
        fail(name, f"one of {', '.join(map(repr, choices))}", x)
    return x


def check_instance(name: str, x: Any, kind: type[T]) -> T:
    """``x`` if it is a ``kind`` (e.g. a ``WorldConfig``); a ``TypeError`` otherwise."""
    if not isinstance(x, kind):
        raise TypeError(f"{name} must be a {kind.__name__}, got {type(x).__name__}: {x!r}"[:300])
    return x


@overload
def check_seed(
    name: str, seed: Any, *, generator: Literal[False] = ..., allow_none: Literal[False] = ...
) -> int: ...
@overload
def check_seed(
    name: str, seed: Any, *, generator: bool, allow_none: Literal[False] = ...
) -> int | np.random.Generator | np.random.SeedSequence: ...
@overload
def check_seed(
    name: str, seed: Any, *, generator: bool = ..., allow_none: bool
) -> int | np.random.Generator | np.random.SeedSequence | None: ...
def check_seed(
    name: str, seed: Any, *, generator: bool = False, allow_none: bool = False
) -> int | np.random.Generator | np.random.SeedSequence | None:
    """A seed: an int >= 0; with ``generator=True`` also a NumPy ``Generator`` or
    ``SeedSequence``; with ``allow_none=True`` also ``None`` (fresh entropy: not
    reproducible, so only where a function documents it)."""
    if seed is None and allow_none:
        return None
    if generator and isinstance(seed, (np.random.Generator, np.random.SeedSequence)):
        return seed
    kinds = ["an int >= 0"]
    if generator:
        kinds.append("a numpy Generator or SeedSequence")
    if allow_none:
        kinds.append("None")
    expected = kinds[0] if len(kinds) == 1 else ", ".join(kinds[:-1]) + " or " + kinds[-1]
    if not _is_int(seed):
        fail(name, expected, seed, TypeError)
    if seed < 0:
        fail(name, expected, seed)
    return int(seed)


def check_n_jobs(name: str, n_jobs: Any) -> int | None:
    """Worker processes: ``None`` (the library's default) or an int >= 1."""
    return check_int(name, n_jobs, minimum=1, allow_none=True)


# --- sequences and arrays -------------------------------------------------------------


@overload
def as_floats(name: str, values: Any, n: Literal[2]) -> tuple[float, float]: ...
@overload
def as_floats(name: str, values: Any, n: Literal[3]) -> tuple[float, float, float]: ...
@overload
def as_floats(name: str, values: Any, n: int) -> tuple[float, ...]: ...
def as_floats(name: str, values: Any, n: int) -> tuple[float, ...]:
    """``values`` as a tuple of ``n`` finite floats: a pose ``(x, y, theta)`` or a point.

    Anything that does not read as ``n`` finite numbers is a ``ValueError`` (as NumPy's
    own conversion), e.g. ``"abc"``, ``(1.0, 2.0)`` for a pose, or a NaN.
    """
    try:
        out = tuple([float(v) for v in values])
    except (TypeError, ValueError):
        out = ()
    if len(out) != n or not all(map(math.isfinite, out)):
        fail(name, f"{n} finite numbers", values)
    return out


def as_1d(name: str, x: ArrayLike, *, min_length: int = 1) -> np.ndarray:
    """``x`` as a 1-D numpy array of at least ``min_length`` elements (no dtype change)."""
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as err:  # ragged nested lists, odd objects
        raise TypeError(f"{name} must be a 1-D array-like, got {type(x).__name__}") from err
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got an array of shape {arr.shape}")
    if arr.size < min_length:
        raise ValueError(f"{name} must hold at least {min_length} value(s), got {arr.size}")
    return arr


def _check_real_dtype(name: str, arr: np.ndarray) -> None:
    kind_ok = np.issubdtype(arr.dtype, np.number) and arr.dtype != bool
    if not kind_ok or np.issubdtype(arr.dtype, np.complexfloating):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")


def as_finite_1d(
    name: str, x: ArrayLike, *, min_length: int = 1, allow_nan: bool = False
) -> np.ndarray:
    """``x`` as a 1-D float64 array of finite numbers (NaN allowed only if asked)."""
    arr = as_1d(name, x, min_length=min_length)
    _check_real_dtype(name, arr)
    arr = arr.astype(np.float64, copy=False)
    bad = np.isinf(arr) if allow_nan else ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name} must be finite, got {arr[i]} at index {i}")
    return arr


def as_finite_2d(name: str, x: ArrayLike) -> np.ndarray:
    """``x`` as a 2-D float64 array (rows x columns) of finite numbers."""
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be a 2-D array-like, got {type(x).__name__}") from err
    if arr.ndim != 2:
        raise ValueError(f"{name} must be 2-D (rows x columns), got shape {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"{name} must not be empty, got shape {arr.shape}")
    _check_real_dtype(name, arr)
    arr = arr.astype(np.float64, copy=False)
    if not np.isfinite(arr).all():
        row, col = (int(i[0]) for i in np.nonzero(~np.isfinite(arr)))
        raise ValueError(f"{name} must be finite, got {arr[row, col]} at [{row}, {col}]")
    return arr


def check_same_length(**arrays: Any) -> int:
    """The common length of the named arrays; ``ValueError`` naming them if they differ.

    Example: ``check_same_length(values=values, labels=labels)``.
    """
    lengths = {name: len(a) for name, a in arrays.items()}
    if len(set(lengths.values())) > 1:
        listed = ", ".join(f"{name} has {n}" for name, n in lengths.items())
        raise ValueError(f"{' and '.join(lengths)} must have the same length: {listed}")
    return next(iter(lengths.values()))
