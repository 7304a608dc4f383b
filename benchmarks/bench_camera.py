"""How fast the robot looks: camera renders and blob features per second, on one core.

First, for each camera (the 64 x 48 panorama, the default 32 x 24 pinhole and the
80 x 60 pinhole), :func:`berkeley.cameras.look` (the label image and the nine features
read off it, what the environment and the experiment do for every frame) beside the
picture's path: ``render`` (the BGR picture) read by
:func:`berkeley.features.blob_features`. The ratio look / picture's path is the figure
to watch; the features are checked equal, bit for bit, on every timed scene (that both
are today's features is tests/test_golden_scenes.py's job). For the pinholes also
``look`` with the compiled kernel switched off (its polygons and the label sums from the
Python reference), and the ratio compiled / Python.

Then, for the pinhole (80 x 60 image),

- ``render``: :meth:`berkeley.cameras.PinholeCamera.render` alone;
- ``blob_features``: :func:`berkeley.features.blob_features` alone, on rendered images,
  beside the earlier path (one ``cv2.moments`` per colour, a copy kept in
  ``bench_world.py``) and the textbook recipe ``cv2.inRange`` + ``cv2.moments``;
- ``look``: the label image and its features, as the environment does at every step;
- ``polygons``: one frame's polygons before OpenCV fills them, from the compiled kernel
  and from the Python reference (``PinholeCamera._reference_polygons``);
- ``clip_polygon``: the room's faces of every frame clipped to the view frustum, by the
  library's plain-Python Sutherland-Hodgman beside the same algorithm with each plane's
  pass vectorised in NumPy (:func:`_numpy_clip`). The faces have four corners and the
  clipped ones five or six, so NumPy's cost per call (a dozen calls a plane) outweighs
  the loop it saves: this is why the library keeps the plain loop;

each the best of a few interleaved repeats in CPU time (``time.process_time``, which other
jobs on a shared machine distort less than wall time), with the load average, then a
short cProfile of look through the Python path. OpenCV and the BLAS are held to one thread.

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

from berkeley import features  # noqa: E402
from berkeley.cameras import (  # noqa: E402
    PinholeCamera,
    clip_polygon,
    look,
    make_camera,
    pinhole,
)
from berkeley.config import (  # noqa: E402
    GREEN,
    PINHOLE_CAMERA,
    RED,
    WHITE,
    PanoramaConfig,
    WorldConfig,
)
from berkeley.features import blob_features  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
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


def best_us(works: dict[str, tuple[Callable, list]], chunk: int = 50) -> dict[str, float]:
    """Mean CPU microseconds per item, each chunk of items at its best of REPEATS passes.

    The works run interleaved, chunk by chunk, so a burst of load from other jobs hits
    them alike; taking each chunk's best pass and summing over the chunks keeps every
    item in the figure while dropping the passes that another job slowed.
    """
    totals = dict.fromkeys(works, 0.0)
    n_items = len(next(iter(works.values()))[1])
    for first in range(0, n_items, chunk):
        best = dict.fromkeys(works, float("inf"))
        for _ in range(REPEATS):
            for name, (work, items) in works.items():
                part = items[first : first + chunk]
                start = time.process_time()
                for item in part:
                    work(item)
                best[name] = min(best[name], time.process_time() - start)
        for name in works:
            totals[name] += best[name]
    return {name: seconds / n_items * 1e6 for name, seconds in totals.items()}


def python_path(work: Callable) -> Callable:
    """``work`` with the pinhole's compiled kernel switched off (its Python reference)."""

    def run(item: object) -> object:
        saved = pinhole.kernel, features.kernel
        pinhole.kernel = features.kernel = None
        try:
            return work(item)
        finally:
            pinhole.kernel, features.kernel = saved

    return run


def compare_paths(name: str, config: WorldConfig, n_scenes: int) -> None:
    """look of one camera beside the picture's path (render the BGR picture, then read it)."""
    camera = make_camera(config)
    cases = scenes(n_scenes, seed=1)
    for case in cases:  # the same features, bit for bit, on every timed scene
        assert look(camera, *case).tobytes() == blob_features(camera.render(*case)).tobytes()
    works = {
        "look (labels + features)": (lambda case: look(camera, *case), cases),
        "render + blob_features": (lambda case: blob_features(camera.render(*case)), cases),
        "labels": (lambda case: camera.labels(*case), cases),
        "render (BGR)": (lambda case: camera.render(*case), cases),
    }
    compiled = isinstance(camera, PinholeCamera) and pinhole.kernel is not None
    if compiled:
        python_look = python_path(lambda case: look(camera, *case))
        for case in cases:
            assert python_look(case).tobytes() == look(camera, *case).tobytes()
        works["look, Python path"] = (python_look, cases)
    us = best_us(works)
    print(f"{name}: {n_scenes} random scenes, best of {REPEATS}, one core, CPU time")
    for label, value in us.items():
        print(f"  {label:32s}: {value:7.1f} us  {1e6 / value:9,.0f} /s")
    look_ratio = us["look (labels + features)"] / us["render + blob_features"]
    print(f"  look / render + blob_features   : {look_ratio:.3f}")
    if compiled:
        kernel_ratio = us["look (labels + features)"] / us["look, Python path"]
        print(f"  look / look through Python      : {kernel_ratio:.3f}")


def main(n_scenes: int = 2000) -> None:
    cv2.setNumThreads(1)
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"load average (1, 5, 15 min): {load} on {os.cpu_count()} cores")
    panorama = WorldConfig(camera=PanoramaConfig())
    compare_paths("panorama 64 x 48 (PanoramaConfig())", panorama, n_scenes)
    compare_paths("pinhole 32 x 24 (the default world)", WorldConfig(), n_scenes)
    compare_paths("pinhole 80 x 60 (PINHOLE_CAMERA)", WorldConfig(camera=PINHOLE_CAMERA), n_scenes)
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
            "look": (lambda case: look(camera, *case), cases),
            "polygons (kernel)": (lambda case: camera._polygons(*case[0], *case[1]), cases),
            "polygons (Python)": (
                lambda case: camera._reference_polygons(*case[0], *case[1]),
                cases,
            ),
            "clip_polygon (Python)": (
                lambda frame: [clip_polygon(face, planes) for face in frame],
                as_lists,
            ),
            "clip in NumPy": (lambda frame: [_numpy_clip(f, plane_array) for f in frame], faces),
        }
    )
    print(f"pinhole: {n_scenes} random scenes, 80 x 60, best of {REPEATS}, one core, CPU time")
    for name, value in us.items():
        print(f"  {name:26s}: {value:7.1f} us  {1e6 / value:9,.0f} /s")
    print(f"  blob_features / earlier   : {us['earlier: cv2.moments'] / us['blob_features']:.2f}x")
    print(f"  NumPy clip / Python clip  : {us['clip in NumPy'] / us['clip_polygon (Python)']:.2f}x")
    if pinhole.kernel is not None:
        ratio = us["polygons (Python)"] / us["polygons (kernel)"]
        print(f"  Python / kernel polygons  : {ratio:.1f}x")
    else:
        print("  (the kernel is not built: both polygon rows are the Python reference)")
    profiler = cProfile.Profile()
    profiler.runcall(python_path(lambda items: [look(camera, *case) for case in items]), cases)
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(10)
    print(out.getvalue())


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
