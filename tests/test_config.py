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
    FieldConfig,
    PanoramaConfig,
    PhysicsConfig,
    PinholeConfig,
    RobotConfig,
    WorldConfig,
)


@pytest.mark.parametrize("forward", [5.0, 0.1501, 1e6])
def test_a_camera_ahead_of_the_robot_is_refused(forward: float) -> None:
    camera = PanoramaConfig(forward=forward)  # the part alone cannot know the robot's size
    with pytest.raises(ValueError, match=r"camera\.forward must be <= robot\.length / 2 = 0\.15"):
        WorldConfig(camera=camera)


def test_a_camera_at_the_front_edge_or_behind_it_is_allowed() -> None:
    robot = RobotConfig()
    for forward in (0.0, robot.length / 4, robot.length / 2):
        assert WorldConfig(camera=PanoramaConfig(forward=forward)).camera.forward == forward
    longer = RobotConfig(length=0.5, wall_margin=0.4)  # a longer robot carries it further
    config = WorldConfig(
        robot=longer, camera=PanoramaConfig(forward=0.25), ball=BallConfig(robot_clearance=0.6)
    )
    assert config.camera.forward == 0.25


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_non_finite_geometry_is_refused(value: float) -> None:
    with pytest.raises(ValueError, match=r"camera\.forward must be a finite number >= 0"):
        PanoramaConfig(forward=value)
    with pytest.raises(ValueError, match=r"field\.length must be a finite number > 0"):
        FieldConfig(length=value)


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: PinholeConfig(hfov_deg="90"), "camera.hfov_deg"),
        (lambda: PanoramaConfig(tilt_deg="x"), "camera.tilt_deg"),
        (lambda: PanoramaConfig(height="0.3"), "camera.height"),
        (lambda: PanoramaConfig(width_px=80.0), "camera.width_px"),
        (lambda: PanoramaConfig(width_px=True), "camera.width_px"),
        (lambda: PanoramaConfig(forward=None), "camera.forward"),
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
        (lambda: WorldConfig(camera=None), "camera must be a PinholeConfig or a PanoramaConfig"),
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
        (lambda: PinholeConfig(hfov_deg=170.0), r"camera\.hfov_deg must be in \(0, 170\), got 170"),
        (lambda: PanoramaConfig(tilt_deg=95), r"camera\.tilt_deg must be in \[-80, 89\], got 95"),
        (lambda: PanoramaConfig(width_px=4), r"camera\.width_px must be an int >= 8, got 4"),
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
    camera = PinholeConfig(width_px=np.int64(32), height_px=np.int32(24), hfov_deg=np.float32(90))
    assert camera == PinholeConfig(width_px=32, height_px=24, hfov_deg=90.0)
    assert type(camera.width_px) is int and type(camera.hfov_deg) is float
    robot = RobotConfig(n_sensors=np.int64(16))
    assert type(robot.n_sensors) is int
    assert FieldConfig(goals=np.bool_(False)).goals is False
    assert PhysicsConfig(substeps=np.uint8(8)).substeps == 8


def test_equal_worlds_have_equal_keys_whatever_number_type_spelled_them() -> None:
    plain = WorldConfig()
    spelled = WorldConfig(
        field=FieldConfig(length=np.float64(4.43), width=np.float64(3.9427)),
        camera=PinholeConfig(width_px=np.int64(48), height_px=np.int16(36), hfov_deg=119.61),
    )
    assert json.dumps(spelled.to_dict(), sort_keys=True) == json.dumps(
        plain.to_dict(), sort_keys=True
    )


def test_replace_checks_again() -> None:
    with pytest.raises(ValueError, match=r"camera\.forward"):
        WorldConfig().replace(camera=PanoramaConfig(forward=0.4))


def test_each_camera_model_has_its_own_fields_and_to_dict_names_it() -> None:
    pinhole, panorama = PinholeConfig(), PanoramaConfig()
    assert (pinhole.model, panorama.model) == ("pinhole", "panoramic")
    assert not hasattr(pinhole, "vfov_deg")  # a pinhole's height follows from its width
    assert (panorama.hfov_deg, pinhole.hfov_deg) == (360.0, 119.61)
    shared = {"width_px": 64, "height_px": 48, "height": 0.2, "tilt_deg": 5.0, "forward": 0.1}
    keys = [WorldConfig(camera=kind(**shared)).to_dict()["camera"] for kind in CONFIGS]
    assert keys[0]["model"] == "pinhole" and keys[1]["model"] == "panoramic"
    assert keys[0] != keys[1]  # the same shared fields, two cache keys
    with pytest.raises(TypeError, match="model"):
        PinholeConfig(model="panoramic")  # the class is the model: no second way to say it


CONFIGS = (PinholeConfig, PanoramaConfig)


def test_the_default_camera_is_a_forward_pinhole_of_the_search() -> None:
    # the default scenario's (berkeley.scenario.DEFAULT; its numbers are pinned where
    # they are stored, tests/test_scenario.py): a pinhole below the walls' top
    config = WorldConfig()
    camera = config.camera
    assert isinstance(camera, PinholeConfig)
    assert camera.height < config.field.wall_height
    # 35 rows or more: the paper's f2 fails the variation rule, sqrt(2.9) / 35 < 0.05
    assert math.sqrt(2.9) / camera.height_px < 0.05
    # the panorama of the first search (berkeley/data/panorama_finals.csv, trial 189)
    panorama = PanoramaConfig()
    assert (panorama.width_px, panorama.height_px, panorama.vfov_deg, panorama.hfov_deg) == (
        64, 48, 116.24, 360.0,
    )  # fmt: skip
    assert (panorama.height, panorama.tilt_deg, panorama.forward) == (0.1972, 1.63, 0.14)


@pytest.mark.parametrize("hfov", [0.0, -10.0, 360.5])
def test_a_panorama_covers_at_most_the_whole_circle(hfov: float) -> None:
    with pytest.raises(ValueError, match=r"camera\.hfov_deg must be in \(0, 360\]"):
        PanoramaConfig(hfov_deg=hfov)
