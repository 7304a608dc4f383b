"""Tests of berkeley.world, berkeley.robot and the world's config checks (section 4).

Independent facts used: differential-drive kinematics by hand (a3 drives v*T straight, a1
and a5 pivot about the stopped wheel, which stays put); the placement rules of the
config; the reflex's documented turn range; a light ball gives way, a static wall does
not; determinism of a seeded generator; and, in the slow test, plain geometry of
rectangles and discs checked after every one of 10^5 random actions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from berkeley.bumper import to_field, to_robot_frame
from berkeley.config import (
    ACTIONS,
    BallConfig,
    PhysicsConfig,
    RobotConfig,
    WorldConfig,
)
from berkeley.robot import Motion, action_motion, arc_pose, check_action, reflex_motions
from berkeley.world import StepResult, World, robot_distance

FAR_BALL = (0.6, 0.6)  # a corner: out of the way of a robot at the field's centre, for short runs
BEYOND_X = WorldConfig().field.length + 0.05  # through the wall at x = length


def wrap(angle: float) -> float:
    return math.remainder(angle, math.tau)


# ------------------------------------------------------------------ robot.py
def test_action_motions_by_hand() -> None:
    robot = RobotConfig()  # 0.5 m/s, wheel base 0.36 m, 0.4 s
    expected = [  # (v, omega) = ((l + r) / 2 * 0.5, (r - l) * 0.5 / 0.36)
        (0.25, 0.5 / 0.36),
        (0.375, 0.25 / 0.36),
        (0.5, 0.0),
        (0.375, -0.25 / 0.36),
        (0.25, -0.5 / 0.36),
    ]
    for action, (v, omega) in enumerate(expected):
        motion = action_motion(action, robot)
        assert motion.speed == pytest.approx(v)
        assert motion.turn_rate == pytest.approx(omega)
        assert motion.duration == 0.4


def test_arc_pose_straight_and_quarter_circle() -> None:
    assert arc_pose((1.0, 1.0, 0.0), Motion(0.5, 0.0, 0.4)) == pytest.approx((1.2, 1.0, 0.0))
    # a quarter circle of radius 1 to the left, from heading +x: ends at (+1, +1), facing +y
    quarter = Motion(math.pi / 2, math.pi / 2, 1.0)
    assert arc_pose((0.0, 0.0, 0.0), quarter) == pytest.approx((1.0, 1.0, math.pi / 2))


@pytest.mark.parametrize("bad", [5, -1, 2.0, "a1", True, None, np.float64(1.0)])
def test_check_action_rejects(bad: object) -> None:
    with pytest.raises(ValueError, match="action"):
        check_action(bad)


def test_check_action_accepts_numpy_ints() -> None:
    assert check_action(np.int64(4)) == 4


def test_reflex_turn_in_documented_range() -> None:
    robot = RobotConfig()
    rng = np.random.default_rng(3)
    turns = []
    for _ in range(200):
        back, turn = reflex_motions(robot, rng)
        assert back.speed * back.duration == pytest.approx(-robot.reflex_backoff)
        assert back.turn_rate == 0.0 and turn.speed == 0.0
        turns.append(turn.turn_rate * turn.duration)
    turns = np.degrees(turns)
    assert np.all((np.abs(turns) >= 90 - 1e-9) & (np.abs(turns) <= 180 + 1e-9))
    assert (turns > 0).any() and (turns < 0).any()  # both sides


# ------------------------------------------------------------------ free motion
@pytest.mark.parametrize("action", range(len(ACTIONS)))
def test_free_motion_ends_on_the_arc(world: World, centre_pose, action: int) -> None:
    world.place(centre_pose, FAR_BALL)
    world.step(action)
    expected = arc_pose(centre_pose, action_motion(action, world.config.robot))
    np.testing.assert_allclose(world.pose[:2], expected[:2], atol=1e-4)
    assert wrap(world.pose[2] - expected[2]) == pytest.approx(0.0, abs=1e-9)


def test_a3_drives_v_times_t_straight(world: World, centre_pose) -> None:
    world.place(centre_pose, FAR_BALL)
    world.step(2)
    x, y, theta = centre_pose
    assert world.pose == pytest.approx(
        (x + 0.2 * math.cos(theta), y + 0.2 * math.sin(theta), theta)
    )


@pytest.mark.parametrize(("action", "wheel_y"), [(0, 0.18), (4, -0.18)])
def test_pivots_keep_the_stopped_wheel_in_place(world: World, centre_pose, action, wheel_y) -> None:
    world.place(centre_pose, FAR_BALL)
    wheel = to_field(centre_pose, (0.0, wheel_y))
    world.step(action)
    np.testing.assert_allclose(to_field(world.pose, (0.0, wheel_y)), wheel, atol=1e-4)
    turned = wrap(world.pose[2] - centre_pose[2])
    assert abs(turned) == pytest.approx(0.5 / 0.36 * 0.4)  # omega * T


# ------------------------------------------------------------------ placement
@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_reset_places_validly(seed: int) -> None:
    config = WorldConfig()
    world = World(config)
    world.reset(np.random.default_rng(seed))
    x, y, theta = world.pose
    margin, (length, width) = config.robot.wall_margin, (config.field.length, config.field.width)
    assert margin <= x <= length - margin and margin <= y <= width - margin
    assert -math.pi <= theta <= math.pi
    bx, by = world.ball_xy
    ball_margin = config.ball.wall_margin
    assert ball_margin <= bx <= length - ball_margin and ball_margin <= by <= width - ball_margin
    assert math.dist((x, y), (bx, by)) >= config.ball.robot_clearance
    assert robot_distance(config, world.pose, world.ball_xy) > config.ball.radius


def test_reset_is_seeded() -> None:
    a, b = World(), World()
    a.reset(np.random.default_rng(11))
    b.reset(np.random.default_rng(11))
    assert (a.pose, a.ball_xy) == (b.pose, b.ball_xy)
    b.reset(np.random.default_rng(12))
    assert a.pose != b.pose


def test_respawn_ball_moves_only_the_ball(world: World) -> None:
    pose, ball = world.pose, world.ball_xy
    world.respawn_ball()
    assert world.pose == pose and world.ball_xy != ball
    assert math.dist(pose[:2], world.ball_xy) >= world.config.ball.robot_clearance


def test_respawn_without_a_generator_says_what_to_do() -> None:
    with pytest.raises(RuntimeError, match="reset"):
        World().respawn_ball()


@pytest.mark.parametrize(
    ("robot", "ball", "name"),
    [
        ((0.05, 1.2, 0.0), FAR_BALL, "robot"),  # sticks out of the wall x = 0
        ((1.5, 1.2, 0.0), (1.5, 1.2), "ball"),  # inside the robot
        ((1.5, 1.2, 0.0), (BEYOND_X, 1.2), "ball"),  # through the wall x = length
        ((1.5, math.nan, 0.0), FAR_BALL, "robot"),
        ((1.5, 1.2), FAR_BALL, "robot"),
        ((1.5, 1.2, 0.0), "ab", "ball"),
    ],
)
def test_place_rejects(world: World, robot, ball, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        world.place(robot, ball)


def test_world_rejects_a_non_config() -> None:
    with pytest.raises(TypeError, match="config"):
        World({"robot": None})  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [5, -1, 1.0, "a3", True])
def test_step_rejects_bad_actions(world: World, bad: object) -> None:
    with pytest.raises(ValueError, match="action"):
        world.step(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: RobotConfig(length=-0.3), "robot.length"),
        (lambda: RobotConfig(n_sensors=0), "robot.n_sensors"),
        (lambda: BallConfig(damping=1.5), "ball.damping"),
        (lambda: PhysicsConfig(collision_slop=0.0), "physics.collision_slop"),
        (lambda: WorldConfig(robot=RobotConfig(wall_margin=0.1)), "robot.wall_margin"),
        (lambda: WorldConfig(ball=BallConfig(robot_clearance=0.2)), "ball.robot_clearance"),
        (
            lambda: WorldConfig(ball=BallConfig(radius=0.95, wall_margin=0.9, robot_clearance=1.2)),
            "ball.wall_margin",
        ),
        (lambda: WorldConfig(physics=PhysicsConfig(substeps=1)), "physics.substeps"),
    ],
)
def test_impossible_config_is_named(make, name: str) -> None:
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        make()


# ------------------------------------------------------------------ stepping
def test_step_result_shapes(world: World) -> None:
    result = world.step(2)
    assert isinstance(result, StepResult) and result.action == 2
    for mask in (result.ball_sensors, result.wall_sensors):
        assert mask.shape == (16,) and mask.dtype == bool


def test_same_seed_same_trajectory() -> None:
    def run(seed: int) -> list:
        world, rng = World(), np.random.default_rng(seed)
        world.reset(rng)
        trace = []
        for action in rng.integers(5, size=300):
            result = world.step(int(action))
            if result.touched_ball:
                world.respawn_ball()
            trace.append((world.pose, world.ball_xy, result.ball_sensors.tobytes(), result.reflex))
        return trace

    first = run(5)
    assert first == run(5)
    assert any(t[3] for t in first)  # the run went through the reflex's random draws
    assert first != run(6)


def _trace(world: World, seed: int, n: int) -> list:
    """Poses, balls, touches and the flags of every result, on a seeded random walk."""
    rng = np.random.default_rng(seed)
    world.reset(rng)
    trace = []
    for action in rng.integers(5, size=n):
        result = world.step(int(action))
        if result.touched_ball:
            world.respawn_ball()
        flags = (result.touched_ball, result.touched_wall, result.ball_gave_way, result.reflex)
        trace.append(
            (world.pose, world.ball_xy, world.touches, result.ball_sensors.tobytes(), flags)
        )
    return trace


def test_chipmunks_bare_step_is_pymunks_public_step(monkeypatch) -> None:
    """World steps chipmunk's cpSpaceStep itself while pymunk has nothing pending; the
    same walk through pymunk's public Space.step must be the same walk, bit for bit."""
    import berkeley.world as world_module

    bare = _trace(World(), 8, 400)
    monkeypatch.setattr(world_module, "_bare_step_is_same", lambda space: False)
    public = _trace(World(), 8, 400)
    assert bare == public
    flags = np.array([t[-1] for t in bare])
    assert flags.any(axis=0).all()  # touches, walls, a ball giving way and reflexes all ran


def test_the_bare_step_waits_for_pymunks_pending_work() -> None:
    from berkeley.world import _bare_step_is_same

    world = World()
    space = world._space
    assert not _bare_step_is_same(space)  # bodies added, not yet checked by a public step
    world.step(0)
    assert _bare_step_is_same(space)
    space.add_post_step_callback(lambda s, key: None, "key")
    assert not _bare_step_is_same(space)
    world.step(0)  # the public step ran and cleared it
    assert _bare_step_is_same(space)


def test_wall_reflex_backs_off_and_turns(world: World) -> None:
    config = world.config
    front = config.robot.length / 2
    start = (config.field.length - front - 0.05, 1.2, 0.0)
    world.place(start, (0.8, 1.2))
    result = world.step(2)
    assert result.reflex and result.touched_wall
    x, _, theta = world.pose
    # it reached the wall (centre at length - front), then backed off 0.15 m
    assert config.field.length - front - x == pytest.approx(config.robot.reflex_backoff, abs=0.01)
    assert abs(wrap(theta)) >= math.radians(config.robot.reflex_turn_min_deg) - 1e-6


def test_a_pinned_walk_escapes(world: World) -> None:
    """Straight ahead into a wall, again and again: the reflex turns the robot away."""
    config = world.config
    world.place((config.field.length - 0.3, 1.2, 0.0), (0.8, 1.2))
    xs = []
    for _ in range(20):
        world.step(2)
        xs.append(world.pose[0])
    assert min(xs) < config.field.length - 1.0  # it left the wall


def test_the_ball_gives_way_the_wall_does_not(world: World, centre_pose, ball_touching) -> None:
    ball = ball_touching(world.config, centre_pose, 0.0)
    world.place(centre_pose, ball)
    pushed = world.step(2)
    assert pushed.touched_ball and pushed.ball_gave_way
    # the robot hardly slowed: the ball is light (0.45 kg against 15 kg)
    free = arc_pose(centre_pose, action_motion(2, world.config.robot))
    assert math.dist(world.pose[:2], free[:2]) < 0.01


def test_a_ball_hit_at_the_end_of_the_step_gave_way(world: World, centre_pose, ball_touching):
    # a3 drives 0.2 m: a ball 0.19 m ahead is hit in the step's last substep
    world.place(centre_pose, ball_touching(world.config, centre_pose, 0.0, gap=0.19))
    result = world.step(2)
    assert result.touched_ball and result.ball_gave_way


def test_ball_wedged_against_a_wall_holds_the_robot(world: World) -> None:
    """Overlaps stay below one substep's travel: discrete contacts, solved, no tunnelling."""
    config = world.config
    r, length = config.ball.radius, config.field.length
    front = config.robot.length / 2
    substep_travel = config.robot.max_wheel_speed * config.robot.action_duration / 8
    world.place((length - 2 * r - front - 0.1, 1.2, 0.0), (length - r - 0.05, 1.2))
    for _ in range(3):
        assert world.step(2).touched_ball
        assert world.ball_xy[0] <= length - r + substep_travel
        assert robot_distance(config, world.pose, world.ball_xy) >= r - substep_travel
    # wedged: the robot stopped short of where it would have driven (0.6 m further)
    assert world.pose[0] + front < length - 2 * r + 0.01


# ------------------------------------------------------------------ robustness
def _check_geometry(world: World, result: StepResult, tol: dict[str, float]) -> None:
    """Everything that must hold after a step, from plain geometry."""
    config, bumper = world.config, world.bumper
    length, width, r = config.field.length, config.field.width, config.ball.radius
    half_l, half_w = config.robot.length / 2, config.robot.width / 2
    pose, ball = world.pose, world.ball_xy
    assert np.all(np.isfinite(pose)) and np.all(np.isfinite(ball))
    corners = [to_field(pose, (u, v)) for u in (-half_l, half_l) for v in (-half_w, half_w)]
    for cx, cy in corners:  # robot inside the field: no tunnelling
        assert (
            -tol["wall"] <= cx <= length + tol["wall"] and -tol["wall"] <= cy <= width + tol["wall"]
        )
    assert r - tol["wall"] <= ball[0] <= length - r + tol["wall"]
    assert r - tol["wall"] <= ball[1] <= width - r + tol["wall"]
    assert robot_distance(config, pose, ball) >= r - tol["overlap"]
    for touch in world.touches:
        if touch.kind == "ball":
            # the ball was within reach of the front edge, over the sensors that fired
            u, v = to_robot_frame(touch.pose, touch.ball_xy)
            closest = min(max(v, -half_w), half_w)
            assert math.hypot(u - half_l, v - closest) <= r + 1e-6
            under = bumper.sensor_at(closest)
            assert touch.first - 1 <= under <= touch.last + 1
        else:
            # a wall touches the stretch of edge under the sensors that fired
            ends = bumper.span(touch.pose, touch.first, touch.last)
            inset = min(min(x, length - x, y, width - y) for x, y in ends)
            assert inset <= tol["overlap"] + bumper.sensor_width
    assert result.touched_ball == result.ball_sensors.any()
    assert result.reflex == result.touched_wall
    assert not result.ball_gave_way or result.touched_ball


@pytest.mark.slow
def test_100k_random_actions_keep_the_world_sound() -> None:
    world, rng = World(), np.random.default_rng(2024)
    world.reset(rng)
    config = world.config
    # one substep's travel of the fastest robot point (a1/a5 corners), plus pymunk's slop
    substep = config.robot.action_duration / config.physics.substeps
    reach = math.hypot(config.robot.length / 2, config.robot.width)
    step_travel = config.robot.max_wheel_speed / config.robot.width * reach * substep
    tol = {"wall": 3 * config.physics.collision_slop, "overlap": step_travel + 0.002}
    touches = 0
    for action in rng.integers(5, size=100_000):
        result = world.step(int(action))
        _check_geometry(world, result, tol)
        if result.touched_ball:
            touches += 1
            world.respawn_ball()
    # the walk does reach the ball: the default world gives 323-350 touch series per
    # 58,223 actions on seeds 0-9 (world_finals.csv, with respawns as here), so about
    # 580 touches per 100,000
    assert touches > 450
