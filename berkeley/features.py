"""The nine colour-blob features f1..f9 of a camera image (section 4.1).

The paper describes each image by three coloured regions, red (the ball), green (the
ground) and white (the walls), and each region by its centre of gravity and its area:

====  =======  ====  =========  ====  ==========
f1    red x    f4    green x    f7    white x
f2    red y    f5    green y    f8    white y
f3    red area f6    green area f9    white area
====  =======  ====  =========  ====  ==========

Units and conventions
---------------------
x and y are the mean column and row of all pixels of that colour (image x to the right,
y downwards, pixel centres at integer coordinates, so the top-left pixel is (0, 0));
area is the number of those pixels. The pixels of a colour need not be connected: the
paper speaks of "the colored area", and a wall seen on both sides of the ball is still
one white region.

**Absent colour.** When no pixel has a colour, its area is 0 and its x, y are the image
centre, ``((W - 1) / 2, (H - 1) / 2)``. Area 0 is therefore the "absent" flag; the
centre is only a placeholder, chosen because it is the value that moves least when a
blob appears or vanishes. It still matters downstream: a ball out of view contributes
(centre, 0) to the correlations of eq. (1), so the sign of r for red x or red y can
come from this encoding alone. Filter on area > 0 before reading anything into them.

Colour segmentation
-------------------
A pixel is of a colour when each of its channels lies in the same quarter of 0..255 as
that colour's (the top two bits of blue, green and red agree): a 4 x 4 x 4 colour cube,
as in the colour lookup tables of RoboCup vision systems. With the colours of
:mod:`berkeley.config` this tolerates noise of up to +-31 levels per channel (green's 160
may move to 129..191; red's and white's 0 and 255 may move 63 levels), so JPEG
artefacts or a little sensor noise do not break it, while every blend of two scene
colours (an antialiased edge) falls in no class at all. The colours are checked at
import: each must sit at least :data:`TOLERANCE` levels inside its quarter.

How the masks are summed: one ``cv2.cvtColor`` (BGR to BGRA, so a pixel is one 32-bit
word) and one masked comparison give the three colours' 0/1 masks at once, stacked as
(3, H, W). One ``cv2.reduce`` over that stack counts each colour's pixels in every row
(all three colours in one pass), and one per colour counts them in every column; the
area is the total of a colour's counts and the centroid their mean index. Every sum is
of integers, so the result is exact: the same numbers as ``cv2.moments`` (m00,
m10 / m00, m01 / m00) of each mask. The stack is there so that the image is walked
once for the three colours, where ``cv2.inRange`` and ``cv2.moments`` walk it twice per
colour; ``benchmarks/bench_camera.py`` times this path against them.

From a label image
------------------
The cameras draw a label image before any colour (:mod:`berkeley.cameras.labels`), and
:func:`label_features` reads the features off it: one comparison gives the same
(3, H, W) stack of masks that the colour cells give for the BGR picture, and the same
sums read it, so the two agree to the last bit (``tests/test_features.py``). Where the
compiled kernel is built (``berkeley/_features_kernel.c``, an optional extension), one
pass of C over the labels does those integer sums instead, without making the masks;
the counts and sums are the same integers, divided once, so the features are the same
bits either way (``tests/test_features.py``, ``tests/test_pinhole_kernel.py``;
``benchmarks/bench_camera.py`` times ``look`` with and without the kernel).
:func:`berkeley.cameras.look`, the robot's one way of seeing, asks the camera for its
frame's moments (the pinhole reads its labels so; the panorama sums its bands without
drawing them) and :func:`from_moments` makes them f1..f9, so no BGR image is made
unless a caller asks for a picture.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from berkeley import _kernels
from berkeley._validate import as_finite_1d
from berkeley.config import BALL, FLOOR, GREEN, RED, WALL, WHITE

# the compiled sums, where built (pip install, scripts/build_kernels.py) from
# today's C source; else None, and the Python path runs
kernel = _kernels.load("_features_kernel")


@dataclass(frozen=True)
class Feature:
    """One row of the feature schema: one moment of the pixels of one colour.

    Attributes
    ----------
    id : str
        ``"f1"`` ... (the paper's name).
    colour : {"red", "green", "white"}
        Whose pixels: the ball's, the floor's or the walls' (:data:`COLOUR_CODES`).
    moment : {"x", "y", "area"}
        Their mean column, mean row, or number.
    """

    id: str
    colour: str
    moment: str

    @property
    def name(self) -> str:
        """``"red x"``, ``"red area"``, ...: the colour and the moment."""
        return f"{self.colour} {self.moment}"

    @property
    def is_area(self) -> bool:
        """An area is 0 when its colour is not in view (the "absent" flag)."""
        return self.moment == "area"


# The one schema of the features: every other module reads ids, names, areas, scales and
# observation bounds from here. A feature of another colour needs that colour in
# COLOUR_CODES (and in the cameras' moments); another moment of these colours, a rule
# in from_moments, scales and observation_high.
FEATURES: tuple[Feature, ...] = (
    Feature("f1", "red", "x"),
    Feature("f2", "red", "y"),
    Feature("f3", "red", "area"),
    Feature("f4", "green", "x"),
    Feature("f5", "green", "y"),
    Feature("f6", "green", "area"),
    Feature("f7", "white", "x"),
    Feature("f8", "white", "y"),
    Feature("f9", "white", "area"),
)
FEATURE_IDS: tuple[str, ...] = tuple(f.id for f in FEATURES)
FEATURE_NAMES: tuple[str, ...] = tuple(f.name for f in FEATURES)
N_FEATURES = len(FEATURES)
# the colours, in the order a camera gives their moments (count, sum of x, sum of y)
COLOURS: tuple[str, ...] = tuple(dict.fromkeys(f.colour for f in FEATURES))
# the label codes (berkeley.config.REGIONS) each colour counts, and its BGR picture colour
COLOUR_CODES: dict[str, int] = {"red": BALL, "green": FLOOR, "white": WALL}
COLOUR_BGR: dict[str, tuple[int, int, int]] = {"red": RED, "green": GREEN, "white": WHITE}
AREAS: tuple[str, ...] = tuple(f.id for f in FEATURES if f.is_area)
# each feature's area: the one that is 0 when the feature's colour is out of view
AREA_OF: dict[str, str] = {
    f.id: next(a.id for a in FEATURES if a.is_area and a.colour == f.colour) for f in FEATURES
}
# per feature: its colour's index in the moments, and which of (count, sum x, sum y)
_PLAN = tuple((COLOURS.index(f.colour), {"area": 0, "x": 1, "y": 2}[f.moment]) for f in FEATURES)

Moments = Sequence[tuple[int, int, int]]  # per colour of COLOURS: (count, sum x, sum y)


def from_moments(moments: Moments, width: int, height: int) -> np.ndarray:
    """f1..f9 from each colour's moments in a ``width`` x ``height`` image.

    x and y are ``sum / count`` (one division of exact integers, so every path that
    counts the same pixels gives the same bits), the area is the count; an absent colour
    (count 0) has x, y at the image centre ``((W - 1) / 2, (H - 1) / 2)``.

    >>> from_moments([(4, 2, 6), (0, 0, 0), (1, 3, 0)], 4, 3).tolist()
    [0.5, 1.5, 4.0, 1.5, 1.0, 0.0, 3.0, 0.0, 1.0]
    """
    centre = (0, (width - 1) / 2, (height - 1) / 2)  # by moment: count, x, y
    out = []
    for k, m in _PLAN:
        moment = moments[k]
        count = moment[0]
        out.append(count if m == 0 else moment[m] / count if count else centre[m])
    return np.array(out, dtype=float)


def scales(image_size: tuple[int, int], mean_area: Mapping[str, float]) -> np.ndarray:
    """What each feature's variation is measured against (:mod:`berkeley.selection`): a
    centroid against the image's extent on its axis, an area against ``mean_area[id]``."""
    width, height = image_size
    extent = {"x": width, "y": height}
    return np.array(
        [mean_area[f.id] if f.is_area else extent[f.moment] for f in FEATURES], dtype=float
    )


def observation_high(width: int, height: int) -> np.ndarray:
    """The largest value of each feature in a ``width`` x ``height`` image (the lowest
    is 0): the last column, the last row, every pixel."""
    high = {"x": width - 1, "y": height - 1, "area": width * height}
    return np.array([high[f.moment] for f in FEATURES], dtype=float)


TOLERANCE = 31  # noise (levels per channel) every colour tolerates; checked below

_QUARTER = 0xC0  # the top two bits of a channel: which quarter of 0..255 it lies in
# A BGRA pixel read as a little-endian 32-bit word is 0xAARRGGBB; keep B, G, R's quarters.
_WORD_MASK = np.uint32(_QUARTER | _QUARTER << 8 | _QUARTER << 16)


def _cell(colour: tuple[int, int, int]) -> int:
    """The 32-bit word of a BGR colour's cell (its channels' quarters)."""
    blue, green, red = (channel & _QUARTER for channel in colour)
    return blue | green << 8 | red << 16


def _margin(channel: int) -> float:
    """How far a channel value may move before it leaves its quarter of 0..255."""
    low = channel & _QUARTER
    below = channel - low if low > 0 else np.inf  # nothing lies below 0
    above = low + 63 - channel if low < _QUARTER else np.inf  # nor above 255
    return min(below, above)


def _check_colours(colours: tuple[tuple[int, int, int], ...]) -> None:
    """Each colour must tolerate TOLERANCE levels of noise in every channel."""
    for name, colour in zip(COLOURS, colours, strict=True):
        if min(_margin(channel) for channel in colour) < TOLERANCE:
            raise ValueError(
                f"colour {name} = {colour} lies within {TOLERANCE} levels of the edge of its "
                f"colour-cube cell; move it (berkeley.config) so blob_features tolerates noise"
            )


_check_colours(tuple(COLOUR_BGR[c] for c in COLOURS))
_CELLS = np.array([_cell(COLOUR_BGR[c]) for c in COLOURS], dtype=np.uint32)[:, None, None]
# the codes of the label image that are each colour's (red: ball, green: floor, white: wall)
_CODES = np.array([COLOUR_CODES[c] for c in COLOURS], dtype=np.uint8)[:, None, None]


def _check_image(image_bgr: np.ndarray) -> np.ndarray:
    """``image_bgr`` as a C-contiguous uint8 (H, W, 3) array, or a ValueError naming it."""
    expected = "image_bgr must be a uint8 BGR array of shape (H, W, 3)"
    if not isinstance(image_bgr, np.ndarray):
        raise ValueError(f"{expected}, got {type(image_bgr).__name__}")
    if image_bgr.dtype != np.uint8:
        raise ValueError(f"{expected}, got dtype {image_bgr.dtype}")
    if image_bgr.ndim != 3 or image_bgr.shape[2] != 3 or 0 in image_bgr.shape:
        raise ValueError(f"{expected}, got shape {image_bgr.shape}")
    return np.ascontiguousarray(image_bgr)


def _masks(image: np.ndarray) -> np.ndarray:
    """(3, H, W) uint8 0 / 1 masks of the red, green and white pixels of a checked image."""
    height, width, _ = image.shape
    # one conversion: every pixel becomes one little-endian 32-bit word 0xAARRGGBB
    words = cv2.cvtColor(image, cv2.COLOR_BGR2BGRA).view("<u4").reshape(height, width)
    return ((words & _WORD_MASK) == _CELLS).view(np.uint8)


def colour_masks(image_bgr: np.ndarray) -> dict[str, np.ndarray]:
    """The pixels of each colour, as ``blob_features`` classifies them.

    Returns ``{"red": mask, "green": mask, "white": mask}``, boolean ``(H, W)`` arrays:
    what the notebooks draw to show where f1..f9 come from.
    """
    masks = _masks(_check_image(image_bgr))
    return {name: mask.astype(bool) for name, mask in zip(COLOURS, masks, strict=True)}


def blob_features(image_bgr: np.ndarray) -> np.ndarray:
    """The nine blob features f1..f9 of a BGR image (section 4.1).

    Parameters
    ----------
    image_bgr : ndarray, shape (H, W, 3), dtype uint8
        An OpenCV BGR image, e.g. from :meth:`berkeley.cameras.PinholeCamera.render`.

    Returns
    -------
    ndarray, shape (9,), dtype float64
        (x, y, area) of the red, green and white pixels, in the order of
        :data:`FEATURE_NAMES`. An absent colour has area 0 and x, y at the image centre
        (see the module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> from berkeley.config import RED
    >>> image = np.zeros((120, 160, 3), np.uint8)
    >>> image[10:20, 40:44] = RED
    >>> blob_features(image)[:3]
    array([41.5, 14.5, 40. ])
    """
    return _from_masks(_masks(_check_image(image_bgr)))


def label_features(labels: np.ndarray) -> np.ndarray:
    """The nine blob features f1..f9 of a label image (:mod:`berkeley.cameras.labels`).

    The same numbers, bit for bit, as :func:`blob_features` of its picture
    (:func:`berkeley.cameras.labels.paint`): red is the ball, green the floor, white
    the walls.

    Parameters
    ----------
    labels : ndarray, shape (H, W), dtype uint8
        Codes 0..5, e.g. from :meth:`berkeley.cameras.PanoramicCamera.labels`.

    Returns
    -------
    ndarray, shape (9,), dtype float64
        As :func:`blob_features`.

    Examples
    --------
    >>> from berkeley.config import BALL, SKY
    >>> labels = np.full((120, 160), SKY, np.uint8)
    >>> labels[10:20, 40:44] = BALL
    >>> label_features(labels)[:3]
    array([41.5, 14.5, 40. ])
    """
    if not isinstance(labels, np.ndarray) or labels.dtype != np.uint8 or labels.ndim != 2:
        raise ValueError(
            f"labels must be a uint8 array of shape (H, W), got "
            f"{getattr(labels, 'dtype', type(labels).__name__)} of shape "
            f"{getattr(labels, 'shape', None)}"
        )
    if 0 in labels.shape:
        raise ValueError(f"labels must not be empty, got shape {labels.shape}")
    return from_moments(label_moments(labels), labels.shape[1], labels.shape[0])


def label_moments(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """Each colour's (count, sum of x, sum of y) in a checked label image: one pass of
    the compiled kernel where it is built, else NumPy's sums (the same integers)."""
    if kernel is None:
        return _moments_of_masks((labels == _CODES).view(np.uint8))
    out = np.empty(3 * len(COLOURS), dtype=np.int64)
    kernel.label_moments(labels, _CODE_BYTES, out)
    flat = out.tolist()
    return [(flat[k], flat[k + 1], flat[k + 2]) for k in range(0, len(flat), 3)]


_CODE_BYTES = bytes(_CODES.ravel().tolist())  # the kernel's codes, one per colour


def _moments_of_masks(masks: np.ndarray) -> list[tuple[int, int, int]]:
    """Each colour's (count, sum of x, sum of y) of a (colours, H, W) uint8 0 / 1 stack."""
    n, height, width = masks.shape
    stack = masks.reshape(n * height, width)  # colour k's rows: k H .. k H + H - 1
    # pixels per row of each colour: one sum along every row of the stack
    per_row = cv2.reduce(stack, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).reshape(n, height)
    # pixels per column of each colour: the same along the rows of the transposed stack
    flipped = cv2.transpose(stack).reshape(n * width, height)  # row w n + k: column w, colour k
    per_column = cv2.reduce(flipped, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).reshape(width, n)
    areas = per_row.sum(axis=1).tolist()  # exact integers, like every sum here
    sums_y = (per_row @ np.arange(height)).tolist()
    sums_x = (np.arange(width) @ per_column).tolist()
    return list(zip(areas, sums_x, sums_y, strict=True))


def _from_masks(masks: np.ndarray) -> np.ndarray:
    """f1..f9 of a (colours, H, W) uint8 stack of 0 / 1 masks."""
    _, height, width = masks.shape
    return from_moments(_moments_of_masks(masks), width, height)


def feature_table(values: np.ndarray) -> list[tuple[str, str, float]]:
    """Pair nine feature values with their ids and names, for printing tables.

    Parameters
    ----------
    values : array_like, shape (9,)
        One value per feature f1..f9 (features, variances, correlations...).

    Returns
    -------
    list of (id, name, value)
        E.g. ``[("f1", "red x", 79.5), ...]``.
    """
    arr = as_finite_1d("values", values, allow_nan=True)  # NaN: an undefined r, say
    if arr.shape != (N_FEATURES,):
        raise ValueError(
            f"values must hold one number per feature, shape ({N_FEATURES},), got {arr.shape}"
        )
    return list(zip(FEATURE_IDS, FEATURE_NAMES, arr.tolist(), strict=True))
