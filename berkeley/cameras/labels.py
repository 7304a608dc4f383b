"""The label image: what each pixel of a camera sees, as one small code per pixel.

Both cameras draw a label image first (:meth:`berkeley.cameras.PinholeCamera.labels`,
:meth:`berkeley.cameras.PanoramicCamera.labels`): a ``uint8`` array of shape
``(height_px, width_px)`` holding one code per pixel,

====  ===========  ==============================
code  region       colour (:mod:`berkeley.config`)
====  ===========  ==============================
0     floor        ``GREEN``
1     wall         ``WHITE``
2     sky          ``BACKGROUND`` (above the walls)
3     blue goal    ``BLUE``
4     yellow goal  ``YELLOW``
5     ball         ``RED``
====  ===========  ==============================

The codes and their colours are :data:`berkeley.config.REGIONS` and
:data:`berkeley.config.REGION_COLOURS`. The features read the labels directly
(:func:`berkeley.features.label_features`); only a caller that wants a picture pays for
colouring them (:func:`paint`, what ``render`` returns). The picture and the labels say
the same: the BGR image has exactly the pixels of each code in that code's colour.
"""

from __future__ import annotations

import cv2
import numpy as np

from berkeley.config import REGION_COLOURS

PALETTE = np.array(REGION_COLOURS, dtype=np.uint8)  # row k: the BGR colour of code k
PALETTE.flags.writeable = False
# each colour as one little-endian 32-bit BGRA word, so a pixel is coloured by one lookup
_BGRA = np.zeros((len(PALETTE), 4), np.uint8)
_BGRA[:, :3] = PALETTE
_WORDS = _BGRA.view("<u4").ravel()


def paint(labels: np.ndarray) -> np.ndarray:
    """The BGR picture of a label image: each pixel in its region's colour.

    Parameters
    ----------
    labels : ndarray, shape (H, W), dtype uint8
        Codes 0..5 (see the module docstring).

    Returns
    -------
    ndarray, shape (H, W, 3), dtype uint8
        The BGR image, e.g. for :func:`berkeley.features.blob_features` or a plot.

    Examples
    --------
    >>> from berkeley.config import BALL, FLOOR
    >>> paint(np.array([[BALL, FLOOR]], np.uint8)).tolist()
    [[[0, 0, 255], [0, 160, 0]]]
    """
    if not isinstance(labels, np.ndarray) or labels.dtype != np.uint8 or labels.ndim != 2:
        raise ValueError(
            f"labels must be a uint8 array of shape (H, W), got "
            f"{getattr(labels, 'dtype', type(labels).__name__)} of shape "
            f"{getattr(labels, 'shape', None)}"
        )
    try:
        words = _WORDS.take(labels)  # one BGRA word per pixel
    except IndexError:
        raise ValueError(
            f"labels must be codes 0..{len(PALETTE) - 1}, got {int(labels.max())}"
        ) from None
    bgra = words.view(np.uint8).reshape(*labels.shape, 4)
    return cv2.cvtColor(bgra, cv2.COLOR_BGRA2BGR) if labels.size else bgra[..., :3].copy()
