"""The panoramic camera (berkeley.cameras.panoramic): hand-worked rows and columns, an
independent per-pixel oracle, and invariants of a 360-degree view."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from berkeley.cameras import PanoramicCamera, PinholeCamera, make_camera
from berkeley.config import (
    BACKGROUND,
    BLUE,
    GREEN,
    RED,
    WHITE,
    YELLOW,
    BallConfig,
    FieldConfig,
    PanoramaConfig,
    WorldConfig,
)
from berkeley.features import blob_features

PANORAMA = PanoramaConfig(
    width_px=64, height_px=32, vfov_deg=90.0, tilt_deg=0.0, height=0.15,
    forward=0.1,
)  # fmt: skip
CFG = WorldConfig(
    field=FieldConfig(length=3.0, width=2.4, wall_height=0.4),
    ball=BallConfig(wall_margin=0.6, robot_clearance=0.5),
    camera=PANORAMA,
)  # field 3.0 x 2.4 m, walls 0.4 m
CAM = PanoramicCamera(CFG)
ROW_DEG = 90.0 / 32  # each row spans 2.8125 degrees
COL_RAD = 2 * math.pi / 64


def colour_at(image: np.ndarray, v: int, u: int) -> tuple[int, int, int]:
    return tuple(int(c) for c in image[v, u])


def test_make_camera_picks_the_model() -> None:
    assert isinstance(make_camera(CFG), PanoramicCamera)
    assert isinstance(make_camera(WorldConfig(camera=PanoramaConfig())), PanoramicCamera)
    assert isinstance(make_camera(WorldConfig()), PinholeCamera)  # the default
    with pytest.raises(ValueError, match="make_camera"):
        PinholeCamera(CFG)
    with pytest.raises(ValueError, match="make_camera"):
        PanoramicCamera(WorldConfig())
    with pytest.raises(TypeError, match="config must be a WorldConfig"):
        make_camera("panoramic")


def test_the_centre_column_looks_along_the_heading_and_the_seam_behind() -> None:
    # columns 31 and 32 straddle the heading: azimuths +-half a column
    assert CAM.azimuth[31] == pytest.approx(COL_RAD / 2)
    assert CAM.azimuth[32] == pytest.approx(-COL_RAD / 2)
    assert CAM.azimuth[0] == pytest.approx(31.5 * COL_RAD)  # just short of straight back
    # rows: 2.8125 deg each, the horizon between rows 15 and 16 when tilt is 0
    assert math.degrees(CAM.elevation[15]) == pytest.approx(ROW_DEG / 2)
    assert math.degrees(CAM.elevation[0]) == pytest.approx(15.5 * ROW_DEG)


def test_project_by_hand() -> None:
    pose = (1.0, 1.2, 0.0)  # the camera is at (1.1, 1.2, 0.15)
    ahead, left, behind = (2.1, 1.2, 0.15), (1.1, 2.2, 0.15), (0.1, 1.2, 0.15)
    uv = CAM.project(pose, np.array([ahead, left, behind]))
    np.testing.assert_allclose(uv[0], [31.5, 15.5])
    np.testing.assert_allclose(uv[1], [31.5 - 16, 15.5])  # 90 deg left: a quarter turn
    assert uv[2, 0] == pytest.approx(-0.5)  # straight back: the seam, u in [-0.5, W - 0.5)
    # one metre ahead and 1 m up: 45 deg above the horizon, 16 rows up
    np.testing.assert_allclose(CAM.project(pose, np.array([2.1, 1.2, 1.15])), [31.5, -0.5])
    assert np.isnan(CAM.project(pose, np.array([1.1, 1.2, 0.5]))).all()  # straight above


def test_floor_wall_and_sky_rows_by_hand() -> None:
    # Facing the x = 3 wall from x = 1.9: the camera (x = 2.0) is D = 1.0 m from it.
    image = CAM.render((1.9, 1.2, 0.0), (0.5, 0.5))  # ball behind, out of the way
    # the wall's foot: elevation -atan(0.15 / 1.0) = -8.53 deg -> v = 15.5 + 3.03 = 18.53
    # the wall's top: +atan(0.25 / 1.0) = 14.04 deg -> v = 15.5 - 4.99 = 10.51
    # the goal (0.8 m wide about y = 1.2) is 0.25 m high: its top at +atan(0.10 / 1.0)
    # = 5.71 deg -> v = 15.5 - 2.03 = 13.47, so rows 14-18 are yellow, 11-13 white
    column = [colour_at(image, v, 31) for v in range(32)]
    assert column[10] == BACKGROUND and column[11] == WHITE and column[13] == WHITE
    assert column[14] == YELLOW and column[18] == YELLOW and column[19] == GREEN
    # far to the side the wall is the long one at y = 2.4: white, not a goal
    side = [colour_at(image, v, 31 - 16) for v in range(32)]  # 90 deg left: D = 1.2 m
    # foot: -atan(0.15/1.2) = -7.13 deg -> v = 18.03 ; top: atan(0.25/1.2) = 11.77 -> 11.32
    assert side[11] == BACKGROUND and side[12] == WHITE
    assert side[18] == WHITE and side[19] == GREEN


def test_the_blue_goal_is_behind() -> None:
    image = CAM.render((1.9, 1.2, 0.0), (2.6, 0.5))
    assert colour_at(image, 17, 0) == BLUE and colour_at(image, 17, 63) == BLUE


def _oracle(config: WorldConfig, pose, ball_xy) -> np.ndarray:
    """Per pixel, by explicit plane and sphere intersections (an independent path)."""
    cam, field, r = config.camera, config.field, config.ball.radius
    x, y, theta = pose
    o = np.array([x + cam.forward * math.cos(theta), y + cam.forward * math.sin(theta), cam.height])
    c = np.array([ball_xy[0], ball_xy[1], r])
    image = np.zeros((cam.height_px, cam.width_px, 3), np.uint8)
    for v in range(cam.height_px):
        el = math.radians(cam.vfov_deg) * ((cam.height_px - 1) / 2 - v) / cam.height_px
        el -= math.radians(cam.tilt_deg)
        for u in range(cam.width_px):
            az = theta + 2 * math.pi * ((cam.width_px - 1) / 2 - u) / cam.width_px
            d = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
            hits = []  # (distance along the ray, colour)
            b = d @ (c - o)
            disc = b * b - ((c - o) @ (c - o) - r * r)
            if disc > 0 and b - math.sqrt(disc) > 0:
                hits.append((b - math.sqrt(disc), RED))
            if d[2] < 0:
                hits.append((-o[2] / d[2], GREEN))
            for axis, bound in ((0, 0.0), (0, field.length), (1, 0.0), (1, field.width)):
                if d[axis] != 0 and (t := (bound - o[axis]) / d[axis]) > 0:
                    p = o + t * d
                    inside = all(
                        -1e-9 <= p[k] <= (field.length, field.width)[k] + 1e-9 for k in (0, 1)
                    )
                    if inside and p[2] >= 0:
                        colour = WHITE if p[2] < field.wall_height else BACKGROUND
                        goal = abs(p[1] - field.width / 2) <= field.goal_width / 2
                        if axis == 0 and goal and p[2] < field.goal_height:
                            colour = BLUE if bound == 0.0 else YELLOW
                        hits.append((t, colour))
            image[v, u] = min(hits, key=lambda h: h[0])[1]
    return image


@pytest.mark.parametrize(
    ("pose", "ball"),
    [
        ((1.0, 1.2, 0.0), (1.5, 1.3)),
        ((2.2, 0.6, 2.5), (1.0, 1.8)),
        ((0.4, 2.0, -1.0), (0.75, 1.55)),
    ],
)
def test_render_agrees_with_an_independent_ray_caster(pose, ball) -> None:
    config = WorldConfig(camera=dataclasses.replace(PANORAMA, tilt_deg=12.0, vfov_deg=110.0))
    ours = PanoramicCamera(config).render(pose, ball)
    expected = _oracle(config, pose, ball)
    differ = (ours != expected).any(axis=2)
    assert differ.mean() < 0.005, f"{differ.sum()} pixels differ"


def test_turning_by_one_column_rolls_the_image() -> None:
    config = WorldConfig(camera=dataclasses.replace(PANORAMA, forward=0.0))
    cam = PanoramicCamera(config)
    before = cam.render((1.5, 1.2, 0.3), (2.2, 0.9))
    after = cam.render((1.5, 1.2, 0.3 + COL_RAD), (2.2, 0.9))
    # turning left moves the scene right in the image, by exactly one column
    same = (np.roll(before, 1, axis=1) == after).all(axis=2)
    assert same.mean() > 0.995


def test_the_ball_shrinks_as_it_moves_away_and_stays_in_view() -> None:
    areas = []
    for d in (0.3, 0.5, 0.8, 1.2, 1.7):
        areas.append(blob_features(CAM.render((0.3, 1.2, 0.0), (0.4 + d, 1.2)))[2])
    assert all(a > b for a, b in zip(areas, areas[1:], strict=False))
    assert areas[-1] > 0


def test_walls_are_in_view_from_every_heading() -> None:
    rng = np.random.default_rng(0)
    for theta in rng.uniform(-math.pi, math.pi, 20):
        features = blob_features(CAM.render((1.5, 1.2, theta), (0.7, 0.7)))
        assert features[8] > 0 and features[5] > 0  # white and green areas
        assert abs(features[6] - 31.5) < 6  # walls all round: white x near the centre


def test_panoramic_camera_config_is_validated() -> None:
    with pytest.raises(TypeError, match="model"):
        PanoramaConfig(model="fisheye")  # the config's class is its model
    with pytest.raises(ValueError, match="camera.vfov_deg"):
        PanoramaConfig(vfov_deg=200.0)
    with pytest.raises(ValueError, match=r"camera\.hfov_deg must be in \(0, 360\], got 361"):
        PanoramaConfig(hfov_deg=361)
    with pytest.raises(ValueError, match=r"camera\.hfov_deg must be in \(0, 360\], got 0"):
        PanoramaConfig(hfov_deg=0)
    with pytest.raises(ValueError, match="camera.height must be <"):
        PanoramicCamera(CFG.replace(camera=dataclasses.replace(PANORAMA, height=0.5)))  # walls 0.4


@pytest.mark.parametrize("pose", [(1.0, 1.2), (1.0, "a", 0.0), (1.0, 1.2, math.inf)])
def test_bad_pose_is_named(pose) -> None:
    with pytest.raises(ValueError, match="pose must be 3 finite numbers"):
        CAM.render(pose, (2.0, 1.2))
    with pytest.raises(ValueError, match="ball_xy must be 2 finite numbers"):
        CAM.render((1.0, 1.2, 0.0), (2.0,))


def test_a_sector_spans_its_coverage_centred_on_the_heading() -> None:
    # 120 degrees over 48 columns: 2.5 degrees a column, the heading between columns 23, 24
    sector = dataclasses.replace(PANORAMA, width_px=48, hfov_deg=120.0, forward=0.0)
    cam = PanoramicCamera(CFG.replace(camera=sector))
    assert np.degrees(cam.azimuth[0]) == pytest.approx(60 - 1.25)
    assert np.degrees(cam.azimuth[-1]) == pytest.approx(-60 + 1.25)
    pose = (1.5, 1.2, 0.0)
    # a point straight ahead lands between the two middle columns, one 60 degrees to the
    # left on the image's left edge, one behind far outside the image
    points = [(2.5, 1.2, 0.15), (1.5 + math.cos(math.pi / 3), 1.2 + math.sin(math.pi / 3), 0.15),
              (0.5, 1.2, 0.15)]  # fmt: skip
    u = cam.project(pose, np.array(points))[:, 0]
    assert u[0] == pytest.approx(23.5) and u[1] == pytest.approx(-0.5)
    assert u[2] < -0.5 or u[2] > 47.5
    # what lies behind is not drawn: a ball behind the robot is out of view
    assert blob_features(cam.render(pose, (0.7, 1.2)))[2] == 0
    assert blob_features(cam.render(pose, (2.3, 1.2)))[2] > 0
