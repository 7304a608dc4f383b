"""A panoramic camera: the circle around the robot (or a sector of it), unwrapped.

RoboCup robots of the paper's era often looked at the field through a curved mirror
above a camera (an *omnidirectional* camera), which sees every heading at once. The
paper does not say which camera its robot had, but its Table 2 leaves a fingerprint of
one: the white walls' centroid barely moves (var(f7) = 8.0, var(f8) = 0.3 against
var(f1) = 271.8), which is what happens when the walls are in view all around, and the
ball is in view in nearly every row of Table 4. This module is that camera, chosen with
:class:`berkeley.config.PanoramaConfig`; :mod:`berkeley.cameras.pinhole` is the forward
pinhole.
Notebook 02 shows both, and notebook 06 how the choice changes Tables 2-4.

The model
---------
The camera is a point ``camera.forward`` ahead of the robot's centre and
``camera.height`` above the ground. Every pixel looks along one direction given by its
azimuth and elevation (an *equirectangular* unwrapping, as a cylinder map):

.. math::

    \\varphi(u) = \\frac{\\mathrm{hfov}}{W} \\left(\\frac{W - 1}{2} - u\\right), \\qquad
    \\epsilon(v) = \\frac{\\mathrm{vfov}}{H} \\left(\\frac{H - 1}{2} - v\\right) - \\mathrm{tilt},

where ``phi`` is counter-clockwise from the heading (so the heading is the centre
column and the robot's left lies left of it) and ``epsilon`` is above the horizontal.
``W x H`` is ``width_px x height_px``, ``hfov`` is ``camera.hfov_deg``, the horizontal
coverage (360 degrees, the default, is the whole circle: the column at the seam looks
straight back; less is a sector centred on the heading), ``vfov`` is
``camera.vfov_deg``, and ``tilt`` (``camera.tilt_deg``) lowers the centre row's
elevation. The direction of a pixel in the world, for a robot heading ``theta``, is

.. math::

    d = (\\cos\\epsilon \\cos(\\theta + \\varphi),\\
         \\cos\\epsilon \\sin(\\theta + \\varphi),\\
         \\sin\\epsilon).

How it draws
------------
Each pixel's colour is what its ray meets first, sampled at the pixel's centre (no
antialiasing, so every pixel has exactly one of the scene's colours):

- the red ball, if the ray passes within ``ball.radius`` of its centre in front of the
  camera. The ball stands inside the room, so nothing else can hide it;
- otherwise the floor or the walls. The ray's horizontal part leaves the room through
  one wall at horizontal distance ``D`` (the same for a whole column); there the ray is
  at height ``z = camera.height + D tan(epsilon)``. If ``z < 0`` it met the green floor
  first, if ``0 <= z < wall_height`` it meets the white wall (or a goal panel, on the
  short walls below ``goal_height``), and above the walls it sees ``BACKGROUND``.

The robot's own body is not drawn: a mirror on a mast looks out over it. Everything is
computed for all pixels at once with NumPy (a 64 x 32 image in about 40 us).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from berkeley._validate import as_floats
from berkeley.config import (
    BACKGROUND,
    BLUE,
    GREEN,
    RED,
    WHITE,
    YELLOW,
    PanoramaConfig,
    WorldConfig,
)

_WALL_CLEARANCE = 1e-3  # m: the camera stays at least this far inside the walls
# colour codes of the label image, and the BGR colour of each
_FLOOR, _WALL, _SKY, _BLUE_GOAL, _YELLOW_GOAL, _BALL = range(6)
_PALETTE = np.array([GREEN, WHITE, BACKGROUND, BLUE, YELLOW, RED], dtype=np.uint8)


class PanoramicCamera:
    """The robot's panoramic camera (see the module docstring for the model).

    Parameters
    ----------
    config : WorldConfig
        The world; ``config.camera`` (a :class:`~berkeley.config.PanoramaConfig`) gives
        the resolution, ``hfov_deg``, ``vfov_deg``, ``tilt_deg`` and the mounting;
        ``config.field`` the room, ``config.ball`` the ball's radius.

    Examples
    --------
    >>> from berkeley.config import PanoramaConfig, WorldConfig
    >>> config = WorldConfig(camera=PanoramaConfig(width_px=64, height_px=32))
    >>> camera = PanoramicCamera(config)
    >>> camera.render((1.0, 1.2, 0.0), (2.0, 1.2)).shape
    (32, 64, 3)
    >>> round(float(camera.azimuth[0]), 4)  # the first column looks almost straight back
    3.0925
    """

    def __init__(self, config: WorldConfig) -> None:
        if not isinstance(config, WorldConfig):
            raise TypeError(f"config must be a WorldConfig, got {type(config).__name__}")
        if not isinstance(config.camera, PanoramaConfig):
            raise ValueError(
                f"config.camera must be a PanoramaConfig for PanoramicCamera, got a "
                f"{type(config.camera).__name__}: make_camera(config) builds the camera it names"
            )
        cam, field = config.camera, config.field
        if cam.height >= field.wall_height:
            raise ValueError(
                f"config.camera.height must be < config.field.wall_height = "
                f"{field.wall_height} m (the camera looks out from inside the walls), "
                f"got {cam.height!r}"
            )
        self.config = config
        self.width_px, self.height_px = cam.width_px, cam.height_px
        self.columns = np.arange(cam.width_px, dtype=float)
        self.rows = np.arange(cam.height_px, dtype=float)
        #: the horizontal coverage, rad (2 pi: the whole circle)
        self.span = 2 * math.pi * (cam.hfov_deg / 360)
        #: azimuth of each column, rad, counter-clockwise from the heading
        self.azimuth = (self.span / cam.width_px) * ((cam.width_px - 1) / 2 - self.columns)
        #: elevation of each row, rad, above the horizontal
        self.elevation = math.radians(cam.vfov_deg) / cam.height_px * (
            (cam.height_px - 1) / 2 - self.rows
        ) - math.radians(cam.tilt_deg)
        self._neg_tan = -np.tan(self.elevation)  # ascending down the rows
        self._row_index = np.arange(cam.height_px)[:, None]
        self._cos_el = np.cos(self.elevation)[:, None]
        self._sin_el = np.sin(self.elevation)[:, None]

    # ----------------------------------------------------------------- geometry

    def origin(self, pose: Sequence[float]) -> np.ndarray:
        """The camera's centre in world coordinates (m), kept 1 mm inside the walls."""
        x, y, theta = as_floats("pose", pose, 3)
        cam, field = self.config.camera, self.config.field
        x = min(
            max(x + cam.forward * math.cos(theta), _WALL_CLEARANCE), field.length - _WALL_CLEARANCE
        )
        y = min(
            max(y + cam.forward * math.sin(theta), _WALL_CLEARANCE), field.width - _WALL_CLEARANCE
        )
        return np.array([x, y, cam.height])

    def project(self, pose: Sequence[float], points: np.ndarray) -> np.ndarray:
        """Pixel coordinates ``(u, v)`` of world points seen from ``pose``.

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's pose.
        points : array_like, shape (3,) or (n, 3)
            World points (x, y, z) in metres.

        Returns
        -------
        ndarray, shape (2,) or (n, 2)
            Image x (column) and y (row), pixel centres at integers. With the whole
            circle in view ``u`` is in ``[-0.5, W - 0.5)``, wrapping at the seam behind
            the robot; with a sector, points outside it give columns outside the image.
            Points straight above or below the camera give NaN; points outside the
            vertical field of view give rows outside the image.
        """
        pts = np.asarray(points, dtype=float)
        if pts.shape[-1:] != (3,) or pts.ndim not in (1, 2) or not np.isfinite(pts).all():
            raise ValueError(
                f"points must be finite world points of shape (3,) or (n, 3), got shape {pts.shape}"
            )
        theta = as_floats("pose", pose, 3)[2]
        rel = pts.reshape(-1, 3) - self.origin(pose)
        ground = np.hypot(rel[:, 0], rel[:, 1])
        phi = (
            np.remainder(np.arctan2(rel[:, 1], rel[:, 0]) - theta + math.pi, 2 * math.pi) - math.pi
        )
        cam = self.config.camera
        w, h = self.width_px, self.height_px
        u = (w - 1) / 2 - phi * w / self.span
        if cam.hfov_deg == 360:
            u = np.remainder(u + 0.5, w) - 0.5
        epsilon = np.arctan2(rel[:, 2], ground)
        v = (h - 1) / 2 - (epsilon + math.radians(cam.tilt_deg)) * h / math.radians(cam.vfov_deg)
        uv = np.column_stack((u, v))
        uv[ground == 0] = np.nan
        return uv.reshape(pts.shape[:-1] + (2,))

    def wall_distance(self, pose: Sequence[float]) -> np.ndarray:
        """Per column, the horizontal distance (m) from the camera to the wall it faces."""
        ox, oy, _ = self.origin(pose)
        heading = self.azimuth + as_floats("pose", pose, 3)[2]
        return self._wall_hits(ox, oy, np.cos(heading), np.sin(heading))[0]

    def _inf(self) -> np.ndarray:
        return np.full(self.width_px, np.inf)

    def _wall_hits(
        self, ox: float, oy: float, c: np.ndarray, s: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance to the wall per column, whether it is a short (x) wall, and hit y."""
        field = self.config.field
        tx = np.divide(np.where(c > 0, field.length - ox, -ox), c, out=self._inf(), where=c != 0)
        ty = np.divide(np.where(s > 0, field.width - oy, -oy), s, out=self._inf(), where=s != 0)
        short = tx <= ty
        distance = np.minimum(tx, ty)
        return distance, short, oy + distance * s

    # ------------------------------------------------------------------ drawing

    def labels(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """What each pixel sees, as codes 0..5 (floor, wall, sky, blue, yellow, ball).

        Along a column the ray's height at the wall, ``z = h + D tan(epsilon)``, falls
        row by row, so each boundary (sky | wall | goal | floor) is one row per column,
        found by a binary search in the rows' ``-tan(epsilon)`` (ascending).
        """
        bx, by = as_floats("ball_xy", ball_xy, 2)
        ox, oy, oz = self.origin(pose)
        heading = self.azimuth + as_floats("pose", pose, 3)[2]
        c, s = np.cos(heading), np.sin(heading)
        field = self.config.field
        distance, short, hit_y = self._wall_hits(ox, oy, c, s)
        # z < 0 (floor)  <=>  -tan(epsilon) > h / D, and so on for each boundary height
        rows = self._row_index
        first_floor = np.searchsorted(self._neg_tan, oz / distance, side="right")
        last_sky = np.searchsorted(self._neg_tan, (oz - field.wall_height) / distance, "right")
        out = np.where(rows >= first_floor, _FLOOR, np.where(rows < last_sky, _SKY, _WALL))
        if field.goals:
            goals = np.flatnonzero(
                short & (np.abs(hit_y - field.width / 2) <= field.goal_width / 2)
            )
            if len(goals):
                g_dist = distance[goals]
                low = np.searchsorted(self._neg_tan, (oz - field.goal_height) / g_dist, "right")
                panel = (rows >= low) & (rows < first_floor[goals])
                colour = np.where(c[goals] > 0, _YELLOW_GOAL, _BLUE_GOAL)
                out[:, goals] = np.where(panel, colour, out[:, goals])
        vx, vy, vz = bx - ox, by - oy, self.config.ball.radius - oz
        along = self._cos_el * (vx * c + vy * s) + self._sin_el * vz
        miss2 = (vx * vx + vy * vy + vz * vz) - along * along
        out[(along > 0) & (miss2 < self.config.ball.radius**2)] = _BALL
        return out.astype(np.uint8, copy=False)

    def render(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """The panoramic image at a robot pose with the ball at ``ball_xy``.

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's centre (m) and heading (rad).
        ball_xy : (x, y)
            The ball's centre on the ground (m); its centre is ``ball.radius`` high.

        Returns
        -------
        ndarray, shape (camera.height_px, camera.width_px, 3), dtype uint8
            BGR image, read by :func:`berkeley.features.blob_features` like the
            pinhole's. The same arguments always give the same image.
        """
        labels = self.labels(pose, ball_xy)
        return _PALETTE.take(labels.ravel(), axis=0).reshape(*labels.shape, 3)
