"""The robot's cameras: one module per model, and :func:`make_camera` to build either.

- :mod:`berkeley.cameras.pinhole`: :class:`PinholeCamera`, a forward pinhole drawn with
  OpenCV polygons (configured by :class:`berkeley.config.PinholeConfig`, the default);
- :mod:`berkeley.cameras.panoramic`: :class:`PanoramicCamera`, the circle around the
  robot or a sector of it, unwrapped (:class:`berkeley.config.PanoramaConfig`, the
  earlier default);
- :mod:`berkeley.cameras.mount`: where either camera sits on the robot.

Both render BGR images in the same colours, read by the same
:func:`berkeley.features.blob_features`; :func:`berkeley.features.look` is the one path
from a pose and a ball to the nine features.
"""

from __future__ import annotations

from berkeley.cameras.panoramic import PanoramicCamera
from berkeley.cameras.pinhole import PinholeCamera, clip_polygon
from berkeley.config import PanoramaConfig, PinholeConfig, WorldConfig

__all__ = ["PanoramicCamera", "PinholeCamera", "clip_polygon", "make_camera"]


def make_camera(config: WorldConfig) -> PinholeCamera | PanoramicCamera:
    """The camera ``config.camera`` configures.

    Parameters
    ----------
    config : WorldConfig
        The world; a :class:`~berkeley.config.PinholeConfig` camera gives a
        :class:`PinholeCamera`, a :class:`~berkeley.config.PanoramaConfig` a
        :class:`PanoramicCamera`.

    Examples
    --------
    >>> from berkeley.config import PanoramaConfig, WorldConfig
    >>> type(make_camera(WorldConfig())).__name__
    'PinholeCamera'
    >>> type(make_camera(WorldConfig(camera=PanoramaConfig()))).__name__
    'PanoramicCamera'
    """
    if not isinstance(config, WorldConfig):
        raise TypeError(f"config must be a WorldConfig, got {type(config).__name__}")
    if isinstance(config.camera, PanoramaConfig):
        return PanoramicCamera(config)
    if isinstance(config.camera, PinholeConfig):
        return PinholeCamera(config)
    raise TypeError(  # WorldConfig refuses any other, so this is only a guard
        f"config.camera must be a PinholeConfig or a PanoramaConfig, got {config.camera!r}"
    )
