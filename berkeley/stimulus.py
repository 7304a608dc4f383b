"""The discounted tactile stimulus of an action series, and its ten classes (section 3.1).

An action series ``a_t, ..., a_1, a_0`` ends when a tactile sensor touches the ball. The
step taken ``t`` steps before the touch gets the stimulus

.. math:: s_t = \\gamma^t, \\qquad \\gamma = 0.9 \\text{ in the paper},

so the touching step has ``s_0 = 1`` and earlier steps fade geometrically. For ChiMerge
(eq. 2) the stimulus is cut into ten classes of width 0.1: class ``k`` holds
``[(k - 1) / 10, k / 10)``, and class 10 also holds 1.0 (the paper writes them on the
scale ``10 * s``: ``[0, 1), ..., [9, 10]``). Notebook ``03_selection`` plots both.

References
----------
The paper, sections 3.1 and 4.1 (cited in :mod:`berkeley.paper`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from berkeley._validate import as_finite_1d, check_int, check_real, check_unit_interval

N_CLASSES = 10  # the paper's ten stimulus classes, so ChiMerge has 10 - 1 = 9 degrees of freedom
GAMMA = 0.9  # the paper's discount
# 10 * s can land a hair below an integer by rounding (10 * 0.7 is fine, but a stimulus
# computed another way might give 6.999999999999999); 10 * s within this below an
# integer counts as on it, i.e. s within 1e-10 below a class boundary.
_BOUNDARY_TOLERANCE = 1e-9


def steps_before_touch(length: int) -> np.ndarray:
    """``t`` for each step of a series of ``length`` steps: ``length - 1, ..., 1, 0``.

    Element ``i`` is the number of steps between step ``i`` and the touch; the last step
    (the touching one) has ``t = 0``.
    """
    length = check_int("length", length, minimum=1)
    return np.arange(length - 1, -1, -1)


def discounted_stimulus(length: int, gamma: float = GAMMA) -> np.ndarray:
    """The stimulus ``s_t = gamma ** t`` of each step of a touch-ended series.

    Parameters
    ----------
    length : int
        Number of steps in the series, the touching step included (>= 1).
    gamma : float
        The discount, in [0, 1]; the paper uses 0.9.

    Returns
    -------
    numpy.ndarray
        Shape ``(length,)``, in the series' order: element ``i`` belongs to step ``i``,
        so the last element (the touch) is 1.0, the one before ``gamma``, and so on.

    Examples
    --------
    >>> discounted_stimulus(3)
    array([0.81, 0.9 , 1.  ])
    """
    gamma = check_unit_interval("gamma", gamma)
    return gamma ** steps_before_touch(length).astype(np.float64)


def stimulus_classes(s: ArrayLike) -> np.ndarray:
    """The class, 1..10, of each stimulus value in ``s``, any shape (vectorised
    :func:`stimulus_class`); the result has the shape of ``s``.

    Class ``k`` is ``[(k - 1) / 10, k / 10)``; class 10 is ``[0.9, 1.0]``. The class is a
    floor, not a rounding: 0.19 is class 2. Values within 1e-10 below a boundary count
    as on it, so ``0.9 ** 1`` is class 10 and ``0.9 ** 2 = 0.81`` class 9 whatever the
    last bit of their floating-point value.
    """
    shape = np.shape(s)
    values = as_finite_1d("s", np.ravel(s), min_length=0)
    outside = (values < 0) | (values > 1)
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise ValueError(f"s must be in [0, 1], got {values[i]} at index {i}")
    classes = np.floor(N_CLASSES * values + _BOUNDARY_TOLERANCE).astype(np.int64) + 1
    return np.minimum(classes, N_CLASSES).reshape(shape)


def stimulus_class(s: float) -> int:
    """The class, 1..10, of one stimulus value ``s`` in [0, 1] (see :func:`stimulus_classes`).

    >>> stimulus_class(1.0), stimulus_class(0.9), stimulus_class(0.81), stimulus_class(0.05)
    (10, 10, 9, 1)
    """
    value = check_real("s", s)
    if not 0 <= value <= 1:
        raise ValueError(f"s must be in [0, 1], got {s!r}")
    return int(stimulus_classes(value))
