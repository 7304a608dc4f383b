"""Tests of berkeley.states: intervals as states (IntervalStates, state_spaces, make_env).

Independent facts used: the definition of an interval (bound_k <= v < bound_k+1);
mixed-radix numbers worked by hand; a binomial test of how often a stand-in env ends;
ChiMerge's own ``interval_of``; Gymnasium's env checker and its spec machinery.
"""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats
from stand_in_envs import ChainEnv, FeatureEnv

from berkeley.chimerge import chimerge
from berkeley.config import PanoramaConfig, WorldConfig
from berkeley.env import BallReachEnv
from berkeley.features import FEATURE_IDS
from berkeley.qlearning import QLearner, train
from berkeley.states import IntervalStates, make_env, state_spaces

P_MIN = 1e-3  # significance of the frequency test (its seeds are fixed)


def features(**values: float) -> np.ndarray:
    x = np.zeros(9)
    for name, value in values.items():
        x[int(name[1:]) - 1] = value
    return x


def test_interval_of_one_feature_hand_cases():
    wrapper = IntervalStates(FeatureEnv(), {"f3": [0.0, 10.0, 50.0]})
    assert wrapper.n_states == 3 and wrapper.observation_space == spaces.Discrete(3)
    cases = {0.0: 0, 9.99: 0, 10.0: 1, 49.0: 1, 50.0: 2, 1e6: 2, -5.0: 0}
    for value, interval in cases.items():
        assert wrapper.state_of(features(f3=value)) == interval, value
    assert wrapper.decode(2) == (2,)


def test_product_state_is_mixed_radix_in_the_given_order():
    f3_first = IntervalStates(FeatureEnv(), {"f3": [0.0, 10.0, 50.0], "f1": [0.0, 80.0]})
    x = features(f3=20.0, f1=100.0)  # f3 in interval 1 of 3, f1 in interval 1 of 2
    assert f3_first.n_states == 6 and f3_first.dims == (3, 2)
    assert f3_first.state_of(x) == 1 * 2 + 1
    assert f3_first.decode(3) == (1, 1)
    f1_first = IntervalStates(FeatureEnv(), {"f1": [0.0, 80.0], "f3": [0.0, 10.0, 50.0]})
    assert f1_first.state_of(x) == 1 * 3 + 1
    assert f1_first.state_of(features(f3=50.0, f1=-1.0)) == 0 * 3 + 2
    by_index = IntervalStates(FeatureEnv(), [(2, [0.0, 10.0, 50.0]), (0, [0.0, 80.0])])
    assert by_index.state_of(x) == f3_first.state_of(x)
    # every state decodes to distinct digits and back
    digits = {f3_first.decode(s) for s in range(6)}
    assert digits == {(i, j) for i in range(3) for j in range(2)}


class _Result:  # what a ChiMerge result looks like to the wrapper
    bounds = np.array([1.0, 2.0])


def test_a_chimerge_result_stands_for_its_bounds():
    wrapper = IntervalStates(FeatureEnv(), {"f3": _Result()})
    assert wrapper.state_of(features(f3=2.0)) == 1


@given(
    st.lists(st.floats(-100, 100), min_size=1, max_size=8, unique=True),
    st.floats(-200, 200),
)
def test_a_value_lies_in_its_interval(bounds, value):
    bounds = sorted(bounds)
    k = IntervalStates(FeatureEnv(), {"f5": bounds}).state_of(features(f5=value))
    assert 0 <= k < len(bounds)
    assert value >= bounds[k] or k == 0
    assert k == len(bounds) - 1 or value < bounds[k + 1]


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped")  # checking the wrapper
def test_wrapped_env_passes_gymnasium_checks():
    env = IntervalStates(FeatureEnv(), {"f3": [0.0, 3.0, 6.0, 9.0], "f1": [0.0, 5.0]})
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert isinstance(obs, int) and env.observation_space.contains(obs)
    raw, _ = FeatureEnv().reset(seed=0)  # the same draw, unwrapped
    assert obs == env.state_of(raw)


def test_training_through_the_wrapper_sees_the_envs_ends():
    """FeatureEnv ends with chance 0.1 per step whatever the action (f3 >= 9), and
    truncates at 20 steps: an episode succeeds with probability 1 - 0.9^20 = 0.878, a
    failed one lasts exactly 20 steps, and the return is 1 exactly on a success."""
    env = IntervalStates(FeatureEnv(), {"f3": [0.0, 3.0, 6.0, 9.0], "f1": [0.0, 5.0]})
    curve = train(env, QLearner(env.n_states, 5, seed=0), episodes=400, seed=0)
    np.testing.assert_array_equal(curve.returns, curve.successes.astype(float))
    assert (curve.lengths[~curve.successes] == 20).all()
    p_success = 1 - 0.9**20
    assert stats.binomtest(int(curve.successes.sum()), 400, p_success).pvalue > P_MIN
    # the mean length of a geometric episode cut at 20: sum_{t<20} 0.9^t = (1 - 0.9^20) / 0.1
    assert curve.lengths.mean() == pytest.approx(p_success / 0.1, rel=0.1)


# --- the wrapper and its lookup ---------------------------------------------------------


def test_states_are_chimerges_intervals():
    rng = np.random.default_rng(0)
    values = rng.uniform(0, 100, 300)
    result = chimerge(values, (values > 40).astype(int) + (values > 70), threshold=3.0)
    wrapper = IntervalStates(FeatureEnv(), {"f3": result})
    probes = np.concatenate([values, result.bounds, [-1.0, 1e9]])
    got = [wrapper.state_of(features(f3=v)) for v in probes]
    np.testing.assert_array_equal(got, result.interval_of(probes))


@pytest.mark.filterwarnings("ignore:.*env.reset to get variables from other wrappers")
def test_the_wrapper_is_recorded_in_the_spec_and_make_rebuilds_it():
    env = gymnasium.make("berkeley/BallReach-v0", max_steps=5)
    wrapped = IntervalStates(env, {"f3": [0.0, 10.0, 50.0]})
    recorded = wrapped.spec.additional_wrappers[-1]
    assert recorded.name == "IntervalStates"
    assert recorded.entry_point == "berkeley.states:IntervalStates"
    assert recorded.kwargs == {"bounds": {"f3": [0.0, 10.0, 50.0]}, "feature_ids": FEATURE_IDS}
    rebuilt = gymnasium.make(wrapped.spec)
    assert rebuilt.observation_space == spaces.Discrete(3)
    for seed in (0, 1, 2):
        assert rebuilt.reset(seed=seed)[0] == wrapped.reset(seed=seed)[0]


# --- the state spaces and the task ----------------------------------------------------


def test_state_spaces_are_the_papers_and_one_with_the_ball_side():
    config = WorldConfig().replace(camera=PanoramaConfig(width_px=90, height_px=60))
    result = chimerge([0.0, 1.0, 5.0, 6.0, 20.0, 21.0], [1, 1, 5, 5, 9, 9], threshold=1.0)
    assert result.bounds.tolist() == [0.0, 5.0, 20.0]
    got = state_spaces("f3", result, config)
    assert got == {
        "f3 (paper)": {"f3": [0.0, 5.0, 20.0]},
        "f3 + ball side (f1)": {"f3": [0.0, 5.0, 20.0], "f1": [0.0, 30.0, 60.0]},
    }
    assert list(got) == ["f3 (paper)", "f3 + ball side (f1)"]  # the paper's first


def test_make_env_is_the_task_through_the_intervals():
    config = WorldConfig()
    env = make_env(config, {"f3": [0.0, 10.0], "f1": [0.0, 40.0]}, max_steps=np.int64(3))
    assert isinstance(env.unwrapped, BallReachEnv) and env.unwrapped.max_steps == 3
    assert env.n_states == 4 and env.dims == (2, 2)
    state, _ = env.reset(seed=4)
    raw, _ = BallReachEnv(config, max_steps=3).reset(seed=4)
    assert state == env.state_of(raw)
    ends = [env.step(2)[2:4] for _ in range(3)]  # (terminated, truncated) per step
    assert ends[-1] in {(True, False), (False, True)}  # touched, or cut at max_steps


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: state_spaces("f10", [0.0, 1.0], WorldConfig()), ValueError, "chosen"),
        (lambda: state_spaces("f3", [1.0, 0.0], WorldConfig()), ValueError, "increasing"),
        (lambda: state_spaces("f3", [0.0, 1.0], {}), TypeError, "config must be a WorldConfig"),
        (lambda: make_env(WorldConfig(), [0.0, 1.0], 5), TypeError, "space must be a mapping"),
        (lambda: make_env(WorldConfig(), {"f3": [0.0]}, 0), ValueError, "max_steps"),
        (lambda: make_env(WorldConfig(), {"f3": [0.0]}, 2.5), TypeError, "max_steps"),
        (lambda: make_env({}, {"f3": [0.0]}, 5), TypeError, "config"),
        (lambda: IntervalStates(FeatureEnv(), "f3"), TypeError, "bounds must be a mapping"),
        (lambda: IntervalStates(FeatureEnv(), {"f3": ["a"]}), TypeError, "sequence of numbers"),
        (lambda: IntervalStates(FeatureEnv(), [(True, [0.0])]), TypeError, "feature index"),
    ],
)
def test_bad_state_spaces_are_named(call, error, match):
    with pytest.raises(error, match=match):
        call()


@pytest.mark.parametrize(
    "bounds, message",
    [
        ({"f10": [0.0]}, "unknown feature"),
        ({}, "at least one"),
        ({"f3": []}, "non-empty"),
        ({"f3": [1.0, 1.0]}, "strictly increasing"),
        ({"f3": [2.0, 1.0]}, "strictly increasing"),
        ({"f3": [0.0, math.nan]}, "finite"),
        ([(2, [0.0]), (2, [1.0])], "twice"),
        ([(9, [0.0])], "bounds feature index"),
    ],
)
def test_interval_states_bad_bounds(bounds, message):
    with pytest.raises(ValueError, match=message):
        IntervalStates(FeatureEnv(), bounds)


def test_interval_states_bad_env_and_observations():
    with pytest.raises(TypeError, match="observation_space"):
        IntervalStates(ChainEnv(), {"f1": [0.0]})
    with pytest.raises(ValueError, match="feature_ids"):
        IntervalStates(FeatureEnv(), {"a": [0.0]}, feature_ids=("a", "b"))
    wrapper = IntervalStates(FeatureEnv(), {"f3": [0.0, 1.0]})
    with pytest.raises(ValueError, match="f3"):
        wrapper.state_of(features(f3=math.nan))
    with pytest.raises(ValueError, match="shape"):
        wrapper.state_of([1.0, 2.0])
    with pytest.raises(ValueError, match="state"):
        wrapper.decode(2)
    with pytest.raises(TypeError, match="features must be numbers"):
        wrapper.state_of(["a"] * 9)
