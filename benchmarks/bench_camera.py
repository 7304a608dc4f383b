"""How fast the robot looks: camera renders and blob features per second, on one core.

Prints, for random poses and ball positions in the default world (160 x 120 image),

- ``render``: :meth:`berkeley.camera.Camera.render` alone;
- ``blob_features``: :func:`berkeley.features.blob_features` alone, on rendered images;
- ``render + features``: both, as the experiment does before every action;
- for comparison, the textbook recipe ``cv2.inRange`` + ``cv2.moments`` for the features;

each the best of a few repeats in CPU time (``time.process_time``, which other jobs on a
shared machine distort less than wall time), then a short cProfile of render + features.
OpenCV and the BLAS are held to one thread. The whole act + render + features loop must
reach 6,000 actions/s (166 us per action; see ``bench_world.py``), so render + features
should stay well under 100 us.

Run: ``python benchmarks/bench_camera.py [n_scenes]``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OMP_NUM_THREADS", "1")

import cProfile  # noqa: E402
import io  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from berkeley.camera import Camera  # noqa: E402
from berkeley.config import GREEN, RED, WHITE, WorldConfig  # noqa: E402
from berkeley.features import blob_features  # noqa: E402

REPEATS = 5


def scenes(n: int, seed: int = 0) -> list[tuple[tuple[float, float, float], tuple[float, float]]]:
    """Random robot poses and ball positions inside the default field."""
    rng = np.random.default_rng(seed)
    field = WorldConfig().field
    out = []
    for _ in range(n):
        x, y = rng.uniform(0.3, field.length - 0.3), rng.uniform(0.3, field.width - 0.3)
        ball = (rng.uniform(0.2, field.length - 0.2), rng.uniform(0.2, field.width - 0.2))
        out.append(((x, y, rng.uniform(-np.pi, np.pi)), ball))
    return out


def inrange_moments(image: np.ndarray) -> list[float]:
    """The textbook recipe: one cv2.inRange and one cv2.moments per colour."""
    out = []
    for colour in (RED, GREEN, WHITE):
        m = cv2.moments(cv2.inRange(image, colour, colour), binaryImage=True)
        out += [m["m10"] / m["m00"], m["m01"] / m["m00"], m["m00"]] if m["m00"] else [0, 0, 0]
    return out


def best_us(work, items) -> float:
    """Best mean CPU microseconds per item over REPEATS passes."""
    best = float("inf")
    for _ in range(REPEATS):
        start = time.process_time()
        for item in items:
            work(item)
        best = min(best, (time.process_time() - start) / len(items))
    return best * 1e6


def main(n_scenes: int = 2000) -> None:
    cv2.setNumThreads(1)
    camera = Camera(WorldConfig())
    cases = scenes(n_scenes)
    images = [camera.render(pose, ball) for pose, ball in cases]
    rows = [
        ("render", best_us(lambda case: camera.render(*case), cases)),
        ("blob_features", best_us(blob_features, images)),
        ("render + features", best_us(lambda case: blob_features(camera.render(*case)), cases)),
        ("cv2.inRange + cv2.moments", best_us(inrange_moments, images)),
    ]
    print(f"{n_scenes} random scenes, 160 x 120, best of {REPEATS}, one core, CPU time")
    for name, us in rows:
        print(f"  {name:26s}: {us:7.1f} us  {1e6 / us:9,.0f} /s")
    profiler = cProfile.Profile()
    profiler.runcall(lambda: [blob_features(camera.render(*case)) for case in cases])
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(10)
    print(out.getvalue())


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
