"""The cameras give today's features bit for bit: the label-image renderers against a
frozen copy of the renderers they replaced (tests/frozen_cameras.py).

Independent fact used: the frozen code itself (the library's cameras of commit 1e4da04,
read by three ``cv2.moments`` calls), run on the same 2,000 random scenes per world. Not
one pixel and not one bit of the nine features may differ, for both models and several
worlds: the default panorama, sectors of it, a steep wide panorama (whose rows look past
the vertical, where the ball's box cannot be bounded), the first version's pinhole, and
pinholes of other heights and tilts. The scenes mix balls far, near, cut by the image's
border, behind the camera and around it, and robots pressed against the walls. Both
cameras are checked on both their paths, the compiled kernel and the Python reference
(the kernel set to None): the panorama's through ``panorama_path``, the pinhole's worlds
drawn both ways (tests/test_panorama_kernel.py, tests/test_pinhole_kernel.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from frozen_cameras import frozen_camera, frozen_look
from test_pinhole_kernel import use_path

from berkeley.cameras import make_camera, panoramic
from berkeley.config import PINHOLE_CAMERA, FieldConfig, PanoramaConfig, PinholeConfig, WorldConfig
from berkeley.features import label_features, look

N_SCENES = 2000
DEFAULT = WorldConfig(camera=PanoramaConfig())  # the default world with its panorama
SMALL_FIELD = FieldConfig(length=3.0, width=2.4, wall_height=0.4)  # the first version's
WORLDS = {
    "default panorama": DEFAULT,
    "sector 120": DEFAULT.replace(camera=PanoramaConfig(hfov_deg=120.0)),
    "sector 181.5": DEFAULT.replace(camera=PanoramaConfig(hfov_deg=181.5, width_px=33)),
    "steep wide panorama": DEFAULT.replace(
        camera=PanoramaConfig(vfov_deg=170.0, tilt_deg=40.0, width_px=48, height_px=40)
    ),
    "small panorama": WorldConfig(
        field=SMALL_FIELD,
        camera=PanoramaConfig(width_px=64, height_px=32, vfov_deg=90, tilt_deg=0, height=0.15),
    ),
    "first pinhole": DEFAULT.replace(camera=PINHOLE_CAMERA),
    "default pinhole": WorldConfig(),
    "pinhole 120 deg, 10 deg down": DEFAULT.replace(
        camera=PinholeConfig(width_px=80, height_px=60, hfov_deg=120, height=0.2, tilt_deg=10)
    ),
}

PINHOLES = [name for name in WORLDS if "pinhole" in name]
# (world, path): the pinhole's worlds through its kernel and its Python path ("-": a panorama)
CASES = [pytest.param(name, "-", id=name) for name in WORLDS if name not in PINHOLES] + [
    pytest.param(name, path, id=f"{name}, {path}")
    for name in PINHOLES
    for path in ("compiled", "python")
]


def scenes(config: WorldConfig, n: int, seed: int) -> list[tuple[tuple, tuple]]:
    """Random poses anywhere in the field (walls included) and balls far, near and on top."""
    rng = np.random.default_rng(seed)
    field, r = config.field, config.ball.radius
    out = []
    for i in range(n):
        x, y = rng.uniform(0.02, field.length - 0.02), rng.uniform(0.02, field.width - 0.02)
        theta = rng.uniform(-np.pi, np.pi)
        if i % 4 == 0:  # near the camera: big, cut by the border, beside it or around it
            distance, bearing = rng.uniform(0.0, 0.5), rng.uniform(-np.pi, np.pi)
            bx, by = x + distance * np.cos(bearing), y + distance * np.sin(bearing)
        else:
            bx, by = rng.uniform(r, field.length - r), rng.uniform(r, field.width - r)
        out.append(((x, y, theta), (float(bx), float(by))))
    return out


@pytest.mark.parametrize(("name", "path"), CASES)
def test_the_features_are_todays_bit_for_bit(monkeypatch, name: str, path: str) -> None:
    if path != "-":
        use_path(monkeypatch, path)
    config = WORLDS[name]
    camera, frozen = make_camera(config), frozen_camera(config)
    visible = cut = 0
    for pose, ball in scenes(config, N_SCENES, seed=len(name)):
        expected = frozen_look(frozen, pose, ball)
        got = look(camera, pose, ball)
        assert got.dtype == expected.dtype and got.tobytes() == expected.tobytes(), (pose, ball)
        visible += expected[2] > 0
        cut += 0 < expected[2] and (expected[0] < 3 or expected[0] > config.camera.width_px - 4)
    # the scenes are not all of one kind: the ball is seen and missed, and cut at the border
    assert visible > N_SCENES / 10 and cut > 10


@pytest.mark.parametrize(("name", "path"), CASES)
def test_the_pictures_are_todays_pixel_for_pixel(monkeypatch, name: str, path: str) -> None:
    if path != "-":
        use_path(monkeypatch, path)
    config = WORLDS[name]
    camera, frozen = make_camera(config), frozen_camera(config)
    for pose, ball in scenes(config, 200, seed=100 + len(name)):
        assert np.array_equal(camera.render(pose, ball), frozen.render(pose, ball)), (pose, ball)


@pytest.fixture(params=["python", "compiled"])
def panorama_path(request, monkeypatch) -> str:
    """The panorama's features by its Python path, or by its compiled kernel (which
    fails where a C compiler could have built it and skips only where none is)."""
    from test_panorama_kernel import require_the_kernel  # here: it imports this module

    if request.param == "compiled":
        require_the_kernel()
    else:
        monkeypatch.setattr(panoramic, "kernel", None)
    return request.param


@pytest.mark.parametrize(
    "name", [n for n, c in WORLDS.items() if isinstance(c.camera, PanoramaConfig)]
)
def test_the_panoramas_features_are_todays_on_both_paths(panorama_path: str, name: str) -> None:
    config = WORLDS[name]
    camera, frozen = make_camera(config), frozen_camera(config)
    for pose, ball in scenes(config, N_SCENES, seed=1000 + len(name)):
        expected = frozen_look(frozen, pose, ball)
        assert look(camera, pose, ball).tobytes() == expected.tobytes(), (pose, ball)


def test_a_camera_inside_the_ball_is_drawn_as_before(panorama_path: str) -> None:
    # the default panorama, 0.197 m high, is lower than the ball's top (0.22 m): with the
    # ball on it, every ray that leaves towards the ball's centre's side is red, the
    # others are not (the per-pixel test has no box here: every pixel is tested)
    pose = (1.5, 1.5, 0.3)
    forward = DEFAULT.camera.forward
    ball = (1.5 + forward * np.cos(0.3), 1.5 + forward * np.sin(0.3))
    features = look(make_camera(DEFAULT), pose, ball)
    expected = frozen_look(frozen_camera(DEFAULT), pose, ball)
    assert features.tobytes() == expected.tobytes() and features[2] > 64 * 48 / 2


@pytest.mark.parametrize("name", ["default panorama", "sector 181.5"])
def test_a_column_heading_along_an_axis_is_drawn_as_before(panorama_path: str, name: str) -> None:
    # the one heading where a sine is exactly 0: a column looks straight along +x
    config = WORLDS[name]
    camera, frozen = make_camera(config), frozen_camera(config)
    for k in (0, 5, config.camera.width_px // 2):
        theta = -float(camera.azimuth[k])
        for pose, ball in scenes(config, 50, seed=k):
            pose = (pose[0], pose[1], theta)
            assert look(camera, pose, ball).tobytes() == frozen_look(frozen, pose, ball).tobytes()
            assert np.array_equal(camera.render(pose, ball), frozen.render(pose, ball))


@pytest.mark.parametrize("name", [n for n in WORLDS if "panorama" in n or "sector" in n])
def test_the_panoramas_features_are_those_of_its_labels(panorama_path: str, name: str) -> None:
    # features() sums the bands without drawing them; labels() draws them
    camera = make_camera(WORLDS[name])
    for pose, ball in scenes(WORLDS[name], 300, seed=7):
        expected = label_features(camera.labels(pose, ball))
        assert camera.features(pose, ball).tobytes() == expected.tobytes()


@pytest.mark.parametrize("small_box", [0, 10**9])
def test_the_ball_is_the_same_tested_ray_by_ray_or_in_numpy(monkeypatch, small_box: int) -> None:
    # the panorama tests a small box ray by ray in Python and a large one in NumPy; force
    # each way on every scene and compare with the frozen renderer (the features by the
    # Python path: the compiled kernel has one way)
    monkeypatch.setattr(panoramic, "_SMALL_BOX", small_box)
    monkeypatch.setattr(panoramic, "kernel", None)
    for name in ("default panorama", "sector 181.5"):
        config = WORLDS[name]
        camera, frozen = make_camera(config), frozen_camera(config)
        for pose, ball in scenes(config, 400, seed=3):
            expected = frozen_look(frozen, pose, ball)
            assert look(camera, pose, ball).tobytes() == expected.tobytes(), (pose, ball)
            assert np.array_equal(camera.render(pose, ball), frozen.render(pose, ball))
