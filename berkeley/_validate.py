"""Small input checks shared by the library's public functions.

Every check raises ``ValueError`` (or ``TypeError`` for a wrong kind of object) whose
message names the argument and says what was expected, so a newcomer's mistake surfaces
at the call they wrote, not as a numpy traceback three frames deeper.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Integral, Real
from typing import Any

import numpy as np
from numpy.typing import ArrayLike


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


def as_finite_1d(
    name: str, x: ArrayLike, *, min_length: int = 1, allow_nan: bool = False
) -> np.ndarray:
    """``x`` as a 1-D float64 array of finite numbers (NaN allowed only if asked)."""
    arr = as_1d(name, x, min_length=min_length)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.complexfloating):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    bad = np.isinf(arr) if allow_nan else ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name} must be finite, got {arr[i]} at index {i}")
    return arr


def as_finite_2d(name: str, x: ArrayLike) -> np.ndarray:
    """``x`` as a 2-D float64 array (rows x columns) of finite numbers."""
    arr = np.asarray(x)
    if arr.ndim != 2:
        raise ValueError(f"{name} must be 2-D (rows x columns), got shape {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"{name} must not be empty, got shape {arr.shape}")
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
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


def check_real(name: str, x: Any) -> float:
    """``x`` as a finite float (not a bool)."""
    if isinstance(x, bool) or not isinstance(x, Real) or not math.isfinite(x):
        raise ValueError(f"{name} must be a finite real number, got {x!r}")
    return float(x)


def check_positive(name: str, x: Any) -> float:
    """``x`` as a finite float > 0."""
    value = check_real(name, x)
    if value <= 0:
        raise ValueError(f"{name} must be > 0, got {x!r}")
    return value


def check_unit_interval(name: str, x: Any, *, open_: bool = False) -> float:
    """``x`` as a float in [0, 1] (or in (0, 1) with ``open_=True``)."""
    value = check_real(name, x)
    inside = 0 < value < 1 if open_ else 0 <= value <= 1
    if not inside:
        raise ValueError(f"{name} must be in {'(0, 1)' if open_ else '[0, 1]'}, got {x!r}")
    return value


def check_int(name: str, x: Any, *, minimum: int | None = None) -> int:
    """``x`` as an int (not a bool), at least ``minimum`` if given."""
    if isinstance(x, bool) or not isinstance(x, Integral):
        raise TypeError(f"{name} must be an int, got {x!r}")
    if minimum is not None and x < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {x!r}")
    return int(x)


def check_choice(name: str, x: Any, choices: Sequence[str]) -> str:
    """``x`` if it is one of ``choices``."""
    if not isinstance(x, str) or x not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}; got {x!r}")
    return x
