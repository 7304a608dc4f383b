"""Golden frames: stored scenes, their label pictures, BGR pictures and f1..f9.

``tests/data/golden_scenes.npz`` holds, for each world of :data:`WORLDS`, its config (as
JSON, so a new default world does not change it), random scenes (robot pose and ball:
far, near, cut by the border, behind and around the camera, robots against the walls),
the features :func:`berkeley.cameras.look` gave on each, the label images of the first
:data:`N_LABELS` scenes and the BGR pictures of the first :data:`N_PICTURES`. The cameras
must reproduce them bit for bit (tests/test_golden_scenes.py).

The file was first written when the cameras were checked equal, bit for bit, to the
renderers of commit 1e4da04 (the frozen copy that it replaces). A deliberate change of
rendering regenerates it, and the diff of the figures says what changed:

    python scripts/freeze_scenes.py

which calls :func:`freeze`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from berkeley.cameras import CAMERAS, look, make_camera
from berkeley.config import (
    PINHOLE_CAMERA,
    BallConfig,
    FieldConfig,
    PanoramaConfig,
    PhysicsConfig,
    PinholeConfig,
    RobotConfig,
    WorldConfig,
)

PATH = Path(__file__).resolve().parent / "data" / "golden_scenes.npz"
N_SCENES = 600  # random scenes per world
N_LABELS = 80  # of them with their label image
N_PICTURES = 16  # and with their BGR picture
AXIS_SCENES = 12  # per axis heading of a panorama's column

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
        ball=BallConfig(wall_margin=0.9, robot_clearance=0.555),  # as frozen: a ball that fits
        camera=PanoramaConfig(width_px=64, height_px=32, vfov_deg=90, tilt_deg=0, height=0.15),
    ),
    "first pinhole": DEFAULT.replace(camera=PINHOLE_CAMERA),
    "default pinhole": WorldConfig(),
    "pinhole 120 deg, 10 deg down": DEFAULT.replace(
        camera=PinholeConfig(width_px=80, height_px=60, hfov_deg=120, height=0.2, tilt_deg=10)
    ),
}
_PARTS = {"field": FieldConfig, "ball": BallConfig, "robot": RobotConfig, "physics": PhysicsConfig}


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


def _hard_scenes(config: WorldConfig) -> list[tuple[tuple, tuple]]:
    """A panorama's column looking straight along +x (a sine exactly 0), and the camera
    inside the ball (every pixel tested: no box)."""
    if not isinstance(config.camera, PanoramaConfig):
        return []
    camera, out = make_camera(config), []
    for k in (0, 5, config.camera.width_px // 2):
        theta = -float(camera.azimuth[k])
        out += [((p[0], p[1], theta), b) for p, b in scenes(config, AXIS_SCENES, seed=k)]
    forward = config.camera.forward
    out.append(((1.5, 1.5, 0.3), (1.5 + forward * np.cos(0.3), 1.5 + forward * np.sin(0.3))))
    return out


def config_from_json(text: str) -> WorldConfig:
    """The :class:`WorldConfig` whose ``to_dict()`` was stored as ``text``."""
    parts: dict[str, Any] = json.loads(text)
    camera = dict(parts["camera"])
    by_model = {config_type.model: config_type for config_type in CAMERAS}
    camera_type = by_model[camera.pop("model")]
    return WorldConfig(camera=camera_type(**camera), **{k: _PARTS[k](**parts[k]) for k in _PARTS})


def freeze(path: Path = PATH) -> dict[str, np.ndarray]:
    """Render every world's scenes with today's cameras and store them at ``path``."""
    arrays: dict[str, np.ndarray] = {}
    for w, (name, config) in enumerate(WORLDS.items()):
        camera = make_camera(config)
        chosen = scenes(config, N_SCENES, seed=len(name)) + _hard_scenes(config)
        poses = np.array([p for p, _ in chosen], dtype=np.float64)
        balls = np.array([b for _, b in chosen], dtype=np.float64)
        key = f"w{w}"
        arrays[f"{key}_name"] = np.array(name)
        arrays[f"{key}_config"] = np.array(json.dumps(config.to_dict(), sort_keys=True))
        arrays[f"{key}_poses"], arrays[f"{key}_balls"] = poses, balls
        arrays[f"{key}_features"] = np.array([look(camera, p, b) for p, b in chosen])
        arrays[f"{key}_labels"] = np.array(
            [camera.labels(p, b) for p, b in chosen[:N_LABELS]], dtype=np.uint8
        )
        arrays[f"{key}_pictures"] = np.array(
            [camera.render(p, b) for p, b in chosen[:N_PICTURES]], dtype=np.uint8
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)
    return arrays


class GoldenWorld:
    """One world's stored scenes: ``config``, ``poses``, ``balls``, ``features``,
    ``labels`` and ``pictures`` (the first scenes' label images and BGR pictures)."""

    def __init__(self, data: Any, key: str) -> None:
        self.name = str(data[f"{key}_name"])
        self.config = config_from_json(str(data[f"{key}_config"]))
        for part in ("poses", "balls", "features", "labels", "pictures"):
            setattr(self, part, data[f"{key}_{part}"])

    def scenes(self, n: int | None = None) -> list[tuple[tuple, tuple]]:
        """The stored ``(pose, ball)`` pairs (the first ``n``), as the cameras take them."""
        pairs = zip(self.poses.tolist(), self.balls.tolist(), strict=True)
        return [(tuple(p), tuple(b)) for p, b in list(pairs)[:n]]


def load(path: Path = PATH) -> dict[str, GoldenWorld]:
    """Every stored world, by name."""
    with np.load(path) as data:
        keys = sorted({k.split("_")[0] for k in data.files}, key=lambda k: int(k[1:]))
        worlds = [GoldenWorld(data, key) for key in keys]
    return {world.name: world for world in worlds}
