"""The paper's task as a Gymnasium environment: reach the ball (sections 4 and 4.2).

Importing this module registers it as ``berkeley/BallReach-v0``::

    import gymnasium
    import berkeley.env  # noqa: F401  (registers the id)

    env = gymnasium.make("berkeley/BallReach-v0", max_steps=200)

Q-learning (eq. 3, :mod:`berkeley.qlearning`) sees the world through this interface; a
discretised observation is a wrapper (``IntervalStates``), not another environment.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import cv2
import gymnasium
import numpy as np
from gymnasium import spaces

from berkeley.camera import make_camera
from berkeley.config import ACTIONS, WorldConfig
from berkeley.features import blob_features
from berkeley.topdown import render_topdown
from berkeley.world import StepResult, World

ENV_ID = "berkeley/BallReach-v0"
OBSERVATIONS = ("features", "image")


class BallReachEnv(gymnasium.Env[np.ndarray, int]):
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
    ``terminated`` on a ball touch; ``truncated`` after ``max_steps`` steps. A wall touch
    does not end the episode: the robot's wall reflex backs it off and turns it
    (:mod:`berkeley.world`).

    ## Starting state
    Robot and ball at random valid places (:meth:`berkeley.world.World.reset`), drawn,
    like the wall reflex's turns, from ``self.np_random``, so ``reset(seed=...)`` fixes
    the whole episode.

    ## Info
    ``pose`` (x, y, theta) and ``ball_xy`` after the step; after a step also every
    field of :class:`berkeley.world.StepResult` (``ball_sensors``, ``wall_sensors``,
    ``touched_ball``, ``touched_wall``, ``ball_gave_way``, ``reflex``, ``action``).

    ## Rendering
    ``render_mode="rgb_array"``: the robot's camera image, RGB. ``render_mode="topdown"``:
    the field from above with robot, ball and the episode's trajectory (Figures 2, 5).

    Parameters
    ----------
    config : the world; the default ``WorldConfig()`` if None.
    max_steps : the step limit (``truncated``), an int >= 1.
    observation : ``"features"`` or ``"image"``.
    render_mode : None, ``"rgb_array"`` or ``"topdown"``.
    """

    metadata = {"render_modes": ["rgb_array", "topdown"], "render_fps": 2.5}  # 1 / 0.4 s

    def __init__(
        self,
        config: WorldConfig | None = None,
        max_steps: int = 100,
        observation: str = "features",
        render_mode: str | None = None,
    ) -> None:
        config = WorldConfig() if config is None else config
        if not isinstance(config, WorldConfig):
            raise TypeError(f"config must be a WorldConfig or None, got {type(config).__name__}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be an int >= 1, got {max_steps!r}")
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
        self.world = World(config)
        self.camera = make_camera(config)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.observation_space = _observation_space(config, observation)
        self._frame: np.ndarray | None = None  # the last camera image, BGR
        self._steps = 0
        self._trajectory: list[tuple[float, float, float]] = []

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.world.reset(self.np_random)
        self._steps = 0
        self._trajectory = [self.world.pose]
        return self._observe(), self._where()

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._frame is None:
            raise RuntimeError("call reset() before step()")
        result = self.world.step(action)  # checks the action
        self._steps += 1
        self._trajectory.append(self.world.pose)
        terminated = result.touched_ball
        truncated = self._steps >= self.max_steps and not terminated
        reward = 1.0 if terminated else 0.0
        return self._observe(), reward, terminated, truncated, self._info(result)

    def render(self) -> np.ndarray | None:
        if self.render_mode == "rgb_array":
            return cv2.cvtColor(self._camera_frame(), cv2.COLOR_BGR2RGB)
        if self.render_mode == "topdown":
            path = np.array(self._trajectory or [self.world.pose])[:, :2]  # centres
            return render_topdown(self.config, self.world.pose, self.world.ball_xy, path)
        return None

    # ------------------------------------------------------------------ helpers
    def _camera_frame(self) -> np.ndarray:
        if self._frame is None:
            self._frame = self.camera.render(self.world.pose, self.world.ball_xy)
        return self._frame

    def _observe(self) -> np.ndarray:
        self._frame = self.camera.render(self.world.pose, self.world.ball_xy)
        if self.observation == "image":
            return cv2.cvtColor(self._frame, cv2.COLOR_BGR2RGB)
        return blob_features(self._frame).astype(np.float32)

    def _where(self) -> dict[str, Any]:
        return {"pose": self.world.pose, "ball_xy": self.world.ball_xy}

    def _info(self, result: StepResult) -> dict[str, Any]:
        return {f.name: getattr(result, f.name) for f in fields(result)} | self._where()


def _observation_space(config: WorldConfig, observation: str) -> spaces.Box:
    """The Box of the nine features (bounds from the image size) or of the RGB image."""
    width, height = config.camera.width_px, config.camera.height_px
    if observation == "image":
        return spaces.Box(0, 255, (height, width, 3), dtype=np.uint8)
    high = np.array([width - 1, height - 1, width * height] * 3, dtype=np.float32)
    return spaces.Box(np.zeros_like(high), high, dtype=np.float32)


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="berkeley.env:BallReachEnv")
