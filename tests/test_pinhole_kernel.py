"""The pinhole's compiled kernel (berkeley/cameras/_pinhole_kernel.c) against its Python
reference, bit for bit.

Independent fact used: the Python reference itself (``PinholeCamera._reference_polygons``
and NumPy's sums in ``label_features``), which tests/test_golden_scenes.py and
tests/test_camera.py tie to the golden frames and to a ray caster. Here the kernel must
give the same polygons (every fixed-point vertex, every span, the background) and the
same features to the last bit, on random scenes (Hypothesis) and on the hard cases: the
ball cut by the image's border, beside, behind and around the camera, robots pressed
against the walls and in the corners, headings along the axes, for several cameras.
The kernel's tests fail where a C compiler could have built it and skip only where none
is (as ChiMerge's compiled loop, tests/test_chimerge.py).
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from kernels import assert_declared, require_kernel
from test_camera import BAD_POSES_AND_BALLS

from berkeley import features
from berkeley.cameras import PinholeCamera, pinhole
from berkeley.config import (
    BALL,
    PINHOLE_CAMERA,
    SKY,
    WALL,
    BallConfig,
    FieldConfig,
    PinholeConfig,
    WorldConfig,
)
from berkeley.features import label_features

CONFIGS = {
    "default": WorldConfig(),
    "PINHOLE_CAMERA": WorldConfig(camera=PINHOLE_CAMERA),
    "120 deg, 10 deg down": WorldConfig(
        camera=PinholeConfig(width_px=80, height_px=60, hfov_deg=120, height=0.2, tilt_deg=10)
    ),
    "no goals, small field, steep": WorldConfig(
        field=FieldConfig(length=3.0, width=2.4, wall_height=0.4, goals=False),
        ball=BallConfig(wall_margin=0.6, robot_clearance=0.5),
        camera=PinholeConfig(width_px=40, height_px=30, hfov_deg=60, height=0.3, tilt_deg=45),
    ),
}
CAMERAS = {name: PinholeCamera(config) for name, config in CONFIGS.items()}


def require_the_kernel() -> None:
    """Skip only where the kernel cannot be built; where it can, a missing one fails."""
    require_kernel(pinhole.kernel, "the pinhole kernel")
    require_kernel(features.kernel, "the features kernel (label sums)")


def test_the_kernel_is_declared_an_optional_extension_without_fused_products() -> None:
    assert_declared("berkeley.cameras._pinhole_kernel", "berkeley/cameras/_pinhole_kernel.c")
    # the label sums' kernel (integer sums, one division each) needs no such flag
    assert_declared("berkeley._features_kernel", "berkeley/_features_kernel.c", fused_ok=True)


def use_path(monkeypatch: pytest.MonkeyPatch, path: str) -> None:
    """Draw and sum through the compiled kernel ("compiled") or the Python ("python")."""
    if path == "compiled":
        require_the_kernel()
    else:
        monkeypatch.setattr(pinhole, "kernel", None)
        monkeypatch.setattr(features, "kernel", None)


both_paths = pytest.mark.parametrize("path", ["python", "compiled"])


def assert_same_polygons(camera: PinholeCamera, pose: tuple, ball: tuple) -> tuple:
    """The kernel's polygons are the reference's, bit for bit; returns them."""
    background, vertices, spans = camera._reference_polygons(*pose, *ball)
    got_background, got_vertices, got_spans = camera._polygons(*pose, *ball)
    assert (got_background, got_spans) == (background, spans), (pose, ball)
    for start, stop, _ in spans:
        assert np.array_equal(got_vertices[start:stop], vertices[start:stop]), (pose, ball)
    return background, vertices, spans


def random_scenes(config: WorldConfig, n: int, seed: int) -> list[tuple[tuple, tuple]]:
    """Poses anywhere (a little into the walls too), balls far, near, around the camera."""
    rng = np.random.default_rng(seed)
    field, r = config.field, config.ball.radius
    out = []
    for i in range(n):
        x = rng.uniform(-0.01, field.length + 0.01)
        y = rng.uniform(-0.01, field.width + 0.01)
        theta = rng.uniform(-4.0, 4.0)
        if i % 3 == 0:  # close to the camera: cut by the border, beside, behind, around it
            cam = config.camera
            cx, cy = x + cam.forward * math.cos(theta), y + cam.forward * math.sin(theta)
            distance, bearing = rng.uniform(0.0, 0.4), rng.uniform(-np.pi, np.pi)
            ball = (cx + distance * math.cos(bearing), cy + distance * math.sin(bearing))
        else:
            ball = (rng.uniform(r, field.length - r), rng.uniform(r, field.width - r))
        out.append(((float(x), float(y), float(theta)), (float(ball[0]), float(ball[1]))))
    return out


# ------------------------------------------------------------------ the polygons


@pytest.mark.parametrize("name", list(CONFIGS))
def test_the_kernels_polygons_are_the_references_on_many_scenes(name: str) -> None:
    require_the_kernel()
    camera, config = CAMERAS[name], CONFIGS[name]
    kinds = {"inside": 0, "ellipse": 0, "clipped ball": 0, "no ball": 0}
    for pose, ball in random_scenes(config, 1500, seed=len(name)):
        background, _, spans = assert_same_polygons(camera, pose, ball)
        balls = [stop - start for start, stop, code in spans if code == BALL]
        if background == BALL:
            kinds["inside"] += 1
        elif not balls:
            kinds["no ball"] += 1
        else:
            kinds["ellipse" if balls == [32] else "clipped ball"] += 1
    # every way of drawing the ball was taken (the camera inside it: tested below); the
    # steep camera sees the whole ball only in a few scenes
    assert min(kinds["ellipse"], kinds["clipped ball"], kinds["no ball"]) >= 5, kinds


@settings(max_examples=300, deadline=None)
@given(
    name=st.sampled_from(list(CONFIGS)),
    x=st.floats(-0.02, 1.02),
    y=st.floats(-0.02, 1.02),
    theta=st.floats(-10.0, 10.0),
    bx=st.floats(-0.1, 1.1),
    by=st.floats(-0.1, 1.1),
)
def test_the_kernels_polygons_are_the_references_for_any_pose(name, x, y, theta, bx, by):
    require_the_kernel()
    field = CONFIGS[name].field
    pose = (x * field.length, y * field.width, theta)
    assert_same_polygons(CAMERAS[name], pose, (bx * field.length, by * field.width))


@pytest.mark.parametrize("name", list(CONFIGS))
@pytest.mark.parametrize("theta", [0.0, math.pi / 2, math.pi, -math.pi / 2, -math.pi, 2 * math.pi])
def test_headings_along_the_axes_and_robots_in_the_corners(name: str, theta: float) -> None:
    require_the_kernel()
    camera, config = CAMERAS[name], CONFIGS[name]
    length, width = config.field.length, config.field.width
    places = [(0.0, 0.0), (length, width), (0.0, width), (length, 0.0), (-0.005, width / 2)]
    places += [(length / 2, width / 2), (0.2, 0.2)]
    for x, y in places:
        for ball in ((length / 2, width / 2), (x + 0.3, y), (x, y + 0.3), (x - 0.3, y)):
            assert_same_polygons(camera, (x, y, theta), ball)


@pytest.mark.parametrize("name", list(CONFIGS))
def test_the_ball_around_beside_behind_and_cut_by_the_border(name: str) -> None:
    require_the_kernel()
    camera, config = CAMERAS[name], CONFIGS[name]
    pose = (1.0, 1.0, 0.7)
    (ox, oy, _), _ = camera._pose_frame(*pose)
    heading = np.array([math.cos(0.7), math.sin(0.7)])
    side = np.array([-heading[1], heading[0]])
    seen_inside = False
    for ahead in np.linspace(-0.3, 0.6, 19):  # behind, beside, at and ahead of the camera
        for across in np.linspace(-0.4, 0.4, 17):
            ball = tuple((np.array([ox, oy]) + ahead * heading + across * side).tolist())
            background, _, spans = assert_same_polygons(camera, pose, ball)
            seen_inside |= background == BALL
            if background == BALL:  # the camera inside the ball: only red
                assert spans == ()
    # the camera inside the ball where it is lower than the ball's top (0.22 m)
    assert seen_inside == (config.camera.height < 2 * config.ball.radius)


@both_paths
def test_the_frames_are_the_same_either_way(monkeypatch, path: str) -> None:
    # the label image and the picture from the chosen path equal the reference's fills
    use_path(monkeypatch, path)
    camera = CAMERAS["default"]
    for pose, ball in random_scenes(CONFIGS["default"], 300, seed=5):
        background, vertices, spans = camera._reference_polygons(*pose, *ball)
        expected = np.full((camera.height_px, camera.width_px), background, np.uint8)
        for start, stop, code in spans:
            cv2_fill(expected, vertices[start:stop], code)
        assert np.array_equal(camera.labels(pose, ball), expected), (pose, ball)
        assert camera.features(pose, ball).tobytes() == label_features(expected).tobytes()


def cv2_fill(image: np.ndarray, vertices: np.ndarray, code: int) -> None:
    cv2.fillConvexPoly(image, vertices, code, cv2.LINE_8, 8)


def test_a_camera_inside_the_ball_draws_only_the_ball() -> None:
    require_the_kernel()
    camera = CAMERAS["default"]  # 0.17 m high, below the ball's top
    pose = (1.0, 1.0, 0.3)
    (ox, oy, _), _ = camera._pose_frame(*pose)
    background, _, spans = assert_same_polygons(camera, pose, (ox, oy))
    assert (background, spans) == (BALL, ())
    assert (camera.labels(pose, (ox, oy)) == BALL).all()
    background, _, spans = assert_same_polygons(camera, pose, (ox + 1.0, oy))
    assert background == WALL and spans


# ------------------------------------------------------------------ the features


@settings(max_examples=200, deadline=None)
@given(
    height=st.integers(1, 30),
    width=st.integers(1, 40),
    values=st.integers(0, 7),
    seed=st.integers(0, 2**32 - 1),
    step=st.sampled_from([1, 2]),
)
def test_label_features_are_the_same_compiled_or_not(height, width, values, seed, step):
    require_the_kernel()
    rng = np.random.default_rng(seed)
    labels = rng.integers(0, values + 1, size=(height * step, width * step), dtype=np.uint8)
    labels = labels[::step, ::step]  # non-contiguous as well
    compiled = label_features(labels)
    saved = features.kernel
    try:
        features.kernel = None
        python = label_features(labels)
    finally:
        features.kernel = saved
    assert compiled.tobytes() == python.tobytes()


def test_label_features_hand_computed() -> None:
    require_the_kernel()
    labels = np.full((4, 5), SKY, np.uint8)  # the open top: no colour
    labels[1, 2] = labels[3, 4] = BALL  # red at (2, 1) and (4, 3): mean (3, 2), area 2
    labels[0, :] = WALL  # white: the top row, x 0..4, mean (2, 0), area 5
    expected = [3.0, 2.0, 2.0, 2.0, 1.5, 0.0, 2.0, 0.0, 5.0]  # no green: the centre, 0
    assert label_features(labels).tolist() == expected
    assert label_features(np.asfortranarray(labels)).tolist() == expected


# ------------------------------------------------------------------ bad input


@both_paths
@pytest.mark.parametrize(
    ("pose", "ball_xy", "name"),
    [
        *BAD_POSES_AND_BALLS,
        ((1.0, 1.0), (2.0,), "ball_xy"),  # both bad: the ball is checked first
    ],
)
def test_bad_input_is_refused_the_same_way_on_both_paths(monkeypatch, path, pose, ball_xy, name):
    use_path(monkeypatch, path)
    with pytest.raises(ValueError, match=f"^{name} must be 2|^{name} must be 3"):
        CAMERAS["default"].labels(pose, ball_xy)


@both_paths
def test_bad_labels_are_refused_the_same_way_on_both_paths(monkeypatch, path) -> None:
    use_path(monkeypatch, path)
    for bad in (np.zeros((3, 4), np.int32), np.zeros((3, 4, 1), np.uint8), [[1, 2]]):
        with pytest.raises(ValueError, match="^labels must be a uint8 array"):
            label_features(bad)
    with pytest.raises(ValueError, match="^labels must not be empty"):
        label_features(np.zeros((0, 4), np.uint8))


def test_the_kernel_refuses_wrong_buffers() -> None:
    require_the_kernel()
    camera, kernel = CAMERAS["default"], pinhole.kernel
    args = (1.0, 1.0, 0.3, 2.0, 1.2)
    with pytest.raises(ValueError, match="params"):
        kernel.polygons(camera._kernel_params[:-8], np.empty((1024, 2), np.int32), *args)
    with pytest.raises(ValueError, match="int32"):
        kernel.polygons(camera._kernel_params, np.empty((1024, 2)), *args)
    with pytest.raises(ValueError, match="room"):  # a frame needs more than 3 vertices
        kernel.polygons(camera._kernel_params, np.empty((3, 2), np.int32), *args)
    with pytest.raises(ValueError, match="out"):
        features.kernel.label_moments(
            np.zeros((2, 2), np.uint8), features._CODE_BYTES, np.empty(8, np.int64)
        )
