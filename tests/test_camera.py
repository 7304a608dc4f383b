"""The pinhole camera (berkeley.cameras.pinhole) and the top-down view (berkeley.topdown).

The reference for the camera is an independent per-pixel ray caster written here in
numpy: it shoots one ray through every pixel centre and asks what it hits first (ball,
floor, open top, a goal, a wall). The renderer, which clips and fills polygons with
OpenCV, must agree with it everywhere except on pixels next to an edge.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from berkeley.cameras import PinholeCamera, clip_polygon
from berkeley.config import (
    BACKGROUND,
    BLUE,
    GREEN,
    PINHOLE_CAMERA,
    RED,
    WHITE,
    YELLOW,
    BallConfig,
    FieldConfig,
    PinholeConfig,
    WorldConfig,
)
from berkeley.features import blob_features
from berkeley.topdown import render_topdown

# The camera these tests' hand-computed numbers were worked out for; the shipped default
# (berkeley.config) is checked against the ray caster below as well.
TEST_CAMERA = PinholeConfig(
    width_px=160, height_px=120, hfov_deg=90.0, height=0.20, tilt_deg=15.0, forward=0.15
)
CFG = WorldConfig(
    field=FieldConfig(length=3.0, width=2.4, wall_height=0.4),
    ball=BallConfig(wall_margin=0.6, robot_clearance=0.5),
    camera=TEST_CAMERA,
)  # the field of the library's first version, 3.0 x 2.4 m with 0.4 m walls


def _camera(**changes: float) -> PinholeConfig:
    """The test camera with some parameters changed."""
    return dataclasses.replace(TEST_CAMERA, **changes)


CAMERA = PinholeCamera(CFG)
W, H = CFG.camera.width_px, CFG.camera.height_px
F = CFG.camera.focal_px  # 80 px: hfov 90 deg over 160 px
CX, CY = (W - 1) / 2, (H - 1) / 2
LABELS = {BACKGROUND: 0, GREEN: 1, WHITE: 2, RED: 3, BLUE: 4, YELLOW: 5}


def labels_of(image: np.ndarray) -> np.ndarray:
    """Each pixel's scene colour as a label; -1 for a colour the scene does not have."""
    out = np.full(image.shape[:2], -1)
    for colour, label in LABELS.items():
        out[(image == colour).all(axis=2)] = label
    return out


def ray_cast(config: WorldConfig, pose, ball_xy, border: int = 0) -> np.ndarray:
    """Labels of the scene by casting one ray through every pixel centre (the oracle).

    ``border`` extends the image by that many pixels on every side.
    """
    cam, field, r = config.camera, config.field, config.ball.radius
    x, y, heading = pose
    tilt = math.radians(cam.tilt_deg)
    forward = np.array([math.cos(heading), math.sin(heading), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(forward, up)  # facing +x, the right hand points to -y
    axis = math.cos(tilt) * forward - math.sin(tilt) * up
    down = np.cross(axis, right)
    origin = np.array([x, y, cam.height]) + cam.forward * forward
    f = cam.focal_px
    columns = np.arange(-border, cam.width_px + border) - (cam.width_px - 1) / 2
    rows = np.arange(-border, cam.height_px + border) - (cam.height_px - 1) / 2
    u, v = np.meshgrid(columns, rows)
    d = u[..., None] * right + v[..., None] * down + f * axis  # (H, W, 3) ray directions
    dx, dy, dz = d[..., 0], d[..., 1], d[..., 2]
    labels = np.full(u.shape, LABELS[WHITE])
    with np.errstate(divide="ignore", invalid="ignore"):
        # floor (z = 0) and open top (z = wall_height): each is hit if inside the field
        for height, colour, going in (
            (0.0, GREEN, dz < 0),
            (field.wall_height, BACKGROUND, dz > 0),
        ):
            t = (height - origin[2]) / dz
            px, py = origin[0] + t * dx, origin[1] + t * dy
            hit = going & (px >= 0) & (px <= field.length) & (py >= 0) & (py <= field.width)
            labels[hit] = LABELS[colour]
        if field.goals:  # the first wall a ray meets; a goal if it is a short wall's panel
            tx = np.where(dx < 0, -origin[0] / dx, (field.length - origin[0]) / dx)
            ty = np.where(dy < 0, -origin[1] / dy, (field.width - origin[1]) / dy)
            pz = origin[2] + tx * dz
            py = origin[1] + tx * dy
            y0, y1 = (field.width - field.goal_width) / 2, (field.width + field.goal_width) / 2
            panel = (tx < ty) & (pz >= 0) & (pz <= field.goal_height) & (py >= y0) & (py <= y1)
            labels[panel & (dx < 0)] = LABELS[BLUE]
            labels[panel & (dx > 0)] = LABELS[YELLOW]
    # the ball: |origin + t d - c| = r has a root t > 0
    oc = origin - np.array([ball_xy[0], ball_xy[1], r])
    a = (d * d).sum(-1)
    b = 2 * (d @ oc)
    c = oc @ oc - r * r
    disc = b * b - 4 * a * c
    far_root = (-b + np.sqrt(np.maximum(disc, 0))) / (2 * a)
    labels[(disc >= 0) & (far_root > 0)] = LABELS[RED]
    return labels


def near_an_edge(labels: np.ndarray) -> np.ndarray:
    """Pixels whose 3 x 3 neighbourhood holds more than one label (one-pixel border dropped)."""
    inner = labels[1:-1, 1:-1]
    same = np.ones(inner.shape, bool)
    for di in (0, 1, 2):
        for dj in (0, 1, 2):
            same &= labels[di : di + inner.shape[0], dj : dj + inner.shape[1]] == inner
    return ~same


def assert_matches_ray_cast(config: WorldConfig, pose, ball_xy) -> None:
    rendered = labels_of(PinholeCamera(config).render(pose, ball_xy))
    extended = ray_cast(config, pose, ball_xy, border=1)
    expected, edges = extended[1:-1, 1:-1], near_an_edge(extended)
    wrong = rendered != expected
    assert not (wrong & ~edges).any(), (
        f"pose {pose}, ball {ball_xy}: {int((wrong & ~edges).sum())} pixels "
        "away from any edge disagree with the ray caster"
    )
    assert wrong.mean() < 0.03


# ------------------------------------------------------------------ the interface


def test_render_returns_a_bgr_uint8_image_of_the_configured_size():
    image = CAMERA.render((1.0, 1.2, 0.0), (2.0, 1.2))
    assert image.shape == (120, 160, 3)
    assert image.dtype == np.uint8
    small = PinholeCamera(CFG.replace(camera=_camera(width_px=64, height_px=48)))
    assert small.render((1.0, 1.2, 0.0), (2.0, 1.2)).shape == (48, 64, 3)


def test_every_pixel_has_a_scene_colour():
    image = CAMERA.render((1.0, 1.0, 0.7), (2.0, 1.5))
    assert (labels_of(image) >= 0).all()


def test_same_pose_gives_the_identical_image_even_from_a_new_camera():
    pose, ball = (1.234, 0.987, 2.1), (0.6, 0.5)
    first = CAMERA.render(pose, ball)
    CAMERA.render((2.0, 2.0, -1.0), (1.0, 1.0))  # no state carries over
    assert np.array_equal(first, CAMERA.render(pose, ball))
    assert np.array_equal(first, PinholeCamera(CFG).render(pose, ball))


# ------------------------------------------------------------------ the pinhole model


def test_project_matches_a_hand_computed_pinhole_without_tilt():
    camera = PinholeCamera(CFG.replace(camera=_camera(tilt_deg=0.0)))
    pose = (1.0, 1.0, 0.0)  # camera at (1.15, 1.0, 0.2), looking along +x
    points = [
        (2.15, 1.0, 0.2),  # 1 m straight ahead: the principal point
        (2.15, 0.5, 0.2),  # 0.5 m to the right (facing +x, right is -y): u = 79.5 + 80 * 0.5
        (2.15, 1.0, 0.0),  # 0.2 m below: v = 59.5 + 80 * 0.2
        (3.15, 1.5, 0.7),  # 2 m ahead, 0.5 m left, 0.5 m up: u = v = 59.5 - 80 * 0.25
    ]
    expected = [(79.5, 59.5), (119.5, 59.5), (79.5, 75.5), (59.5, 39.5)]
    np.testing.assert_allclose(camera.project(pose, points), expected, atol=1e-9)


def test_project_with_tilt_puts_the_ray_at_the_tilt_angle_on_the_principal_point():
    tilt = math.radians(CFG.camera.tilt_deg)
    pose = (1.0, 1.0, 0.0)
    ahead = (1.15 + 1.0, 1.0, 0.2 - math.tan(tilt))  # 1 m ahead, depressed by the tilt
    np.testing.assert_allclose(CAMERA.project(pose, ahead), (CX, CY), atol=1e-9)
    delta = math.radians(5)  # 5 deg further down: v = c_y + f tan(5 deg)
    lower = (2.15, 1.0, 0.2 - math.tan(tilt + delta))
    np.testing.assert_allclose(
        CAMERA.project(pose, lower), (CX, CY + F * math.tan(delta)), atol=1e-9
    )


def test_project_turns_with_the_heading():
    pose = (1.0, 1.0, math.pi / 2)  # facing +y: the camera is at (1, 1.15), right is +x
    camera = PinholeCamera(CFG.replace(camera=_camera(tilt_deg=0.0)))
    np.testing.assert_allclose(
        camera.project(pose, [(1.0, 2.15, 0.2), (1.5, 2.15, 0.2)]),
        [(79.5, 59.5), (119.5, 59.5)],
        atol=1e-9,
    )


def test_project_gives_nan_behind_the_camera():
    uv = CAMERA.project((1.0, 1.0, 0.0), [(0.5, 1.0, 0.2), (2.0, 1.0, 0.2)])
    assert np.isnan(uv[0]).all() and np.isfinite(uv[1]).all()


@pytest.mark.parametrize("tilt_deg", [-10.0, 0.0, 15.0, 30.0])
def test_horizon_lies_where_the_tilt_puts_it(tilt_deg):
    # a 100 m field: its far walls, 50 m away, shrink to within 0.3 px of the horizon
    config = WorldConfig(
        field=FieldConfig(length=100.0, width=100.0, goals=False),
        camera=_camera(tilt_deg=tilt_deg),
    )
    image = PinholeCamera(config).render((50.0, 50.0, 0.3), (10.0, 10.0))
    column = labels_of(image)[:, W // 2]
    first_green = np.flatnonzero(column == LABELS[GREEN])[0]
    horizon = CY - F * math.tan(math.radians(tilt_deg))
    assert horizon - 1 <= first_green <= horizon + 1.5
    assert (column[first_green:] == LABELS[GREEN]).all()
    assert (column[: int(horizon) - 1] == LABELS[BACKGROUND]).all()


def test_facing_a_wall_from_close_by_sees_mostly_white():
    # camera 5 cm from the wall at x = length, away from the goal
    pose = (CFG.field.length - 0.2, 0.5, 0.0)
    labels = labels_of(CAMERA.render(pose, (1.0, 1.0)))
    assert (labels == LABELS[WHITE]).mean() > 0.95


def test_facing_the_field_from_a_corner_shows_ground_walls_and_the_open_top():
    labels = labels_of(CAMERA.render((0.3, 0.3, math.pi / 4), (2.7, 2.1)))
    # ground at the bottom, background at the top, walls in between
    assert (labels[-1] == LABELS[GREEN]).all()
    assert (labels[0] == LABELS[BACKGROUND]).all()
    assert (labels[:, W // 2] == LABELS[WHITE]).any()


def test_camera_cannot_see_through_the_wall_it_touches():
    # a centre 0.1 m from the wall would put the camera 5 cm behind it: it is clamped
    # 1 mm inside, exactly as for a robot 0.151 m from the wall
    past = CAMERA.render((CFG.field.length - 0.10, 0.5, 0.0), (1.0, 1.0))
    at = CAMERA.render((CFG.field.length - 0.151, 0.5, 0.0), (1.0, 1.0))
    assert np.array_equal(past, at)


# ------------------------------------------------------------------ against the ray caster


RANDOM = np.random.default_rng(20240613)
RANDOM_SCENES = [
    (
        (RANDOM.uniform(0.2, 2.8), RANDOM.uniform(0.2, 2.2), RANDOM.uniform(-math.pi, math.pi)),
        (RANDOM.uniform(0.15, 2.85), RANDOM.uniform(0.15, 2.25)),
    )
    for _ in range(25)
]


@pytest.mark.parametrize(("pose", "ball_xy"), RANDOM_SCENES)
def test_render_agrees_with_a_ray_caster_at_random_poses(pose, ball_xy):
    assert_matches_ray_cast(CFG, pose, ball_xy)


@pytest.mark.parametrize(
    ("pose", "ball_xy"),
    [
        ((1.0, 1.2, 0.0), (1.26, 1.2)),  # ball touching the front: a huge blob
        ((1.0, 1.2, 0.0), (1.17, 1.43)),  # ball at the front-left corner, half out of view
        ((1.0, 1.2, 0.0), (1.05, 0.95)),  # beside the camera: its outline is no ellipse
        ((2.7, 1.2, 0.0), (2.85, 1.5)),  # by the yellow goal, close up
        ((0.3, 1.0, math.pi), (0.12, 1.1)),  # camera 4 cm from the blue goal
        ((1.5, 1.2, 0.0), (2.9, 0.1)),  # the far corner
    ],
)
def test_render_agrees_with_a_ray_caster_in_hard_cases(pose, ball_xy):
    assert_matches_ray_cast(CFG, pose, ball_xy)


OTHER_CAMERAS = [
    PINHOLE_CAMERA,  # the pinhole of the first version
    _camera(tilt_deg=40.0, hfov_deg=120.0),
    _camera(width_px=64, height_px=64, hfov_deg=60.0, height=0.35, tilt_deg=-5.0, forward=0.0),
]


@pytest.mark.parametrize("camera", OTHER_CAMERAS)
def test_render_agrees_with_a_ray_caster_for_other_cameras(camera):
    config = CFG.replace(camera=camera)
    for pose, ball_xy in RANDOM_SCENES[:8]:
        assert_matches_ray_cast(config, pose, ball_xy)


def test_goals_can_be_left_out():
    config = CFG.replace(field=dataclasses.replace(CFG.field, goals=False))
    labels = labels_of(PinholeCamera(config).render((1.5, 1.2, 0.0), (0.5, 0.5)))
    assert not np.isin(labels, [LABELS[BLUE], LABELS[YELLOW]]).any()
    assert (labels_of(CAMERA.render((1.5, 1.2, 0.0), (0.5, 0.5))) == LABELS[YELLOW]).any()


# ------------------------------------------------------------------ the ball


def test_ball_straight_ahead_is_centred_and_shrinks_with_distance():
    pose = (0.3, 1.2, 0.0)  # camera at x = 0.45
    areas = []
    for gap in (0.15, 0.3, 0.5, 0.8, 1.1, 1.5, 1.9, 2.3):
        features = blob_features(CAMERA.render(pose, (0.45 + gap, 1.2)))
        assert abs(features[0] - CX) <= 0.5  # red x
        areas.append(features[2])
    assert all(near > far > 0 for near, far in zip(areas, areas[1:], strict=False))


def test_ball_image_is_the_cone_s_ellipse():
    # For a sphere of radius r at camera-frame centre (cx, cy, cz), with A = cz^2 - r^2,
    # completing the square in the cone of grazing rays gives an ellipse with semi-axes
    # f r sqrt(cx^2 + cy^2 + A) / A (towards the principal point) and f r / sqrt(A),
    # centred f cz / A * (cx, cy) from the principal point. Worked out here independently.
    pose, ball = (1.0, 1.0, 0.0), (2.0, 1.35)
    r = CFG.ball.radius
    forward, left = 1.0 + 0.15, 1.0  # the camera's position
    ahead, aside, below = ball[0] - forward, ball[1] - left, CFG.camera.height - r
    tilt = math.radians(CFG.camera.tilt_deg)
    cx_ = -aside  # to the right
    cy_ = -math.sin(tilt) * ahead + math.cos(tilt) * below  # down
    cz = math.cos(tilt) * ahead + math.sin(tilt) * below  # along the axis
    a_ = cz**2 - r**2
    semi_major = F * r * math.sqrt(cx_**2 + cy_**2 + a_) / a_
    semi_minor = F * r / math.sqrt(a_)
    centre = np.array([CX, CY]) + F * cz / a_ * np.array([cx_, cy_])
    ellipse = CAMERA.ball_ellipse(
        CAMERA.frame(pose)[1] @ (np.array([*ball, r]) - CAMERA.frame(pose)[0])
    )
    np.testing.assert_allclose(ellipse[:4], [*centre, semi_major, semi_minor], rtol=1e-12)
    features = blob_features(CAMERA.render(pose, ball))
    # OpenCV paints every pixel its outline touches: regions grow by about half a pixel
    area = features[2]
    assert math.pi * semi_major * semi_minor <= area
    assert area <= math.pi * (semi_major + 0.75) * (semi_minor + 0.75)
    np.testing.assert_allclose(features[:2], centre, atol=0.5)


def test_ball_behind_or_beside_the_robot_is_not_drawn():
    for ball in ((0.3, 1.2), (1.0, 0.5), (1.0, 1.9)):  # behind, right, left of (1, 1.2)
        assert blob_features(CAMERA.render((1.0, 1.2, 0.0), ball))[2] == 0


def test_camera_inside_the_ball_sees_only_red():
    camera_xy = (1.15, 1.2)  # the camera's own position: 9 cm from the ball's centre
    image = CAMERA.render((1.0, 1.2, 0.0), camera_xy)
    assert (labels_of(image) == LABELS[RED]).all()


# ------------------------------------------------------------------ helpers and errors


def test_ground_footprint_is_the_floor_in_view():
    pose = (1.0, 1.2, 0.4)
    footprint = CAMERA.ground_footprint(pose)
    assert len(footprint) >= 3
    assert (footprint >= -1e-9).all()
    assert (footprint <= (CFG.field.length + 1e-9, CFG.field.width + 1e-9)).all()
    uv = CAMERA.project(pose, np.column_stack((footprint, np.zeros(len(footprint)))))
    assert (uv >= -0.5 - 1e-6).all() and (uv <= (W - 0.5 + 1e-6, H - 0.5 + 1e-6)).all()
    assert len(CAMERA.ground_footprint((CFG.field.length - 0.2, 0.5, 0.0))) == 0


def test_clip_polygon_cuts_a_square_in_half():
    square = [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)]
    half = clip_polygon(square, [(1.0, 0.0, 0.0)])  # keep x >= 0
    assert sorted(half) == sorted(
        [(0.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
    )
    assert clip_polygon(square, [(0.0, 0.0, 1.0)]) == square  # all on the plane: kept
    beyond = [(x + 3.0, y, z) for x, y, z in square]  # x in [2, 4]
    assert clip_polygon(beyond, [(-1.0, 0.0, 0.0)]) == []  # keep x <= 0: nothing left


# a bad pose or ball, and the argument the error must name (tests/test_pinhole_kernel.py too)
BAD_POSES_AND_BALLS = [
    ((1.0, 1.0), (2.0, 1.0), "pose"),
    ((1.0, float("nan"), 0.0), (2.0, 1.0), "pose"),
    ("abc", (2.0, 1.0), "pose"),
    ((1.0, 1.0, 0.0), (2.0,), "ball_xy"),
    ((1.0, 1.0, 0.0), (2.0, float("inf")), "ball_xy"),
]


@pytest.mark.parametrize(("pose", "ball_xy", "name"), BAD_POSES_AND_BALLS)
def test_bad_pose_or_ball_names_the_argument(pose, ball_xy, name):
    with pytest.raises(ValueError, match=name):
        CAMERA.render(pose, ball_xy)


def test_bad_config_is_refused():
    with pytest.raises(TypeError, match="config"):
        PinholeCamera(CFG.camera)
    with pytest.raises(ValueError, match="camera.height"):
        PinholeCamera(CFG.replace(camera=_camera(height=0.5)))  # above the 0.4 m walls
    with pytest.raises(ValueError, match="points"):
        CAMERA.project((1.0, 1.0, 0.0), [(1.0, 2.0)])


# ------------------------------------------------------------------ top-down view


def test_topdown_draws_field_ball_robot_and_path_in_rgb():
    scale = 100
    pose, ball = (1.0, 0.8, 0.0), (2.2, 1.6)
    path = [(0.3, 0.3), (0.6, 0.5), (1.0, 0.8)]
    image = render_topdown(CFG, pose, ball, path, scale_px_per_m=scale)
    margin = 0.1
    assert image.shape == (round((2.4 + 2 * margin) * scale), round((3.0 + 2 * margin) * scale), 3)
    assert image.dtype == np.uint8

    def pixel(x, y):
        return tuple(
            image[image.shape[0] - 1 - round((y + margin) * scale), round((x + margin) * scale)]
        )

    assert pixel(*ball) == (255, 0, 0)  # RGB red
    assert pixel(0.5, 2.0) == GREEN[::-1]  # ground, BGR -> RGB
    assert pixel(0.9, 0.8) == (60, 60, 60)  # the robot: x from 0.85 to 1.15
    on_path = np.array(pixel(0.45, 0.4), int)  # on the segment (0.3, 0.3) -> (0.6, 0.5)
    assert np.abs(on_path - (200, 0, 200)).max() <= 40  # magenta, give or take antialiasing


def test_topdown_rejects_bad_input():
    with pytest.raises(ValueError, match="trajectory"):
        render_topdown(CFG, (1.0, 1.0, 0.0), (2.0, 1.0), [(1.0, 2.0, 3.0)])
    with pytest.raises(ValueError, match="scale_px_per_m"):
        render_topdown(CFG, (1.0, 1.0, 0.0), (2.0, 1.0), scale_px_per_m=0)
    with pytest.raises(ValueError, match="pose"):
        render_topdown(CFG, (1.0, 1.0), (2.0, 1.0))
