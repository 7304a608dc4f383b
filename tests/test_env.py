"""Tests of berkeley.env: the Gymnasium environment of the ball-reaching task.

Independent facts used: Gymnasium's own env checker; the env's observation must equal the
camera image (or its blob features) at the world's pose; a ball placed just ahead is
touched by driving straight (the bumper tests show why); a ball behind a pivoting robot
is not; seeded resets repeat exactly.
"""

from __future__ import annotations

import importlib
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import berkeley.env
from berkeley.env import ENV_ID, BallReachEnv
from berkeley.features import blob_features
from berkeley.topdown import ROBOT, render_topdown

A1, A3 = 0, 2


@pytest.mark.parametrize(
    ("observation", "render_mode"),
    [("features", None), ("image", None), ("features", "rgb_array"), ("features", "topdown")],
)
def test_gymnasium_env_checker_passes(observation: str, render_mode: str | None) -> None:
    # through make, so the env has a spec and the checker tries the other render modes too
    env = gymnasium.make(ENV_ID, observation=observation, render_mode=render_mode).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings are failures too
        check_env(env, skip_render_check=render_mode is None)


def test_make_by_id_and_registration_is_idempotent() -> None:
    importlib.reload(berkeley.env)  # registers again: must not raise or warn
    env = gymnasium.make(ENV_ID, max_steps=7)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert set(info) == {"pose", "ball_xy"}
    assert env.unwrapped.max_steps == 7


def test_features_observation_is_the_cameras_blob_features() -> None:
    env = BallReachEnv()
    obs, info = env.reset(seed=3)
    image = env.camera.render(info["pose"], info["ball_xy"])
    np.testing.assert_allclose(obs, blob_features(image), rtol=1e-6)
    obs, *_, info = env.step(A1)
    image = env.camera.render(info["pose"], info["ball_xy"])
    np.testing.assert_allclose(obs, blob_features(image), rtol=1e-6)


def test_image_observation_and_render_are_the_camera_in_rgb() -> None:
    env = BallReachEnv(observation="image", render_mode="rgb_array")
    obs, info = env.reset(seed=4)
    bgr = env.camera.render(info["pose"], info["ball_xy"])
    np.testing.assert_array_equal(obs, bgr[..., ::-1])
    np.testing.assert_array_equal(env.render(), bgr[..., ::-1])
    assert obs.shape == (env.config.camera.height_px, env.config.camera.width_px, 3)


def test_topdown_render_is_the_field_with_the_episodes_path() -> None:
    env = BallReachEnv(render_mode="topdown")
    _, info = env.reset(seed=0)
    poses = [info["pose"]]
    for _ in range(3):
        *_, info = env.step(A3)
        poses.append(info["pose"])
    frame = env.render()
    path = np.array(poses)[:, :2]  # the robot's centres, reset included
    expected = render_topdown(env.config, info["pose"], info["ball_xy"], path)
    np.testing.assert_array_equal(frame, expected)
    scale, margin = 150, 0.1  # render_topdown's default pixels per metre, its surround

    def pixel(x: float, y: float) -> tuple[int, ...]:
        row = frame.shape[0] - 1 - round((y + margin) * scale)
        return tuple(int(c) for c in frame[row, round((x + margin) * scale)])

    assert pixel(*info["ball_xy"]) == (255, 0, 0)  # the ball, red in RGB
    x, y, theta = info["pose"]  # a point inside the robot, behind its centre
    assert pixel(x - 0.05 * np.cos(theta), y - 0.05 * np.sin(theta)) == ROBOT[::-1]


def test_render_without_a_mode_returns_none() -> None:
    env = BallReachEnv()
    env.reset(seed=0)
    assert env.render() is None


def test_touching_the_ball_rewards_and_terminates(centre_pose, ball_touching) -> None:
    env = BallReachEnv()
    env.reset(seed=0)
    env.world.place(centre_pose, ball_touching(env.config, centre_pose, 0.0))
    obs, reward, terminated, truncated, info = env.step(A3)
    assert (reward, terminated, truncated) == (1.0, True, False)
    assert info["touched_ball"] and info["ball_sensors"][7:9].any()
    assert info["ball_sensors"].shape == (16,)
    assert info["pose"] == env.world.pose and info["ball_xy"] == env.world.ball_xy


def test_truncated_at_max_steps_without_a_touch(centre_pose) -> None:
    env = BallReachEnv(max_steps=3)
    env.reset(seed=0)
    x, y, theta = centre_pose
    behind = (x - 0.8 * np.cos(theta), y - 0.8 * np.sin(theta))
    env.world.place(centre_pose, behind)
    flags = [env.step(A1)[2:4] for _ in range(3)]  # pivots on the spot: never reaches it
    assert flags == [(False, False), (False, False), (False, True)]


def test_same_seed_same_episode() -> None:
    def episode(seed: int) -> list:
        env = BallReachEnv()
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for action in [2, 2, 0, 4, 2, 1, 3, 2, 2, 2] * 3:
            obs, reward, terminated, truncated, info = env.step(action)
            out.append((obs.tobytes(), reward, info["pose"], info["reflex"]))
            if terminated or truncated:
                break
        return out

    first = episode(9)
    assert first[1:] == episode(9)[1:]
    np.testing.assert_array_equal(first[0], episode(9)[0])
    assert first[1:] != episode(10)[1:]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"max_steps": 0}, "max_steps"),
        ({"max_steps": 2.5}, "max_steps"),
        ({"observation": "pixels"}, "observation"),
        ({"render_mode": "human"}, "render_mode"),
    ],
)
def test_bad_arguments_are_named(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        BallReachEnv(**kwargs)


def test_bad_config_type() -> None:
    with pytest.raises(TypeError, match="config"):
        BallReachEnv(config="default")  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [5, -1, 2.5])
def test_bad_action(bad: object) -> None:
    env = BallReachEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(bad)  # type: ignore[arg-type]


def test_step_before_reset() -> None:
    with pytest.raises(RuntimeError, match="reset"):
        BallReachEnv().step(A3)
