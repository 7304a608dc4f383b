"""The camera contract: one base class, one registry by config type, no dispatch elsewhere.

Independent facts used: a toy camera model written here (it sees only sky and a floor
band, with moments worked by hand), registered for its own config type, which every
consumer (make_camera, look, the env, the top view, the cache key) must take as it is.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import berkeley
from berkeley import experiment, topdown
from berkeley.cameras import (
    CAMERAS,
    Camera,
    PanoramicCamera,
    PinholeCamera,
    look,
    make_camera,
)
from berkeley.cameras import base as camera_base
from berkeley.config import FLOOR, SKY, CameraConfig, PanoramaConfig, PinholeConfig, WorldConfig
from berkeley.env import BallReachEnv
from berkeley.features import label_features


@dataclasses.dataclass(frozen=True)
class BandConfig(CameraConfig):
    """A toy camera: its bottom ``floor_rows`` rows are floor, the rest sky."""

    width_px: int = 10
    height_px: int = 8
    floor_rows: int = 2
    model: str = dataclasses.field(default="band", init=False)


class BandCamera(Camera):
    config_type = BandConfig

    def labels(self, pose, ball_xy) -> np.ndarray:
        labels = np.full((self.height_px, self.width_px), SKY, np.uint8)
        labels[self.height_px - self.config.camera.floor_rows :] = FLOOR
        return labels

    def moments(self, pose, ball_xy):
        w, h, k = self.width_px, self.height_px, self.config.camera.floor_rows
        rows = range(h - k, h)
        return [(0, 0, 0), (w * k, k * w * (w - 1) // 2, w * sum(rows)), (0, 0, 0)]


@pytest.fixture
def band_world(monkeypatch: pytest.MonkeyPatch) -> WorldConfig:
    monkeypatch.setitem(CAMERAS, BandConfig, BandCamera)
    return WorldConfig(camera=BandConfig())


def test_the_registry_holds_both_models_by_config_type() -> None:
    assert CAMERAS == {PinholeConfig: PinholeCamera, PanoramaConfig: PanoramicCamera}
    assert all(issubclass(camera, Camera) for camera in CAMERAS.values())


def test_a_new_model_is_built_seen_and_drawn_without_another_edit(band_world) -> None:
    camera = make_camera(band_world)
    assert type(camera) is BandCamera
    # 10 x 8, floor rows 6 and 7: 20 pixels, mean column 4.5, mean row 6.5
    expected = [4.5, 3.5, 0.0, 4.5, 6.5, 20.0, 4.5, 3.5, 0.0]
    assert look(camera, (1.0, 1.0, 0.0), (2.0, 1.0)).tolist() == expected
    labels = camera.labels((1.0, 1.0, 0.0), (2.0, 1.0))
    assert label_features(labels).tolist() == expected  # its moments are its labels'
    assert camera.render((1.0, 1.0, 0.0), (2.0, 1.0)).shape == (8, 10, 3)
    env = BallReachEnv(config=band_world, max_steps=3)
    observation, _ = env.reset(seed=0)
    assert observation.tolist() == expected
    picture = topdown.render_topdown(band_world, (1.0, 1.0, 0.0), (2.0, 1.0))
    assert picture.ndim == 3  # no footprint: no wedge, and no error
    assert experiment._params(100, 0, band_world, {})["camera"] == "BandCamera"


def test_an_unregistered_config_type_is_refused_by_name() -> None:
    @dataclasses.dataclass(frozen=True)
    class Unknown(CameraConfig):
        model: str = dataclasses.field(default="unknown", init=False)

    with pytest.raises(TypeError, match="config.camera must be one of .*got Unknown"):
        make_camera(WorldConfig(camera=Unknown()))
    with pytest.raises(ValueError, match="registered for PinholeConfig already"):
        camera_base.register(type("Again", (PinholeCamera,), {}))


def test_a_model_refuses_another_models_config() -> None:
    with pytest.raises(ValueError, match="must be a PanoramaConfig for PanoramicCamera"):
        PanoramicCamera(WorldConfig())


def test_the_top_view_builds_a_camera_once_per_world() -> None:
    config = WorldConfig()
    topdown._camera.cache_clear()
    for theta in np.linspace(0, 3, 5):
        topdown.render_topdown(config, (1.0, 1.0, float(theta)), (2.0, 1.0))
    info = topdown._camera.cache_info()
    assert (info.misses, info.hits) == (1, 4)


def test_no_module_dispatches_on_the_camera_type_itself() -> None:
    root = Path(berkeley.__file__).parent
    for path in root.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        assert "isinstance(config.camera" not in text, path
        assert 'model == "pinhole"' not in text and "CAMERA_CONFIGS" not in text, path
