"""Tests of berkeley.env: the Gymnasium environment of the ball-reaching task.

Independent facts used: Gymnasium's own env checker; the env's observation must equal the
camera image (or its blob features) at the world's pose; a ball placed just ahead is
touched by driving straight (the bumper tests show why); a ball behind a pivoting robot
is not; seeded resets repeat exactly; the top-down frame's pixel arithmetic (150 px per
metre, 0.1 m of surround, rows flipped) puts the ball and the robot on known pixels.
"""

from __future__ import annotations

import dataclasses
import importlib
import subprocess
import sys
import warnings

import gymnasium
import matplotlib.pyplot as plt
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import berkeley
from berkeley.cameras import make_camera
from berkeley.config import WorldConfig
from berkeley.env import ENV_ID, BallReachEnv, _Window
from berkeley.experiment import run_life
from berkeley.features import blob_features
from berkeley.scenario import COURSE
from berkeley.topdown import ROBOT, render_topdown
from berkeley.world import StepResult, World

A1, A3 = 0, 2
NO_DISPLAY = "interactive matplotlib backend"  # what human mode says on a headless machine


@pytest.mark.parametrize(
    ("observation", "render_mode"),
    [("features", None), ("image", None), ("features", "rgb_array"), ("image", "human")],
)
def test_gymnasium_env_checker_passes(observation: str, render_mode: str | None) -> None:
    # through make, so the env has a spec and the checker tries the other render modes too
    env = gymnasium.make(ENV_ID, observation=observation, render_mode=render_mode).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings are failures too
        # ... except human mode's own note that this headless machine has no display
        warnings.filterwarnings("ignore", message=f".*{NO_DISPLAY}")
        check_env(env, skip_render_check=render_mode is None)


def test_import_berkeley_registers_the_env_without_loading_the_simulator() -> None:
    # a fresh interpreter: nothing of this test session is imported yet
    script = (
        "import sys, gymnasium, berkeley\n"
        "loaded = [m for m in ('berkeley.env', 'berkeley.world', 'pymunk', 'cv2') "
        "if m in sys.modules]\n"
        "assert not loaded, loaded\n"
        "env = gymnasium.make('berkeley/BallReach-v0')\n"
        "assert 'pymunk' in sys.modules\n"
        "env.reset(seed=0)\n"
        "print(type(env.unwrapped).__name__, env.spec.max_episode_steps)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["BallReachEnv", "100"]


def test_make_by_id_and_registration_is_idempotent() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.reload(berkeley)  # registers again: must not raise or warn
    assert gymnasium.spec(ENV_ID).max_episode_steps == berkeley.MAX_EPISODE_STEPS == 100
    env = gymnasium.make(ENV_ID, max_steps=7)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert set(info) == {"pose", "ball_xy"}
    assert env.unwrapped.max_steps == 7


def test_make_adds_gymnasiums_time_limit(centre_pose) -> None:
    env = gymnasium.make(ENV_ID, max_episode_steps=3)
    env.reset(seed=0)
    x, y, theta = centre_pose
    env.unwrapped.world.place(centre_pose, (x - 0.8 * np.cos(theta), y - 0.8 * np.sin(theta)))
    flags = [env.step(A1)[2:4] for _ in range(3)]  # pivots on the spot: never reaches it
    assert flags == [(False, False), (False, False), (False, True)]
    assert BallReachEnv().max_steps is None  # built directly: no limit of its own


def test_features_observation_is_the_cameras_blob_features() -> None:
    env = BallReachEnv()
    obs, info = env.reset(seed=3)
    image = env.camera.render(info["pose"], info["ball_xy"])
    np.testing.assert_allclose(obs, blob_features(image), rtol=1e-6)
    obs, *_, info = env.step(A1)
    image = env.camera.render(info["pose"], info["ball_xy"])
    np.testing.assert_allclose(obs, blob_features(image), rtol=1e-6)


def test_image_observation_is_the_camera_in_rgb() -> None:
    env = BallReachEnv(observation="image")
    obs, info = env.reset(seed=4)
    bgr = env.camera.render(info["pose"], info["ball_xy"])
    np.testing.assert_array_equal(obs, bgr[..., ::-1])
    assert obs.shape == (env.config.camera.height_px, env.config.camera.width_px, 3)


def _pixel(frame: np.ndarray, xy: tuple[float, float]) -> tuple[int, ...]:
    """The RGB pixel of a top-down frame under field point ``xy``, by hand: 150 px per
    metre, 0.1 m of surround, world y up (image rows flipped)."""
    column = round((xy[0] + 0.1) * 150)
    row = round(frame.shape[0] - 1 - (xy[1] + 0.1) * 150)
    return tuple(int(c) for c in frame[row, column])


def test_rgb_array_frames_show_the_robot_and_the_ball_where_they_are() -> None:
    env = BallReachEnv(config=COURSE.world, render_mode="rgb_array")  # a stored world
    _, start = env.reset(seed=0)
    frames = [env.render()]
    for action in (A3, A3, A1, A3):  # no touch, no reflex for this seed
        assert not any(env.step(action)[2:4])
        frames.append(env.render())
    assert frames[0].dtype == np.uint8 and frames[0].shape == (621, 694, 3)  # 4.63 x 4.14 m
    pose, ball = env.world.pose, env.world.ball_xy
    path = np.array(env._trajectory)[:, :2]  # the robot's centres, reset included
    np.testing.assert_array_equal(frames[-1], render_topdown(env.config, pose, ball, path))
    red, robot = (255, 0, 0), ROBOT[::-1]  # RGB
    assert _pixel(frames[-1], ball) == red
    assert _pixel(frames[-1], pose[:2]) == robot
    # the robot moved 0.6 m: where it started, the first frame shows it, the last does not
    assert _pixel(frames[0], start["pose"][:2]) == robot != _pixel(frames[-1], start["pose"][:2])
    # and the ball is nowhere else: every red pixel lies within its radius (+1 px of edge)
    rows, columns = np.nonzero((frames[-1] == red).all(axis=2))
    x = columns / 150 - 0.1
    y = (frames[-1].shape[0] - 1 - rows) / 150 - 0.1
    assert np.hypot(x - ball[0], y - ball[1]).max() <= env.config.ball.radius + 1 / 150


def test_render_without_a_mode_warns_and_returns_none() -> None:
    env = BallReachEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_human_mode_without_a_display_warns_once_and_shows_nothing() -> None:
    assert plt.get_backend().lower() == "agg"  # the test machine is headless
    plt.close("all")  # figures other tests in this process left open are not the env's
    env = BallReachEnv(render_mode="human")
    with pytest.warns(UserWarning, match=NO_DISPLAY):
        env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # once is enough
        _, _, _, _, _ = env.step(A3)
        assert env.render() is None
    assert plt.get_fignums() == []
    env.close()


def test_human_mode_shows_the_rgb_array_frame(monkeypatch) -> None:
    # as with a display: pretend the backend is interactive, and do not wait in pause()
    monkeypatch.setattr(_Window, "__init__", lambda self, fps: _fake_window(self))
    paused = []
    monkeypatch.setattr(plt, "pause", paused.append)
    plt.close("all")  # figures other tests in this process left open are not the env's
    human, frames = BallReachEnv(render_mode="human"), BallReachEnv(render_mode="rgb_array")
    human.reset(seed=6)
    frames.reset(seed=6)
    for action in (A3, A1):
        human.step(action)
        frames.step(action)
    shown = human._window._image.get_array()
    np.testing.assert_array_equal(shown, frames.render())
    assert len(paused) == 3  # reset and two steps each drew the window
    human.close()
    assert plt.get_fignums() == []


def _fake_window(window: _Window) -> None:
    window._pause, window._image, window.can_show = 0.0, None, True


def test_touching_the_ball_rewards_and_terminates(centre_pose, ball_touching) -> None:
    env = BallReachEnv()
    env.reset(seed=0)
    env.world.place(centre_pose, ball_touching(env.config, centre_pose, 0.0))
    obs, reward, terminated, truncated, info = env.step(A3)
    assert (reward, terminated, truncated) == (1.0, True, False)
    assert info["touched_ball"] and info["ball_sensors"][7:9].any()
    assert info["ball_sensors"].shape == (16,)
    assert info["pose"] == env.world.pose and info["ball_xy"] == env.world.ball_xy
    fields = [f.name for f in dataclasses.fields(StepResult)]
    assert list(info) == [*fields, "pose", "ball_xy"]  # every field of the step, as documented


def test_the_path_is_kept_only_for_a_rendered_frame() -> None:
    walks = {}
    for mode in ("rgb_array", None):
        env = BallReachEnv(render_mode=mode)
        _, start = env.reset(seed=2)
        steps = [env.step(action) for action in (A1, A3, A3, A1)]
        walks[mode] = (env, start, steps)
    drawn, start, steps = walks["rgb_array"]
    assert drawn._trajectory == [start["pose"], *[info["pose"] for *_, info in steps]]
    plain, _, plain_steps = walks[None]
    assert plain._trajectory == [start["pose"]]  # nothing is drawn, so no path is kept
    # the render mode changes nothing of the walk itself
    assert [s[0].tobytes() for s in plain_steps] == [s[0].tobytes() for s in steps]
    assert [s[4]["pose"] for s in plain_steps] == [s[4]["pose"] for s in steps]


def test_step_after_terminated_warns_once_an_episode(centre_pose, ball_touching) -> None:
    env = BallReachEnv()
    for seed in (0, 1):
        env.reset(seed=seed)
        env.world.place(centre_pose, ball_touching(env.config, centre_pose, 0.0))
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert env.step(A3)[2]  # terminated, no warning yet
        with pytest.warns(UserWarning, match=r"after this episode terminated.*reset\(\)"):
            env.step(A1)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            env.step(A1)  # warned once already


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
        ({"max_steps": True}, "max_steps"),
        ({"render_mode": "topdown"}, "render_mode"),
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


# ------------------------------------------------------------------ one stepping path
def _eager_life(n_actions: int, seed: int, wall_policy: str) -> dict:
    """The experiment's random walk as it was first written: look before every action."""
    rng = np.random.default_rng(seed)
    config = WorldConfig()
    world, camera = World(config), make_camera(config)
    world.reset(rng)
    kept, current, n_wall = [], {"features": [], "actions": []}, 0
    for action in rng.integers(5, size=n_actions):
        current["features"].append(blob_features(camera.render(world.pose, world.ball_xy)))
        current["actions"].append(int(action))
        result = world.step(int(action))
        if result.touched_ball:
            kept.append(current)
            world.respawn_ball()
            current = {"features": [], "actions": []}
        elif result.touched_wall:
            n_wall += 1
            if wall_policy == "discard":
                current = {"features": [], "actions": []}
    return {"series": kept, "n_wall": n_wall}


@pytest.mark.parametrize("wall_policy", ["discard", "keep"])
def test_the_experiment_looking_only_at_kept_series_sees_what_looking_always_sees(wall_policy):
    lazy = run_life(800, 21, WorldConfig(), wall_policy, memory=None)
    eager = _eager_life(800, 21, wall_policy)
    assert lazy["n_wall"] == eager["n_wall"] > 0
    assert len(lazy["series"]) == len(eager["series"]) > 3
    for ours, theirs in zip(lazy["series"], eager["series"], strict=True):
        assert ours["actions"] == theirs["actions"]
        np.testing.assert_array_equal(ours["features"], theirs["features"])


def test_an_episode_observes_the_features_the_experiment_records() -> None:
    # the same generator drives both: the env's reset draws the start as run_life's does
    seed = 7  # its first series ends within 300 actions in the course world
    life = run_life(300, seed, COURSE.world, wall_policy="keep", memory=None)
    first = life["series"][0]  # with "keep", the walk from the start to the first touch
    env = BallReachEnv(config=COURSE.world)
    env.np_random = np.random.default_rng(seed)
    obs, _ = env.reset()
    actions = env.np_random.integers(5, size=300)  # drawn after the start, as run_life does
    seen = [obs]
    for action in actions[: len(first["actions"])]:
        obs, _, terminated, _, _ = env.step(int(action))
        seen.append(obs)
    assert terminated and list(actions[: len(first["actions"])]) == first["actions"]
    np.testing.assert_array_equal(seen[:-1], np.asarray(first["features"], dtype=np.float32))
