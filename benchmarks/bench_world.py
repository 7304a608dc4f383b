"""How fast the world runs: actions per second of the experiment's walk, on one core.

Prints, at the default world (its camera: the 64 x 48 panorama), the rate of

- ``act``: ``World.step`` alone (physics, bumper, wall reflex), the ball respawned after
  a touch;
- ``act + render + features``: a camera image and its nine blob features before every
  action, what :class:`berkeley.env.BallReachEnv` does at every step;
- ``run_life``: the paper's experiment as :func:`berkeley.experiment.run_life` runs it
  (the features of the kept series only, worked out at their touch), first under the
  earlier series rules (series dropped at a wall, whole series: the same work as the
  earlier loop), then under the default ones (series kept past walls, a memory of 40
  frames: only the remembered frames are drawn);

each beside the earlier implementation, measured in the same run: the features by one
``cv2.moments`` per colour (:func:`_moments_features`, a copy of the old path) and, for
the experiment, a look before every action (:func:`_eager_life`). The ratio is new /
old. ``World.step`` itself is shared by both, so its own gain (about 5 % of ``act``,
from precomputed motions) is not in the ratios.

Every figure is the best of ``REPEATS`` runs, the runs of all variants interleaved, in
CPU time (``time.process_time``) with OpenCV on one thread, so that other jobs on a
shared machine distort it less; the load average is printed beside it. Target: >= 10,000
actions/s for the experiment (the paper's 58,223 actions in under 6 s).

Run: ``python benchmarks/bench_world.py [n_actions]``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from berkeley.cameras import make_camera  # noqa: E402
from berkeley.config import ACTIONS, GREEN, RED, WHITE, WorldConfig  # noqa: E402
from berkeley.experiment import run_life  # noqa: E402
from berkeley.features import blob_features  # noqa: E402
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
def _walk(n_actions: int, features: Callable[[np.ndarray], np.ndarray] | None) -> None:
    """Step a fresh seeded world; before each action, look if ``features`` is given."""
    rng = np.random.default_rng(SEED)
    config = WorldConfig()
    world, camera = World(config), make_camera(config)
    world.reset(rng)
    for action in rng.integers(len(ACTIONS), size=n_actions):
        if features is not None:
            features(camera.render(world.pose, world.ball_xy))
        if world.step(int(action)).touched_ball:
            world.respawn_ball()


def main(n_actions: int = 10_000) -> None:
    cv2.setNumThreads(1)
    config = WorldConfig()
    earlier_rules = {"wall_policy": "discard", "memory": None}
    lazy, eager = run_life(2000, SEED, config, **earlier_rules), _eager_life(2000, SEED, config)
    for ours, theirs in zip(lazy["series"], eager["series"], strict=True):  # same numbers
        assert np.array_equal(ours["features"], theirs["features"])
    variants: dict[str, Callable[[], object]] = {
        "act": lambda: _walk(n_actions, None),
        "act + render + features": lambda: _walk(n_actions, blob_features),
        "earlier: cv2.moments features": lambda: _walk(n_actions, _moments_features),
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
        "act + render + features",
        "run_life (the experiment)",
        "run_life, default rules",
    )
    for name in names:
        print(f"  {name:29s}: {rate[name]:9,.0f} actions/s")
    pairs = [
        ("act + render + features", "earlier: cv2.moments features"),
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
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000)
