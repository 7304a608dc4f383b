"""The world's config refuses what cannot exist and names what was wrong.

Independent facts used: the geometry of the robot (a camera ahead of its front edge is
outside it); Python's and NumPy's number types (a bool is not a count, ``np.int64(80)``
is); JSON's spelling of ``3`` and ``3.0`` (cache keys hash ``to_dict``).
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from berkeley.config import (
    BallConfig,
    CameraConfig,
    FieldConfig,
    PhysicsConfig,
    RobotConfig,
    WorldConfig,
)


@pytest.mark.parametrize("forward", [5.0, 0.1501, 1e6])
def test_a_camera_ahead_of_the_robot_is_refused(forward: float) -> None:
    camera = CameraConfig(forward=forward)  # the part alone cannot know the robot's size
    with pytest.raises(ValueError, match=r"camera\.forward must be <= robot\.length / 2 = 0\.15"):
        WorldConfig(camera=camera)


def test_a_camera_at_the_front_edge_or_behind_it_is_allowed() -> None:
    robot = RobotConfig()
    for forward in (0.0, robot.length / 4, robot.length / 2):
        assert WorldConfig(camera=CameraConfig(forward=forward)).camera.forward == forward
    longer = RobotConfig(length=0.5, wall_margin=0.4)  # a longer robot carries it further
    config = WorldConfig(
        robot=longer, camera=CameraConfig(forward=0.25), ball=BallConfig(robot_clearance=0.6)
    )
    assert config.camera.forward == 0.25


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_non_finite_geometry_is_refused(value: float) -> None:
    with pytest.raises(ValueError, match=r"camera\.forward must be a finite number >= 0"):
        CameraConfig(forward=value)
    with pytest.raises(ValueError, match=r"field\.length must be a finite number > 0"):
        FieldConfig(length=value)


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: CameraConfig(hfov_deg="90"), "camera.hfov_deg"),
        (lambda: CameraConfig(tilt_deg="x"), "camera.tilt_deg"),
        (lambda: CameraConfig(height="0.3"), "camera.height"),
        (lambda: CameraConfig(width_px=80.0), "camera.width_px"),
        (lambda: CameraConfig(width_px=True), "camera.width_px"),
        (lambda: CameraConfig(forward=None), "camera.forward"),
        (lambda: BallConfig(friction="0.5"), "ball.friction"),
        (lambda: BallConfig(damping=[0.5]), "ball.damping"),
        (lambda: RobotConfig(reflex_turn_min_deg="90"), "robot.reflex_turn_min_deg"),
        (lambda: RobotConfig(reflex_backoff="far"), "robot.reflex_backoff"),
        (lambda: RobotConfig(n_sensors=True), "robot.n_sensors"),
        (lambda: RobotConfig(n_sensors=16.0), "robot.n_sensors"),
        (lambda: FieldConfig(goals="no"), "field.goals"),
        (lambda: FieldConfig(goals=1), "field.goals"),
        (lambda: FieldConfig(length=True), "field.length"),
        (lambda: PhysicsConfig(substeps="8"), "physics.substeps"),
        (lambda: WorldConfig(field="abc"), "field must be a FieldConfig"),
        (lambda: WorldConfig(camera=None), "camera must be a CameraConfig"),
        (lambda: WorldConfig(ball=RobotConfig()), "ball must be a BallConfig"),
        (lambda: WorldConfig().replace(physics={}), "physics must be a PhysicsConfig"),
    ],
)
def test_a_wrong_type_is_a_type_error_naming_the_field(make, name: str) -> None:
    with pytest.raises(TypeError, match="^" + re.escape(name)):
        make()


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: CameraConfig(hfov_deg=170.0), r"camera\.hfov_deg must be in \(0, 170\), got 170"),
        (lambda: CameraConfig(tilt_deg=95), r"camera\.tilt_deg must be in \[-80, 89\], got 95"),
        (lambda: CameraConfig(width_px=4), r"camera\.width_px must be an int >= 8, got 4"),
        (lambda: BallConfig(friction=1.5), r"ball\.friction must be in \[0, 1\], got 1\.5"),
        (
            lambda: RobotConfig(reflex_turn_min_deg=200),
            r"reflex_turn_min_deg must be in \[0, 180\]",
        ),
        (lambda: PhysicsConfig(iterations=0), r"physics\.iterations must be an int >= 1, got 0"),
    ],
)
def test_a_value_out_of_range_says_what_is_allowed(make, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        make()


def test_numpy_numbers_are_the_numbers_they_stand_for() -> None:
    camera = CameraConfig(width_px=np.int64(64), height_px=np.int32(48), hfov_deg=np.float32(90))
    assert camera == CameraConfig()
    assert type(camera.width_px) is int and type(camera.hfov_deg) is float
    robot = RobotConfig(n_sensors=np.int64(16))
    assert type(robot.n_sensors) is int
    assert FieldConfig(goals=np.bool_(False)).goals is False
    assert PhysicsConfig(substeps=np.uint8(8)).substeps == 8


def test_equal_worlds_have_equal_keys_whatever_number_type_spelled_them() -> None:
    plain = WorldConfig()
    spelled = WorldConfig(
        field=FieldConfig(length=np.float64(3.7), width=np.float64(3.663)),
        camera=CameraConfig(width_px=np.int64(64), height_px=np.int16(48), hfov_deg=90),
    )
    assert json.dumps(spelled.to_dict(), sort_keys=True) == json.dumps(
        plain.to_dict(), sort_keys=True
    )


def test_replace_checks_again() -> None:
    with pytest.raises(ValueError, match=r"camera\.forward"):
        WorldConfig().replace(camera=CameraConfig(forward=0.4))
