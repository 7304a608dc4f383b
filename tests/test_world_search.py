"""The world search's shared parts (berkeley.world_search): the space, a point of it
as a world, the reaching constraint, the Pareto front."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from berkeley.config import WorldConfig
from berkeley.scenario import DEFAULT, SeriesRules
from berkeley.world_search import (
    FRAMES,
    SPACE,
    pareto_front,
    point_of,
    reach_shortfall,
    world_from_params,
)

POINT = {
    "wall_height": 0.52, "camera_share": 0.25, "hfov_deg": 140.0, "tilt_deg": 4.0,
    "forward": 0.13, "res": "32x24", "field_length": 4.0, "field_aspect": 0.8,
    "ball_wall_margin": 0.6, "clearance_share": 0.0, "wall_policy": "keep", "memory": 40,
    "after_touch": "respawn",
}  # fmt: skip


def test_a_point_becomes_the_world_it_names() -> None:
    world = world_from_params(POINT, name="here")
    config, camera = world.world, world.world.camera
    assert world.name == "here" and world.frames == FRAMES == "ball"
    assert camera.model == "pinhole" and camera.height == pytest.approx(0.13)
    assert (camera.width_px, camera.height_px, camera.forward) == (32, 24, 0.13)
    assert (config.field.length, config.field.width) == pytest.approx((4.0, 3.2))
    # clearance_share 0: the smallest clearance that keeps the ball off the robot
    assert config.ball.robot_clearance == pytest.approx((0.3**2 + 0.36**2) ** 0.5 / 2 + 0.11)
    assert world.rules == SeriesRules(wall_policy="keep", memory=40, after_touch="respawn")
    assert world_from_params({**POINT, "memory": 0}).rules.memory is None


def test_the_default_scenario_is_a_point_of_the_space() -> None:
    # point_of inverts world_from_params: the default world comes back to within the
    # rounding of its shares (4 decimals), with its rules and frame rule exactly
    point = point_of(DEFAULT)
    assert point["res"] == "48x36" and point["memory"] == 100
    near = world_from_params(point)
    assert near.rules == DEFAULT.rules and near.frames == DEFAULT.frames
    assert near.world.camera == DEFAULT.world.camera == WorldConfig().camera
    assert near.world.field.width == pytest.approx(DEFAULT.world.field.width, abs=1e-4)
    ball, default_ball = near.world.ball, DEFAULT.world.ball
    assert ball.robot_clearance == pytest.approx(default_ball.robot_clearance, abs=1e-4)
    # a point of a trial comes back exactly: its shares have fewer digits than point_of's
    assert point_of(world_from_params(POINT)) == POINT


def test_only_a_pinhole_world_is_a_point() -> None:
    from berkeley.config import PanoramaConfig

    panorama = DEFAULT.replace(world=DEFAULT.world.replace(camera=PanoramaConfig()))
    with pytest.raises(ValueError, match="scenario must have a pinhole camera"):
        point_of(panorama)


def test_the_default_point_lies_in_the_space() -> None:
    # a new study may start from it (scripts/world_search.py), so Optuna must accept it
    point = point_of(DEFAULT)
    assert set(point) == set(SPACE)
    for name, spec in SPACE.items():
        value = point[name]
        if spec[0] == "float":
            assert spec[1] <= value <= spec[2], name
        else:
            assert value in spec[1], name


def test_every_corner_of_the_space_is_a_valid_world() -> None:
    lows = {k: (v[1] if v[0] == "float" else v[1][0]) for k, v in SPACE.items()}
    highs = {k: (v[2] if v[0] == "float" else v[1][-1]) for k, v in SPACE.items()}
    for corner in (lows, highs):
        config = world_from_params(corner).world
        assert config.camera.model == "pinhole"
        assert config.camera.height < config.field.wall_height


def test_a_point_must_name_every_parameter() -> None:
    with pytest.raises(ValueError, match="missing"):
        world_from_params({"hfov_deg": 90.0})
    with pytest.raises(ValueError, match="res must be 'WIDTHxHEIGHT'"):
        world_from_params({**POINT, "res": "wide"})


def test_reaching_is_met_only_with_the_success_and_the_speed() -> None:
    assert reach_shortfall(0.95, 25.0, 75.0) == 0.0  # exactly both targets
    assert reach_shortfall(0.94, 25.0, 75.0) == pytest.approx(0.01 / 0.95)
    assert reach_shortfall(1.0, 26.0, 75.0) == pytest.approx(1 / 25)
    assert reach_shortfall(0.0, 100.0, 75.0) == pytest.approx(1 + 75 / 25)


@given(st.lists(st.tuples(st.integers(0, 9), st.integers(0, 9)), min_size=1, max_size=30))
def test_the_pareto_front_is_what_nothing_beats(points) -> None:
    rows = [{"a": a, "b": b} for a, b in points]
    front = pareto_front(rows, ("a", "b"))
    for row in rows:
        beaten = any(
            o["a"] <= row["a"] and o["b"] <= row["b"] and (o["a"], o["b"]) != (row["a"], row["b"])
            for o in rows
        )
        assert (row in front) == (not beaten)
    assert [r["a"] for r in front] == sorted(r["a"] for r in front)
