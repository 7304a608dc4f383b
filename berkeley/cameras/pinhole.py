"""The robot's forward camera: a pinhole model drawn with OpenCV polygons (Figure 2).

The paper's robot sees the field through one forward camera; section 4.1 reads nine
colour-blob features off its images (:mod:`berkeley.features`). The paper gives no camera
model, so this module fixes one, with every number in :class:`berkeley.config.PinholeConfig`.

The model
---------
The camera sits ``camera.forward`` ahead of the robot's centre along its heading
``theta``, ``camera.height`` above the ground, and is pitched down by ``camera.tilt_deg``
(no roll). It is an ideal pinhole with square pixels: a point at camera coordinates
``(X, Y, Z)`` (X right, Y down, Z along the optical axis) lands on pixel

.. math::

    u = c_x + f X / Z, \\qquad v = c_y + f Y / Z,

with the principal point at the image centre, ``c_x = (W - 1) / 2``, ``c_y = (H - 1) / 2``
(pixel centres sit at integer coordinates, the top-left pixel's centre at ``(0, 0)``),
and focal length ``f = (W / 2) / tan(hfov / 2)`` pixels (:attr:`PinholeConfig.focal_px`).

An example, :data:`berkeley.config.PINHOLE_CAMERA` (the library's first default, kept as
a comparison; the default is :class:`~berkeley.config.PinholeConfig`'s 32 x 24 pinhole,
140 deg wide, which the world search chose): 80 x 60 pixels, horizontal
field of view 90 deg, so ``f = 40`` px, vertical field of view ``2 atan(30 / 40) =
73.7`` deg, principal point ``(39.5, 29.5)``. The camera is 0.35 m high and 0.15 m
ahead of the centre (the robot's front edge), tilted 30 deg down: the horizon lies on
row ``c_y - f tan(30 deg) = 6.4``.

How it draws
------------
The room is a convex box open at the top, and the camera is inside it, so every ray of
sight leaves through exactly one of: the green floor, the open top (colour
``BACKGROUND``), or one of the four white walls. The renderer therefore fills the label
image (:mod:`berkeley.cameras.labels`) with the wall's code, paints the goals on it
(panels on the short walls), then the projections of the open top and of the floor,
then the ball, which stands inside the room in front of everything. No two of these
overlap except the ball, so painter's order is exact. :meth:`PinholeCamera.render`
draws the same polygons in the regions' colours for a picture; the features read the
labels.

Each face is clipped in 3-D against the four planes of the view frustum (Sutherland and
Hodgman's polygon clipping, :func:`clip_polygon`), which also removes everything behind
the camera, then projected and filled with ``cv2.fillConvexPoly`` in fixed point
(``shift`` = 8 fractional bits) for sub-pixel accuracy. Edges are not antialiased, so
every pixel has exactly one of the scene's regions. OpenCV paints every pixel that a
polygon's outline passes through as well as those whose centres lie inside, so each
region comes out about half a pixel wider all round than the exact projection (a ball
of radius 3 px covers 38 to 45 pixels, not 28; one of radius 10 px, 341 to 353, not
314). The bias grows with a region's perimeter, the same way in every image, so an
area still falls strictly as its object moves away.

The ball is drawn from its exact outline. When it lies wholly in front of the camera,
its image is an ellipse with closed-form centre and axes (:meth:`PinholeCamera.ball_ellipse`),
drawn as a 32-gon: the inscribed one, scaled up by 0.3 % so that its area equals the
ellipse's. When it is partly out of the image or beside the
camera, the circle along which the grazing rays touch the sphere is clipped to the
frustum like the faces (its image is then not always an ellipse). A ball behind the
camera is not drawn; a camera inside the ball sees only red.

The camera never sits in a wall: :func:`berkeley.cameras.mount.camera_origin` moves it
back to 1 mm inside the field if the robot's centre is that close.

Two paths to the same polygons
------------------------------
A frame is drawn in two steps: its polygons (the camera's frame, the faces moved into
it, clipped and projected to fixed point, the ball's polygon), then one
``cv2.fillConvexPoly`` per polygon. The polygons come from a compiled kernel
(``_pinhole_kernel.c``, an optional extension that ``pip install`` builds) if it is
there, else from the plain-Python reference (:meth:`PinholeCamera._reference_polygons`);
OpenCV fills them either way. The two give the same polygons bit for bit
(``tests/test_pinhole_kernel.py``): the kernel does the reference's operations in its
order (``+ - * /``, ``sqrt``, and the same ``cos`` and ``sin`` of the C library; Python's
``round`` is C's ``nearbyint``, both round half to even), and neither uses a matrix
product: every product of a vector and the rotation is written as an explicit sum in
a fixed order. A NumPy matrix product hands the sum to the BLAS, whose kernel the CPU
picks at run time (OpenBLAS fuses multiply-adds on some), so its last bits, and now and
then a vertex, would depend on the machine; the explicit sums do not.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, cast

import cv2
import numpy as np

from berkeley import _kernels
from berkeley._validate import as_floats
from berkeley.cameras.base import Camera, register
from berkeley.cameras.mount import WALL_CLEARANCE, camera_origin
from berkeley.config import (
    BALL,
    BLUE_GOAL,
    FLOOR,
    REGION_COLOURS,
    SKY,
    WALL,
    YELLOW_GOAL,
    PinholeConfig,
    WorldConfig,
)
from berkeley.features import Moments, label_moments

# the compiled polygons, where built (pip install, scripts/build_kernels.py) from
# today's C source; else None, and the Python path runs
kernel = _kernels.load("cameras._pinhole_kernel")

_SHIFT = 8  # fractional bits of the fixed-point vertex coordinates given to OpenCV
_CLIP_MARGIN_PX = 2.0  # the clipping frustum reaches this far beyond the image's border
_BALL_VERTICES = 32  # vertices of the polygon that draws the ball's outline

# The unit circle as a polygon for the ball's outline, its radius scaled so that its area
# is the circle's (a regular n-gon of radius rho has area (n / 2) rho^2 sin(2 pi / n)).
_PHI = 2 * np.pi * np.arange(_BALL_VERTICES) / _BALL_VERTICES
_AREA_SCALE = math.sqrt(2 * math.pi / (_BALL_VERTICES * math.sin(2 * math.pi / _BALL_VERTICES)))
_UNIT_CIRCLE = _AREA_SCALE * np.column_stack((np.cos(_PHI), np.sin(_PHI)))
_CIRCLE_ROWS: tuple[tuple[float, float], ...] = tuple(map(tuple, _UNIT_CIRCLE.tolist()))
# room for the fixed-point vertices of one frame: each pass of the clipper at most doubles
# a polygon (it keeps every vertex and adds one per crossing edge), so four faces of 4
# corners and the ball's 32-gon give at most 4 * 64 + 512 = 768 vertices
_MAX_VERTICES = 1024

Polygon = list[tuple[float, float, float]]
Rotation = tuple[tuple[float, float, float], ...]
# one frame's polygons: the code the image starts as, the fixed-point vertices of all
# polygons as one (n, 2) int32 array, and per polygon its rows (start, stop) and its code
Polygons = tuple[int, np.ndarray, tuple[tuple[int, int, int], ...]]
# the inks a frame is drawn in, indexed by region code: the codes themselves (the label
# image), or their BGR colours (the picture)
_LABELS: tuple[int, ...] = tuple(range(len(REGION_COLOURS)))
_COLOURS: tuple[tuple[int, int, int], ...] = REGION_COLOURS


def clip_polygon(polygon: Polygon, planes: Sequence[Sequence[float]]) -> Polygon:
    """Clip a convex 3-D polygon to the half-spaces ``a x + b y + c z >= 0``.

    Sutherland and Hodgman's algorithm: walk around the polygon once per plane, keep
    the vertices inside, and put a new vertex where an edge crosses the plane. Plain
    Python, because the polygons are small (a few vertices) and numpy's per-call cost
    would dominate.

    Parameters
    ----------
    polygon : list of (x, y, z)
        Vertices in order around a convex polygon.
    planes : sequence of (a, b, c)
        Inward normals of planes through the origin.

    Returns
    -------
    list of (x, y, z)
        The clipped polygon, empty if nothing is left.
    """
    for a, b, c in planes:
        d = [a * x + b * y + c * z for x, y, z in polygon]
        if not d or min(d) >= 0:  # nothing left, or nothing to cut by this plane
            continue
        if max(d) < 0:
            return []
        kept = []
        (px, py, pz), dp = polygon[-1], d[-1]
        for (qx, qy, qz), dq in zip(polygon, d, strict=True):
            if (dp >= 0) != (dq >= 0):  # the edge p -> q crosses: cut it where d = 0
                t = dp / (dp - dq)
                kept.append((px + t * (qx - px), py + t * (qy - py), pz + t * (qz - pz)))
            if dq >= 0:
                kept.append((qx, qy, qz))
            px, py, pz, dp = qx, qy, qz, dq
        polygon = kept
    return polygon


@register
class PinholeCamera(Camera):
    """The robot's forward pinhole camera (see the module docstring for the model).

    Parameters
    ----------
    config : WorldConfig
        The world; ``config.camera`` gives resolution, intrinsics and mounting,
        ``config.field`` the room it looks at, ``config.ball`` the ball's radius.

    Examples
    --------
    >>> from berkeley.config import PINHOLE_CAMERA, WorldConfig
    >>> camera = PinholeCamera(WorldConfig(camera=PINHOLE_CAMERA))
    >>> camera.render((1.0, 1.2, 0.0), (2.0, 1.2)).shape
    (60, 80, 3)
    """

    config_type = PinholeConfig

    def __init__(self, config: WorldConfig) -> None:
        super().__init__(config)
        cam = cast(PinholeConfig, config.camera)  # Camera.__init__ checked its type
        self.focal_px = cam.focal_px
        self.principal_point = ((cam.width_px - 1) / 2, (cam.height_px - 1) / 2)
        tilt = math.radians(cam.tilt_deg)
        self._cos_tilt, self._sin_tilt = math.cos(tilt), math.sin(tilt)
        self._draw_planes = self._frustum(_CLIP_MARGIN_PX)
        self._view_planes = self._frustum(0.0)
        self._unit_planes = [tuple(np.array(p) / np.linalg.norm(p)) for p in self._draw_planes]
        one = 1 << _SHIFT  # fixed point: pixel coordinates times 2^shift
        self._fixed_intrinsics = tuple(one * k for k in (self.focal_px, *self.principal_point))
        # what the faces below leave is a wall: as a label image, and as a BGR picture
        self._blank = {
            _LABELS: np.full((cam.height_px, cam.width_px), WALL, np.uint8),
            _COLOURS: np.empty((cam.height_px, cam.width_px, 3), np.uint8),
        }
        self._blank[_COLOURS][:] = REGION_COLOURS[WALL]
        self._corners, self._faces = self._room_faces()
        corners = self._corners.tolist()  # per face its corners as tuples, and its code
        self._face_corners = [
            (tuple(map(tuple, corners[rows])), code) for rows, code in self._faces
        ]
        self._unit_planes = [tuple(map(float, p)) for p in self._unit_planes]
        self._kernel_params = self._pack_kernel_params()

    # ----------------------------------------------------------------- geometry

    def _frustum(self, margin_px: float) -> list[tuple[float, float, float]]:
        """Inward normals of the four side planes of the view frustum, camera frame."""
        f = self.focal_px
        half_w = self.width_px / 2 + margin_px
        half_h = self.height_px / 2 + margin_px
        # e.g. the left plane: u - c_x >= -half_w  <=>  f X + half_w Z >= 0
        return [(f, 0.0, half_w), (-f, 0.0, half_w), (0.0, f, half_h), (0.0, -f, half_h)]

    def _room_faces(self) -> tuple[np.ndarray, list[tuple[slice, int]]]:
        """The faces drawn over the white walls, in painter's order.

        Returns the corners of all faces as one (n, 3) world array, so one matrix product
        moves them all into the camera frame, and per face its rows and its label.
        """
        field = self.config.field
        length, width, top = field.length, field.width, field.wall_height
        corners: list[list[float]] = []
        faces = []

        def add(polygon: list[list[float]], code: int) -> None:
            faces.append((slice(len(corners), len(corners) + len(polygon)), code))
            corners.extend(polygon)

        if field.goals:
            y0, y1, z = (
                (width - field.goal_width) / 2,
                (width + field.goal_width) / 2,
                field.goal_height,
            )
            add([[0, y0, 0], [0, y1, 0], [0, y1, z], [0, y0, z]], BLUE_GOAL)
            add([[length, y0, 0], [length, y1, 0], [length, y1, z], [length, y0, z]], YELLOW_GOAL)
        add([[0, 0, top], [length, 0, top], [length, width, top], [0, width, top]], SKY)
        add([[0, 0, 0], [length, 0, 0], [length, width, 0], [0, width, 0]], FLOOR)  # floor last
        return np.array(corners, dtype=float), faces

    def frame(self, pose: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """The camera's position and orientation for a robot pose.

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's centre (m) and heading (rad, counter-clockwise from +x).

        Returns
        -------
        origin : ndarray, shape (3,)
            The camera's centre in world coordinates (m), clamped 1 mm inside the walls.
        rotation : ndarray, shape (3, 3)
            Rows are the camera's X (right), Y (down) and Z (optical axis) axes in world
            coordinates, so ``rotation @ (p - origin)`` is ``p`` in the camera frame.
        """
        origin, rotation = self._pose_frame(*as_floats("pose", pose, 3))
        return np.array(origin), np.array(rotation)

    def _pose_frame(
        self, x: float, y: float, theta: float
    ) -> tuple[tuple[float, float, float], Rotation]:
        """:meth:`frame` of a checked pose, as tuples (the arithmetic the kernel repeats)."""
        c, s = math.cos(theta), math.sin(theta)
        ct, st = self._cos_tilt, self._sin_tilt
        rotation = (
            (s, -c, 0.0),  # X: to the robot's right
            (-st * c, -st * s, -ct),  # Y: down in the image
            (ct * c, ct * s, -st),  # Z: the heading, pitched down by the tilt
        )
        return camera_origin(self.config, x, y, c, s), rotation

    def project(self, pose: Sequence[float], points: np.ndarray) -> np.ndarray:
        """Pixel coordinates of world points seen from ``pose`` (pinhole, no clipping).

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's pose.
        points : array_like, shape (3,) or (n, 3)
            World points (x, y, z) in metres.

        Returns
        -------
        ndarray, shape (2,) or (n, 2)
            ``(u, v)`` per point: image x right, y down, pixel centres at integers.
            Points on or behind the camera's image plane (``Z <= 0``) give NaN; points
            in front but outside the image give coordinates outside it.
        """
        pts = np.asarray(points, dtype=float)
        if pts.shape[-1:] != (3,) or pts.ndim not in (1, 2) or not np.isfinite(pts).all():
            raise ValueError(
                f"points must be finite world points of shape (3,) or (n, 3), got shape {pts.shape}"
            )
        origin, rotation = self.frame(pose)
        cam_xyz = (pts.reshape(-1, 3) - origin) @ rotation.T
        z = cam_xyz[:, 2:]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = self.focal_px * cam_xyz[:, :2] / z + self.principal_point
        uv[z[:, 0] <= 0] = np.nan
        return uv.reshape(pts.shape[:-1] + (2,))

    def ground_footprint(self, pose: Sequence[float]) -> np.ndarray:
        """The part of the floor inside the image, as a world polygon.

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's pose.

        Returns
        -------
        ndarray, shape (n, 2)
            Vertices (x, y) in metres of the convex polygon of floor the camera sees
            (the green region of :meth:`render`); shape (0, 2) if it sees none.
        """
        origin, rotation = self.frame(pose)
        floor = self._corners[self._faces[-1][0]]
        seen = clip_polygon(((floor - origin) @ rotation.T).tolist(), self._view_planes)
        return (np.array(seen, dtype=float).reshape(-1, 3) @ rotation + origin)[:, :2]

    # ------------------------------------------------------------------ drawing

    def _project_clipped(
        self,
        polygon: Polygon,
        code: int,
        fixed: list[tuple[int, int]],
        spans: list[tuple[int, int, int]],
    ) -> None:
        """Clip a convex polygon (camera frame) to the frustum, project it to fixed point,
        and append its vertices to ``fixed`` and its rows and ``code`` to ``spans``."""
        polygon = clip_polygon(polygon, self._draw_planes)
        if len(polygon) < 3:
            return
        f, cx, cy = self._fixed_intrinsics
        start = len(fixed)
        fixed += [(round(cx + f * x / z), round(cy + f * y / z)) for x, y, z in polygon]
        spans.append((start, len(fixed), code))

    def _ball_outline(self, centre: Sequence[float]) -> Polygon:
        """The circle along which the cone of sight touches the ball, camera frame.

        For a sphere of radius ``r`` whose centre ``c`` is at distance ``D`` from the
        camera, the rays that graze it touch it along a circle of radius
        ``r sqrt(D^2 - r^2) / D`` centred at ``(1 - r^2 / D^2) c``, in the plane
        perpendicular to ``c``. Its image is the ball's exact outline.

        Returns
        -------
        list of (x, y, z)
            The circle as an area-preserving polygon of ``_BALL_VERTICES`` vertices.
        """
        r = self.config.ball.radius
        x, y, z = centre
        dist = math.sqrt(x * x + y * y + z * z)
        # e1 = centre x (0, 1, 0), normalised: horizontal in the image for a ball ahead,
        # so the polygon is mirror-symmetric about the image column through the ball
        # (fall back to (1, 0, 0) if the ball is straight above or below the camera)
        e1 = (-z, 0.0, x) if x * x + z * z > 1e-12 * dist * dist else (0.0, z, -y)
        norm = math.sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2])
        e1 = (e1[0] / norm, e1[1] / norm, e1[2] / norm)
        e2 = (  # (centre / dist) x e1
            (y * e1[2] - z * e1[1]) / dist,
            (z * e1[0] - x * e1[2]) / dist,
            (x * e1[1] - y * e1[0]) / dist,
        )
        radius = r * math.sqrt(dist * dist - r * r) / dist
        shrink = 1 - r * r / (dist * dist)
        mx, my, mz = x * shrink, y * shrink, z * shrink
        ax, ay, az = radius * e1[0], radius * e1[1], radius * e1[2]
        bx, by, bz = radius * e2[0], radius * e2[1], radius * e2[2]
        return [
            (mx + (cu * ax + su * bx), my + (cu * ay + su * by), mz + (cu * az + su * bz))
            for cu, su in _CIRCLE_ROWS
        ]

    def ball_ellipse(self, centre: Sequence[float]) -> tuple[float, ...] | None:
        """The ellipse that is the ball's image, if the ball is wholly in front.

        A sphere of radius ``r`` with camera-frame centre ``(x, y, z)``, ``z > r``, images
        to an ellipse: with ``A = z^2 - r^2``, ``s^2 = x^2 + y^2 + A`` (squared length of
        a tangent from the camera) and ``rho = sqrt(x^2 + y^2)``, its centre lies
        ``f rho z / A`` pixels from the principal point towards ``(x, y)``, its semi-axis
        along that direction is ``f r s / A`` and the other ``f r / sqrt(A)``. (Write the
        cone of grazing rays, ``(d . c)^2 = s^2 |d|^2``, for ``d = (u, v, f)`` and
        complete the square.)

        Parameters
        ----------
        centre : (x, y, z)
            The ball's centre in the camera frame (m).

        Returns
        -------
        (u0, v0, major, minor, ex, ey) or None
            Centre (pixels), semi-axes (pixels) and the unit direction ``(ex, ey)`` of the
            major axis; None if part of the ball lies level with or behind the camera,
            where its outline is no ellipse.
        """
        x, y, z = centre
        r = self.config.ball.radius
        a = z * z - r * r
        if z <= r or a <= 0:
            return None
        rho2 = x * x + y * y
        f, (cx, cy) = self.focal_px, self.principal_point
        k = f * z / a
        major, minor = f * r * math.sqrt(rho2 + a) / a, f * r / math.sqrt(a)
        rho = math.sqrt(rho2)
        ex, ey = (x / rho, y / rho) if rho > 0 else (1.0, 0.0)
        return cx + k * x, cy + k * y, major, minor, ex, ey

    def _ball_polygon(
        self,
        centre: Sequence[float],
        fixed: list[tuple[int, int]],
        spans: list[tuple[int, int, int]],
    ) -> int:
        """Append the ball's polygon (centre in the camera frame) to ``fixed`` and
        ``spans``; return the code the image starts as: BALL if the camera is inside the
        ball (then nothing else is drawn: ``fixed`` and ``spans`` are emptied), else WALL."""
        x, y, z = centre
        r = self.config.ball.radius
        if x * x + y * y + z * z <= r * r:  # the camera is inside the ball
            fixed.clear()
            spans.clear()
            return BALL
        if any(a * x + b * y + c * z < -r for a, b, c in self._unit_planes):
            return WALL  # wholly beyond one side of the frustum (behind the camera, say)
        ellipse = self.ball_ellipse(centre)
        if ellipse is not None and self._inside_image(*ellipse[:3]):  # the common case
            u0, v0, major, minor, ex, ey = ellipse
            a00, a01, a10, a11 = major * ex, major * ey, -minor * ey, minor * ex
            one = 1 << _SHIFT
            ou, ov = one * u0, one * v0
            start = len(fixed)
            fixed += [
                (round(one * (cu * a00 + su * a10) + ou), round(one * (cu * a01 + su * a11) + ov))
                for cu, su in _CIRCLE_ROWS
            ]
            spans.append((start, len(fixed), BALL))
        else:  # partly out of the image, or beside the camera: clip the outline in 3-D
            self._project_clipped(self._ball_outline(centre), BALL, fixed, spans)
        return WALL

    def _inside_image(self, u: float, v: float, radius: float) -> bool:
        """Whether a disc of ``radius`` pixels about (u, v) lies within the clipping margin."""
        low = -0.5 - _CLIP_MARGIN_PX + radius
        return low <= u <= self.width_px - 1 - low and low <= v <= self.height_px - 1 - low

    def labels(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """What each pixel sees, as codes 0..5 (:mod:`berkeley.cameras.labels`).

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's centre (m) and heading (rad).
        ball_xy : (x, y)
            The ball's centre on the ground (m); it rests on the floor, so its centre is
            ``ball.radius`` high.

        Returns
        -------
        ndarray, shape (camera.height_px, camera.width_px), dtype uint8
            The label image; :func:`berkeley.features.label_features` reads f1..f9 off it.
        """
        return self._draw(pose, ball_xy, _LABELS)

    def _draw(
        self, pose: Sequence[float], ball_xy: Sequence[float], inks: tuple[Any, ...]
    ) -> np.ndarray:
        """Draw the frame with ``inks[code]`` for each region: codes, or BGR colours."""
        bx, by = as_floats("ball_xy", ball_xy, 2)
        x, y, theta = as_floats("pose", pose, 3)
        background, vertices, spans = self._polygons(x, y, theta, bx, by)
        image = self._blank[inks].copy()
        if background != WALL:  # the camera is inside the ball
            image[:] = inks[background]
        for start, stop, code in spans:
            cv2.fillConvexPoly(image, vertices[start:stop], inks[code], cv2.LINE_8, _SHIFT)
        return image

    def _polygons(self, x: float, y: float, theta: float, bx: float, by: float) -> Polygons:
        """One frame's polygons (:data:`Polygons`), from the kernel if it is built."""
        if kernel is None:
            return self._reference_polygons(x, y, theta, bx, by)
        vertices = np.empty((_MAX_VERTICES, 2), np.int32)
        background, spans = kernel.polygons(self._kernel_params, vertices, x, y, theta, bx, by)
        return background, vertices, spans

    def _reference_polygons(
        self, x: float, y: float, theta: float, bx: float, by: float
    ) -> Polygons:
        """One frame's polygons in Python: the reference the kernel repeats bit for bit.

        The room's faces in painter's order, then the ball. Every product with the
        rotation or the ball's axes is an explicit sum in a fixed order, not a matrix
        product, so that the camera's arithmetic does not depend on the BLAS kernel the
        CPU picks (and the kernel can repeat it); squares are products, not ``**`` (C's
        ``pow``). The golden scenes (``tests/test_golden_scenes.py``) hold its frames.
        """
        (ox, oy, oz), rotation = self._pose_frame(x, y, theta)
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation

        def to_camera(px: float, py: float, pz: float) -> tuple[float, float, float]:
            dx, dy, dz = px - ox, py - oy, pz - oz
            return (
                r00 * dx + r01 * dy + r02 * dz,
                r10 * dx + r11 * dy + r12 * dz,
                r20 * dx + r21 * dy + r22 * dz,
            )

        fixed: list[tuple[int, int]] = []
        spans: list[tuple[int, int, int]] = []
        for corners, code in self._face_corners:
            self._project_clipped([to_camera(*p) for p in corners], code, fixed, spans)
        background = self._ball_polygon(to_camera(bx, by, self.config.ball.radius), fixed, spans)
        return background, np.array(fixed, np.int32).reshape(-1, 2), tuple(spans)

    def _pack_kernel_params(self) -> bytes:
        """The camera's constants as the kernel reads them (``struct Params`` in
        ``_pinhole_kernel.c``): float64s, in this order."""
        cam, field = self.config.camera, self.config.field
        head = [
            cam.forward, field.length, field.width, cam.height, self._cos_tilt,
            self._sin_tilt, WALL_CLEARANCE, self.config.ball.radius, self.focal_px,
            *self.principal_point, *self._fixed_intrinsics, float(1 << _SHIFT),
            float(self.width_px), float(self.height_px), _CLIP_MARGIN_PX,
            float(WALL), float(BALL),
        ]  # fmt: skip
        planes = [v for plane in (*self._draw_planes, *self._unit_planes) for v in plane]
        faces = [len(self._face_corners)]
        for corners, code in self._face_corners:
            if len(corners) != 4:
                raise ValueError(f"the kernel draws faces of 4 corners, got {len(corners)}")
            faces += [code, *(v for corner in corners for v in corner)]
        return np.array(head + planes + _UNIT_CIRCLE.ravel().tolist() + faces, float).tobytes()

    def moments(self, pose: Sequence[float], ball_xy: Sequence[float]) -> Moments:
        """Each colour's (count, sum of x, sum of y) in the frame:
        :func:`berkeley.features.label_moments` of :meth:`labels`."""
        return label_moments(self.labels(pose, ball_xy))

    def render(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """The camera image at a robot pose with the ball at ``ball_xy``.

        Parameters
        ----------
        pose : (x, y, theta)
            The robot's centre (m) and heading (rad).
        ball_xy : (x, y)
            The ball's centre on the ground (m); it rests on the floor, so its centre is
            ``ball.radius`` high.

        Returns
        -------
        ndarray, shape (camera.height_px, camera.width_px, 3), dtype uint8
            BGR image: :meth:`labels` in the regions' colours (drawn in them
            directly, the same pixels). The same arguments always give the same image.
        """
        return self._draw(pose, ball_xy, _COLOURS)
