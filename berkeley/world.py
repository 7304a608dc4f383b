"""The simulated world: field, walls, ball and robot in pymunk (section 4, Table 1).

The paper's world is a RoboCup field seen from above: a flat green ground inside white
walls, a red ball and the robot. Table 1 says what touch reveals about each object: the
walls are heavy (they do not give way), the ball is light (it rolls away when pushed).
In pymunk (a 2D rigid-body engine) that is:

- the **walls**: four static segments, ``physics.wall_thickness`` thick, just outside
  the field, so their inner faces are the lines ``x = 0``, ``x = length``, ``y = 0``,
  ``y = width``;
- the **ball**: a light dynamic disc that loses ``ball.damping`` of its speed per second
  while it rolls (pymunk's space damping; nothing else is damped);
- the **robot**: a heavy dynamic rectangle, ``robot.length`` by ``robot.width``, with the
  bumper (:mod:`berkeley.bumper`) on its front edge.

Driving the robot
-----------------
An action is a constant (forward speed, turn rate) held for ``robot.action_duration``
(:mod:`berkeley.robot`); in free space the robot's centre follows an arc about a fixed
centre of rotation. The motors are a *guide*: a kinematic pymunk body placed at that
centre and spinning at the action's turn rate (or, for a straight action, sliding at its
speed), tied to the robot by a pivot joint and a gear joint. The joints only match
velocities (``max_bias = 0``, they never pull the robot back onto the plan) and have a
bounded force (:func:`motor_force`), so the contact solver lets the robot push the
light ball aside while the static walls stop it. The motion is then integrated in
``physics.substeps`` pymunk steps with no Python work per step. Robot-wall contacts are
inelastic (the motors hold the robot against the wall; it does not bounce).

The guide plans in field coordinates from the pose at the start of the motion. If a
wall turns the robot during a motion, the robot keeps the planned velocities until the
motion ends (it slides a little, like a robot whose wheels slip); every motion is planned
afresh from the actual pose, and a wall touch sets off the reflex anyway.

Contacts are discrete, as in any stepped simulation: shapes are found touching after
they have moved into each other, so an overlap of up to one substep's travel (2.5 cm at
the defaults) can be seen right after a hit; the solver then pushes them apart. The walls
are far thicker than anything moves in a substep (checked by ``WorldConfig``), so nothing
tunnels through them. A ball wedged between robot and wall needs
``physics.iterations`` (50) solver iterations to hold the 33-times-heavier robot within
that bound.

pymunk moves bodies *before* it solves contacts and joints, so a new velocity must pass
the solver before it moves the robot: every motion starts with one substep in which the
robot stands still (the ball rolls on) while the solver takes the new wheel speeds. An
action thus takes ``action_duration`` of driving plus one substep at rest, and the robot
comes to rest between actions. For the same reason the guide starts half a substep
*behind* the robot: the robot then drives each substep along the chord of its arc, and in
free space ends on the arc (:func:`berkeley.robot.arc_pose`) up to rounding.

What the bumper feels
---------------------
A pymunk collision callback (``Space.on_collision``, ``pre_solve``) sees each
robot-ball and robot-wall contact in every substep in which the shapes touch, before
the solver pushes them apart, so a touch registers before the ball is pushed away.
Each contact's points on the robot's outline are mapped to sensors by
:class:`~berkeley.bumper.Bumper`. A sensor fires only from such a contact, and only from
points where the shapes touch or overlap. :attr:`World.touches` keeps every contact of
the last step with the poses at that moment, for tests and notebooks.

The wall reflex
---------------
If the bumper touched a wall during an action, the robot then backs off and turns on the
spot by a random angle (:func:`berkeley.robot.reflex_motions`, drawn from the world's
random generator), within the same :meth:`World.step`; ``StepResult.reflex`` says so. A
random walk of forward-moving actions would otherwise stay pinned against the wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

try:  # chipmunk's own step, without pymunk's per-call bookkeeping (see World._substeps)
    from pymunk._chipmunk import lib as _chipmunk
except ImportError:  # pragma: no cover - a pymunk laid out otherwise: its public step
    _chipmunk = None

from berkeley._validate import as_floats, check_instance, check_range
from berkeley.bumper import Bumper, Pose, Touch, to_field, to_robot_frame
from berkeley.config import ACTIONS, DEFAULT, WorldConfig
from berkeley.robot import Motion, action_motion, check_action, reflex_motions

# The touched ball "gave way" (Table 1) when it moved further than this during the step,
# or was left moving this far per substep (a touch in the step's last substep has set it
# moving, but pymunk moves it only in the next step).
GIVE_WAY = 1e-3  # m
# Candidate ball positions drawn at once in a placement by rejection sampling.
_CANDIDATES = 64

# pymunk collision types
_ROBOT, _BALL, _WALL = 1, 2, 3


@dataclass(frozen=True)
class StepResult:
    """What one action (and any reflex it set off) did, as the bumper felt it.

    Attributes
    ----------
    action : the action taken, 0..4 for a1..a5.
    ball_sensors : ``(n_sensors,)`` bool, sensors that touched the ball during the step.
    wall_sensors : ``(n_sensors,)`` bool, sensors that touched a wall during the step.
    touched_ball : whether any sensor touched the ball (the paper's end of a series).
    touched_wall : whether any sensor touched a wall (then the reflex ran).
    ball_gave_way : the ball was touched and moved (it is light; walls never move).
    reflex : whether the wall reflex ran during this step.
    """

    action: int
    ball_sensors: np.ndarray
    wall_sensors: np.ndarray
    touched_ball: bool
    touched_wall: bool
    ball_gave_way: bool
    reflex: bool


class World:
    """The field, the ball and the robot, stepped one action at a time.

    Parameters
    ----------
    config : every size and constant of the world.

    Notes
    -----
    A new world has the robot at a quarter of the field's length facing +x and the ball
    ahead of it at three quarters; :meth:`reset` or :meth:`place` sets a real start. The
    wall reflex and :meth:`respawn_ball` draw from the generator passed to :meth:`reset`
    (or to :meth:`place`).
    """

    def __init__(self, config: WorldConfig = DEFAULT) -> None:
        self.config = check_instance("config", config, WorldConfig)
        self.bumper = Bumper(config.robot)
        self._rng: np.random.Generator | None = None
        self._touches: list[Touch] = []
        self._max_dt = config.robot.action_duration / config.physics.substeps
        # the five actions' motions, worked out once (they never change)
        self._motions = tuple(action_motion(a, config.robot) for a in range(len(ACTIONS)))
        self._space = self._build_space()
        self._robot_body = self._add_robot()
        self._ball_body = self._add_ball()
        self._add_walls()
        self._guide, self._pivot = self._add_motors()
        length, width = config.field.length, config.field.width
        self.place((length / 4, width / 2, 0.0), (3 * length / 4, width / 2))

    # ----------------------------------------------------------------- the field
    def _build_space(self) -> pymunk.Space:
        space = pymunk.Space()
        space.iterations = self.config.physics.iterations
        space.collision_slop = self.config.physics.collision_slop
        # fraction of velocity kept after one second; only the ball integrates with it
        space.damping = 1.0 - self.config.ball.damping
        space.on_collision(_ROBOT, _BALL, pre_solve=self._on_ball_contact)
        space.on_collision(_ROBOT, _WALL, pre_solve=self._on_wall_contact)
        return space

    def _add_walls(self) -> None:
        length, width = self.config.field.length, self.config.field.width
        t = self.config.physics.wall_thickness
        h = t / 2  # segment centre lines run h outside the field; ends overlap at corners
        ends = [
            ((-t, -h), (length + t, -h)),
            ((-t, width + h), (length + t, width + h)),
            ((-h, -t), (-h, width + t)),
            ((length + h, -t), (length + h, width + t)),
        ]
        for a, b in ends:
            wall = pymunk.Segment(self._space.static_body, a, b, h)
            wall.friction, wall.elasticity, wall.collision_type = 1.0, 1.0, _WALL
            self._space.add(wall)

    def _add_robot(self) -> pymunk.Body:
        robot = self.config.robot
        size = (robot.length, robot.width)
        body = pymunk.Body(robot.mass, pymunk.moment_for_box(robot.mass, size))
        shape = pymunk.Poly.create_box(body, size)
        # friction and elasticity multiply per pair: the ball's own values then rule
        # robot-ball contacts; robot-wall contacts are made inelastic in their callback
        shape.friction, shape.elasticity, shape.collision_type = 1.0, 1.0, _ROBOT
        self._space.add(body, shape)
        return body

    def _add_motors(self) -> tuple[pymunk.Body, pymunk.PivotJoint]:
        """The guide (a kinematic body) and the joints that make the robot follow it."""
        guide = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        pivot = pymunk.PivotJoint(guide, self._robot_body, (0.0, 0.0), (0.0, 0.0))
        gear = pymunk.GearJoint(guide, self._robot_body, 0.0, 1.0)
        force, torque = motor_force(self.config)
        pivot.max_force, gear.max_force = force, torque
        pivot.max_bias = gear.max_bias = 0.0  # match velocities only
        self._space.add(guide, pivot, gear)
        return guide, pivot

    def _add_ball(self) -> pymunk.Body:
        ball = self.config.ball
        body = pymunk.Body(ball.mass, pymunk.moment_for_circle(ball.mass, 0, ball.radius))
        shape = pymunk.Circle(body, ball.radius)
        shape.friction, shape.elasticity, shape.collision_type = (
            ball.friction,
            ball.elasticity,
            _BALL,
        )
        self._space.add(body, shape)
        return body

    # ----------------------------------------------------------------- state
    @property
    def pose(self) -> Pose:
        """The robot's centre ``x, y`` (m) and heading ``theta`` in ``[-pi, pi]``."""
        x, y = self._robot_body.position
        return float(x), float(y), math.remainder(self._robot_body.angle, math.tau)

    @property
    def ball_xy(self) -> tuple[float, float]:
        """The ball's centre ``x, y`` (m)."""
        x, y = self._ball_body.position
        return float(x), float(y)

    @property
    def touches(self) -> tuple[Touch, ...]:
        """Every bumper contact of the last step, with the poses at the moment of contact."""
        return tuple(self._touches)

    # ----------------------------------------------------------------- placement
    def reset(self, rng: np.random.Generator) -> None:
        """Put the robot and the ball at random valid places; keep ``rng`` for later draws.

        The robot's centre is at least ``robot.wall_margin`` from every wall, its heading
        uniform; the ball is at least ``ball.wall_margin`` from every wall and
        ``ball.robot_clearance`` from the robot's centre (so nothing overlaps).
        """
        self._set_rng(rng)
        margin = self.config.robot.wall_margin
        x, y = self._uniform_in_field(margin, 1)[0]
        pose = (float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        self._put_robot(pose)
        self._put_ball(self._random_ball_xy(pose))

    def place(
        self,
        robot: tuple[float, float, float],
        ball: tuple[float, float],
        rng: np.random.Generator | None = None,
    ) -> None:
        """Put the robot at pose ``robot`` and the ball at ``ball``, both at rest.

        Parameters
        ----------
        robot : ``(x, y, theta)``; the robot's rectangle must lie inside the field.
        ball : ``(x, y)``; the ball must lie inside the field and not overlap the robot
            (deeper than ``physics.collision_slop``: a ball may be placed just touching).
        rng : the generator for the wall reflex and :meth:`respawn_ball`; by default the
            world keeps the one it had.
        """
        pose = as_floats("robot", robot, 3)
        ball_xy = as_floats("ball", ball, 2)
        self._check_robot_inside(pose)
        self._check_ball_free(ball_xy, pose)
        if rng is not None:
            self._set_rng(rng)
        self._put_robot(pose)
        self._put_ball(ball_xy)

    def respawn_ball(self) -> None:
        """Move the ball to a new random valid place (after a touch); the robot stays."""
        self._put_ball(self._random_ball_xy(self.pose))

    def _set_rng(self, rng: np.random.Generator) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self._rng = rng

    def _need_rng(self) -> np.random.Generator:
        if self._rng is None:
            raise RuntimeError(
                "the world has no random generator yet (the wall reflex and respawn_ball "
                "draw from it): call reset(rng) or place(robot, ball, rng=rng) first"
            )
        return self._rng

    def _uniform_in_field(self, margin: float, n: int) -> np.ndarray:
        """``n`` points uniform in the field shrunk by ``margin`` on every side."""
        length, width = self.config.field.length, self.config.field.width
        return self._need_rng().uniform((margin, margin), (length - margin, width - margin), (n, 2))

    def _random_ball_xy(self, pose: Pose) -> tuple[float, float]:
        """A uniform ball position, by rejection of candidates too near the robot."""
        clearance = self.config.ball.robot_clearance
        while True:  # WorldConfig guarantees valid positions exist
            xy = self._uniform_in_field(self.config.ball.wall_margin, _CANDIDATES)
            far = np.hypot(xy[:, 0] - pose[0], xy[:, 1] - pose[1]) >= clearance
            if far.any():
                x, y = xy[np.argmax(far)]
                return float(x), float(y)

    def _put_robot(self, pose: Pose) -> None:
        body = self._robot_body
        body.position, body.angle = pose[:2], pose[2]
        body.velocity, body.angular_velocity = (0.0, 0.0), 0.0
        self._space.reindex_shapes_for_body(body)

    def _put_ball(self, xy: tuple[float, float]) -> None:
        body = self._ball_body
        body.position, body.velocity, body.angular_velocity = xy, (0.0, 0.0), 0.0
        self._space.reindex_shapes_for_body(body)

    def _check_robot_inside(self, pose: Pose) -> None:
        robot, field = self.config.robot, self.config.field
        c, s = math.cos(pose[2]), math.sin(pose[2])
        half_x = (abs(c) * robot.length + abs(s) * robot.width) / 2  # bounding box
        half_y = (abs(s) * robot.length + abs(c) * robot.width) / 2
        inside = (
            half_x <= pose[0] <= field.length - half_x and half_y <= pose[1] <= field.width - half_y
        )
        if not inside:
            raise ValueError(f"robot must be a pose (x, y, theta) inside the field, got {pose}")

    def _check_ball_free(self, xy: tuple[float, float], pose: Pose) -> None:
        r, field = self.config.ball.radius, self.config.field
        if not (r <= xy[0] <= field.length - r and r <= xy[1] <= field.width - r):
            raise ValueError(f"ball must be (x, y) inside the field by its radius {r}, got {xy}")
        gap = robot_distance(self.config, pose, xy) - r
        if gap < -self.config.physics.collision_slop:
            raise ValueError(f"ball must not overlap the robot, got {xy} ({-gap:.4f} m deep)")

    # ----------------------------------------------------------------- stepping
    def step(self, action: int | np.integer) -> StepResult:
        """Take action ``action`` (0..4 for a1..a5) for ``robot.action_duration`` seconds.

        If the bumper touched a wall, the wall reflex runs too (module docstring).

        Raises
        ------
        ValueError
            If ``action`` is not an int in 0..4.
        """
        action = check_action(action)
        self._touches = touches = list[Touch]()
        ball_before = self._ball_body.position
        self._run(self._motions[action])
        reflex = any(touch.kind == "wall" for touch in touches)
        if reflex:
            for part in reflex_motions(self.config.robot, self._need_rng()):
                self._run(part)
        ball_sensors, wall_sensors = self._sensor_masks()
        touched_ball = any(touch.kind == "ball" for touch in touches)
        return StepResult(
            action=action,
            ball_sensors=ball_sensors,
            wall_sensors=wall_sensors,
            touched_ball=touched_ball,
            touched_wall=reflex,  # a wall touch is what sets off the reflex
            ball_gave_way=touched_ball and self._ball_moved(ball_before) > GIVE_WAY,
            reflex=reflex,
        )

    def _ball_moved(self, before: tuple[float, float]) -> float:
        """How far the ball moved since ``before``, or is moving per substep (GIVE_WAY)."""
        ball = self._ball_body
        return max(math.dist(before, ball.position), abs(ball.velocity) * self._max_dt)

    def _run(self, motion: Motion) -> None:
        """Integrate one motion in substeps no longer than action_duration / substeps."""
        n = max(1, math.ceil(motion.duration / self._max_dt - 1e-9))
        dt = motion.duration / n
        self._aim_guide(motion, dt)
        body = self._robot_body
        body.velocity, body.angular_velocity = (0.0, 0.0), 0.0  # at rest for the first substep
        self._substeps(n + 1, dt)

    def _substeps(self, n: int, dt: float) -> None:
        """``n`` pymunk steps of ``dt``: chipmunk's own step while nothing awaits pymunk.

        ``pymunk.Space.step`` wraps chipmunk's ``cpSpaceStep`` in bookkeeping for bodies
        added, removed or queued by callbacks (as much time again as the step itself at
        this world's size). The world adds nothing once built and its callbacks only
        read, so while none of that is pending the bare step is the same computation;
        otherwise, or on a pymunk without it, the public step runs.
        """
        space = self._space
        if not _bare_step_is_same(space):
            for _ in range(n):
                space.step(dt)
            return
        step, raw = _chipmunk.cpSpaceStep, space._space
        space._locked = True  # as pymunk.Space.step: callbacks see a space being stepped
        try:
            for _ in range(n):
                step(raw, dt)
        finally:
            space._locked = False

    def _aim_guide(self, motion: Motion, dt: float) -> None:
        """Place and spin the guide so the robot drives ``motion`` in substeps of ``dt``.

        The guide's anchor on the circle starts half a substep behind the robot; after
        the first substep (the robot at rest) it is half a substep ahead, so the velocity
        the robot gets in each solve points along the chord of its next substep.
        """
        x, y, theta = self.pose
        guide = self._guide
        if motion.turn_rate == 0.0:
            guide.position, guide.angle = (x, y), 0.0
            guide.velocity = (motion.speed * math.cos(theta), motion.speed * math.sin(theta))
            self._pivot.anchor_a = (0.0, 0.0)
        else:
            radius = motion.speed / motion.turn_rate  # signed: > 0 turns left
            centre = (x - radius * math.sin(theta), y + radius * math.cos(theta))
            guide.position, guide.angle = centre, -motion.turn_rate * dt / 2
            guide.velocity = (0.0, 0.0)
            self._pivot.anchor_a = (x - centre[0], y - centre[1])
        guide.angular_velocity = motion.turn_rate

    # ----------------------------------------------------------------- the bumper
    def _on_ball_contact(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._feel("ball", arbiter)

    def _on_wall_contact(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        arbiter.restitution = 0.0  # the motors hold the robot against the wall: no bounce
        self._feel("wall", arbiter)

    def _feel(self, kind: str, arbiter: pymunk.Arbiter) -> None:
        """Record which sensors a contact fires (points on the robot: ``point_a``)."""
        pose = self.pose
        points = [
            to_robot_frame(pose, point.point_a)
            for point in arbiter.contact_point_set.points
            if point.distance <= 0.0  # touching or overlapping (pymunk reports no other)
        ]
        fired = self.bumper.fired(points)
        if fired is not None:
            self._touches.append(Touch(kind, fired[0], fired[1], pose, self.ball_xy))

    def _sensor_masks(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.bumper.n_sensors
        ball, wall = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        for touch in self._touches:
            (ball if touch.kind == "ball" else wall)[touch.first : touch.last + 1] = True
        return ball, wall


def _bare_step_is_same(space: pymunk.Space) -> bool:
    """Whether chipmunk's bare step does all that ``space.step`` would do now."""
    try:
        pending = (
            space.threaded
            or space._bodies_to_check
            or space._add_later
            or space._remove_later
            or space._removed_shapes
            or space._post_step_callbacks
        )
    except AttributeError:  # pragma: no cover - another pymunk's insides
        return False
    return _chipmunk is not None and not pending


def motor_force(config: WorldConfig) -> tuple[float, float]:
    """The motors' force (N) and torque (N m): full speed from rest in one substep, +20%.

    Strong enough to follow any action from rest, weak enough that the static walls (and
    a ball wedged against them) hold the robot without a long fight in the solver.
    """
    robot = config.robot
    dt = robot.action_duration / config.physics.substeps
    inertia = pymunk.moment_for_box(robot.mass, (robot.length, robot.width))
    top_turn_rate = 2 * robot.max_wheel_speed / robot.width  # wheels at +-max
    margin = 1.2
    return (
        margin * robot.mass * robot.max_wheel_speed / dt,
        margin * inertia * top_turn_rate / dt,
    )


def robot_distance(config: WorldConfig, pose: Pose, xy: tuple[float, float]) -> float:
    """Distance from point ``xy`` to the robot's rectangle at ``pose`` (0 inside it)."""
    x, y = to_robot_frame(pose, xy)
    dx = max(abs(x) - config.robot.length / 2, 0.0)
    dy = max(abs(y) - config.robot.width / 2, 0.0)
    return math.hypot(dx, dy)


def ball_ahead(
    config: WorldConfig, pose: Pose, gap: float = 0.0, side: float = 0.0
) -> tuple[float, float]:
    """The ball's centre ``gap`` m ahead of the bumper, ``side`` m to the robot's left.

    With ``gap = 0`` the ball touches the front edge (the bumper) at robot-frame
    ``y = side``; a negative ``gap`` overlaps it by that much.

    Examples
    --------
    >>> ball_ahead(WorldConfig(), (1.0, 1.0, 0.0), gap=0.5)  # 1 + 0.15 + 0.11 + 0.5
    (1.76, 1.0)
    """
    gap = check_range("gap", gap)
    side = check_range("side", side)
    front = check_instance("config", config, WorldConfig).robot.length / 2
    return to_field(pose, (front + config.ball.radius + gap, side))
