"""How fast the world runs: actions per second of the experiment's walk, on one core.

Prints, at the default world (its camera: the 32 x 24 forward pinhole), the rate of

- ``act``: ``World.step`` alone (physics, bumper, wall reflex), the ball respawned after
  a touch;
- ``act + look``: :func:`berkeley.cameras.look` (the label image and the nine features
  read off it, no BGR picture) before every action, what
  :class:`berkeley.env.BallReachEnv` does at every step; and the same with the
  pinhole's compiled kernel switched off (``act + look, Python path``: its polygons and
  the label sums from the Python reference);
- ``run_life``: the paper's experiment as :func:`berkeley.experiment.run_life` runs it
  (the features of the kept series only, worked out at their touch), first under the
  earlier series rules (series dropped at a wall, whole series: the same work as the
  earlier loop), then under the default ones (series kept past walls, a memory of 40
  frames: only the remembered frames are drawn);

each beside the earlier implementation, measured in the same run: a BGR render and its
features by one ``cv2.moments`` per colour (:func:`_moments_features`, a copy of the old
path) and, for the experiment, a look before every action (:func:`_eager_life`). The ratio is new /
old. ``World.step`` itself is shared by both, so its own gain (about 5 % of ``act``,
from precomputed motions) is not in the ratios.

Every figure is the best of ``REPEATS`` runs, the runs of all variants interleaved, in
CPU time (``time.process_time``) with OpenCV on one thread, so that other jobs on a
shared machine distort it less; the load average is printed beside it. Target: >= 10,000
actions/s for the experiment (the paper's 58,223 actions in under 6 s).

Then the environment (issue 21): steps/s of ``gymnasium.make("berkeley/BallReach-v0")``
(with Gymnasium's checker, order and time-limit wrappers), of the unwrapped
:class:`berkeley.env.BallReachEnv`, and of the learner's direct path
(:class:`berkeley.reaching._ReachTask`), for a pinhole also ``gym.make`` with its
compiled kernel switched off (the Python path), each beside a plain pymunk loop with an
equally sized frame measured in the same run (:class:`_PlainLoop`: the same bodies and solver
settings, velocities set every substep through pymunk's public API, the panorama
ray-cast pixel by pixel, one ``cv2.moments`` per colour). Target: ``gym.make`` at least
3.5x the plain loop. ``/proc/loadavg`` is printed before and after.

Run: ``python benchmarks/bench_world.py [n_actions] [--env-only] [--profile]``;
``--profile`` prints cProfile's top of 2,000 unwrapped env steps.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OMP_NUM_THREADS", "1")

import cProfile  # noqa: E402
import io  # noqa: E402
import math  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import gymnasium  # noqa: E402
import numpy as np  # noqa: E402
import pymunk  # noqa: E402

from berkeley import ENV_ID, features  # noqa: E402
from berkeley.cameras import look, make_camera, pinhole  # noqa: E402
from berkeley.config import (  # noqa: E402
    ACTIONS,
    BACKGROUND,
    GREEN,
    RED,
    WHITE,
    PanoramaConfig,
    WorldConfig,
)
from berkeley.env import BallReachEnv  # noqa: E402
from berkeley.experiment import run_life  # noqa: E402
from berkeley.paper import RANDOM_ACTIONS  # noqa: E402
from berkeley.world import World  # noqa: E402

REPEATS = 7
SEED = 0

# ------------------------------------------------------------------ the earlier paths
_QUARTER = 0xC0
_WORD_MASK = np.uint32(_QUARTER | _QUARTER << 8 | _QUARTER << 16)
_CELLS = np.array(
    [
        (b & _QUARTER) | (g & _QUARTER) << 8 | (r & _QUARTER) << 16
        for b, g, r in (RED, GREEN, WHITE)
    ],
    dtype=np.uint32,
)[:, None, None]


def _moments_features(image: np.ndarray) -> np.ndarray:
    """blob_features as it was: the same masks, then one cv2.moments per colour."""
    height, width, _ = image.shape
    words = cv2.cvtColor(image, cv2.COLOR_BGR2BGRA).view("<u4").reshape(height, width)
    features = np.empty(9)
    for k, mask in enumerate(((words & _WORD_MASK) == _CELLS).view(np.uint8)):
        m = cv2.moments(mask)
        area = m["m00"]
        if area > 0:
            features[3 * k : 3 * k + 3] = m["m10"] / area, m["m01"] / area, area
        else:
            features[3 * k : 3 * k + 3] = (width - 1) / 2, (height - 1) / 2, 0.0
    return features


def _eager_life(n_actions: int, seed: int, config: WorldConfig) -> dict:
    """run_life as it was: render and take the features before every action."""
    rng = np.random.default_rng(seed)
    world, camera = World(config), make_camera(config)
    world.reset(rng)
    kept, n_wall = [], 0
    current: dict = {"features": [], "actions": [], "poses": [], "balls": []}
    for action in rng.integers(len(ACTIONS), size=n_actions):
        pose, ball = world.pose, world.ball_xy
        current["features"].append(_moments_features(camera.render(pose, ball)))
        current["actions"].append(int(action))
        current["poses"].append(pose)
        current["balls"].append(ball)
        result = world.step(int(action))
        if result.touched_ball:
            current["sensors"] = result.ball_sensors.copy()
            kept.append(current)
            world.respawn_ball()
            current = {"features": [], "actions": [], "poses": [], "balls": []}
        elif result.touched_wall:
            n_wall += 1
            current = {"features": [], "actions": [], "poses": [], "balls": []}
    return {"series": kept, "n_wall": n_wall}


# ------------------------------------------------------------------ the loops timed
def _walk(n_actions: int, see: Callable[[object, tuple, tuple], object] | None) -> None:
    """Step a fresh seeded world; before each action, ``see(camera, pose, ball)`` if given."""
    rng = np.random.default_rng(SEED)
    config = WorldConfig()
    world, camera = World(config), make_camera(config)
    world.reset(rng)
    for action in rng.integers(len(ACTIONS), size=n_actions):
        if see is not None:
            see(camera, world.pose, world.ball_xy)
        if world.step(int(action)).touched_ball:
            world.respawn_ball()


def _render_moments(camera: object, pose: tuple, ball: tuple) -> np.ndarray:
    """The earlier look: a BGR picture, then one cv2.moments per colour."""
    return _moments_features(camera.render(pose, ball))


def _python_path(work: Callable[[], object]) -> Callable[[], object]:
    """``work`` with the pinhole's compiled kernel switched off (its Python reference)."""

    def run() -> None:
        saved = pinhole.kernel, features.kernel
        pinhole.kernel = features.kernel = None
        try:
            work()
        finally:
            pinhole.kernel, features.kernel = saved

    return run


# ------------------------------------------------------------------ the environment
class _PlainLoop:
    """The task as a plain pymunk prototype would run it: the reference of the env's rate.

    The world's bodies (walls, ball, robot; masses, solver iterations and substeps of
    the default config) in one pymunk space; an action sets the robot's velocity and
    turn rate before every substep through pymunk's public API (no guide joints, no
    bumper, no reflex); a ball touch (a contact callback) respawns the ball. After every
    action an equally sized frame, ray-cast pixel by pixel over the camera's own field of
    view (floor, wall or sky per pixel from its ray, the ball by each ray's miss distance),
    coloured, then one mask and ``cv2.moments`` per colour, as a first version would.
    """

    def __init__(self, config: WorldConfig, seed: int) -> None:
        self.config, self.rng = config, np.random.default_rng(seed)
        field, physics, robot = config.field, config.physics, config.robot
        self.space = space = pymunk.Space()
        space.iterations, space.damping = physics.iterations, 1.0 - config.ball.damping
        t = physics.wall_thickness
        for a, b in (
            ((0, -t), (field.length, -t)),
            ((0, field.width + t), (field.length, field.width + t)),
            ((-t, 0), (-t, field.width)),
            ((field.length + t, 0), (field.length + t, field.width)),
        ):
            space.add(pymunk.Segment(space.static_body, a, b, t))
        self.robot = pymunk.Body(
            robot.mass, pymunk.moment_for_box(robot.mass, (robot.length, robot.width))
        )
        box = pymunk.Poly.create_box(self.robot, (robot.length, robot.width))
        box.collision_type = 1
        ball = config.ball
        self.ball = pymunk.Body(ball.mass, pymunk.moment_for_circle(ball.mass, 0, ball.radius))
        disc = pymunk.Circle(self.ball, ball.radius)
        disc.collision_type = 2
        space.add(self.robot, box, self.ball, disc)
        self.touched = False
        space.on_collision(1, 2, begin=self._touch)
        self.robot.position = (field.length / 2, field.width / 2)
        self.ball.position = (field.length / 4, field.width / 4)
        self.dt = robot.action_duration / physics.substeps
        self.steps = physics.substeps + 1
        speed = robot.max_wheel_speed
        self.motions = [
            ((left + right) / 2 * speed, (right - left) * speed / robot.width)
            for left, right in ACTIONS
        ]
        cam = config.camera
        w, h = cam.width_px, cam.height_px
        # one ray per pixel over the camera's own field of view (a pinhole's vertical one
        # from its width's), so the frame is as large as the library's and as wide
        hfov = math.radians(cam.hfov_deg)
        if cam.model == "panoramic":
            vfov = math.radians(cam.vfov_deg)
        else:
            vfov = 2 * math.atan(math.tan(hfov / 2) * h / w)
        azimuth = (hfov / w) * ((w - 1) / 2 - np.arange(w))
        elevation = vfov / h * ((h - 1) / 2 - np.arange(h)) - math.radians(cam.tilt_deg)
        self.azimuth, self.elevation = np.meshgrid(azimuth, elevation)  # per pixel
        self.palette = np.array([GREEN, WHITE, BACKGROUND, RED], dtype=np.uint8)

    def _touch(self, arbiter: object, space: object, data: object) -> None:
        self.touched = True

    def step(self, action: int) -> np.ndarray:
        speed, turn = self.motions[action]
        robot = self.robot
        for _ in range(self.steps):
            angle = robot.angle
            robot.velocity = (speed * math.cos(angle), speed * math.sin(angle))
            robot.angular_velocity = turn
            self.space.step(self.dt)
        if self.touched:
            self.touched = False
            field = self.config.field
            self.ball.position = tuple(
                self.rng.uniform(0.2, 1.0, 2) * (field.length - 0.4, field.width - 0.4)
            )
            self.ball.velocity = (0.0, 0.0)
        return self.features(self.frame())

    def frame(self) -> np.ndarray:
        """The panorama, every pixel's ray on its own."""
        field, cam, ball = self.config.field, self.config.camera, self.config.ball
        x, y = self.robot.position
        theta = self.robot.angle
        ox, oy, oz = (
            x + cam.forward * math.cos(theta),
            y + cam.forward * math.sin(theta),
            cam.height,
        )
        heading = self.azimuth + theta
        c, s = np.cos(heading), np.sin(heading)
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(c > 0, (field.length - ox) / c, np.where(c < 0, -ox / c, np.inf))
            ty = np.where(s > 0, (field.width - oy) / s, np.where(s < 0, -oy / s, np.inf))
        wall = np.minimum(tx, ty)
        z = oz + wall * np.tan(self.elevation)
        labels = np.where(z < 0, 0, np.where(z < field.wall_height, 1, 2))
        bx, by = self.ball.position
        vx, vy, vz = bx - ox, by - oy, ball.radius - oz
        dx, dy, dz = np.cos(self.elevation) * c, np.cos(self.elevation) * s, np.sin(self.elevation)
        along = vx * dx + vy * dy + vz * dz
        miss2 = vx * vx + vy * vy + vz * vz - along * along
        labels[(along > 0) & (miss2 < ball.radius**2)] = 3
        return self.palette[labels]

    @staticmethod
    def features(image: np.ndarray) -> np.ndarray:
        features = np.empty(9)
        for k, colour in enumerate((RED, GREEN, WHITE)):
            m = cv2.moments(np.all(image == colour, axis=2).astype(np.uint8))
            area = m["m00"]
            features[3 * k : 3 * k + 3] = (
                (m["m10"] / area, m["m01"] / area, area) if area else (0, 0, 0)
            )
        return features


def _env_steps(env: gymnasium.Env, n_steps: int) -> None:
    """Seeded random actions; a new episode when one terminates or truncates."""
    rng = np.random.default_rng(SEED)
    env.reset(seed=SEED)
    for action in rng.integers(len(ACTIONS), size=n_steps):
        _, _, terminated, truncated, _ = env.step(int(action))
        if terminated or truncated:
            env.reset()


def _plain_steps(config: WorldConfig, n_steps: int) -> None:
    loop = _PlainLoop(config, SEED)
    for action in np.random.default_rng(SEED).integers(len(ACTIONS), size=n_steps):
        loop.step(int(action))


def _loadavg() -> str:
    return Path("/proc/loadavg").read_text().strip()


def env_rates(n_steps: int = 2_000, repeats: int = 5) -> None:
    """The env's steps/s beside the plain pymunk loop's, in the default world (a forward
    pinhole) and in the panorama's, each with a plain loop drawing an equal frame."""
    for name, config in WORLDS.items():
        print(f"--- {name}: {config.camera.model}, {config.camera.width_px} x "
              f"{config.camera.height_px} px")  # fmt: skip
        _env_rates(config, n_steps, repeats)


WORLDS = {
    "the default world": WorldConfig(),
    "the panorama's world": WorldConfig(camera=PanoramaConfig()),
}


def _env_rates(config: WorldConfig, n_steps: int, repeats: int) -> None:
    """The env's steps/s beside the plain pymunk loop's, best of ``repeats``, interleaved."""
    width = config.camera.width_px
    space = {"f3": [0.0, 3.0, 10.0, 30.0], "f1": [0.0, width / 3, 2 * width / 3]}
    made = lambda: gymnasium.make(ENV_ID, config=config)  # noqa: E731
    variants: dict[str, Callable[[], object]] = {
        "gymnasium.make (checked)": lambda: _env_steps(made(), n_steps),
        "BallReachEnv, unwrapped": lambda: _env_steps(BallReachEnv(config, max_steps=100), n_steps),
        "plain pymunk loop": lambda: _plain_steps(config, n_steps),
    }
    try:  # the learner's direct path (absent before issue 21: the benchmark runs there too)
        from berkeley.reaching import _ReachTask

        task = lambda: _env_steps(_ReachTask(config, space, 100), n_steps)  # noqa: E731
        variants = {**dict(list(variants.items())[:2]), "direct path (learner)": task} | variants
    except ImportError:
        pass
    if config.camera.model == "pinhole" and pinhole.kernel is not None:  # then the plain loop
        plain = variants.pop("plain pymunk loop")
        variants["gym.make, Python camera"] = _python_path(variants["gymnasium.make (checked)"])
        variants["plain pymunk loop"] = plain
    print(f"/proc/loadavg before: {_loadavg()}")
    best = dict.fromkeys(variants, float("inf"))
    for _ in range(repeats):
        for name, work in variants.items():
            start = time.process_time()
            work()
            best[name] = min(best[name], time.process_time() - start)
    print(f"/proc/loadavg after:  {_loadavg()}")
    plain = n_steps / best["plain pymunk loop"]
    print(f"{n_steps:,} env steps, best of {repeats}, CPU time; ratio = steps/s / plain loop's")
    for name, seconds in best.items():
        rate = n_steps / seconds
        print(f"  {name:26s}: {rate:9,.0f} steps/s   {rate / plain:5.2f}x")
    print("target: gymnasium.make >= 3.50x the plain pymunk loop")


def profile_env(n_steps: int = 2_000) -> None:
    """cProfile's top of ``n_steps`` unwrapped env steps (cumulative time)."""
    env = BallReachEnv(max_steps=100)
    _env_steps(env, 200)  # warm
    profiler = cProfile.Profile()
    profiler.runcall(_env_steps, env, n_steps)
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("cumulative").print_stats(20)
    print(f"cProfile of {n_steps:,} unwrapped BallReachEnv steps; /proc/loadavg: {_loadavg()}")
    print(out.getvalue())


def main(n_actions: int = 10_000) -> None:
    cv2.setNumThreads(1)
    config = WorldConfig()
    earlier_rules = {"wall_policy": "discard", "memory": None}
    lazy, eager = run_life(2000, SEED, config, **earlier_rules), _eager_life(2000, SEED, config)
    for ours, theirs in zip(lazy["series"], eager["series"], strict=True):  # same numbers
        assert np.array_equal(ours["features"], theirs["features"])
    variants: dict[str, Callable[[], object]] = {
        "act": lambda: _walk(n_actions, None),
        "act + look": lambda: _walk(n_actions, look),
        "act + look, Python path": _python_path(lambda: _walk(n_actions, look)),
        "earlier: render + cv2.moments": lambda: _walk(n_actions, _render_moments),
        "run_life (the experiment)": lambda: run_life(n_actions, SEED, config, **earlier_rules),
        "earlier: look every action": lambda: _eager_life(n_actions, SEED, config),
        "run_life, default rules": lambda: run_life(n_actions, SEED, config),
    }
    best = dict.fromkeys(variants, float("inf"))
    for _ in range(REPEATS):
        for name, work in variants.items():
            start = time.process_time()
            work()
            best[name] = min(best[name], time.process_time() - start)
    rate = {name: n_actions / seconds for name, seconds in best.items()}
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    cam = config.camera
    size = f"{cam.model} {cam.width_px} x {cam.height_px} camera"
    print(f"{n_actions:,} random actions, {size}, best of {REPEATS}, one core, CPU time")
    print(f"load average (1, 5, 15 min): {load} on {os.cpu_count()} cores")
    names = (
        "act",
        "act + look",
        "act + look, Python path",
        "run_life (the experiment)",
        "run_life, default rules",
    )
    for name in names:
        print(f"  {name:29s}: {rate[name]:9,.0f} actions/s")
    pairs = [
        ("act + look", "earlier: render + cv2.moments"),
        ("run_life (the experiment)", "earlier: look every action"),
    ]
    for new, old in pairs:
        ratio = rate[new] / rate[old]
        print(f"  {old:29s}: {rate[old]:9,.0f} actions/s   {new} / earlier = {ratio:.2f}")
    experiment, earlier = (RANDOM_ACTIONS / rate[name] for name in pairs[1])
    print(f"the paper's {RANDOM_ACTIONS:,} actions: {experiment:.1f} s (earlier {earlier:.1f} s)")
    default = RANDOM_ACTIONS / rate["run_life, default rules"]
    print(f"  under the default series rules: {default:.1f} s")
    looked = sum(len(s["actions"]) for s in lazy["series"])
    print(f"run_life drew {looked:,} of 2,000 frames (the rest: series discarded at a wall)")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    cv2.setNumThreads(1)
    if "--profile" in sys.argv:
        profile_env()
    elif "--env-only" in sys.argv:
        env_rates()
    else:
        main(int(args[0]) if args else 10_000)
        env_rates()
