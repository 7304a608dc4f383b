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
Each pixel sees what its ray meets first, sampled at the pixel's centre (no
antialiasing, so every pixel has exactly one of the scene's regions):

- the red ball, if the ray passes within ``ball.radius`` of its centre in front of the
  camera. The ball stands inside the room, so nothing else can hide it;
- otherwise the floor or the walls. The ray's horizontal part leaves the room through
  one wall at horizontal distance ``D`` (the same for a whole column); there the ray is
  at height ``z = camera.height + D tan(epsilon)``. If ``z < 0`` it met the green floor
  first, if ``0 <= z < wall_height`` it meets the white wall (or a goal panel, on the
  short walls below ``goal_height``), and above the walls it sees ``BACKGROUND``.

The robot's own body is not drawn: a mirror on a mast looks out over it.

Drawn by what changes
---------------------
:meth:`PanoramicCamera.labels` draws the label image (:mod:`berkeley.cameras.labels`)
without testing every pixel for every region. Along a column the ray's height at the
wall, ``z = h + D tan(epsilon)``, falls row by row, so the column is four runs, sky |
wall | goal | floor, whose three boundaries are found by one binary search in the rows'
``-tan(epsilon)`` (ascending); the image is those runs laid side by side. The ball can
cover only a box: a ray at azimuth ``phi`` passes within ``r`` of the ball's centre only
if ``|phi - phi_ball| <= asin(r / rho)`` (``rho`` the horizontal distance to the
centre), and its elevation lies within ``asin(r / d)`` of the centre's (``d`` the
distance). Each ray of that box (widened by a millionth of a pixel, far more than any
rounding) is tested exactly as above; outside it no ray can meet the ball. (Where the
box cannot be bounded, a camera within the ball's vertical cylinder, or rows looking
past the vertical, every pixel is tested.) The result is the same image, pixel for
pixel, as testing every ray (``tests/test_golden_scenes.py``).

The features need not even the image: :meth:`PanoramicCamera.features` sums the runs
(a band's area and its sums of x and y are sums of whole runs) and takes the ball's
pixels off the band each lies on. That is what :func:`berkeley.cameras.look` asks for.

Two paths to the features
-------------------------
:meth:`PanoramicCamera.features` runs a compiled kernel where one is built
(``_panorama_kernel.c``, an optional extension that ``pip install`` builds where a C
compiler is, ``scripts/build_kernels.py`` in place), else the Python path above,
which stays the reference. The kernel does a frame's work in one call: the walls'
distances, the band edges (by NumPy's own binary search, whose memory of the previous
key matters where rows look past the vertical), the goal columns, the ball's box and
its rays, the sums. It uses the same operations in the same order, compiled without
fused multiply-adds, so its nine numbers are the Python path's bit for bit
(``tests/test_panorama_kernel.py``). What NumPy computes with its own vector code stays
in Python and is handed in: the columns' cosines and sines of the heading, per frame,
and the rows' tangents, cosines and sines, when the camera is made. The pictures
(:meth:`labels`, :meth:`render`) are drawn in Python. ``benchmarks/bench_camera.py``
times ``look`` against drawing the BGR picture and reading its colours.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple, cast

import numpy as np

from berkeley import _kernels
from berkeley._validate import as_floats
from berkeley.cameras.base import Camera, register
from berkeley.cameras.mount import WALL_CLEARANCE, camera_origin
from berkeley.config import (
    BALL,
    BLUE_GOAL,
    FLOOR,
    SKY,
    WALL,
    YELLOW_GOAL,
    PanoramaConfig,
    WorldConfig,
)
from berkeley.features import COLOUR_CODES, COLOURS, Moments, from_moments

# the compiled moments, where built (pip install, scripts/build_kernels.py) from
# today's C source; else None, and the Python path runs
kernel = _kernels.load("cameras._panorama_kernel")

# the regions whose moments the panorama sums, in its order: the ball's, the floor's, the
# walls' (the goals count as none); the schema's colours must be these, in this order
_SUMMED = (BALL, FLOOR, WALL)
if tuple(COLOUR_CODES[c] for c in COLOURS) != _SUMMED:  # pragma: no cover - a schema edit
    raise ImportError("the panorama sums the ball, floor and wall: teach it the new colours")

_SMALL_BOX = 40  # pixels: a ball's box up to this size is tested ray by ray in Python
_BOX_MARGIN = 1e-6  # of a pixel: how far the ball's box reaches beyond its exact bounds


class _Scene(NamedTuple):
    """One frame's parts: what :meth:`PanoramicCamera.labels` draws and ``features`` reads."""

    edges: np.ndarray  # (3, W) per column: last sky row + 1, goal panel's top, first floor row
    c: np.ndarray  # (W,) cosine of each column's heading (> 0: it faces the yellow goal)
    ball_rows: list[int]  # the ball's pixels
    ball_columns: list[int]


@register
class PanoramicCamera(Camera):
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

    config_type = PanoramaConfig

    def __init__(self, config: WorldConfig) -> None:
        super().__init__(config)
        # Camera.__init__ checked that config.camera is a config_type: typed as one here
        self.camera_config = cam = cast(PanoramaConfig, config.camera)
        field = config.field
        w, h = cam.width_px, cam.height_px
        self.columns = np.arange(w, dtype=float)
        self.rows = np.arange(h, dtype=float)
        #: the horizontal coverage, rad (2 pi: the whole circle)
        self.span = 2 * math.pi * (cam.hfov_deg / 360)
        #: azimuth of each column, rad, counter-clockwise from the heading
        self.azimuth = (self.span / w) * ((w - 1) / 2 - self.columns)
        #: elevation of each row, rad, above the horizontal
        self.elevation = math.radians(cam.vfov_deg) / h * ((h - 1) / 2 - self.rows) - math.radians(
            cam.tilt_deg
        )
        self._neg_tan = -np.tan(self.elevation)  # ascending down the rows
        self._cos_el = np.cos(self.elevation)[:, None]
        self._sin_el = np.sin(self.elevation)[:, None]
        # z = h + D tan(epsilon) < top  <=>  -tan(epsilon) > (h - top) / D, for the tops of
        # the wall, the goal panels and the floor: their rows, per column, in this order
        self._drops = np.array([[cam.height - field.wall_height], [cam.height - field.goal_height],
                                [cam.height]])  # fmt: skip
        self._goal_half = field.goal_width / 2 if field.goals else -1.0  # -1: no goal column
        self._cs = np.empty((2, w))  # per column the cosine and sine of its heading
        self._axis_thetas = set((-self.azimuth).tolist())  # a column then heads along +x
        self._column_sum_matrix = np.column_stack((np.ones(w, np.int64), np.arange(w)))
        self._per_rad = w / self.span  # columns per radian of azimuth
        self._per_row = math.radians(cam.vfov_deg) / h  # radians of elevation per row
        # the ball's box can be bounded while no row looks past the vertical
        self._boxable = bool(np.abs(self.elevation).max() < math.pi / 2 - self._per_row)
        self._cos_el_list = self._cos_el[:, 0].tolist()
        self._sin_el_list = self._sin_el[:, 0].tolist()
        self._column_ids = np.arange(w)
        self._edges = np.zeros((w, 5), np.int64)  # per column 0 | sky | wall | goal | floor | h
        self._edges[:, 4] = h
        self._codes = np.empty((w, 4), np.uint8)  # per column the codes of its four runs
        self._codes[:] = (SKY, WALL, WALL, FLOOR)
        self._kernel = kernel.Panorama(**self._kernel_tables()) if kernel is not None else None

    def _kernel_tables(self) -> dict[str, object]:
        """What the compiled features are made with: the numbers the Python path uses."""
        cam, field = self.camera_config, self.config.field
        return dict(
            cs=self._cs,  # held: refilled by _column_headings before each frame
            neg_tan=self._neg_tan,
            cos_el=np.ascontiguousarray(self._cos_el[:, 0]),
            sin_el=np.ascontiguousarray(self._sin_el[:, 0]),
            length=field.length,
            width=field.width,
            goal_half=self._goal_half,
            forward=cam.forward,
            clearance=WALL_CLEARANCE,
            height=cam.height,
            radius=self.config.ball.radius,
            radius2=self.config.ball.radius**2,
            drops=tuple(self._drops[:, 0].tolist()),
            boxable=self._boxable,
            full_circle=cam.hfov_deg == 360,
            per_rad=self._per_rad,
            per_row=self._per_row,
            tilt=math.radians(cam.tilt_deg),
            margin=_BOX_MARGIN,
        )

    def __getstate__(self) -> dict[str, object]:
        """A copy or a pickle leaves the compiled kernel behind and makes its own."""
        return {**self.__dict__, "_kernel": None}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._kernel = kernel.Panorama(**self._kernel_tables()) if kernel is not None else None

    # ----------------------------------------------------------------- geometry

    def origin(self, pose: Sequence[float]) -> np.ndarray:
        """The camera's centre in world coordinates (m), kept 1 mm inside the walls."""
        return np.array(self._origin(*as_floats("pose", pose, 3)))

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
        cam = self.camera_config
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

    def _scene(self, pose: Sequence[float], ball_xy: Sequence[float]) -> _Scene:
        """What a frame is made of: per column its band edges, and the ball in its box."""
        bx, by = as_floats("ball_xy", ball_xy, 2)
        x, y, theta = as_floats("pose", pose, 3)
        ox, oy, oz = self._origin(x, y, theta)
        cs = self._cs
        c, s = self._column_headings(theta)
        # a cosine is never exactly 0, and a sine only at heading 0: then no column is
        # along an axis, and _wall_hits' sums simplify to one division
        if -theta not in self._axis_thetas:
            field = self.config.field
            ahead = np.array(((field.length - ox,), (field.width - oy,)))
            t = np.where(cs > 0, ahead, np.array(((-ox,), (-oy,))))
            t /= cs  # rows: the distance to the wall x = 0 or length, and y = 0 or width
            distance = np.minimum(t[0], t[1])
            short, hit_y = t[0] <= t[1], oy + distance * s
        else:
            distance, short, hit_y = self._wall_hits(ox, oy, c, s)
        # the first row below each top, per column: wall's top, goal's top, floor
        edges = self._neg_tan.searchsorted(self._drops / distance, "right")
        goals = np.abs(hit_y - self.config.field.width / 2) <= self._goal_half
        goals &= short
        np.copyto(edges[1], edges[2], where=~goals)  # no goal panel: an empty run
        return _Scene(edges, c, *self._ball(ox, oy, oz, theta, c, s, bx, by))

    def _column_headings(self, theta: float) -> tuple[np.ndarray, np.ndarray]:
        """Per column the cosine and sine of its heading, into ``self._cs`` (both paths')."""
        heading = self.azimuth + theta
        return np.cos(heading, out=self._cs[0]), np.sin(heading, out=self._cs[1])

    def _origin(self, x: float, y: float, theta: float) -> tuple[float, float, float]:
        return camera_origin(self.config, x, y, math.cos(theta), math.sin(theta))

    def _ball(
        self,
        ox: float,
        oy: float,
        oz: float,
        theta: float,
        c: np.ndarray,
        s: np.ndarray,
        bx: float,
        by: float,
    ) -> tuple[list[int], list[int]]:
        """The rows and columns of the ball's pixels, found in its box.

        A ray meets the ball if it passes within ``r`` of its centre, ahead of the camera:
        with ``v`` the camera-to-centre vector and ``d`` the ray's unit direction,
        ``d . v > 0`` and ``|v|^2 - (d . v)^2 < r^2``. A small box is tested ray by ray
        in Python, a large one in NumPy: the same products and sums in the same order,
        so the same pixels.
        """
        r = self.config.ball.radius
        vx, vy, vz = bx - ox, by - oy, r - oz
        rho2 = vx * vx + vy * vy
        if self._boxable and rho2 > r * r:
            rho = math.sqrt(rho2)
            phi = math.atan2(vy, vx) - theta
            phi -= 2 * math.pi * math.floor((phi + math.pi) / (2 * math.pi))  # in [-pi, pi)
            columns = self._box_columns(phi, math.asin(r / rho))
            rows = self._box_rows(math.atan2(vz, rho), math.asin(r / math.sqrt(rho2 + vz * vz)))
        else:  # within the ball's vertical cylinder, or rows past the vertical: test all
            columns, rows = slice(0, self.width_px), slice(0, self.height_px)
        ids = self._column_ids[columns]
        if (rows.stop - rows.start) * len(ids) <= _SMALL_BOX:  # a far ball: ray by ray
            cos_el, sin_el = self._cos_el_list, self._sin_el_list
            k, r2 = vx * vx + vy * vy + vz * vz, r**2
            ids = ids.tolist()
            pairs = zip(c[columns].tolist(), s[columns].tolist(), strict=True)
            across = [vx * cu + vy * su for cu, su in pairs]  # the same sums as below
            hit_rows, hit_columns = [], []
            for v in range(rows.start, rows.stop):
                ce, se = cos_el[v], sin_el[v] * vz
                for u, a in zip(ids, across, strict=True):
                    along = ce * a + se
                    if along > 0 and k - along * along < r2:
                        hit_rows.append(v)
                        hit_columns.append(u)
            return hit_rows, hit_columns
        along = self._cos_el[rows] * (vx * c[columns] + vy * s[columns]) + self._sin_el[rows] * vz
        miss2 = (vx * vx + vy * vy + vz * vz) - along * along
        hit = miss2 < r**2
        hit &= along > 0
        hit_v, hit_u = np.nonzero(hit)
        return (hit_v + rows.start).tolist(), ids[hit_u].tolist()

    def _box_rows(self, elevation: float, half: float) -> slice:
        """The rows whose elevation is within ``half`` of ``elevation`` (rad).

        Widened by :data:`_BOX_MARGIN` of a row: far more than the rounding of the
        per-ray test, so no ray it finds on the ball lies outside.
        """
        h, tilt = self.height_px, math.radians(self.camera_config.tilt_deg)
        middle = (h - 1) / 2
        first = math.ceil(middle - (elevation + half + tilt) / self._per_row - _BOX_MARGIN)
        last = math.floor(middle - (elevation - half + tilt) / self._per_row + _BOX_MARGIN)
        return slice(min(max(first, 0), h), min(max(last + 1, 0), h))

    def _box_columns(self, phi: float, half: float) -> slice | np.ndarray:
        """The columns whose azimuth is within ``half`` of ``phi`` (rad), widened alike."""
        w, per_rad = self.width_px, self._per_rad
        middle = (w - 1) / 2
        if self.camera_config.hfov_deg == 360:  # the columns wrap round at the seam
            first = math.ceil(middle - (phi + half) * per_rad - _BOX_MARGIN)
            last = math.floor(middle - (phi - half) * per_rad + _BOX_MARGIN)
            if last - first + 1 >= w:
                return slice(0, w)
            if first >= 0 and last < w:
                return slice(first, last + 1)
            return np.arange(first, last + 1) % w
        spans = []  # a sector: the ball's azimuth may also be phi - 2 pi or phi + 2 pi
        for shift in (-2 * math.pi, 0.0, 2 * math.pi):
            first = max(math.ceil(middle - (phi + shift + half) * per_rad - _BOX_MARGIN), 0)
            last = min(math.floor(middle - (phi + shift - half) * per_rad + _BOX_MARGIN), w - 1)
            if first <= last:
                spans.append(np.arange(first, last + 1))
        if len(spans) == 1:
            return slice(int(spans[0][0]), int(spans[0][-1]) + 1)
        return np.unique(np.concatenate(spans)) if spans else slice(0, 0)

    def labels(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """What each pixel sees, as codes 0..5 (:mod:`berkeley.cameras.labels`).

        Drawn by what changes (see the module docstring): four runs per column, then
        the ball's pixels in its box.

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's centre (m) and heading (rad).
        ball_xy : (x, y)
            The ball's centre on the ground (m); its centre is ``ball.radius`` high.

        Returns
        -------
        ndarray, shape (camera.height_px, camera.width_px), dtype uint8
            The label image, for a picture (:meth:`render`); :meth:`features` reads the
            same frame's f1..f9 without drawing it.
        """
        scene = self._scene(pose, ball_xy)
        h, w = self.height_px, self.width_px
        codes, edges = self._codes, self._edges
        codes[:, 2] = np.where(scene.c > 0, YELLOW_GOAL, BLUE_GOAL)
        edges[:, 1:4] = scene.edges.T
        runs = np.diff(edges, axis=1)  # per column: sky, wall, goal panel, floor
        out = np.repeat(codes.ravel(), runs.ravel()).reshape(w, h).T.copy()
        out[scene.ball_rows, scene.ball_columns] = BALL
        return out

    @staticmethod
    def _ball_sums(
        scene: _Scene, area: list[int], sum_x: list[int], sum_y: list[int]
    ) -> tuple[int, int, int]:
        """The ball's area and sums of x and y; takes its pixels off the floor's and wall's."""
        rows, columns = scene.ball_rows, scene.ball_columns
        if len(rows) <= _SMALL_BOX:
            last_sky, goal_top, first_floor = scene.edges.tolist()
            for v, u in zip(rows, columns, strict=True):
                band = 1 if v >= first_floor[u] else 2 if last_sky[u] <= v < goal_top[u] else 0
                if band:
                    area[band] -= 1
                    sum_x[band] -= u
                    sum_y[band] -= v
            return len(rows), sum(columns), sum(rows)
        vs, us = np.array(rows), np.array(columns)
        last_sky, goal_top, first_floor = scene.edges[:, us]
        # the band under each of the ball's pixels: 1 floor, 2 wall, 0 sky or goal panel
        band = (vs >= first_floor).view(np.int8) + 2 * ((vs >= last_sky) & (vs < goal_top))
        for k, (n, x, y) in enumerate(
            zip(
                np.bincount(band, minlength=3).tolist(),
                np.bincount(band, us, minlength=3).tolist(),
                np.bincount(band, vs, minlength=3).tolist(),
                strict=True,
            )
        ):
            if k:
                area[k] -= n
                sum_x[k] -= int(x)
                sum_y[k] -= int(y)
        return len(rows), sum(columns), sum(rows)

    def moments(self, pose: Sequence[float], ball_xy: Sequence[float]) -> Moments:
        """Each colour's (count, sum of x, sum of y) in the frame :meth:`labels` draws,
        without drawing it.

        Per column the floor is rows ``first_floor .. H - 1`` and the wall rows
        ``last_sky .. goal_top - 1``, so each band's area and sums of x and y are sums
        of whole runs (``a + (a + 1) + ... + (b - 1) = (b (b - 1) - a (a - 1)) / 2``);
        the ball's pixels are counted in its box and taken off the band each lies on.
        Every sum is of integers, so the result is that of
        :func:`berkeley.features.label_moments` of the labels. The compiled kernel,
        where it is built, computes the same (see the module docstring).

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's centre (m) and heading (rad).
        ball_xy : (x, y)
            The ball's centre on the ground (m).

        Returns
        -------
        list of (int, int, int)
            One per colour of :data:`berkeley.features.COLOURS` (red, green, white).
        """
        if kernel is None or self._kernel is None:
            return self._moments_python(pose, ball_xy)
        bx, by = as_floats("ball_xy", ball_xy, 2)  # validated here, as the Python path does
        x, y, theta = as_floats("pose", pose, 3)
        self._column_headings(theta)  # the kernel reads them from self._cs
        out = np.empty(9, dtype=np.int64)
        self._kernel.moments(x, y, theta, bx, by, out)
        flat = out.tolist()
        return [
            (flat[0], flat[1], flat[2]),
            (flat[3], flat[4], flat[5]),
            (flat[6], flat[7], flat[8]),
        ]

    def _features_python(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """:meth:`features` by the Python path: the reference the kernel equals bit for bit."""
        moments = self._moments_python(pose, ball_xy)
        return from_moments(moments, self.width_px, self.height_px)

    def _moments_python(self, pose: Sequence[float], ball_xy: Sequence[float]) -> Moments:
        """:meth:`moments` in Python."""
        scene = self._scene(pose, ball_xy)
        h, w = self.height_px, self.width_px
        # per edge (last_sky, goal_top, first_floor): its sum over the columns, the same
        # weighted by the column, and the sum of its squares
        (n_sky, x_sky), (n_goal, x_goal), (n_floor, x_floor) = (
            scene.edges @ self._column_sum_matrix
        ).tolist()
        q_sky, q_goal, q_floor = (scene.edges * scene.edges).sum(axis=1).tolist()
        # rows a .. b - 1 sum to T(b) - T(a), T(n) = n (n - 1) / 2 = (n^2 - n) / 2
        area = [0, w * h - n_floor, n_goal - n_sky]  # red, green (floor), white (wall)
        sum_x = [0, h * (w * (w - 1) // 2) - x_floor, x_goal - x_sky]
        sum_y = [
            0,
            (w * h * (h - 1) - q_floor + n_floor) // 2,
            (q_goal - n_goal - q_sky + n_sky) // 2,
        ]
        if scene.ball_rows:
            area[0], sum_x[0], sum_y[0] = self._ball_sums(scene, area, sum_x, sum_y)
        return list(zip(area, sum_x, sum_y, strict=True))
