"""A top-down view of the field: robot, ball, camera wedge and trajectory (Figures 2, 5).

The paper shows its simulator from above (Figure 2, left) and one learned action series
reaching the ball (Figure 5). :func:`render_topdown` draws both kinds of picture with
OpenCV: the green field inside its white walls, the two goals, the red ball, the robot
as an oriented rectangle with its bumper's sensors marked along the front edge, the
floor the camera sees (a translucent wedge,
:meth:`~berkeley.cameras.Camera.ground_footprint`; none for a camera that sees all
round), and an optional trajectory of (x, y) points.

World x runs to the right and world y upwards (the image's rows are flipped), so the
picture reads like the paper's figures and like a matplotlib plot of the same points.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import ArrayLike

from berkeley._validate import as_floats, check_instance, check_range
from berkeley.cameras import Camera, make_camera
from berkeley.config import BLUE, GREEN, RED, WHITE, YELLOW, WorldConfig

MARGIN_M = 0.1  # m of surround drawn outside the walls
SURROUND = (90, 90, 90)  # BGR: outside the field
ROBOT = (60, 60, 60)  # BGR: the robot's body
SENSOR = (0, 200, 255)  # BGR: the bumper's sensors (orange)
WEDGE = (255, 255, 0)  # BGR: the floor the camera sees (cyan), blended
TRAJECTORY = (200, 0, 200)  # BGR: the path (magenta)
_SHIFT = 4  # fractional bits of fixed-point coordinates for OpenCV


class _Canvas:
    """World metres -> fixed-point pixel coordinates of the top-down image."""

    def __init__(self, config: WorldConfig, scale: float) -> None:
        self.scale = scale
        self.width = int(round((config.field.length + 2 * MARGIN_M) * scale))
        self.height = int(round((config.field.width + 2 * MARGIN_M) * scale))

    def px(self, xy: ArrayLike) -> np.ndarray:
        """Fixed-point pixel coordinates of world points, shape (n, 2) int32."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        u = (xy[:, 0] + MARGIN_M) * self.scale
        v = self.height - 1 - (xy[:, 1] + MARGIN_M) * self.scale
        return np.rint(np.column_stack((u, v)) * (1 << _SHIFT)).astype(np.int32)

    def length(self, metres: float) -> int:
        """A length in fixed-point pixels."""
        return int(round(metres * self.scale * (1 << _SHIFT)))


def extent(config: WorldConfig) -> tuple[float, float, float, float]:
    """Where :func:`render_topdown`'s image lies in field coordinates (m): matplotlib's
    ``imshow(image, extent=extent(config))`` then plots on it in metres.

    Examples
    --------
    >>> [round(v, 3) for v in extent(WorldConfig())]  # 4.43 x 3.943 m, 0.1 m round it
    [-0.1, 4.53, -0.1, 4.043]
    """
    field = check_instance("config", config, WorldConfig).field
    return (-MARGIN_M, field.length + MARGIN_M, -MARGIN_M, field.width + MARGIN_M)


def robot_outline(config: WorldConfig, pose: Sequence[float]) -> np.ndarray:
    """The robot's rectangle in field coordinates (m), shape (4, 2), front edge first.

    Corner 0 is the front right, corner 1 the front left (the bumper runs between them),
    then the back left and the back right: a polygon to draw, e.g. with matplotlib's
    ``Polygon(robot_outline(config, pose))``.

    Parameters
    ----------
    config : WorldConfig
        The world (the robot's length and width).
    pose : (x, y, theta)
        The robot's centre (m) and heading (rad).
    """
    check_instance("config", config, WorldConfig)
    x, y, theta = as_floats("pose", pose, 3)
    half_l, half_w = config.robot.length / 2, config.robot.width / 2
    local = np.array([[half_l, -half_w], [half_l, half_w], [-half_l, half_w], [-half_l, -half_w]])
    c, s = np.cos(theta), np.sin(theta)
    return local @ np.array([[c, s], [-s, c]]) + (x, y)


def _draw_walls(image: np.ndarray, canvas: _Canvas, config: WorldConfig) -> None:
    """The white walls and the two goals (drawn over the ground and the wedge)."""
    field = config.field
    corners = canvas.px([(0, 0), (field.length, 0), (field.length, field.width), (0, field.width)])
    thick = max(2, int(0.03 * canvas.scale))
    cv2.polylines(image, [corners], True, WHITE, thick, cv2.LINE_AA, _SHIFT)
    if field.goals:
        y0, y1 = (field.width - field.goal_width) / 2, (field.width + field.goal_width) / 2
        for x, colour in ((0.0, BLUE), (field.length, YELLOW)):
            ends = canvas.px([(x, y0), (x, y1)])
            cv2.line(image, tuple(ends[0]), tuple(ends[1]), colour, 2 * thick, cv2.LINE_AA, _SHIFT)


@functools.lru_cache(maxsize=8)
def _camera(config: WorldConfig) -> Camera:
    """The world's camera, built once per config (a frame of a player draws many)."""
    return make_camera(config)


def _draw_wedge(image: np.ndarray, canvas: _Canvas, footprint: np.ndarray) -> None:
    if len(footprint) < 3:
        return
    overlay = image.copy()
    cv2.fillConvexPoly(overlay, canvas.px(footprint), WEDGE, cv2.LINE_AA, _SHIFT)
    cv2.addWeighted(overlay, 0.35, image, 0.65, 0, dst=image)


def _draw_robot(
    image: np.ndarray, canvas: _Canvas, config: WorldConfig, pose: tuple[float, float, float]
) -> None:
    outline = robot_outline(config, pose)
    cv2.fillConvexPoly(image, canvas.px(outline), ROBOT, cv2.LINE_AA, _SHIFT)
    # the bumper: n sensors evenly spread along the front edge (corner 0 to corner 1)
    n = config.robot.n_sensors
    share = (np.arange(n) + 0.5) / n
    sensors = outline[0] + share[:, None] * (outline[1] - outline[0])
    radius = max(canvas.length(config.robot.width / (2.5 * n)), 1 << _SHIFT)
    for point in canvas.px(sensors):
        cv2.circle(image, tuple(point), radius, SENSOR, -1, cv2.LINE_AA, _SHIFT)


def render_topdown(
    config: WorldConfig,
    pose: Sequence[float],
    ball_xy: Sequence[float],
    trajectory: np.ndarray | Sequence[Sequence[float]] | None = None,
    *,
    scale_px_per_m: float = 150,
) -> np.ndarray:
    """The field seen from above, with the robot, the ball and optionally a path.

    Parameters
    ----------
    config : WorldConfig
        The world (field, robot, ball and camera sizes).
    pose : (x, y, theta)
        The robot's centre (m) and heading (rad).
    ball_xy : (x, y)
        The ball's centre (m).
    trajectory : array_like, shape (n, 2), optional
        Points (x, y) in metres, drawn as a polyline (e.g. the robot's centre along an
        action series, Figure 5).
    scale_px_per_m : float, keyword-only
        Pixels per metre; the image is ``(width + 0.2 m) x (length + 0.2 m)`` at this scale.

    Returns
    -------
    ndarray, shape (rows, columns, 3), dtype uint8
        An RGB image (not BGR: it goes to matplotlib, notebooks and ``Env.render``).
    """
    check_instance("config", config, WorldConfig)
    pose = as_floats("pose", pose, 3)
    ball_xy = as_floats("ball_xy", ball_xy, 2)
    scale = check_range("scale_px_per_m", scale_px_per_m, 10, 2000)
    canvas = _Canvas(config, scale)
    image = np.empty((canvas.height, canvas.width, 3), np.uint8)
    image[:] = SURROUND
    field = config.field
    ground = [(0, 0), (field.length, 0), (field.length, field.width), (0, field.width)]
    cv2.fillConvexPoly(image, canvas.px(ground), GREEN, cv2.LINE_AA, _SHIFT)
    footprint = _camera(config).ground_footprint(pose)  # None: it sees all round
    if footprint is not None:
        _draw_wedge(image, canvas, footprint)
    _draw_walls(image, canvas, config)
    if trajectory is not None:
        try:
            path = np.asarray(trajectory, dtype=float)
        except (TypeError, ValueError):
            path = np.empty(0)
        if path.ndim != 2 or path.shape[1] != 2 or not np.isfinite(path).all():
            raise ValueError(
                f"trajectory must be finite (x, y) points, shape (n, 2), got {path.shape}"
            )
        thick = max(1, int(0.015 * canvas.scale))
        cv2.polylines(image, [canvas.px(path)], False, TRAJECTORY, thick, cv2.LINE_AA, _SHIFT)
    cv2.circle(
        image,
        tuple(canvas.px(ball_xy)[0]),
        canvas.length(config.ball.radius),
        RED,
        -1,
        cv2.LINE_AA,
        _SHIFT,
    )
    _draw_robot(image, canvas, config, pose)
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
