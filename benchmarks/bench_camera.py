"""How fast the robot looks: camera renders and blob features per second, on one core.

Prints, for random poses and ball positions in the default world (80 x 60 image),

- ``render``: :meth:`berkeley.cameras.PinholeCamera.render` alone;
- ``blob_features``: :func:`berkeley.features.blob_features` alone, on rendered images,
  beside the earlier path (one ``cv2.moments`` per colour, a copy kept in
  ``bench_world.py``) and the textbook recipe ``cv2.inRange`` + ``cv2.moments``;
- ``render + features``: both, as the environment does at every step;
- ``clip_polygon``: the room's faces of every frame clipped to the view frustum, by the
  library's plain-Python Sutherland-Hodgman beside the same algorithm with each plane's
  pass vectorised in NumPy (:func:`_numpy_clip`). The faces have four corners and the
  clipped ones five or six, so NumPy's cost per call (a dozen calls a plane) outweighs
  the loop it saves: this is why the library keeps the plain loop;

each the best of a few interleaved repeats in CPU time (``time.process_time``, which other
jobs on a shared machine distort less than wall time), with the load average, then a
short cProfile of render + features. OpenCV and the BLAS are held to one thread.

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
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from berkeley.cameras import PinholeCamera, clip_polygon  # noqa: E402
from berkeley.config import GREEN, PINHOLE_CAMERA, RED, WHITE, WorldConfig  # noqa: E402
from berkeley.features import blob_features  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_world import _moments_features  # noqa: E402

REPEATS = 7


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


def _numpy_clip(polygon: np.ndarray, planes: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman, each plane's pass vectorised over the vertices in NumPy."""
    for plane in planes:
        d = polygon @ plane
        if len(d) == 0 or d.min() >= 0:
            continue
        if d.max() < 0:
            return polygon[:0]
        before, d_before = np.roll(polygon, 1, axis=0), np.roll(d, 1)
        cross = (d_before >= 0) != (d >= 0)  # the edge into vertex i crosses the plane
        t = d_before[cross] / (d_before[cross] - d[cross])
        slots = np.empty((len(d), 2, 3))  # per vertex: the cut on its edge in, then itself
        slots[cross, 0] = before[cross] + t[:, None] * (polygon[cross] - before[cross])
        slots[:, 1] = polygon
        polygon = slots[np.column_stack((cross, d >= 0))]
    return polygon


def best_us(works: dict[str, tuple[Callable, list]]) -> dict[str, float]:
    """Best mean CPU microseconds per item over REPEATS interleaved passes."""
    best = dict.fromkeys(works, float("inf"))
    for _ in range(REPEATS):
        for name, (work, items) in works.items():
            start = time.process_time()
            for item in items:
                work(item)
            best[name] = min(best[name], (time.process_time() - start) / len(items))
    return {name: seconds * 1e6 for name, seconds in best.items()}


def main(n_scenes: int = 2000) -> None:
    cv2.setNumThreads(1)
    camera = PinholeCamera(WorldConfig(camera=PINHOLE_CAMERA))  # the pinhole's clipper is timed
    cases = scenes(n_scenes)
    images = [camera.render(pose, ball) for pose, ball in cases]
    for image in images[:200]:  # the one-pass sums give the earlier numbers exactly
        assert np.array_equal(blob_features(image), _moments_features(image))
    planes = camera._draw_planes
    faces = []  # per frame, its faces in the camera frame (what render clips)
    for pose, _ in cases:
        origin, rotation = camera.frame(pose)
        corners = (camera._corners - origin) @ rotation.T
        faces.append([corners[rows] for rows, _ in camera._faces])
    for frame in faces[:200]:  # the two clippers give the same polygons
        for face in frame:
            np.testing.assert_allclose(
                _numpy_clip(face, np.array(planes)),
                np.array(clip_polygon(face.tolist(), planes)).reshape(-1, 3),
                atol=1e-12,
            )
    as_lists = [[face.tolist() for face in frame] for frame in faces]
    plane_array = np.array(planes)
    us = best_us(
        {
            "render": (lambda case: camera.render(*case), cases),
            "blob_features": (blob_features, images),
            "earlier: cv2.moments": (_moments_features, images),
            "cv2.inRange + cv2.moments": (inrange_moments, images),
            "render + features": (lambda case: blob_features(camera.render(*case)), cases),
            "clip_polygon (Python)": (
                lambda frame: [clip_polygon(face, planes) for face in frame],
                as_lists,
            ),
            "clip in NumPy": (lambda frame: [_numpy_clip(f, plane_array) for f in frame], faces),
        }
    )
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"{n_scenes} random scenes, 80 x 60, best of {REPEATS}, one core, CPU time")
    print(f"load average (1, 5, 15 min): {load} on {os.cpu_count()} cores")
    for name, value in us.items():
        print(f"  {name:26s}: {value:7.1f} us  {1e6 / value:9,.0f} /s")
    print(f"  blob_features / earlier   : {us['earlier: cv2.moments'] / us['blob_features']:.2f}x")
    print(f"  NumPy clip / Python clip  : {us['clip in NumPy'] / us['clip_polygon (Python)']:.2f}x")
    profiler = cProfile.Profile()
    profiler.runcall(lambda: [blob_features(camera.render(*case)) for case in cases])
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(10)
    print(out.getvalue())


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
