"""The reaching task's one step: a world, the camera that sees it, and what a step is.

:class:`ReachTask` is the core that every stepping loop shares: the Gymnasium
environment (:class:`berkeley.env.BallReachEnv` wraps it), the experiment's random walk
(:func:`berkeley.experiment.run_life`) and the learner's discrete task
(:class:`berkeley.states.IntervalTask`, the state as a wrapper on the core). A step is
:meth:`berkeley.world.World.step`; a ball touch ends the episode with reward 1, and
``max_steps`` steps without one truncate it. What the robot sees is
:func:`berkeley.cameras.look` of the pose and the ball, the nine features f1..f9; the
environment's observation is those rounded to float32 (:meth:`ReachTask.observation`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from berkeley._validate import check_instance, check_int
from berkeley.cameras import Camera, look, make_camera
from berkeley.config import WorldConfig
from berkeley.world import StepResult, World


class Transition(NamedTuple):
    """What one step of the task gave: the world's :class:`~berkeley.world.StepResult`,
    the reward (1 on a ball touch, else 0), and whether it ended or was cut short."""

    result: StepResult
    reward: float
    terminated: bool
    truncated: bool


class ReachTask:
    """Reach the ball: one world, its camera, and a step counter.

    Parameters
    ----------
    config : WorldConfig
        The world.
    max_steps : int >= 1 or None
        Steps after which an episode without a touch is truncated; None: never.
    sees : bool, keyword-only
        False: no camera is made (for a loop that never looks, the random baseline).
    """

    def __init__(
        self, config: WorldConfig, max_steps: int | None = None, *, sees: bool = True
    ) -> None:
        self.config = check_instance("config", config, WorldConfig)
        self.max_steps = check_int("max_steps", max_steps, minimum=1, allow_none=True)
        self.world = World(config)
        self.camera: Camera | None = make_camera(config) if sees else None
        self.steps = 0

    def reset(self, rng: np.random.Generator) -> None:
        """A new episode: robot and ball placed from ``rng`` (:meth:`World.reset`)."""
        self.world.reset(rng)
        self.steps = 0

    def step(self, action: int | np.integer) -> Transition:
        """One action (:meth:`World.step`, which checks it) and what it gave."""
        result = self.world.step(action)
        self.steps += 1
        terminated = result.touched_ball
        truncated = self.max_steps is not None and self.steps >= self.max_steps and not terminated
        return Transition(result, 1.0 if terminated else 0.0, terminated, truncated)

    def features(
        self, pose: Sequence[float] | None = None, ball_xy: Sequence[float] | None = None
    ) -> np.ndarray:
        """f1..f9 seen from ``pose`` with the ball at ``ball_xy`` (default: now)."""
        if self.camera is None:
            raise RuntimeError("this task was made with sees=False: it has no camera")
        pose = self.world.pose if pose is None else pose
        ball_xy = self.world.ball_xy if ball_xy is None else ball_xy
        return look(self.camera, pose, ball_xy)

    def observation(self) -> np.ndarray:
        """What the environment observes now: the features as float32."""
        return self.features().astype(np.float32)
