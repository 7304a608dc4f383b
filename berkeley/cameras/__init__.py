"""The robot's cameras: one module per model, and :func:`make_camera` to build either.

- :mod:`berkeley.cameras.pinhole`: :class:`PinholeCamera`, a forward pinhole drawn with
  OpenCV polygons (configured by :class:`berkeley.config.PinholeConfig`, the default);
- :mod:`berkeley.cameras.panoramic`: :class:`PanoramicCamera`, the circle around the
  robot or a sector of it, unwrapped (:class:`berkeley.config.PanoramaConfig`);
- :mod:`berkeley.cameras.mount`: where either camera sits on the robot;
- :mod:`berkeley.cameras.base`: the contract (:class:`Camera`) every model fulfils and
  the registry by config type that :func:`make_camera` builds from.

Both render BGR images in the same colours, read by the same
:func:`berkeley.features.blob_features`; :func:`look` is the one path
from a pose and a ball to the nine features.
"""

from __future__ import annotations

from berkeley.cameras.base import CAMERAS, Camera, camera_type, look, make_camera, register
from berkeley.cameras.panoramic import PanoramicCamera
from berkeley.cameras.pinhole import PinholeCamera, clip_polygon

__all__ = [
    "CAMERAS",
    "Camera",
    "PanoramicCamera",
    "PinholeCamera",
    "camera_type",
    "clip_polygon",
    "look",
    "make_camera",
    "register",
]
