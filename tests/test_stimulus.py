"""The discounted tactile stimulus and its ten classes (section 3.1), on hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from berkeley.stimulus import (
    N_CLASSES,
    discounted_stimulus,
    steps_before_touch,
    stimulus_class,
    stimulus_classes,
)


def test_stimulus_of_a_four_step_series_by_hand():
    np.testing.assert_allclose(discounted_stimulus(4), [0.729, 0.81, 0.9, 1.0], rtol=1e-15)
    np.testing.assert_array_equal(steps_before_touch(4), [3, 2, 1, 0])


def test_a_single_step_series_is_the_touch():
    np.testing.assert_array_equal(discounted_stimulus(1), [1.0])


def test_the_discount_is_a_parameter():
    np.testing.assert_allclose(discounted_stimulus(3, gamma=0.5), [0.25, 0.5, 1.0])
    np.testing.assert_array_equal(discounted_stimulus(3, gamma=1.0), [1.0, 1.0, 1.0])


@given(st.integers(1, 200), st.floats(0.01, 1.0))
def test_each_step_back_multiplies_by_gamma(length, gamma):
    s = discounted_stimulus(length, gamma)
    assert s[-1] == 1.0 and len(s) == length
    np.testing.assert_allclose(s[:-1], s[1:] * gamma, rtol=1e-12)


@pytest.mark.parametrize(
    ("s", "expected"),
    [
        (1.0, 10),
        (0.9, 10),  # 0.9 ** 1: class 10 = [0.9, 1.0]
        (0.9**2, 9),  # 0.81
        (0.9**3, 8),  # 0.729
        (0.9**7, 5),  # 0.478...
        (0.9**21, 2),  # 0.109...
        (0.9**22, 1),  # 0.0984...
        (0.0, 1),
        (0.1, 2),  # a boundary belongs to the class above it
        (0.19, 2),  # a floor, not a rounding
        (0.3, 4),  # 10 * 0.3 is 3.0000000000000004
        (0.7, 8),
        (0.699999999, 7),  # 1e-9 below a boundary is below it
    ],
)
def test_stimulus_class_by_hand(s, expected):
    assert stimulus_class(s) == expected


def test_classes_of_a_series():
    # 0.9 ** t for t = 10..0: 0.349, 0.387, 0.430, 0.478, 0.531, 0.590, 0.656, 0.729, 0.81, 0.9, 1
    expected = [4, 4, 5, 5, 6, 6, 7, 8, 9, 10, 10]
    np.testing.assert_array_equal(stimulus_classes(discounted_stimulus(11)), expected)


@given(st.floats(0.0, 1.0))
def test_vectorised_classes_agree_and_stay_in_range(s):
    k = stimulus_class(s)
    assert 1 <= k <= N_CLASSES
    assert stimulus_classes([s, s]).tolist() == [k, k]
    if s < 1.0:
        assert (k - 1) / 10 - 1e-9 <= s < k / 10


def test_classes_keep_the_shape():
    assert stimulus_classes([[0.05, 0.95]]).tolist() == [[1, 10]]
    assert stimulus_classes(0.5).shape == ()


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: discounted_stimulus(0), ValueError, "length must be an int >= 1, got 0"),
        (lambda: discounted_stimulus(2.5), TypeError, "length must be an int"),
        (lambda: discounted_stimulus(True), TypeError, "length must be an int"),
        (lambda: discounted_stimulus(3, gamma=1.5), ValueError, r"gamma must be in \[0, 1\]"),
        (lambda: discounted_stimulus(3, gamma=-0.1), ValueError, "gamma"),
        (lambda: discounted_stimulus(3, gamma=float("nan")), ValueError, "gamma"),
        (lambda: stimulus_class(1.2), ValueError, r"s must be in \[0, 1\]"),
        (lambda: stimulus_class(float("nan")), ValueError, "s must be a finite"),
        (lambda: stimulus_classes([0.5, -0.1]), ValueError, "index 1"),
        (lambda: stimulus_classes([0.5, np.nan]), ValueError, "s must be finite"),
        (lambda: stimulus_classes(["a"]), TypeError, "s must hold real numbers"),
    ],
)
def test_bad_input_names_the_argument(call, error, match):
    with pytest.raises(error, match=match):
        call()
