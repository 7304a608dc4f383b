"""A frozen copy of the cameras as they rendered before the label-image renderer.

The reference that the library's faster renderers must match bit for bit
(tests/test_frozen_cameras.py) and are timed against (benchmarks/bench_camera.py). It is
the library's code of commit 1e4da04 (berkeley/camera.py and berkeley/panorama.py),
unchanged but for three things: the panorama's columns span ``camera.hfov_deg`` (the
sector of :class:`berkeley.config.PanoramaConfig`; 360 gives exactly the old
``2 pi / W`` per column), the pinhole checks its config's class instead of a model
string, and the features are read by three ``cv2.moments`` calls (exact integer sums, the
same numbers as :func:`berkeley.features.blob_features`, test_features.py checks). Do
not edit it to follow the library: it is what "today's features" means.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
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
    PinholeConfig,
    WorldConfig,
)

_SHIFT = 8  # fractional bits of the fixed-point vertex coordinates given to OpenCV
_CLIP_MARGIN_PX = 2.0  # the clipping frustum reaches this far beyond the image's border
_BALL_VERTICES = 32  # vertices of the polygon that draws the ball's outline
_WALL_CLEARANCE = 1e-3  # m: the camera stays at least this far inside the walls

# The unit circle as a polygon for the ball's outline, its radius scaled so that its area
# is the circle's (a regular n-gon of radius rho has area (n / 2) rho^2 sin(2 pi / n)).
_PHI = 2 * np.pi * np.arange(_BALL_VERTICES) / _BALL_VERTICES
_AREA_SCALE = math.sqrt(2 * math.pi / (_BALL_VERTICES * math.sin(2 * math.pi / _BALL_VERTICES)))
_UNIT_CIRCLE = _AREA_SCALE * np.column_stack((np.cos(_PHI), np.sin(_PHI)))

Polygon = list[tuple[float, float, float]]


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


class FrozenPinhole:
    """The robot's forward pinhole camera (see the module docstring for the model).

    Parameters
    ----------
    config : WorldConfig
        The world; ``config.camera`` gives resolution, intrinsics and mounting,
        ``config.field`` the room it looks at, ``config.ball`` the ball's radius.

    """

    def __init__(self, config: WorldConfig) -> None:
        if not isinstance(config, WorldConfig):
            raise TypeError(f"config must be a WorldConfig, got {type(config).__name__}")
        if not isinstance(config.camera, PinholeConfig):
            raise ValueError(
                f"config.camera must be a PinholeConfig for PinholeCamera, got a "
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
        self.width_px = cam.width_px
        self.height_px = cam.height_px
        self.focal_px = cam.focal_px
        self.principal_point = ((cam.width_px - 1) / 2, (cam.height_px - 1) / 2)
        tilt = math.radians(cam.tilt_deg)
        self._cos_tilt, self._sin_tilt = math.cos(tilt), math.sin(tilt)
        self._draw_planes = self._frustum(_CLIP_MARGIN_PX)
        self._view_planes = self._frustum(0.0)
        self._unit_planes = [tuple(np.array(p) / np.linalg.norm(p)) for p in self._draw_planes]
        one = 1 << _SHIFT  # fixed point: pixel coordinates times 2^shift
        self._fixed_intrinsics = tuple(one * k for k in (self.focal_px, *self.principal_point))
        self._walls = np.empty((cam.height_px, cam.width_px, 3), np.uint8)
        self._walls[:] = WHITE
        self._corners, self._faces = self._room_faces()

    # ----------------------------------------------------------------- geometry

    def _frustum(self, margin_px: float) -> list[tuple[float, float, float]]:
        """Inward normals of the four side planes of the view frustum, camera frame."""
        f = self.focal_px
        half_w = self.width_px / 2 + margin_px
        half_h = self.height_px / 2 + margin_px
        # e.g. the left plane: u - c_x >= -half_w  <=>  f X + half_w Z >= 0
        return [(f, 0.0, half_w), (-f, 0.0, half_w), (0.0, f, half_h), (0.0, -f, half_h)]

    def _room_faces(self) -> tuple[np.ndarray, list[tuple[slice, tuple[int, int, int]]]]:
        """The faces drawn over the white walls, in painter's order.

        Returns the corners of all faces as one (n, 3) world array, so one matrix product
        moves them all into the camera frame, and per face its rows and its colour.
        """
        field = self.config.field
        length, width, top = field.length, field.width, field.wall_height
        corners: list[list[float]] = []
        faces = []

        def add(polygon: list[list[float]], colour: tuple[int, int, int]) -> None:
            faces.append((slice(len(corners), len(corners) + len(polygon)), colour))
            corners.extend(polygon)

        if field.goals:
            y0, y1, z = (
                (width - field.goal_width) / 2,
                (width + field.goal_width) / 2,
                field.goal_height,
            )
            add([[0, y0, 0], [0, y1, 0], [0, y1, z], [0, y0, z]], BLUE)
            add([[length, y0, 0], [length, y1, 0], [length, y1, z], [length, y0, z]], YELLOW)
        add([[0, 0, top], [length, 0, top], [length, width, top], [0, width, top]], BACKGROUND)
        add([[0, 0, 0], [length, 0, 0], [length, width, 0], [0, width, 0]], GREEN)  # floor last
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
        x, y, theta = as_floats("pose", pose, 3)
        cam, field = self.config.camera, self.config.field
        c, s = math.cos(theta), math.sin(theta)
        ct, st = self._cos_tilt, self._sin_tilt
        x = min(max(x + cam.forward * c, _WALL_CLEARANCE), field.length - _WALL_CLEARANCE)
        y = min(max(y + cam.forward * s, _WALL_CLEARANCE), field.width - _WALL_CLEARANCE)
        rotation = [
            [s, -c, 0.0],  # X: to the robot's right
            [-st * c, -st * s, -ct],  # Y: down in the image
            [ct * c, ct * s, -st],  # Z: the heading, pitched down by the tilt
        ]
        return np.array([x, y, cam.height]), np.array(rotation)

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

    def _fill(self, image: np.ndarray, polygon: Polygon, colour: tuple[int, int, int]) -> None:
        """Clip a convex polygon (camera frame) to the frustum, project it, fill it."""
        polygon = clip_polygon(polygon, self._draw_planes)
        if len(polygon) < 3:
            return
        f, cx, cy = self._fixed_intrinsics
        fixed = [(round(cx + f * x / z), round(cy + f * y / z)) for x, y, z in polygon]
        cv2.fillConvexPoly(image, np.array(fixed, np.int32), colour, cv2.LINE_8, _SHIFT)

    def _ball_outline(self, centre: Sequence[float]) -> np.ndarray:
        """The circle along which the cone of sight touches the ball, camera frame.

        For a sphere of radius ``r`` whose centre ``c`` is at distance ``D`` from the
        camera, the rays that graze it touch it along a circle of radius
        ``r sqrt(D^2 - r^2) / D`` centred at ``(1 - r^2 / D^2) c``, in the plane
        perpendicular to ``c``. Its image is the ball's exact outline.

        Returns
        -------
        ndarray, shape (_BALL_VERTICES, 3)
            The circle as an area-preserving polygon.
        """
        r = self.config.ball.radius
        x, y, z = centre
        dist = math.sqrt(x * x + y * y + z * z)
        # e1 = centre x (0, 1, 0), normalised: horizontal in the image for a ball ahead,
        # so the polygon is mirror-symmetric about the image column through the ball
        # (fall back to (1, 0, 0) if the ball is straight above or below the camera)
        e1 = (-z, 0.0, x) if x * x + z * z > 1e-12 * dist * dist else (0.0, z, -y)
        norm = math.sqrt(e1[0] ** 2 + e1[1] ** 2 + e1[2] ** 2)
        e1 = (e1[0] / norm, e1[1] / norm, e1[2] / norm)
        e2 = (  # (centre / dist) x e1
            (y * e1[2] - z * e1[1]) / dist,
            (z * e1[0] - x * e1[2]) / dist,
            (x * e1[1] - y * e1[0]) / dist,
        )
        radius = r * math.sqrt(dist * dist - r * r) / dist
        shrink = 1 - r * r / (dist * dist)
        middle = np.array([x * shrink, y * shrink, z * shrink])
        return middle + _UNIT_CIRCLE @ (radius * np.array([e1, e2]))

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

    def _draw_ball(self, image: np.ndarray, centre: Sequence[float]) -> None:
        """Paint the ball whose centre is at ``centre`` (camera frame)."""
        x, y, z = centre
        r = self.config.ball.radius
        if x * x + y * y + z * z <= r * r:  # the camera is inside the ball
            image[:] = RED
            return
        if any(a * x + b * y + c * z < -r for a, b, c in self._unit_planes):
            return  # wholly beyond one side of the frustum (behind the camera, say)
        ellipse = self.ball_ellipse(centre)
        if ellipse is not None and self._inside_image(*ellipse[:3]):  # the common case
            u0, v0, major, minor, ex, ey = ellipse
            axes = np.array([[major * ex, major * ey], [-minor * ey, minor * ex]])
            one = 1 << _SHIFT
            fixed = np.rint(one * (_UNIT_CIRCLE @ axes) + (one * u0, one * v0))
            cv2.fillConvexPoly(image, fixed.astype(np.int32), RED, cv2.LINE_8, _SHIFT)
        else:  # partly out of the image, or beside the camera: clip the outline in 3-D
            self._fill(image, self._ball_outline(centre).tolist(), RED)

    def _inside_image(self, u: float, v: float, radius: float) -> bool:
        """Whether a disc of ``radius`` pixels about (u, v) lies within the clipping margin."""
        low = -0.5 - _CLIP_MARGIN_PX + radius
        return low <= u <= self.width_px - 1 - low and low <= v <= self.height_px - 1 - low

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
            BGR image. The same arguments always give the same image.
        """
        bx, by = as_floats("ball_xy", ball_xy, 2)
        origin, rotation = self.frame(pose)
        image = self._walls.copy()  # white: whatever the faces below leave is a wall
        corners = ((self._corners - origin) @ rotation.T).tolist()
        for rows, colour in self._faces:
            self._fill(image, corners[rows], colour)
        ball = rotation @ (np.array([bx, by, self.config.ball.radius]) - origin)
        self._draw_ball(image, ball.tolist())
        return image


# colour codes of the label image, and the BGR colour of each
_FLOOR, _WALL, _SKY, _BLUE_GOAL, _YELLOW_GOAL, _BALL = range(6)
_PALETTE = np.array([GREEN, WHITE, BACKGROUND, BLUE, YELLOW, RED], dtype=np.uint8)


class FrozenPanorama:
    """The robot's panoramic camera (see the module docstring for the model).

    Parameters
    ----------
    config : WorldConfig
        The world; ``config.camera`` (a :class:`~berkeley.config.PanoramaConfig`) gives
        the resolution, ``hfov_deg``, ``vfov_deg``, ``tilt_deg`` and the mounting;
        ``config.field`` the room, ``config.ball`` the ball's radius.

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


def frozen_features(image_bgr: np.ndarray) -> np.ndarray:
    """f1..f9 of a rendered image: one ``cv2.moments`` per colour (red, green, white)."""
    height, width, _ = image_bgr.shape
    out = []
    for colour in (RED, GREEN, WHITE):
        mask = np.all(image_bgr == colour, axis=2).astype(np.uint8)
        m = cv2.moments(mask, binaryImage=True)
        if m["m00"]:
            out += [m["m10"] / m["m00"], m["m01"] / m["m00"], m["m00"]]
        else:
            out += [(width - 1) / 2, (height - 1) / 2, 0.0]
    return np.array(out, dtype=float)


def frozen_camera(config: WorldConfig) -> FrozenPinhole | FrozenPanorama:
    """The frozen camera of ``config.camera``'s model."""
    if isinstance(config.camera, PanoramaConfig):
        return FrozenPanorama(config)
    return FrozenPinhole(config)


def frozen_look(camera: FrozenPinhole | FrozenPanorama, pose, ball_xy) -> np.ndarray:
    """Today's features: the frozen render read by :func:`frozen_features`."""
    return frozen_features(camera.render(pose, ball_xy))
