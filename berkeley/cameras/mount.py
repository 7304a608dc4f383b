"""Where a camera sits: ``camera.forward`` ahead of the robot's centre, never in a wall.

Both cameras (:mod:`berkeley.cameras.pinhole`, :mod:`berkeley.cameras.panoramic`) sit
``camera.forward`` metres ahead of the robot's centre along its heading ``theta`` and
``camera.height`` above the ground. If the robot's centre is so close to a wall that
the camera would sit in or behind it (pymunk lets bodies overlap by
``physics.collision_slop``), the camera is moved back to :data:`WALL_CLEARANCE` inside
the field: a real camera cannot see through the wall it touches. The compiled kernels
(``_pinhole_kernel.c``, ``_panorama_kernel.c``) repeat this arithmetic, in this order.
"""

from __future__ import annotations

from berkeley.config import WorldConfig

WALL_CLEARANCE = 1e-3  # m: the camera stays at least this far inside the walls


def camera_origin(
    config: WorldConfig, x: float, y: float, cos_theta: float, sin_theta: float
) -> tuple[float, float, float]:
    """The camera's centre (m) for a robot at ``(x, y)`` heading ``theta``.

    Parameters
    ----------
    config : WorldConfig
        The world: ``config.camera`` gives ``forward`` and ``height``, ``config.field``
        the walls.
    x, y : float
        The robot's centre (m).
    cos_theta, sin_theta : float
        ``math.cos(theta)`` and ``math.sin(theta)`` of its heading.

    Returns
    -------
    (x, y, z) : tuple of float
        ``(x + forward cos theta, y + forward sin theta, height)``, each of x and y
        clamped to ``[WALL_CLEARANCE, side - WALL_CLEARANCE]``.

    Examples
    --------
    >>> from berkeley.config import WorldConfig
    >>> config = WorldConfig()  # forward 0.12 m, 0.168 m up
    >>> [round(v, 4) for v in camera_origin(config, 1.0, 1.0, 1.0, 0.0)]
    [1.12, 1.0, 0.168]
    >>> camera_origin(config, 0.05, 1.0, -1.0, 0.0)[0]  # would sit behind the wall x = 0
    0.001
    """
    cam, field = config.camera, config.field
    ox = min(max(x + cam.forward * cos_theta, WALL_CLEARANCE), field.length - WALL_CLEARANCE)
    oy = min(max(y + cam.forward * sin_theta, WALL_CLEARANCE), field.width - WALL_CLEARANCE)
    return ox, oy, cam.height
