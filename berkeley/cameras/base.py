"""The camera contract: what every camera model is, and the registry that builds one.

A camera model is a subclass of :class:`Camera` registered with :func:`register` under
the type of its config (a frozen dataclass deriving from
:class:`berkeley.config.CameraConfig`, with its own ``model`` name). It draws its frame
as a label image (:meth:`Camera.labels`, codes of :data:`berkeley.config.REGIONS`) and
gives each colour's moments (:meth:`Camera.moments`); the features, the BGR picture and
the floor it sees (for the top view) follow from those here, unless the model has a
faster way. :func:`make_camera` builds the camera a world's config names: adding a
model is one module with its config and its class, and one ``register``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import ClassVar

import numpy as np

from berkeley.cameras.labels import paint
from berkeley.config import CameraConfig, WorldConfig
from berkeley.features import Moments, from_moments


class Camera(ABC):
    """A camera model: built from a :class:`~berkeley.config.WorldConfig` whose
    ``camera`` is of the type it is registered for.

    Attributes
    ----------
    config : WorldConfig
        The world it sees.
    width_px, height_px : int
        The image's size.
    """

    config_type: ClassVar[type[CameraConfig]]

    def __init__(self, config: WorldConfig) -> None:
        if not isinstance(config, WorldConfig):
            raise TypeError(f"config must be a WorldConfig, got {type(config).__name__}")
        if type(config.camera) is not self.config_type:
            raise ValueError(
                f"config.camera must be a {self.config_type.__name__} for "
                f"{type(self).__name__}, got a {type(config.camera).__name__}: "
                "make_camera(config) builds the camera it names"
            )
        camera, field = config.camera, config.field
        if camera.height >= field.wall_height:
            raise ValueError(
                f"config.camera.height must be < config.field.wall_height = "
                f"{field.wall_height} m (the camera looks out from inside the walls), "
                f"got {camera.height!r}"
            )
        self.config = config
        self.width_px, self.height_px = camera.width_px, camera.height_px

    @abstractmethod
    def labels(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """The frame as a uint8 label image ``(height_px, width_px)``."""

    @abstractmethod
    def moments(self, pose: Sequence[float], ball_xy: Sequence[float]) -> Moments:
        """Each colour's (count, sum of x, sum of y) in the frame, in the order of
        :data:`berkeley.features.COLOURS`."""

    def features(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """The nine features f1..f9 of the frame: :func:`berkeley.features.from_moments`
        of :meth:`moments` (no BGR picture is made)."""
        return from_moments(self.moments(pose, ball_xy), self.width_px, self.height_px)

    def render(self, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
        """The BGR picture: :meth:`labels` in the scene's colours."""
        return paint(self.labels(pose, ball_xy))

    def ground_footprint(self, pose: Sequence[float]) -> np.ndarray | None:
        """The floor the camera sees, as a world polygon ``(n, 2)`` for the top view, or
        None where there is no wedge to draw (a camera that sees all round)."""
        return None


def look(camera: Camera, pose: Sequence[float], ball_xy: Sequence[float]) -> np.ndarray:
    """What the robot sees: the nine blob features f1..f9 of its camera image.

    The one way from the world's state to an observation, shared by
    :class:`berkeley.env.BallReachEnv` and the experiment's random walk
    (:func:`berkeley.experiment.run_life`). The image, and so the features, depend on
    the robot's pose and the ball's place alone.

    Parameters
    ----------
    camera : berkeley.cameras.Camera
        The robot's camera (:func:`berkeley.cameras.make_camera`): any model of the
        contract.
    pose : (x, y, theta)
        The robot's pose, e.g. :attr:`berkeley.world.World.pose`.
    ball_xy : (x, y)
        The ball's centre, e.g. :attr:`berkeley.world.World.ball_xy`.

    Returns
    -------
    ndarray, shape (9,), dtype float64
        ``camera.features(pose, ball_xy)``: :func:`berkeley.features.label_features` of
        ``camera.labels(pose, ball_xy)`` (the panorama reads them off its bands without
        drawing the labels), the same as :func:`berkeley.features.blob_features` of
        ``camera.render(pose, ball_xy)``, without the picture.
    """
    return camera.features(pose, ball_xy)


CAMERAS: dict[type[CameraConfig], type[Camera]] = {}
"""Config type -> the camera model built from it (:func:`register`)."""


def register(camera: type[Camera]) -> type[Camera]:
    """Register a camera model under its ``config_type`` (a class decorator)."""
    if camera.config_type in CAMERAS:
        raise ValueError(f"a camera is registered for {camera.config_type.__name__} already")
    CAMERAS[camera.config_type] = camera
    return camera


def camera_type(config: WorldConfig) -> type[Camera]:
    """The camera model that ``config.camera`` configures."""
    if not isinstance(config, WorldConfig):
        raise TypeError(f"config must be a WorldConfig, got {type(config).__name__}")
    try:
        return CAMERAS[type(config.camera)]
    except KeyError:
        known = ", ".join(t.__name__ for t in CAMERAS)
        raise TypeError(
            f"config.camera must be one of {known}, got {type(config.camera).__name__}"
        ) from None


def make_camera(config: WorldConfig) -> Camera:
    """The camera ``config.camera`` configures (the model registered for its type).

    Examples
    --------
    >>> from berkeley.config import PanoramaConfig, WorldConfig
    >>> type(make_camera(WorldConfig())).__name__
    'PinholeCamera'
    >>> type(make_camera(WorldConfig(camera=PanoramaConfig()))).__name__
    'PanoramicCamera'
    """
    return camera_type(config)(config)
