"""Exercise on the blob features f1..f9 of a camera image (section 4.1), with OpenCV.

Two kinds of image: camera-like scenes drawn here (:func:`scene`, any size), and frames
of the course world's camera (:func:`camera_frame`, the pinhole of
:data:`berkeley.scenario.COURSE`, as the robot sees the field; a stored scenario, so a
new default world does not change the cases). Both are drawn without antialiasing, so every
pixel has exactly one of the scene's colours (:mod:`berkeley.config`): an exact colour
match and the library's colour cube agree on them.
"""

from __future__ import annotations

import cv2
import numpy as np

from berkeley.config import BACKGROUND, BLUE, GREEN, RED, WHITE
from berkeley.features import COLOUR_BGR
from berkeley.scenario import COURSE

from .spec import Case, Exercise, Hint, Outcome, all_close, as_vector, random_cases

ABS = 1e-6
COLOURS = COLOUR_BGR  # the schema's colours, in the order of f1..f9


def _reference(image_bgr: np.ndarray) -> np.ndarray:
    from berkeley.features import blob_features

    return np.asarray(blob_features(image_bgr), dtype=float)


def scene(
    width: int,
    height: int,
    *,
    horizon: int | None,
    wall: int,
    ball: tuple[int, int, int] | None,
    goal: tuple[int, int, int, int] | None = None,
) -> np.ndarray:
    """A camera-like image: background, a white wall band, green ground, ball, goal.

    ``horizon`` is the first green row (None: no ground); ``wall`` the wall band's
    height in rows above it; ``ball`` (x, y, radius) in pixels; ``goal`` (x0, y0, x1, y1).
    """
    image = np.empty((height, width, 3), np.uint8)
    image[:] = BACKGROUND
    if horizon is not None:
        image[max(horizon - wall, 0) : horizon] = WHITE
        image[horizon:] = GREEN
    if goal is not None:
        cv2.rectangle(image, goal[:2], goal[2:], BLUE, thickness=-1, lineType=cv2.LINE_8)
    if ball is not None:
        cv2.circle(image, ball[:2], ball[2], RED, thickness=-1, lineType=cv2.LINE_8)
    return image


def camera_frame(pose: tuple[float, float, float], ball_xy: tuple[float, float]) -> np.ndarray:
    """The course world's camera's BGR frame (:data:`berkeley.scenario.COURSE`) at ``pose``.

    ``pose`` is the robot's (x, y, theta) in m and rad, ``ball_xy`` the ball's centre (m).
    """
    from berkeley.cameras import make_camera

    return make_camera(COURSE.world).render(pose, ball_xy)


def _ahead(pose: tuple[float, float, float], gap: float, side: float = 0.0) -> np.ndarray:
    """The course camera's frame of a ball ``gap`` m ahead of the bumper, ``side`` m left."""
    from berkeley.world import ball_ahead

    return camera_frame(pose, ball_ahead(COURSE.world, pose, gap, side))


MIDFIELD = (1.2, 1.68, 0.0)  # the robot mid-field, facing +x (the far, yellow goal's wall)


def _camera_cases() -> list[Case]:
    """Frames of the course camera: the ball ahead, touching, aside, behind; a goal."""
    facing_blue = (0.9, 1.68, np.pi)  # facing the blue goal's wall at x = 0
    return [
        Case((_ahead(MIDFIELD, 0.3),), "the course camera: the ball 0.3 m ahead"),
        Case((_ahead(MIDFIELD, 0.0),), "the course camera: the ball at the bumper"),
        Case((_ahead(MIDFIELD, 0.6, 0.5),), "the course camera: the ball ahead, to the left"),
        Case((camera_frame(MIDFIELD, (0.6, 1.68)),), "the course camera: the ball behind"),
        Case((_ahead(facing_blue, 0.4, -0.2),), "the course camera: the ball and a goal"),
    ]


def _random_frames(seed: int, n: int) -> list[Case]:
    """Frames of the course camera from random poses; the ball mostly ahead, else anywhere."""
    from berkeley.world import ball_ahead

    config = COURSE.world
    length, width, r = config.field.length, config.field.width, config.ball.radius

    def frame(rng: np.random.Generator, _: int) -> Case | None:
        pose = (
            rng.uniform(0.3, length - 0.3),
            rng.uniform(0.3, width - 0.3),
            rng.uniform(-np.pi, np.pi),
        )
        if rng.random() < 0.7:
            ball = ball_ahead(config, pose, rng.uniform(0.0, 1.5), rng.uniform(-0.8, 0.8))
        else:
            ball = (rng.uniform(r, length - r), rng.uniform(r, width - r))
        if not (r <= ball[0] <= length - r and r <= ball[1] <= width - r):  # off the field
            return None
        return Case((camera_frame(pose, ball),), "the course camera: a random frame")

    return random_cases(seed, n, frame, until_n=True)


def _cases() -> list[Case]:
    cases = [
        Case((scene(40, 30, horizon=18, wall=6, ball=(12, 22, 4)),), "a ball on the ground"),
        Case(
            (scene(48, 36, horizon=20, wall=8, ball=(30, 24, 5), goal=(2, 14, 14, 19)),),
            "a ball and a blue goal",
        ),
        Case((scene(40, 30, horizon=15, wall=5, ball=None),), "no ball in view"),
        Case((scene(32, 24, horizon=None, wall=0, ball=(16, 12, 20)),), "only the ball, close"),
        Case((scene(30, 20, horizon=None, wall=0, ball=None),), "no colour at all"),
    ]
    return cases + _camera_cases() + _random_scenes(20010607, 8) + _random_frames(20010608, 4)


def _random_scenes(seed: int, n: int) -> list[Case]:
    return random_cases(seed, n, _random_scene)


def _random_scene(rng: np.random.Generator, _: int) -> Case:
    width, height = int(rng.integers(40, 161)), int(rng.integers(30, 121))
    horizon = int(rng.integers(height // 4, height))
    ball = (
        int(rng.integers(0, width)),
        int(rng.integers(horizon // 2, height)),
        int(rng.integers(1, height // 3)),
    )
    goal = None
    if rng.random() < 0.5:
        x0 = int(rng.integers(0, width - 8))
        goal = (x0, max(horizon - 6, 0), x0 + 8, horizon - 1)
    image = scene(
        width,
        height,
        horizon=horizon,
        wall=int(rng.integers(0, horizon + 1)),
        ball=ball if rng.random() < 0.8 else None,
        goal=goal,
    )
    return Case((image,), "a random scene")


def _hidden() -> list[Case]:
    """Edge cases (2 points each), then another seed."""
    edges = [
        Case((scene(10, 8, horizon=None, wall=0, ball=(0, 7, 3)),), "a ball cut by the corner", 2),
        Case(
            (camera_frame((3.3, 1.0, 0.0), (2.0, 2.0)),),
            "the course camera facing a wall, up close (no ball, a goal)",
            2,
        ),
        Case(
            (_ahead(MIDFIELD, -0.05, 0.12),),
            "the course camera: the ball at the bumper, cut by the edge",
            2,
        ),
        Case((scene(12, 9, horizon=8, wall=9, ball=None),), "a wall filling the view", 2),
        Case((scene(1, 1, horizon=0, wall=0, ball=None),), "a one-pixel image", 2),
        Case(
            (scene(160, 120, horizon=40, wall=10, ball=(80, 90, 50), goal=(5, 31, 30, 39)),),
            "a large ball, close",
            2,
        ),
    ]
    return edges + _random_scenes(20010619, 6) + _random_frames(20010620, 4)


def _describe(case: Case) -> str:
    image = case.args[0]
    present = [name for name, bgr in COLOURS.items() if np.all(image == bgr, axis=-1).any()]
    return (
        f"blob_features(image_bgr), a {image.shape[1]} x {image.shape[0]} BGR image with "
        f"{', '.join(present) or 'none of the three colours'}"
    )


def _is(got: Outcome, model: np.ndarray) -> bool:
    return got.answered and all_close(model, got.value, 0.0, ABS)


def _swapped_xy(exp: np.ndarray, *, absent_too: bool) -> np.ndarray:
    blobs = exp.reshape(3, 3)
    swap = np.ones(3, bool) if absent_too else blobs[:, 2] > 0
    blobs = np.where(swap[:, None], blobs[:, [1, 0, 2]], blobs)
    return blobs.ravel()


def _absent_wrong(case: Case, exp: np.ndarray, got: Outcome) -> bool:
    if not got.answered:
        return False
    blobs, wanted = got.value.reshape(3, 3), exp.reshape(3, 3)
    absent = wanted[:, 2] == 0
    return bool(
        absent.any()
        and all_close(wanted[~absent], blobs[~absent], 0.0, ABS)
        and not all_close(wanted[absent], blobs[absent], 0.0, ABS)
    )


def _reordered(case: Case, exp: np.ndarray, got: Outcome) -> bool:
    return got.answered and bool(
        np.allclose(np.sort(got.value), np.sort(exp), atol=ABS) and not _is(got, exp)
    )


HINTS = (
    Hint(
        "swapped x and y",
        "x is the COLUMN (image x to the right) and y the ROW: a NumPy image is indexed "
        "image[y, x], so np.nonzero(mask) gives (rows, columns) = (ys, xs).",
        lambda case, exp, got: (
            _is(got, _swapped_xy(exp, absent_too=True))
            or _is(got, _swapped_xy(exp, absent_too=False))
        ),
    ),
    Hint(
        "RGB instead of BGR",
        "OpenCV images are BGR: red is (0, 0, 255) in (blue, green, red) order. Use the "
        "colours from berkeley.config (RED, GREEN, WHITE), which are BGR already.",
        lambda case, exp, got: _is(got, _reference(np.ascontiguousarray(case.args[0][..., ::-1]))),
    ),
    Hint(
        "area times 255",
        "the area is the NUMBER of pixels; a 0/255 mask's moment m00 is 255 times that "
        "(use cv2.moments(mask, binaryImage=True) or np.count_nonzero).",
        lambda case, exp, got: _is(got, exp * np.tile([1, 1, 255], 3)),
    ),
    Hint(
        "one-based",
        "pixel centres are at whole coordinates starting at 0: the top-left pixel is (0, 0).",
        lambda case, exp, got: _is(
            got, exp + np.tile([1, 1, 0], 3) * (exp.reshape(3, 3)[:, 2] > 0).repeat(3)
        ),
    ),
    Hint(
        "absent colour",
        "a colour with no pixel has area 0 and, by convention, x, y at the image centre: "
        "((W - 1) / 2, (H - 1) / 2) (not 0, not NaN).",
        _absent_wrong,
    ),
    Hint(
        "order",
        "the numbers are right but not in the order f1..f9: red (x, y, area), green "
        "(x, y, area), white (x, y, area).",
        _reordered,
    ),
)

BLOB_FEATURES = Exercise(
    id="blob_features",
    title="Blob features f1..f9 with OpenCV",
    signature="blob_features(image_bgr) -> 9 numbers",
    params=("image_bgr",),
    notebook="../notebooks/02_camera.ipynb",
    tolerance=f"each of the nine numbers within {ABS:g}",
    make_cases=_cases,
    reference=_reference,
    normalise=lambda raw, case: as_vector(raw, 9, "nine numbers, f1..f9"),
    agree=lambda exp, got: all_close(exp, got, 0.0, ABS),
    hints=HINTS,
    make_hidden=_hidden,
    own=("berkeley.features.blob_features",),
    advice="for each colour in the order red, green, white: find its pixels (all three "
    "channels equal), count them (area), and average their columns (x) and rows (y).",
    describe=_describe,
    time_limit=5.0,
)
