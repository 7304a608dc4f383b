"""The bumper: tactile sensors across the robot's front edge (section 4, Figure 3).

The paper's robot carries 16 tactile sensors spread across its front at the height of
the ball's equator; the world is flat, so one row of sensors feels everything a bumper
can. Here the front edge of the robot's rectangle is cut into ``robot.n_sensors`` equal
pieces, one per sensor.

Robot frame: origin at the robot's centre, x forward (along the heading), y to the
robot's left. The front edge is ``x = length / 2``, ``-width / 2 <= y <= width / 2``.
Sensor 0 is at the left end (``y = +width / 2``) and the index grows to the right, the
way image x grows in the robot's camera.

A contact (from pymunk, see :mod:`berkeley.world`) is a set of at most two points on the
robot's outline. Points on the front edge fire the sensors under them; two shapes that
touch along a stretch of the edge (a wall met head-on) fire every sensor between the two
points, since two convex shapes touch along a single interval. Points on the sides or the
back fire nothing: there are no sensors there.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from berkeley._validate import check_instance
from berkeley.config import RobotConfig

# A contact point within this distance of the front line is on the front edge. pymunk
# puts contact points on the outline to rounding error; a corner point is on the edge.
FRONT_TOLERANCE = 1e-3  # m

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class Touch:
    """One contact of the bumper with the ball or a wall, as the bumper felt it.

    Attributes
    ----------
    kind : {"ball", "wall"}
        What the bumper touched.
    first, last : int
        The sensors that fired are ``first..last`` (inclusive), 0 at the robot's left.
    pose : (x, y, theta)
        The robot's pose at the moment of contact.
    ball_xy : (x, y)
        The ball's centre at the moment of contact.
    """

    kind: str
    first: int
    last: int
    pose: Pose
    ball_xy: tuple[float, float]


def to_robot_frame(pose: Pose, xy: tuple[float, float]) -> tuple[float, float]:
    """A point in field coordinates expressed in the robot frame of ``pose``."""
    x, y, theta = pose
    dx, dy = xy[0] - x, xy[1] - y
    c, s = math.cos(theta), math.sin(theta)
    return c * dx + s * dy, -s * dx + c * dy


def to_field(pose: Pose, local: tuple[float, float]) -> tuple[float, float]:
    """A point in the robot frame of ``pose`` expressed in field coordinates."""
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    return x + c * local[0] - s * local[1], y + s * local[0] + c * local[1]


class Bumper:
    """The sensors' layout on the front edge, and which sensors a contact fires.

    Parameters
    ----------
    robot : RobotConfig
        The robot's size and ``n_sensors``.
    """

    def __init__(self, robot: RobotConfig) -> None:
        check_instance("robot", robot, RobotConfig)
        self.n_sensors = robot.n_sensors
        self.front = robot.length / 2  # x of the front edge in the robot frame
        self.half_width = robot.width / 2
        self.sensor_width = robot.width / robot.n_sensors

    def sensor_centres(self) -> np.ndarray:
        """``(n_sensors, 2)`` centres of the sensors in the robot frame, sensor 0 first."""
        y = self.half_width - (np.arange(self.n_sensors) + 0.5) * self.sensor_width
        return np.column_stack([np.full(self.n_sensors, self.front), y])

    def sensor_at(self, y: float) -> int:
        """The sensor under robot-frame ``y`` on the front edge (clipped to the ends)."""
        if not math.isfinite(y):
            raise ValueError(f"y must be a finite number, got {y!r}")
        index = math.floor((self.half_width - y) / self.sensor_width)
        return min(max(index, 0), self.n_sensors - 1)

    def on_front(self, local: tuple[float, float]) -> bool:
        """Whether a robot-frame point lies on the front edge (within FRONT_TOLERANCE)."""
        x, y = local
        return (
            abs(x - self.front) <= FRONT_TOLERANCE and abs(y) <= self.half_width + FRONT_TOLERANCE
        )

    def fired(self, points: Iterable[tuple[float, float]]) -> tuple[int, int] | None:
        """The sensors ``(first, last)`` a contact at robot-frame ``points`` fires.

        Returns ``None`` when no point is on the front edge (a touch on a side or the
        back, where there are no sensors).
        """
        sensors = [self.sensor_at(p[1]) for p in points if self.on_front(p)]
        if not sensors:
            return None
        return min(sensors), max(sensors)

    def mask(self, first: int, last: int) -> np.ndarray:
        """``(n_sensors,)`` bool, True for sensors ``first..last``."""
        mask = np.zeros(self.n_sensors, dtype=bool)
        mask[first : last + 1] = True
        return mask

    def span(self, pose: Pose, first: int, last: int) -> tuple[np.ndarray, np.ndarray]:
        """Field coordinates of the two ends of the stretch covered by sensors first..last."""
        left = self.half_width - first * self.sensor_width
        right = self.half_width - (last + 1) * self.sensor_width
        return (
            np.array(to_field(pose, (self.front, left))),
            np.array(to_field(pose, (self.front, right))),
        )
