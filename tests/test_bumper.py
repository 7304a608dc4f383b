"""Tests of berkeley.bumper and of what the world's bumper feels (section 4, Figure 3).

Independent facts used: the sensor layout computed by hand (16 equal pieces of a 0.36 m
edge); rotations are inverse to each other; which corner of a tilted robot reaches a wall
first (hand geometry); a ball beside the robot or ahead of a gap cannot be in contact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from berkeley.bumper import Bumper, to_field, to_robot_frame
from berkeley.config import RobotConfig, WorldConfig
from berkeley.world import World

A3 = 2  # straight ahead


@pytest.fixture
def bumper() -> Bumper:
    return Bumper(RobotConfig())


def test_sensor_layout_by_hand(bumper: Bumper) -> None:
    centres = bumper.sensor_centres()
    assert centres.shape == (16, 2)
    np.testing.assert_allclose(centres[:, 0], 0.15)  # all on the front edge
    # 0.36 m / 16 = 0.0225 m each; sensor 0 at the left end
    np.testing.assert_allclose(centres[0, 1], 0.18 - 0.01125)
    np.testing.assert_allclose(centres[-1, 1], -0.18 + 0.01125)
    np.testing.assert_allclose(np.diff(centres[:, 1]), -0.0225)


def test_sensor_at_ends_and_boundaries(bumper: Bumper) -> None:
    assert bumper.sensor_at(0.18) == 0
    assert bumper.sensor_at(0.18 - 0.0225 + 1e-9) == 0
    assert bumper.sensor_at(0.18 - 0.0225 - 1e-9) == 1
    assert bumper.sensor_at(0.0 + 1e-9) == 7
    assert bumper.sensor_at(0.0 - 1e-9) == 8
    assert bumper.sensor_at(-0.18) == 15
    assert bumper.sensor_at(-0.5) == 15  # clipped at the end


@given(st.floats(-0.18, 0.18))
def test_sensor_at_is_the_nearest_centre(y: float) -> None:
    bumper = Bumper(RobotConfig())
    centres = bumper.sensor_centres()[:, 1]
    assert abs(centres[bumper.sensor_at(y)] - y) <= bumper.sensor_width / 2 + 1e-12


def test_fired_front_points_span_and_side_points_none(bumper: Bumper) -> None:
    assert bumper.fired([(0.15, 0.0)]) == (8, 8)
    # a wall along the whole edge: two points at the corners fire everything between
    assert bumper.fired([(0.15, 0.18), (0.15, -0.18)]) == (0, 15)
    assert bumper.fired([(0.15, 0.05), (0.15, 0.10)]) == (3, 5)
    assert bumper.fired([(0.10, 0.18)]) is None  # on the left side
    assert bumper.fired([(-0.15, 0.0)]) is None  # on the back
    assert bumper.fired([(0.10, 0.18), (0.15, 0.18)]) == (0, 0)  # the front corner counts
    assert bumper.fired([]) is None


def test_mask(bumper: Bumper) -> None:
    np.testing.assert_array_equal(np.flatnonzero(bumper.mask(3, 5)), [3, 4, 5])


@given(
    st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-7, 7)),
    st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
)
def test_frames_are_inverse(pose, xy) -> None:
    back = to_field(pose, to_robot_frame(pose, xy))
    np.testing.assert_allclose(back, xy, atol=1e-9)


def test_robot_frame_x_is_forward() -> None:
    # heading +y: a point 1 m further along +y is 1 m straight ahead
    assert to_robot_frame((1.0, 1.0, math.pi / 2), (1.0, 2.0)) == pytest.approx((1.0, 0.0))
    # and a point at -x is on the robot's left
    assert to_robot_frame((1.0, 1.0, math.pi / 2), (0.0, 1.0)) == pytest.approx((0.0, 1.0))


# ------------------------------------------------------------------ in the world
@pytest.mark.parametrize("i", range(16))
def test_ball_touching_sensor_i_fires_i(world: World, i: int, centre_pose, ball_touching) -> None:
    centre_y = world.bumper.sensor_centres()[i, 1]
    world.place(centre_pose, ball_touching(world.config, centre_pose, centre_y))
    result = world.step(A3)
    fired = set(np.flatnonzero(result.ball_sensors))
    assert i in fired
    assert fired <= {i - 1, i, i + 1}
    assert result.touched_ball and not result.touched_wall and not result.reflex


def test_touch_registers_before_the_ball_moves(world: World, centre_pose, ball_touching) -> None:
    ball = ball_touching(world.config, centre_pose, 0.03)
    world.place(centre_pose, ball)
    result = world.step(A3)
    first = [t for t in world.touches if t.kind == "ball"][0]
    np.testing.assert_allclose(first.ball_xy, ball, atol=1e-9)  # the ball had not moved
    assert result.ball_gave_way
    # and it was then pushed away, forward (robot frame x grows)
    assert to_robot_frame(centre_pose, world.ball_xy)[0] > to_robot_frame(centre_pose, ball)[0]


def test_no_sensor_fires_without_contact(world: World, centre_pose, ball_touching) -> None:
    config = world.config
    # ahead but just past the left end: the robot drives by it
    y = config.robot.width / 2 + config.ball.radius + 0.01
    world.place(centre_pose, ball_touching(config, centre_pose, y, gap=-config.ball.radius))
    result = world.step(A3)
    assert not result.ball_sensors.any() and not world.touches


def test_a_touch_on_the_side_fires_no_sensor(world: World, centre_pose) -> None:
    config = world.config
    # the ball rests against the robot's left side; driving ahead slides the side past it
    side = to_field(centre_pose, (0.0, config.robot.width / 2 + config.ball.radius))
    world.place(centre_pose, side)
    result = world.step(A3)
    assert not result.touched_ball and not result.ball_sensors.any()


def _facing_wall(config: WorldConfig, theta: float, gap: float) -> tuple[float, float, float]:
    """A pose facing the wall x = length at heading ``theta``, leading corner ``gap`` away."""
    lead = (config.robot.length * math.cos(theta) + config.robot.width * abs(math.sin(theta))) / 2
    return (config.field.length - lead - gap, config.field.width / 2, theta)


def test_driving_into_a_wall_reports_the_wall_not_the_ball(world: World) -> None:
    config = world.config
    world.place(_facing_wall(config, 0.0, 0.05), (0.8, 1.2))  # ball far behind
    result = world.step(A3)
    assert result.touched_wall and not result.touched_ball
    assert not result.ball_sensors.any() and not result.ball_gave_way
    assert result.wall_sensors.all()  # met head-on: the whole edge touches
    assert result.reflex


@pytest.mark.parametrize(("theta", "corner"), [(0.5, 15), (-0.5, 0)])
def test_tilted_into_a_wall_the_leading_corner_fires(
    world: World, theta: float, corner: int
) -> None:
    # turned left (theta > 0) towards the wall x = length, the front-right corner leads
    world.place(_facing_wall(world.config, theta, 0.05), (0.8, 1.2))
    result = world.step(A3)
    fired = np.flatnonzero(result.wall_sensors)
    assert corner in fired
    assert np.all(np.abs(fired - corner) <= 1)
