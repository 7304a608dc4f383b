"""The experiment: touch-ended series, their stimulus, the cache, and the seed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from berkeley import cache, experiment
from berkeley.config import WorldConfig
from berkeley.experiment import LIVES, run_experiment
from berkeley.stimulus import discounted_stimulus, stimulus_classes

ACTIONS = 2400


# every test here writes to a cache of its own (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("private_cache")


@pytest.fixture(scope="module")
def data() -> experiment.Dataset:
    return run_experiment(ACTIONS, seed=3, use_cache=False, n_jobs=1)


def test_every_series_counts_down_to_the_touch(data: experiment.Dataset) -> None:
    assert data.n_series > 0
    for sid in np.unique(data.series):
        steps = data.steps_before_touch[data.series == sid]
        np.testing.assert_array_equal(steps, np.arange(len(steps) - 1, -1, -1))
    assert (data.steps_before_touch == 0).sum() == data.n_series


def test_stimulus_and_classes_follow_section_3_1(data: experiment.Dataset) -> None:
    np.testing.assert_allclose(data.stimulus, 0.9**data.steps_before_touch)
    np.testing.assert_array_equal(data.classes, stimulus_classes(data.stimulus))
    assert set(data.classes[data.steps_before_touch <= 1]) == {10}


def test_each_touch_fired_a_sensor(data: experiment.Dataset) -> None:
    assert data.touch_sensors.shape == (data.n_series, WorldConfig().robot.n_sensors)
    assert data.touch_sensors.any(axis=1).all()


def test_rows_are_consistent(data: experiment.Dataset) -> None:
    n = len(data)
    assert data.features.shape == (n, 9) and np.isfinite(data.features).all()
    assert data.poses.shape == (n, 3) and data.balls.shape == (n, 2)
    assert set(np.unique(data.actions)) <= set(range(5))
    assert data.n_actions == ACTIONS
    assert n + data.n_wall_series <= ACTIONS


def test_the_seed_fixes_the_numbers_and_cores_do_not(data: experiment.Dataset) -> None:
    again = run_experiment(ACTIONS, seed=3, use_cache=False, n_jobs=2)
    for name, array in data.to_arrays().items():
        np.testing.assert_array_equal(array, again.to_arrays()[name], err_msg=name)
    other = run_experiment(ACTIONS, seed=4, use_cache=False, n_jobs=1)
    assert not np.array_equal(other.features[:50], data.features[:50])


def test_keeping_wall_series_only_lengthens_them(data: experiment.Dataset) -> None:
    kept = run_experiment(ACTIONS, seed=3, use_cache=False, n_jobs=1, wall_policy="keep")
    # the same actions in the same worlds: the same touches, series at least as long
    assert kept.n_series == data.n_series
    assert len(kept) >= len(data)
    for sid in range(data.n_series):
        short = data.features[data.series == sid]
        long = kept.features[kept.series == sid]
        np.testing.assert_array_equal(long[-len(short) :], short)


def test_the_cache_is_reused_and_keyed_by_every_parameter(
    private_cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    first = run_experiment(LIVES * 100, seed=1)
    assert len(list(private_cache.glob("experiment-*.npz"))) == 1

    def fail(*args, **kwargs):
        raise AssertionError("recomputed although cached")

    monkeypatch.setattr(experiment, "run_life", fail)
    again = run_experiment(LIVES * 100, seed=1)
    np.testing.assert_array_equal(first.features, again.features)
    with pytest.raises(AssertionError, match="recomputed"):
        run_experiment(LIVES * 100, seed=2)
    camera = WorldConfig().camera
    other = WorldConfig().replace(camera=type(camera)(tilt_deg=camera.tilt_deg + 1))
    with pytest.raises(AssertionError, match="recomputed"):
        run_experiment(LIVES * 100, seed=1, config=other)


def test_an_interrupted_write_leaves_no_entry(
    private_cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def interrupted(handle, **arrays):
        handle.write(b"PK\x03\x04 half a zip")
        raise KeyboardInterrupt

    monkeypatch.setattr(cache.np, "savez", interrupted)
    with pytest.raises(KeyboardInterrupt):
        cache.save("experiment", {"a": 1}, {"x": np.arange(3)})
    assert list(private_cache.iterdir()) == []
    assert cache.load("experiment", {"a": 1}) is None


def test_a_corrupt_entry_is_a_miss(private_cache: Path) -> None:
    path = cache.save("experiment", {"a": 1}, {"x": np.arange(3)})
    np.testing.assert_array_equal(cache.load("experiment", {"a": 1})["x"], np.arange(3))
    path.write_bytes(b"not a zip file")
    assert cache.load("experiment", {"a": 1}) is None


def test_the_key_ignores_order_but_not_values() -> None:
    assert cache.cache_key({"a": 1, "b": 2}) == cache.cache_key({"b": 2, "a": 1})
    assert cache.cache_key({"a": 1}) != cache.cache_key({"a": 1.5})


def test_samples_and_subsets(data: experiment.Dataset) -> None:
    sample = data.sample(100, seed=0)
    assert len(sample) == 100
    np.testing.assert_array_equal(sample.features, data.sample(100, seed=0).features)
    visible = data.where(data.feature("f3") > 0)
    assert (visible.feature("red area") > 0).all()
    with pytest.raises(ValueError, match="n must be"):
        data.sample(len(data) + 1, seed=0)
    with pytest.raises(ValueError, match="mask must have shape"):
        data.where(np.ones(3, dtype=bool))
    with pytest.raises(ValueError, match="feature_id"):
        data.feature("f10")


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"n_actions": 3}, ValueError, "n_actions must be an int >= 8, got 3"),
        ({"n_actions": 1000.5}, TypeError, "n_actions must be an int"),
        ({"n_actions": True}, TypeError, "n_actions must be an int"),
        ({"n_actions": 1000, "seed": -1}, ValueError, "seed must be an int >= 0, got -1"),
        ({"n_actions": 1000, "seed": True}, TypeError, "seed must be an int >= 0, got True"),
        ({"n_actions": 1000, "seed": 1.0}, TypeError, "seed"),
        ({"n_actions": 1000, "config": {}}, TypeError, "config must be a WorldConfig, got dict"),
        ({"n_actions": 1000, "n_jobs": 0}, ValueError, "n_jobs must be None or an int >= 1, got 0"),
        ({"n_actions": 1000, "n_jobs": 1.5}, TypeError, "n_jobs"),
        ({"n_actions": 1000, "wall_policy": "ignore"}, ValueError, "wall_policy"),
        ({"n_actions": 1000, "use_cache": "no"}, TypeError, "use_cache must be True or False"),
        ({"n_actions": 1000, "progress": 1}, TypeError, "progress"),
    ],
)
def test_bad_input_names_the_argument(kwargs: dict, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        run_experiment(**kwargs)


def test_numpy_integers_are_counts_and_seeds() -> None:
    a = run_experiment(np.int64(LIVES * 10), seed=np.int32(2), use_cache=False, n_jobs=1)
    b = run_experiment(LIVES * 10, seed=2, use_cache=False, n_jobs=1)
    assert a.n_actions == LIVES * 10 and type(a.n_actions) is int
    np.testing.assert_array_equal(a.features, b.features)


def test_stimulus_is_discounted_stimulus_of_each_series(data: experiment.Dataset) -> None:
    for sid in np.unique(data.series)[:20]:
        rows = data.series == sid
        np.testing.assert_array_equal(data.stimulus[rows], discounted_stimulus(int(rows.sum())))


def test_sample_checks_its_arguments(data: experiment.Dataset) -> None:
    with pytest.raises(TypeError, match="n must be an int"):
        data.sample(10.0, seed=0)
    with pytest.raises(ValueError, match="seed must be an int >= 0"):
        data.sample(10, seed=-1)
    with pytest.raises(ValueError, match=r"n must be an int in \[1, "):
        data.sample(0, seed=0)
