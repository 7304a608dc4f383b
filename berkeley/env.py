"""The paper's task as a Gymnasium environment: reach the ball (sections 4 and 4.2).

``import berkeley`` registers it as ``berkeley/BallReach-v0`` (by an entry point, so this
module and the simulator load only when an environment is made), with Gymnasium's time
limit of ``berkeley.MAX_EPISODE_STEPS`` = 100 steps::

    import gymnasium
    import berkeley  # noqa: F401  (registers the id)

    env = gymnasium.make("berkeley/BallReach-v0", max_episode_steps=200)

Q-learning (eq. 3, :mod:`berkeley.qlearning`) sees the world through this interface; a
discretised observation is a wrapper (``IntervalStates``), not another environment.

One stepping path
-----------------
The environment and the paper's experiment (:func:`berkeley.experiment.run_life`) move
the robot the same way, :meth:`berkeley.world.World.step` for an action, and see the
same way, :func:`berkeley.cameras.look` at the pose and ball position, so an
episode's observations are the very features the experiment records (here as float32).
The environment looks after every step; the experiment looks only at the frames of the
series it keeps.
"""

from __future__ import annotations

from typing import Any

import cv2
import gymnasium
import numpy as np
from gymnasium import logger, spaces

from berkeley import ENV_ID, MAX_EPISODE_STEPS
from berkeley._validate import check_instance
from berkeley.config import ACTIONS, WorldConfig
from berkeley.features import observation_high
from berkeley.task import ReachTask
from berkeley.topdown import render_topdown
from berkeley.world import StepResult

__all__ = ["ENV_ID", "MAX_EPISODE_STEPS", "OBSERVATIONS", "BallReachEnv"]

OBSERVATIONS = ("features", "image")


class BallReachEnv(gymnasium.Env[np.ndarray, int | np.integer]):
    """Drive the robot until its bumper touches the ball.

    ## Action space
    ``Discrete(5)``: the paper's actions a1..a5 (section 4, Figure 3), wheel speeds
    (left, right) = (0, 1), (0.5, 1), (1, 1), (1, 0.5), (1, 0) times the maximum, each for
    ``robot.action_duration`` seconds (:mod:`berkeley.robot`).

    ## Observation space
    ``observation="features"``: the nine blob features f1..f9 of the camera image
    (:func:`berkeley.features.blob_features`), ``Box(9,)`` float32: x in ``[0, W - 1]``,
    y in ``[0, H - 1]``, area in ``[0, W * H]`` pixels, for a ``W x H`` image; an absent
    colour has area 0. ``observation="image"``: the camera image itself, RGB uint8,
    ``Box(0, 255, (H, W, 3))`` (the library's images are BGR; this one is RGB, as
    Gymnasium's image wrappers expect).

    ## Rewards
    1.0 when a bumper sensor touches the ball during the step, else 0.0.

    ## Episode end
    ``terminated`` on a ball touch. A wall touch does not end the episode: the robot's
    wall reflex backs it off and turns it (:mod:`berkeley.world`). ``truncated`` after
    ``max_steps`` steps if given; ``gymnasium.make`` adds Gymnasium's own time limit
    (``TimeLimit``, ``max_episode_steps``, 100 unless ``make`` is told otherwise), so
    through ``make`` there is no need for ``max_steps``. A ``step()`` after
    ``terminated`` warns, as Gymnasium's own environments do: call ``reset()``.

    ## Starting state
    Robot and ball at random valid places (:meth:`berkeley.world.World.reset`), drawn,
    like the wall reflex's turns, from ``self.np_random``, so ``reset(seed=...)`` fixes
    the whole episode.

    ## Info
    ``pose`` (x, y, theta) and ``ball_xy`` after the step; after a step also every
    field of :class:`berkeley.world.StepResult` (``ball_sensors``, ``wall_sensors``,
    ``touched_ball``, ``touched_wall``, ``ball_gave_way``, ``reflex``, ``action``).

    ## Rendering
    ``render_mode="rgb_array"``: ``render()`` returns the field from above, RGB uint8
    (:func:`berkeley.topdown.render_topdown`: robot, ball, the floor the camera sees and
    the episode's path, Figures 2 and 5), the frames ``gymnasium.wrappers.RecordVideo``
    records. ``render_mode="human"``: the same view in a matplotlib window, redrawn after
    every ``reset()`` and ``step()``; without an interactive matplotlib backend (no
    display) it warns once and shows nothing. The camera image itself is the
    observation ``observation="image"``.

    Parameters
    ----------
    config : the world; the default ``WorldConfig()`` if None.
    max_steps : a step limit of the environment's own (``truncated``), an int >= 1, or
        None (the default) for none.
    observation : ``"features"`` or ``"image"``.
    render_mode : None, ``"human"`` or ``"rgb_array"``.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 2.5}  # 1 / 0.4 s

    def __init__(
        self,
        config: WorldConfig | None = None,
        max_steps: int | None = None,
        observation: str = "features",
        render_mode: str | None = None,
    ) -> None:
        config = WorldConfig() if config is None else check_instance("config", config, WorldConfig)
        if max_steps is not None and (
            isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1
        ):
            raise ValueError(f"max_steps must be None or an int >= 1, got {max_steps!r}")
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {OBSERVATIONS}, got {observation!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        self.config = config
        self.max_steps = max_steps
        self.observation = observation
        self.render_mode = render_mode
        self.task = ReachTask(config, max_steps)  # the step every loop shares
        assert self.task.camera is not None  # a ReachTask sees unless told not to
        self.world, self.camera = self.task.world, self.task.camera
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.observation_space = _observation_space(config, observation)
        self._started = False  # reset() has run
        self._terminated = False  # the episode ended with a touch
        self._warned_terminated = False  # step() after terminated warned (once an episode)
        self._trajectory: list[tuple[float, float, float]] = []
        self._window: _Window | None = None  # render_mode="human"

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.task.reset(self.np_random)
        self._started = True
        self._terminated = self._warned_terminated = False
        pose, ball_xy = self.world.pose, self.world.ball_xy
        self._trajectory = [pose]
        observation = self._observe(pose, ball_xy)
        if self.render_mode == "human":
            self.render()
        return observation, {"pose": pose, "ball_xy": ball_xy}

    def step(
        self, action: int | np.integer
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._terminated and not self._warned_terminated:
            logger.warn(
                "step() was called after this episode terminated (the ball was touched): "
                "call reset() to start a new one; further steps are outside the task."
            )
            self._warned_terminated = True
        result, reward, terminated, truncated = self.task.step(action)  # checks the action
        pose, ball_xy = self.world.pose, self.world.ball_xy
        if self.render_mode is not None:  # the path is drawn only in a rendered frame
            self._trajectory.append(pose)
        self._terminated |= terminated
        observation = self._observe(pose, ball_xy)
        if self.render_mode == "human":
            self.render()
        return observation, reward, terminated, truncated, _info(result, pose, ball_xy)

    def render(self) -> np.ndarray | None:
        """The field from above (``"rgb_array"``), or show it (``"human"``); see the class."""
        if self.render_mode is None:
            logger.warn(
                "render() was called without a render mode: make the environment with "
                'render_mode="rgb_array" (a top-down RGB frame) or "human" (a window).'
            )
            return None
        path = np.array(self._trajectory or [self.world.pose])[:, :2]  # the centres
        frame = render_topdown(self.config, self.world.pose, self.world.ball_xy, path)
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = _Window(self.metadata["render_fps"])
        self._window.show(frame)
        return None

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None
        super().close()

    # ------------------------------------------------------------------ helpers
    def _observe(
        self, pose: tuple[float, float, float], ball_xy: tuple[float, float]
    ) -> np.ndarray:
        if self.observation == "image":
            return cv2.cvtColor(self.camera.render(pose, ball_xy), cv2.COLOR_BGR2RGB)
        return self.task.observation()


class _Window:
    """A matplotlib window showing the frames of ``render_mode="human"``.

    It opens only with an interactive matplotlib backend (one that can draw on a
    display); with any other (Agg on a headless machine, a notebook's inline backend) it
    warns once and shows nothing.
    """

    def __init__(self, fps: float) -> None:
        import matplotlib

        backend = matplotlib.get_backend().lower()  # resolves the default: agg if headless
        self._pause = 1.0 / fps
        self._image: Any = None
        self.can_show = backend in _interactive_backends()
        if not self.can_show:
            logger.warn(
                f'render_mode="human" needs an interactive matplotlib backend (a display); '
                f"the backend is {backend!r}, so nothing is shown. Use "
                f'render_mode="rgb_array" and show or record the frames instead.'
            )

    def show(self, frame: np.ndarray) -> None:
        if not self.can_show:
            return
        import matplotlib.pyplot as plt

        if self._image is None or not plt.fignum_exists(self._image.figure.number):
            figure, axes = plt.subplots(num="berkeley/BallReach-v0")
            axes.set_axis_off()
            self._image = axes.imshow(frame)
            figure.tight_layout()
        else:
            self._image.set_data(frame)
        plt.pause(self._pause)  # draws, and lets the window's event loop run

    def close(self) -> None:
        if self._image is not None:
            import matplotlib.pyplot as plt

            plt.close(self._image.figure)
            self._image = None


def _info(
    result: StepResult, pose: tuple[float, float, float], ball_xy: tuple[float, float]
) -> dict[str, Any]:
    """A step's ``info``: every field of ``result``, then ``pose`` and ``ball_xy``."""
    return {**vars(result), "pose": pose, "ball_xy": ball_xy}


def _interactive_backends() -> list[str]:
    """matplotlib's built-in backends that draw in a window (lower case)."""
    try:
        from matplotlib.backends import BackendFilter, backend_registry
    except ImportError:  # matplotlib < 3.9 has no registry yet
        from matplotlib import rcsetup

        # (matplotlib >= 3.9, whose stubs are checked, has no interactive_bk)
        return [name.lower() for name in rcsetup.interactive_bk]  # type: ignore[attr-defined]
    return backend_registry.list_builtin(BackendFilter.INTERACTIVE)


def _observation_space(config: WorldConfig, observation: str) -> spaces.Box:
    """The Box of the nine features (bounds from the image size) or of the RGB image."""
    width, height = config.camera.width_px, config.camera.height_px
    if observation == "image":
        return spaces.Box(0, 255, (height, width, 3), dtype=np.uint8)
    high = observation_high(width, height).astype(np.float32)
    return spaces.Box(np.zeros_like(high), high, dtype=np.float32)
