"""How the robot moves: the paper's five actions and the reflex at a wall.

Differential drive
------------------
Two wheels sit on one axle, ``robot.width`` apart; the robot's centre is the axle's
midpoint. With left and right wheel speeds ``v_l``, ``v_r`` (m/s) the centre moves forward
at ``v = (v_l + v_r) / 2`` and the robot turns counter-clockwise at
``omega = (v_r - v_l) / width``. The paper's actions a1..a5 (section 4, Figure 3) are
wheel speeds as fractions of ``robot.max_wheel_speed``; each lasts
``robot.action_duration``. Within an action ``v`` and ``omega`` are constant, so the free
path is an arc of radius ``v / omega`` (a line when ``omega = 0``): :func:`arc_pose`.
a1 and a5 stop one wheel and pivot about it.

The wall reflex
---------------
The paper does not say what happens at a wall. Four of the five actions move forward and
none moves back, so a random walk ends up pressed against a wall for good, and most of
its action series would end there rather than at the ball. Here, when the bumper
touches a wall during an action, the robot then runs a reflex, as two more motions:

1. back off straight by ``robot.reflex_backoff`` at full wheel speed;
2. turn on the spot (wheels at full speed in opposite directions) by an angle drawn
   uniformly from ``[robot.reflex_turn_min_deg, 180]`` degrees, to the left or to the
   right with equal chance.

The two draws come from the world's random generator, so a seed fixes them. The reflex
is simulated like an action (:mod:`berkeley.world`): a wall or the ball behind the robot
can stop it. The experiment discards an action series that ended at a wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral

import numpy as np

from berkeley.config import ACTIONS, RobotConfig


@dataclass(frozen=True)
class Motion:
    """A motion at constant forward speed and turn rate.

    Attributes
    ----------
    speed : float
        Forward speed of the robot's centre along its heading, m/s (< 0: backwards).
    turn_rate : float
        Counter-clockwise turn rate, rad/s.
    duration : float
        How long the motion lasts, s.
    """

    speed: float
    turn_rate: float
    duration: float


def check_action(action: object) -> int:
    """Return ``action`` as an int after checking it is one of the paper's actions.

    Parameters
    ----------
    action : int
        An index 0..4 into :data:`berkeley.config.ACTIONS` (a1..a5); Python or NumPy
        integers are accepted, bools and floats are not.

    Raises
    ------
    ValueError
        If ``action`` is not an integer in ``0..len(ACTIONS) - 1``.
    """
    if isinstance(action, (bool, np.bool_)) or not isinstance(action, Integral):
        raise ValueError(
            f"action must be an int in 0..{len(ACTIONS) - 1}, got {action!r} "
            f"of type {type(action).__name__}"
        )
    index = int(action)
    if not 0 <= index < len(ACTIONS):
        raise ValueError(f"action must be an int in 0..{len(ACTIONS) - 1}, got {action!r}")
    return index


def wheel_motion(left: float, right: float, robot: RobotConfig, duration: float) -> Motion:
    """The motion of wheel speeds ``left``, ``right`` (fractions of the maximum).

    ``v = (v_l + v_r) / 2`` and ``omega = (v_r - v_l) / width``, with
    ``v_l = left * max_wheel_speed`` and ``v_r = right * max_wheel_speed``.
    """
    v_left, v_right = left * robot.max_wheel_speed, right * robot.max_wheel_speed
    return Motion((v_left + v_right) / 2, (v_right - v_left) / robot.width, duration)


def action_motion(action: int, robot: RobotConfig) -> Motion:
    """The motion of action ``action`` (0..4 for a1..a5), lasting ``robot.action_duration``."""
    left, right = ACTIONS[check_action(action)]
    return wheel_motion(left, right, robot, robot.action_duration)


def reflex_motions(robot: RobotConfig, rng: np.random.Generator) -> tuple[Motion, Motion]:
    """The wall reflex: back off, then turn on the spot by a random angle.

    Draws the turn's size uniformly from ``[reflex_turn_min_deg, 180]`` degrees, then its
    side (left or right, equal chance), both from ``rng``.

    Returns
    -------
    (back_off, turn) : two motions at full wheel speed.
    """
    speed = robot.max_wheel_speed
    back_off = Motion(-speed, 0.0, robot.reflex_backoff / speed)
    angle = math.radians(rng.uniform(robot.reflex_turn_min_deg, 180.0))
    side = 1.0 if rng.random() < 0.5 else -1.0
    turn_rate = 2 * speed / robot.width  # wheels at +-max_wheel_speed
    turn = Motion(0.0, side * turn_rate, angle / turn_rate)
    return back_off, turn


def arc_pose(pose: tuple[float, float, float], motion: Motion) -> tuple[float, float, float]:
    """Where ``motion`` takes the robot from ``pose`` in free space (no contacts).

    The centre follows an arc of radius ``speed / turn_rate`` about the centre of rotation
    (a straight segment when ``turn_rate == 0``); the heading turns by
    ``turn_rate * duration``.
    """
    x, y, theta = pose
    turn = motion.turn_rate * motion.duration
    if turn == 0.0:
        distance = motion.speed * motion.duration
        return x + distance * math.cos(theta), y + distance * math.sin(theta), theta
    radius = motion.speed / motion.turn_rate
    return (
        x + radius * (math.sin(theta + turn) - math.sin(theta)),
        y - radius * (math.cos(theta + turn) - math.cos(theta)),
        theta + turn,
    )
