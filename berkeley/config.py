"""Every size and constant of the simulated world, in one frozen object.

The paper (section 4) leaves the world's geometry open: field, robot and ball sizes,
the camera, how long an action lasts. This module fixes them. Units are SI throughout:
metres, seconds, kilograms, radians (angles given in degrees say so in their name).

Coordinates: the field spans ``0 <= x <= field.length`` and ``0 <= y <= field.width``;
a pose ``(x, y, theta)`` has ``theta`` counter-clockwise from the +x axis. The robot's
camera and bumper face along ``theta``.

A config is frozen: change it with :func:`dataclasses.replace` or
:meth:`WorldConfig.replace`, which validate again. :meth:`WorldConfig.to_dict` is what
caches hash, so every parameter that shapes a dataset is part of its key.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

from berkeley._validate import (
    check_bool,
    check_instance,
    check_int,
    check_positive,
    check_range,
    fail,
    require,
)

# The paper's five actions (section 4, Figure 3): (left, right) wheel speeds as a
# fraction of the maximum wheel speed. a1 and a5 pivot about one stopped wheel.
ACTIONS: tuple[tuple[float, float], ...] = (
    (0.0, 1.0),  # a1: pivot left about the left wheel
    (0.5, 1.0),  # a2: arc left
    (1.0, 1.0),  # a3: straight ahead
    (1.0, 0.5),  # a4: arc right
    (1.0, 0.0),  # a5: pivot right about the right wheel
)
ACTION_NAMES: tuple[str, ...] = ("a1", "a2", "a3", "a4", "a5")

# Colours of the rendered world, BGR (OpenCV's order). The paper's Table 1: objects are
# coloured by their physical property.
GREEN: tuple[int, int, int] = (0, 160, 0)  # ground: horizontal plane
WHITE: tuple[int, int, int] = (255, 255, 255)  # walls: heavy, vertical plane
RED: tuple[int, int, int] = (0, 0, 255)  # ball: light, globe
BLUE: tuple[int, int, int] = (255, 0, 0)  # one goal (not a feature)
YELLOW: tuple[int, int, int] = (0, 255, 255)  # the other goal (not a feature)
BACKGROUND: tuple[int, int, int] = (40, 40, 40)  # above the walls: matches no colour

# The label image a camera draws (berkeley.cameras.labels): what each pixel sees, as one
# code, and the colour each code is painted in. f1..f9 read red as the ball, green as the
# floor and white as the walls.
REGIONS: tuple[str, ...] = ("floor", "wall", "sky", "blue goal", "yellow goal", "ball")
FLOOR, WALL, SKY, BLUE_GOAL, YELLOW_GOAL, BALL = range(len(REGIONS))
REGION_COLOURS: tuple[tuple[int, int, int], ...] = (GREEN, WHITE, BACKGROUND, BLUE, YELLOW, RED)

Check = Callable[[str, Any], Any]
_fraction: Check = partial(check_range, low=0.0, high=1.0)


def _count(minimum: int) -> Check:
    return partial(check_int, minimum=minimum)


def _checked(part: Any, prefix: str, checks: dict[str, Check]) -> None:
    """Check each named field of a frozen ``part`` and store it in its plain Python type.

    ``np.int64(80)`` becomes ``80`` and ``3`` for a length becomes ``3.0``, so equal
    worlds have equal :meth:`WorldConfig.to_dict` (what cache keys hash).
    """
    for name, check in checks.items():
        object.__setattr__(part, name, check(f"{prefix}.{name}", getattr(part, name)))


@dataclass(frozen=True)
class FieldConfig:
    """The field: green ground inside four white walls, two goals on the short walls."""

    # Defaults: the world search's choice (scripts/world_search.py, its tables in
    # berkeley/data/world_search.csv and world_finals.csv, shown in notebook 06).
    length: float = 4.43  # x extent, m
    width: float = 3.9427  # y extent, m
    wall_height: float = 0.56  # m
    goal_width: float = 0.8  # m, drawn on the walls at x = 0 and x = length
    goal_height: float = 0.25  # m
    goals: bool = True  # draw the goals (they are never a feature)

    def __post_init__(self) -> None:
        sizes = ("length", "width", "wall_height", "goal_width", "goal_height")
        _checked(self, "field", {name: check_positive for name in sizes} | {"goals": check_bool})
        require(self.goal_width < self.width, "field.goal_width", "< field.width", self.goal_width)
        require(
            self.goal_height <= self.wall_height,
            "field.goal_height",
            "<= field.wall_height",
            self.goal_height,
        )


@dataclass(frozen=True)
class BallConfig:
    """The red ball: light, so it gives way when the robot pushes it."""

    radius: float = 0.11  # m (a size-5 football); the bumper sits at its equator
    mass: float = 0.45  # kg
    friction: float = 0.5  # Coulomb friction with robot and walls
    elasticity: float = 0.3
    damping: float = 0.6  # fraction of the ball's speed lost per second of rolling
    # placement of a new ball: the world search's choice (notebook 06)
    wall_margin: float = 0.98  # m: a new ball is at least this far from every wall
    robot_clearance: float = 0.6342  # m: and at least this far from the robot's centre

    def __post_init__(self) -> None:
        sizes = ("radius", "mass", "wall_margin", "robot_clearance")
        fractions = ("friction", "elasticity", "damping")
        _checked(
            self,
            "ball",
            {name: check_positive for name in sizes} | {name: _fraction for name in fractions},
        )


@dataclass(frozen=True)
class RobotConfig:
    """A differential-drive robot with a 16-sensor bumper across its front."""

    length: float = 0.30  # m, front to back
    width: float = 0.36  # m, also the wheel base
    mass: float = 15.0  # kg: heavy next to the ball
    max_wheel_speed: float = 0.5  # m/s at wheel speed 1.0
    action_duration: float = 0.4  # s: every action lasts this long
    n_sensors: int = 16  # the paper's bumper
    wall_margin: float = 0.3  # m: a new robot's centre is at least this far from walls
    # The reflex at a wall (the paper leaves it open): a bumper touch on a wall makes the
    # robot back off by ``reflex_backoff`` and turn on the spot by a random angle in
    # [reflex_turn_min_deg, 180] to either side, so a random walk is not pinned there.
    reflex_backoff: float = 0.15  # m
    reflex_turn_min_deg: float = 90.0

    def __post_init__(self) -> None:
        positive = (
            "length",
            "width",
            "mass",
            "max_wheel_speed",
            "action_duration",
            "wall_margin",
            "reflex_backoff",
        )
        _checked(
            self,
            "robot",
            {name: check_positive for name in positive}
            | {
                "n_sensors": _count(1),
                "reflex_turn_min_deg": partial(check_range, low=0.0, high=180.0),
            },
        )


@dataclass(frozen=True)
class CameraConfig:
    """What every camera model's config shares: its resolution and where it sits on the
    robot. A model's config derives from it, adds its own fields and a ``model`` name,
    and its camera registers for it (:mod:`berkeley.cameras.base`).

    Either model sits ``forward`` ahead of the robot's centre, ``height`` above the
    ground, below the walls' top (checked by the camera), its middle row (pinhole: its
    axis) pitched ``tilt_deg`` down. Height and tilt decide where the horizon and the
    ball fall in the image, hence which features correlate with touch. Not a camera of
    its own: a world takes a model's config (:class:`PinholeConfig`,
    :class:`PanoramaConfig`), and :func:`berkeley.cameras.make_camera` builds the camera
    registered for its type.
    """

    # Defaults: the panorama of the first world search (berkeley/data/panorama_search.csv,
    # its trial 189), which left all of the paper's fingerprints in the data but two and
    # on which the paper's state cannot steer (notebook 06). PinholeConfig has its own.
    width_px: int = 64
    height_px: int = 48
    height: float = 0.1972  # m above the ground: just above the ball's top (0.22 m)
    tilt_deg: float = 1.63  # the middle row's (pinhole: the axis's) downward pitch
    forward: float = 0.14  # m ahead of the robot's centre (its front edge is at 0.15)

    def __post_init__(self) -> None:
        _checked(self, "camera", self._checks())

    def _checks(self) -> dict[str, Check]:
        return {
            "width_px": _count(8),
            "height_px": _count(8),
            "height": check_positive,
            "tilt_deg": partial(check_range, low=-80.0, high=89.0),
            # on the robot: WorldConfig checks it is not ahead of the robot's front edge
            "forward": partial(check_range, low=0.0),
        }


@dataclass(frozen=True)
class PinholeConfig(CameraConfig):
    """A forward pinhole camera (:mod:`berkeley.cameras.pinhole`).

    Square pixels, principal point at the image centre ``((W - 1) / 2, (H - 1) / 2)``,
    no roll, ``hfov_deg`` wide, its axis pitched ``tilt_deg`` down.
    """

    # Defaults: the world search's choice (scripts/world_search.py; notebook 06), the
    # library's default camera: a wide, low forward view, 36 rows at least so that the
    # paper's own f2 fails the variation rule on its Table 2 (berkeley.world_search).
    width_px: int = 48
    height_px: int = 36
    height: float = 0.168  # m above the ground: 5.8 cm above the ball's centre, below its top
    tilt_deg: float = 9.3  # the axis's downward pitch
    forward: float = 0.12  # m ahead of the robot's centre (its front edge is at 0.15)
    hfov_deg: float = 119.61  # horizontal field of view
    model: str = dataclasses.field(default="pinhole", init=False)  # names it in to_dict

    def _checks(self) -> dict[str, Check]:
        hfov = partial(check_range, low=0, high=170, low_open=True, high_open=True)
        return super()._checks() | {"hfov_deg": hfov}

    @property
    def focal_px(self) -> float:
        """Focal length in pixels, from the horizontal field of view."""
        return (self.width_px / 2) / math.tan(math.radians(self.hfov_deg) / 2)


@dataclass(frozen=True)
class PanoramaConfig(CameraConfig):
    """A panoramic camera (:mod:`berkeley.cameras.panoramic`).

    Every column an azimuth, every row an elevation: the columns span ``hfov_deg`` of
    azimuth, a sector centred on the heading (360, the default, is the whole circle
    around the robot), the rows ``vfov_deg`` of elevation, the middle row ``tilt_deg``
    below the horizontal.
    """

    vfov_deg: float = 116.24  # vertical field of view
    hfov_deg: float = 360.0  # horizontal coverage, centred on the heading
    model: str = dataclasses.field(default="panoramic", init=False)  # names it in to_dict

    def _checks(self) -> dict[str, Check]:
        return super()._checks() | {
            "vfov_deg": partial(check_range, low=0, high=180, low_open=True, high_open=True),
            "hfov_deg": partial(check_range, low=0, high=360, low_open=True),
        }


@dataclass(frozen=True)
class PhysicsConfig:
    """How pymunk integrates one action."""

    substeps: int = 8  # pymunk steps per action
    # pymunk solver iterations. The robot is 33 times heavier than the ball, and a ball
    # wedged between robot and wall needs about 50 for the robot not to sink into it by
    # more than one substep's travel (pymunk's default, 10, lets it sink 10 cm).
    iterations: int = 50
    # Overlap pymunk tolerates before pushing shapes apart. Its default, 0.1, assumes
    # pixels; in metres that would let the robot sink 10 cm into a wall.
    collision_slop: float = 0.001  # m
    # The walls' collision thickness, outside the field. Nothing tunnels through a wall
    # as long as nothing moves this far in one substep (checked by WorldConfig).
    wall_thickness: float = 0.2  # m

    def __post_init__(self) -> None:
        _checked(
            self,
            "physics",
            {
                "substeps": _count(1),
                "iterations": _count(1),
                "collision_slop": check_positive,
                "wall_thickness": check_positive,
            },
        )


@dataclass(frozen=True)
class WorldConfig:
    """The whole world: field, ball, robot, camera and physics."""

    field: FieldConfig = dataclasses.field(default_factory=FieldConfig)
    ball: BallConfig = dataclasses.field(default_factory=BallConfig)
    robot: RobotConfig = dataclasses.field(default_factory=RobotConfig)
    camera: CameraConfig = dataclasses.field(default_factory=PinholeConfig)
    physics: PhysicsConfig = dataclasses.field(default_factory=PhysicsConfig)

    def __post_init__(self) -> None:
        for name, kind in _PARTS.items():
            check_instance(name, getattr(self, name), kind)
        if not isinstance(self.camera, CameraConfig):
            models = " or ".join(f"a {t.__name__}" for t in CameraConfig.__subclasses__())
            fail("camera", models, self.camera, TypeError)
        free = min(self.field.length, self.field.width) - 2 * self.ball.wall_margin
        margin = self.ball.wall_margin
        require(free > 0, "ball.wall_margin", "less than half the field's width", margin)
        self._check_placement()
        self._check_tunnelling()
        self._check_camera_mount()

    def _check_placement(self) -> None:
        """Random placements (``World.reset``) must exist and never overlap anything."""
        field, ball, robot = self.field, self.ball, self.robot
        reach = math.hypot(robot.length, robot.width) / 2  # centre to corner
        require(
            robot.wall_margin >= reach,
            "robot.wall_margin",
            f">= the robot's half-diagonal {reach:.3f} m (else a new robot overlaps a wall)",
            robot.wall_margin,
        )
        require(
            2 * robot.wall_margin < min(field.length, field.width),
            "robot.wall_margin",
            "less than half the field's width",
            robot.wall_margin,
        )
        require(
            ball.wall_margin >= ball.radius,
            "ball.wall_margin",
            f">= ball.radius {ball.radius} m",
            ball.wall_margin,
        )
        require(
            ball.robot_clearance >= reach + ball.radius,
            "ball.robot_clearance",
            f">= robot half-diagonal + ball.radius = {reach + ball.radius:.3f} m",
            ball.robot_clearance,
        )
        # the ball's allowed rectangle must stick out of the disc kept clear around the robot
        free = math.hypot(field.length - 2 * ball.wall_margin, field.width - 2 * ball.wall_margin)
        require(
            free > 2 * ball.robot_clearance,
            "ball.robot_clearance",
            f"< {free / 2:.3f} m (half the diagonal of the ball's allowed area)",
            ball.robot_clearance,
        )

    def _check_camera_mount(self) -> None:
        """The camera sits on the robot: at most at its front edge, ``robot.length / 2``."""
        front = self.robot.length / 2
        require(
            self.camera.forward <= front,
            "camera.forward",
            f"<= robot.length / 2 = {front:g} m (the camera sits on the robot, at most at "
            "its front edge)",
            self.camera.forward,
        )

    def _check_tunnelling(self) -> None:
        """No body may move a wall's thickness in one substep (pushed ball: <= 2x robot)."""
        robot, physics = self.robot, self.physics
        substep = 2 * robot.max_wheel_speed * robot.action_duration / physics.substeps
        require(
            substep < physics.wall_thickness,
            "physics.substeps",
            f"large enough that 2 * max_wheel_speed * action_duration / substeps "
            f"< physics.wall_thickness = {physics.wall_thickness} m",
            physics.substeps,
        )

    def replace(self, **parts: Any) -> WorldConfig:
        """A copy with some parts replaced, e.g. ``cfg.replace(camera=PinholeConfig())``."""
        return dataclasses.replace(self, **parts)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Every parameter, nested by part: what cache keys hash."""
        return dataclasses.asdict(self)


_PARTS = {
    "field": FieldConfig,
    "ball": BallConfig,
    "robot": RobotConfig,
    "physics": PhysicsConfig,
}

DEFAULT = WorldConfig()

# A forward pinhole camera, the panorama's alternative (notebooks 02 and 06 compare the
# two): 80 x 60 px, 90 deg wide, 0.35 m high, pitched 30 deg down.
PINHOLE_CAMERA = PinholeConfig(
    width_px=80, height_px=60, hfov_deg=90.0, height=0.35, tilt_deg=30.0,
    forward=0.15,
)  # fmt: skip
