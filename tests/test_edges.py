"""The rules at their boundaries: each comparison on the exact value where it flips.

Three mutations once survived the suite, each on a boundary: ``variation < min_variation``
turned into ``<=``, ``r < r_threshold`` into ``<=``, and the stimulus classes' boundary
tolerance set to 0. Each case below is computed by hand on numbers that floating point
holds exactly (halves, quarters, small integers), so the value *is* the boundary, and the
next float below it is on the other side.

- selection (eq. 1): a feature passes on ``r >= r_threshold`` (``|r|`` in absolute mode)
  and ``variation >= min_variation``: equality selects.
- stimulus classes (section 3.1): class ``floor(10 s + 1e-9) + 1``, so an ``s`` within
  1e-10 below ``k / 10`` counts as on the boundary (class ``k + 1``), and one 2e-10 below
  does not.
"""

from __future__ import annotations

import numpy as np
import pytest

from berkeley.selection import (
    MIN_VARIATION,
    R_THRESHOLD,
    pearson_r,
    select_features,
    select_from_summary,
)
from berkeley.stimulus import stimulus_class, stimulus_classes

BELOW = -np.inf


def _below(x: float) -> float:
    return float(np.nextafter(x, BELOW))


# --- r equal to the threshold ----------------------------------------------------------

# x = (1, 2, 3) against s = (1, 3, 2) / 4: deviations (-1, 0, 1) and (-1, 1, 0) / 4, so
# r = 1 / sqrt(2 * 2) = 0.5 exactly; x reversed gives -0.5.
X = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])
S = np.array([0.25, 0.75, 0.5])
ONE_SERIES = np.zeros(3, dtype=int)


def test_the_hand_computed_r_is_exactly_one_half() -> None:
    assert pearson_r(X[:, 0], S) == 0.5 == R_THRESHOLD
    assert pearson_r(X[:, 1], S) == -0.5


def test_an_r_equal_to_the_threshold_is_selected_and_one_float_below_is_not() -> None:
    at = select_features(X, S, ONE_SERIES, r_threshold=0.5, min_variation=0)
    assert at.selected == ["f1"]
    assert at.rows[0].passes_r and ">= 0.5" in at.rows[0].reason
    above = select_features(X, S, ONE_SERIES, r_threshold=np.nextafter(0.5, 1), min_variation=0)
    assert above.selected == []
    assert not above.rows[0].passes_r


def test_an_absolute_r_equal_to_the_threshold_is_selected() -> None:
    at = select_features(X, S, ONE_SERIES, r_threshold=0.5, mode="absolute", min_variation=0)
    assert at.selected == ["f1", "f2"]  # |-0.5| = 0.5 passes as +0.5 does
    signed = select_features(X, S, ONE_SERIES, r_threshold=0.5, min_variation=0)
    assert signed.selected == ["f1"]


def test_the_summary_rule_selects_at_the_threshold_too() -> None:
    r = {"f1": R_THRESHOLD, "f2": _below(R_THRESHOLD)}
    variance = {"f1": 1.0, "f2": 1.0}
    assert select_from_summary(r, variance).selected == ["f1"]


# --- a variation equal to the minimum --------------------------------------------------

# One series (0, 1): its mean 0.5, deviations +-0.5, so the within-series SD is 0.5, and
# with a scale of 10 the variation is 0.5 / 10 = 0.05 = MIN_VARIATION (the nearest float
# to 0.05 both ways). The stimulus (0.5, 1) gives r = +1.
VARIED = np.array([[0.0], [1.0]])
S2 = np.array([0.5, 1.0])
SERIES2 = np.zeros(2, dtype=int)


def test_a_variation_equal_to_the_minimum_is_selected() -> None:
    at = select_features(VARIED, S2, SERIES2, scale=[10.0])
    assert at.rows[0].variation == MIN_VARIATION == 0.05
    assert at.selected == ["f1"]


def test_a_variation_one_float_below_the_minimum_is_not() -> None:
    below = select_features(VARIED, S2, SERIES2, scale=[np.nextafter(10.0, np.inf)])
    assert below.rows[0].variation < MIN_VARIATION
    assert below.selected == []
    assert below.rows[0].status == "low variation"


def test_the_summary_rule_selects_a_variation_at_the_minimum() -> None:
    # variance 0.25 -> SD 0.5 -> / 10 = 0.05
    chosen = select_from_summary({"f1": 0.9}, {"f1": 0.25}, scale={"f1": 10.0})
    assert chosen.rows[0].variation == MIN_VARIATION
    assert chosen.selected == ["f1"]
    below = select_from_summary({"f1": 0.9}, {"f1": _below(0.25)}, scale={"f1": 10.0})
    assert below.selected == []


# --- the stimulus classes' boundary tolerance -------------------------------------------


@pytest.mark.parametrize("k", range(1, 10))
def test_a_stimulus_a_hair_below_a_boundary_counts_as_on_it(k: int) -> None:
    boundary = k / 10
    assert stimulus_class(boundary) == k + 1  # a boundary belongs to the class above
    assert stimulus_class(_below(boundary)) == k + 1  # one float below: rounding, on it
    assert stimulus_class(boundary - 0.5e-10) == k + 1  # within the tolerance
    assert stimulus_class(boundary - 2e-10) == k  # past it: below the boundary


def test_a_stimulus_computed_another_way_lands_in_its_class() -> None:
    # 1 - 0.9 is 0.09999999999999998 in floating point, so 10 s = 0.9999999999999998: a
    # floor without the tolerance would call it class 1, not 2.
    s = 1 - 0.9
    assert 10 * s < 1
    assert stimulus_class(s) == 2
    # 0.9 ** 2 and 0.9 ** 3 stay in classes 9 and 8 (0.81, 0.729), the touch in 10
    assert stimulus_classes([0.9**0, 0.9**1, 0.9**2, 0.9**3]).tolist() == [10, 10, 9, 8]
