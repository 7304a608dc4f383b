"""How fast the world runs: actions per second of the experiment's inner loop.

Prints, on one core (OpenCV limited to one thread), the rate of

- ``act``: ``World.step`` alone (physics, bumper, wall reflex);
- ``act + render + features``: the experiment's loop (:func:`berkeley.experiment.run_life`),
  a camera image and its nine blob features before every action;

each the best of a few repeats, timed in CPU time (``time.process_time``) so that other
jobs on a shared machine distort it less, then a short cProfile summary of the full loop. Target:
>= 6,000 actions/s for the full loop, so the paper's 58,223 actions take under 10 s.

Run: ``python benchmarks/bench_world.py [n_actions]``.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import sys
import time

import cv2
import numpy as np

from berkeley.camera import Camera
from berkeley.config import WorldConfig
from berkeley.features import blob_features
from berkeley.paper import RANDOM_ACTIONS
from berkeley.world import World

REPEATS = 3


def act(world: World, actions: np.ndarray) -> None:
    """The random walk alone: step, and respawn the ball after a touch."""
    for action in actions:
        if world.step(int(action)).touched_ball:
            world.respawn_ball()


def act_and_look(world: World, camera: Camera, actions: np.ndarray) -> None:
    """The experiment's loop: look (image -> features) before every action."""
    for action in actions:
        blob_features(camera.render(world.pose, world.ball_xy))
        if world.step(int(action)).touched_ball:
            world.respawn_ball()


def rate(loop, n_actions: int, seed: int = 0, **parts) -> float:
    """Best actions/s over REPEATS fresh, identically seeded runs of ``loop``."""
    best = 0.0
    for _ in range(REPEATS):
        rng = np.random.default_rng(seed)
        world = World(WorldConfig())
        world.reset(rng)
        actions = rng.integers(5, size=n_actions)
        start = time.process_time()
        loop(world, *parts.values(), actions)
        best = max(best, n_actions / (time.process_time() - start))
    return best


def profile(n_actions: int) -> str:
    rng = np.random.default_rng(0)
    world, camera = World(), Camera(WorldConfig())
    world.reset(rng)
    actions = rng.integers(5, size=n_actions)
    profiler = cProfile.Profile()
    profiler.runcall(act_and_look, world, camera, actions)
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(12)
    return out.getvalue()


def main(n_actions: int = 20_000) -> None:
    cv2.setNumThreads(1)
    camera = Camera(WorldConfig())
    alone = rate(act, n_actions)
    full = rate(act_and_look, n_actions, camera=camera)
    print(f"{n_actions} random actions, best of {REPEATS}, one core, CPU time")
    print(f"  act                      : {alone:9,.0f} actions/s")
    print(
        f"  act + render + features  : {full:9,.0f} actions/s "
        f"(the paper's {RANDOM_ACTIONS:,} actions in {RANDOM_ACTIONS / full:.1f} s)"
    )
    print(profile(n_actions // 4))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20_000)
