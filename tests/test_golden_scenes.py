"""The cameras give today's features bit for bit: stored golden frames (tests/golden.py).

Independent fact used: ``tests/data/golden_scenes.npz``, written when the cameras were
checked equal, bit for bit, to the renderers of commit 1e4da04 (read by three
``cv2.moments`` calls), and regenerated only for a deliberate change of rendering
(``scripts/freeze_scenes.py``). Not one pixel and not one bit of the nine features may
differ, for both models and several worlds: the default panorama, sectors of it, a steep
wide panorama (whose rows look past the vertical, where the ball's box cannot be
bounded), the first version's pinhole, and pinholes of other heights and tilts. The
scenes mix balls far, near, cut by the image's border, behind the camera and around it,
robots pressed against the walls, a panorama's column along an axis and the camera
inside the ball. Both cameras are checked on both their paths, the compiled kernel and
the Python reference (the kernel set to None).
"""

from __future__ import annotations

import numpy as np
import pytest
from golden import load
from test_pinhole_kernel import use_path

from berkeley.cameras import look, make_camera, panoramic
from berkeley.config import PanoramaConfig
from berkeley.features import label_features

GOLDEN = load()
PANORAMAS = [n for n, g in GOLDEN.items() if isinstance(g.config.camera, PanoramaConfig)]
PINHOLES = [n for n in GOLDEN if n not in PANORAMAS]


@pytest.fixture(params=["python", "compiled"])
def path(request, monkeypatch) -> str:
    """Every kernel on (a missing one fails where a C compiler could have built it), or
    every camera and the label sums through their Python paths."""
    use_path(monkeypatch, request.param)
    if request.param == "compiled":
        from test_panorama_kernel import require_the_kernel

        require_the_kernel()
    else:
        monkeypatch.setattr(panoramic, "kernel", None)
    return request.param


def test_the_golden_scenes_are_of_every_kind() -> None:
    # the ball is seen and missed, and cut at the border, in every world
    assert set(GOLDEN) >= {"default panorama", "default pinhole", "first pinhole"}
    for name, golden in GOLDEN.items():
        f, width = golden.features, golden.config.camera.width_px
        seen = f[:, 2] > 0
        cut = seen & ((f[:, 0] < 3) | (f[:, 0] > width - 4))
        assert 0.1 < seen.mean() < 1 and cut.sum() > 5, name
        assert len(golden.labels) > 50 and len(golden.pictures) > 10, name


@pytest.mark.parametrize("name", GOLDEN)
def test_the_features_are_the_golden_ones_bit_for_bit(path: str, name: str) -> None:
    golden = GOLDEN[name]
    camera = make_camera(golden.config)
    got = np.array([look(camera, pose, ball) for pose, ball in golden.scenes()])
    assert got.dtype == golden.features.dtype
    for i in np.flatnonzero((got != golden.features).any(axis=1)):
        pytest.fail(f"scene {i} {golden.scenes()[i]}: {got[i]} != {golden.features[i]}")


@pytest.mark.parametrize("name", GOLDEN)
def test_the_pictures_are_the_golden_ones_pixel_for_pixel(path: str, name: str) -> None:
    golden = GOLDEN[name]
    camera = make_camera(golden.config)
    for i, (pose, ball) in enumerate(golden.scenes(len(golden.labels))):
        assert np.array_equal(camera.labels(pose, ball), golden.labels[i]), (i, pose, ball)
        if i < len(golden.pictures):
            assert np.array_equal(camera.render(pose, ball), golden.pictures[i]), (i, pose)


@pytest.mark.parametrize("name", PANORAMAS)
def test_the_panoramas_features_are_those_of_its_labels(path: str, name: str) -> None:
    # features() sums the bands without drawing them; labels() draws them
    camera = make_camera(GOLDEN[name].config)
    for pose, ball in GOLDEN[name].scenes(300):
        expected = label_features(camera.labels(pose, ball))
        assert camera.features(pose, ball).tobytes() == expected.tobytes()


@pytest.mark.parametrize("small_box", [0, 10**9])
def test_the_ball_is_the_same_tested_ray_by_ray_or_in_numpy(monkeypatch, small_box: int) -> None:
    # the panorama tests a small box ray by ray in Python and a large one in NumPy; force
    # each way on every scene (the features by the Python path: the kernel has one way)
    monkeypatch.setattr(panoramic, "_SMALL_BOX", small_box)
    monkeypatch.setattr(panoramic, "kernel", None)
    for name in ("default panorama", "sector 181.5"):
        golden = GOLDEN[name]
        camera = make_camera(golden.config)
        for i, (pose, ball) in enumerate(golden.scenes()):
            assert look(camera, pose, ball).tobytes() == golden.features[i].tobytes(), i
            if i < len(golden.labels):
                assert np.array_equal(camera.labels(pose, ball), golden.labels[i]), i


def test_a_camera_inside_the_ball_is_among_the_scenes() -> None:
    # the default panorama, 0.197 m high, is lower than the ball's top (0.22 m): with the
    # ball on it, most of the picture is red
    golden = GOLDEN["default panorama"]
    pose, ball = golden.scenes()[-1]
    forward = golden.config.camera.forward
    assert np.hypot(ball[0] - pose[0], ball[1] - pose[1]) == pytest.approx(forward)
    assert golden.features[-1][2] > 64 * 48 / 2
