"""The panorama's compiled features (berkeley/cameras/_panorama_kernel.c) against its Python path.

Independent fact used: the Python path itself (``PanoramicCamera._features_python``,
which tests/test_golden_scenes.py holds to the golden frames bit for bit, and
tests/test_panorama.py to a per-pixel ray caster). The kernel must give the same nine
float64s, bit for bit, on random scenes (Hypothesis, and 2,000 seeded scenes per world)
of the panorama worlds of tests/golden.py and a field without goals, and
on each case the Python path treats apart: the seam (the ball's box wraps round), a
sector whose ball lies behind or on both sides, a heading along an axis, a camera within
the ball's vertical cylinder, rows past the vertical (where the rows' tangents do not
ascend and numpy's search remembers its previous key), robots pressed into corners.
The kernel's tests fail where a C compiler could have built it and skip only where none
is (the pattern of tests/test_chimerge.py).
"""

from __future__ import annotations

import bisect
import copy
import dataclasses
import math
import pickle

import numpy as np
import pytest
from golden import WORLDS, scenes
from hypothesis import given, settings
from hypothesis import strategies as st
from kernels import assert_declared, require_kernel

from berkeley.cameras import PanoramicCamera, panoramic
from berkeley.config import BALL, PanoramaConfig

PANORAMAS = {name: c for name, c in WORLDS.items() if isinstance(c.camera, PanoramaConfig)}
DEFAULT = PANORAMAS["default panorama"]
PANORAMAS["no goals"] = DEFAULT.replace(field=dataclasses.replace(DEFAULT.field, goals=False))
PANORAMAS["sector 300"] = DEFAULT.replace(camera=PanoramaConfig(hfov_deg=300.0, width_px=50))
PANORAMAS["sector 30, 17 x 9"] = DEFAULT.replace(
    camera=PanoramaConfig(hfov_deg=30.0, width_px=17, height_px=9)
)
CAMERAS = {name: PanoramicCamera(config) for name, config in PANORAMAS.items()}


def require_the_kernel() -> None:
    """Skip only where the kernel cannot be built; where it can, a missing one fails."""
    require_kernel(panoramic.kernel, "the panorama kernel")


def assert_same(camera: PanoramicCamera, pose, ball) -> np.ndarray:
    """The kernel's features (what ``features`` returns) are the Python path's, bit for bit."""
    compiled = camera.features(pose, ball)
    python = camera._features_python(pose, ball)
    assert compiled.dtype == python.dtype == np.float64 and compiled.shape == (9,)
    assert compiled.tobytes() == python.tobytes(), (pose, ball, compiled, python)
    return compiled


@pytest.fixture
def kernel() -> None:
    require_the_kernel()


def test_the_kernel_is_declared_an_optional_extension_without_fused_products() -> None:
    assert_declared("berkeley.cameras._panorama_kernel", "berkeley/cameras/_panorama_kernel.c")


def test_features_take_the_kernel_where_it_is_built(kernel, monkeypatch) -> None:
    camera = PanoramicCamera(DEFAULT)

    def no_python(*args):
        raise AssertionError("features took the Python path")

    monkeypatch.setattr(camera, "_features_python", no_python)
    features = camera.features((1.0, 1.2, 0.3), (2.0, 1.0))
    assert features[2] > 0  # the ball is in view: the kernel found its pixels


def test_without_the_kernel_features_take_the_python_path(monkeypatch) -> None:
    camera = PanoramicCamera(DEFAULT)
    monkeypatch.setattr(panoramic, "kernel", None)
    calls = []
    python = camera._moments_python
    monkeypatch.setattr(camera, "_moments_python", lambda *a: calls.append(a) or python(*a))
    camera.features((1.0, 1.2, 0.3), (2.0, 1.0))
    assert len(calls) == 1


@pytest.mark.parametrize("name", list(PANORAMAS))
def test_the_kernel_is_the_python_path_on_random_scenes(kernel, name: str) -> None:
    camera = CAMERAS[name]
    seen = 0
    for pose, ball in scenes(PANORAMAS[name], 2000, seed=11 + len(name)):
        seen += assert_same(camera, pose, ball)[2] > 0
    assert seen > 100  # the ball is in view in many of them


@st.composite
def any_scene(draw) -> tuple[str, tuple, tuple]:
    """A world, a pose anywhere (past the walls too: the camera is kept inside) with any
    heading or one along an axis, and a ball anywhere, often close to the camera."""
    name = draw(st.sampled_from(sorted(PANORAMAS)))
    field = PANORAMAS[name].field
    x = draw(st.floats(-0.1, field.length + 0.1))
    y = draw(st.floats(-0.1, field.width + 0.1))
    axis = -CAMERAS[name].azimuth[draw(st.integers(0, CAMERAS[name].width_px - 1))]
    theta = draw(st.one_of(st.floats(-10.0, 10.0), st.just(float(axis))))
    if draw(st.booleans()):
        bearing, distance = draw(st.floats(-math.pi, math.pi)), draw(st.floats(0.0, 0.6))
        ball = (x + distance * math.cos(bearing), y + distance * math.sin(bearing))
    else:
        ball = (draw(st.floats(0.0, field.length)), draw(st.floats(0.0, field.width)))
    return name, (x, y, theta), ball


@settings(max_examples=400, deadline=None)
@given(scene=any_scene())
def test_the_kernel_is_the_python_path_on_any_scene(scene) -> None:
    require_the_kernel()
    name, pose, ball = scene
    assert_same(CAMERAS[name], pose, ball)


def _ball_columns(camera: PanoramicCamera, pose, ball) -> set[int]:
    return set(np.nonzero((camera.labels(pose, ball) == BALL).any(axis=0))[0].tolist())


@pytest.mark.parametrize("distance", [0.12, 0.2, 0.35, 0.7, 1.5])
def test_a_ball_on_the_seam_wraps_round(kernel, distance: float) -> None:
    # the full circle's first and last columns look straight back: a ball there has
    # its box wrap round from the last column to the first
    camera = CAMERAS["default panorama"]
    forward = DEFAULT.camera.forward
    for theta in np.linspace(-math.pi, math.pi, 9):
        pose = (2.0, 1.5, float(theta))
        behind = (2.0 + (forward - distance) * math.cos(theta),
                  1.5 + (forward - distance) * math.sin(theta))  # fmt: skip
        assert_same(camera, pose, behind)
        columns = _ball_columns(camera, pose, behind)
        assert {0, camera.width_px - 1} <= columns  # on both sides of the seam


@pytest.mark.parametrize("name", ["sector 120", "sector 181.5", "sector 300", "sector 30, 17 x 9"])
def test_a_sector_with_the_ball_behind_or_on_both_edges(kernel, name: str) -> None:
    camera, config = CAMERAS[name], PANORAMAS[name]
    hidden = both_edges = 0
    for bearing in np.linspace(-math.pi, math.pi, 73):
        for distance in (0.15, 0.3, 1.0):
            pose = (2.0, 1.5, 0.4)
            ox, oy, _ = camera.origin(pose)
            ball = (
                ox + distance * math.cos(0.4 + bearing),
                oy + distance * math.sin(0.4 + bearing),
            )
            features = assert_same(camera, pose, ball)
            hidden += features[2] == 0
            both_edges += {0, config.camera.width_px - 1} <= _ball_columns(camera, pose, ball)
    assert hidden > 0  # behind the sector the ball is out of view
    if name == "sector 300":  # a near ball in the gap behind is cut by both edges
        assert both_edges > 0


@pytest.mark.parametrize("name", ["default panorama", "sector 181.5", "no goals"])
def test_every_heading_along_an_axis(kernel, name: str) -> None:
    # a column heading along +x has a sine of exactly 0: the Python path divides apart
    camera, config = CAMERAS[name], PANORAMAS[name]
    for k in range(camera.width_px):
        theta = -float(camera.azimuth[k])
        for pose, ball in scenes(config, 8, seed=k):
            assert_same(camera, (pose[0], pose[1], theta), ball)


@pytest.mark.parametrize("name", ["default panorama", "small panorama", "sector 120"])
def test_a_camera_within_the_balls_vertical_cylinder(kernel, name: str) -> None:
    # no box then: every ray is tested
    camera, r = CAMERAS[name], PANORAMAS[name].ball.radius
    for theta in (0.0, 1.0, -2.5):
        pose = (1.5, 1.5, theta)
        ox, oy, _ = camera.origin(pose)
        for dx, dy in ((0.0, 0.0), (0.5 * r, 0.0), (0.0, -0.99 * r), (0.7 * r, 0.7 * r)):
            assert_same(camera, pose, (ox + dx, oy + dy))
    assert assert_same(camera, (1.5, 1.5, 0.0), camera.origin((1.5, 1.5, 0.0))[:2])[2] > 0


def test_rows_past_the_vertical_and_numpys_search(kernel) -> None:
    # the steep panorama's lowest rows look past the vertical: their -tan(elevation) do
    # not ascend, no box is bounded, and numpy's searchsorted (which starts each key's
    # search from the previous key's answer) finds other edges than a fresh bisection
    name = "steep wide panorama"
    camera = CAMERAS[name]
    assert not camera._boxable and (np.diff(camera._neg_tan) < 0).any()
    neg_tan = camera._neg_tan.tolist()
    remembered = 0
    for pose, ball in scenes(PANORAMAS[name], 500, seed=5):
        assert_same(camera, pose, ball)
        keys = camera._drops / camera.wall_distance(pose)
        fresh = [[bisect.bisect_right(neg_tan, key) for key in row] for row in keys.tolist()]
        remembered += not np.array_equal(camera._neg_tan.searchsorted(keys, "right"), fresh)
    assert remembered > 10  # the scenes where the search's memory matters are among them


@pytest.mark.parametrize("name", list(PANORAMAS))
def test_robots_pressed_into_the_corners(kernel, name: str) -> None:
    # the camera is kept 1 mm inside the walls; the ball lies in the corner or far off
    camera, field = CAMERAS[name], PANORAMAS[name].field
    for x in (0.0, field.length):
        for y in (0.0, field.width):
            for theta in np.linspace(-math.pi, math.pi, 8, endpoint=False):
                for ball in ((x, y), (field.length - x, field.width - y), (1.0, 1.0)):
                    assert_same(camera, (x, y, float(theta)), ball)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize(
    ("pose", "ball", "message"),
    [
        ((1.0, 1.2), (2.0, 1.2), "pose must be 3 finite numbers"),
        ((1.0, "a", 0.0), (2.0, 1.2), "pose must be 3 finite numbers"),
        ((1.0, 1.2, math.nan), (2.0, 1.2), "pose must be 3 finite numbers"),
        ((1.0, 1.2, 0.0), (2.0,), "ball_xy must be 2 finite numbers"),
        ((1.0, 1.2, 0.0), (2.0, math.inf), "ball_xy must be 2 finite numbers"),
        ((1.0, 1.2), (2.0,), "ball_xy must be 2 finite numbers"),  # the ball first, as before
    ],
)
def test_bad_input_is_named_on_both_paths(monkeypatch, compiled, pose, ball, message) -> None:
    if compiled:
        require_the_kernel()
    else:
        monkeypatch.setattr(panoramic, "kernel", None)
    with pytest.raises(ValueError, match=message):
        CAMERAS["default panorama"].features(pose, ball)


def test_the_kernels_own_arguments_are_checked(kernel) -> None:
    camera = PanoramicCamera(DEFAULT)
    with pytest.raises(ValueError, match="out must hold 9 int64 values"):
        camera._kernel.moments(1.0, 1.2, 0.0, 2.0, 1.2, np.empty(8, np.int64))
    with pytest.raises(TypeError, match="moments"):
        camera._kernel.moments(1.0, 1.2, 0.0, 2.0, 1.2)
    with pytest.raises(TypeError, match="a Panorama is made once"):
        camera._kernel.__init__()
    with pytest.raises(ValueError, match="cs must hold"):
        panoramic.kernel.Panorama(**{**camera._kernel_tables(), "cs": np.empty(5)})


def test_a_world_without_goals_has_no_goal_panel(kernel) -> None:
    # the same white walls all round: the goals' columns count as wall
    with_goals, without = CAMERAS["default panorama"], CAMERAS["no goals"]
    pose, ball = (2.0, 1.5, 0.0), (0.3, 0.3)
    assert assert_same(without, pose, ball)[8] > assert_same(with_goals, pose, ball)[8]


def test_a_copied_or_pickled_camera_makes_its_own_kernel(kernel) -> None:
    # the kernel holds the camera's buffer of cosines and sines: a copy must not share it
    camera = CAMERAS["sector 181.5"]
    frames = scenes(PANORAMAS["sector 181.5"], 20, seed=4)
    for twin in (copy.deepcopy(camera), pickle.loads(pickle.dumps(camera))):
        assert twin._kernel is not None and twin._kernel is not camera._kernel
        for pose, ball in frames:
            expected = camera.features(pose, ball).tobytes()
            assert twin.features(pose, ball).tobytes() == expected
            assert_same(twin, pose, ball)
