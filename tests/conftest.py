"""Shared fixtures: a default world and the geometry helpers its tests place things with."""

from __future__ import annotations

import numpy as np
import pytest

from berkeley.bumper import to_field
from berkeley.config import WorldConfig
from berkeley.world import World

# The robot's centre in the middle of the field, heading off the axes so that no test
# relies on an axis-aligned robot.
CENTRE_POSE = (1.5, 1.2, 0.7)


@pytest.fixture
def config() -> WorldConfig:
    return WorldConfig()


@pytest.fixture
def world(config: WorldConfig) -> World:
    """A default world with its own seeded generator (for the wall reflex)."""
    w = World(config)
    w.reset(np.random.default_rng(0))
    return w


@pytest.fixture
def centre_pose() -> tuple[float, float, float]:
    return CENTRE_POSE


def _ball_touching(
    config: WorldConfig, pose: tuple[float, float, float], y: float, gap: float = 0.0
) -> tuple[float, float]:
    """The ball's centre so that it touches the front edge at robot-frame ``y``.

    ``gap`` > 0 leaves that much space between ball and edge.
    """
    front = config.robot.length / 2
    return to_field(pose, (front + config.ball.radius + gap, y))


@pytest.fixture
def ball_touching():
    """``ball_touching(config, pose, y, gap=0.0)``: where a ball touches the front at ``y``."""
    return _ball_touching
