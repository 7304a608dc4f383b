"""The world search's shared parts (berkeley.world_search): the space, a point of it
as a world, the reaching constraint, the Pareto front."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from berkeley.config import WorldConfig
from berkeley.world_search import (
    DEFAULT_POINT,
    SPACE,
    pareto_front,
    reach_shortfall,
    world_from_params,
    world_of,
)

POINT = {
    "wall_height": 0.52, "camera_share": 0.25, "hfov_deg": 140.0, "tilt_deg": 4.0,
    "forward": 0.13, "res": "32x24", "field_length": 4.0, "field_aspect": 0.8,
    "ball_wall_margin": 0.6, "clearance_share": 0.0, "wall_policy": "keep", "memory": 40,
    "after_touch": "respawn",
}  # fmt: skip


def test_a_point_becomes_the_world_it_names() -> None:
    config, rules = world_from_params(POINT)
    camera = config.camera
    assert camera.model == "pinhole" and camera.height == pytest.approx(0.13)
    assert (camera.width_px, camera.height_px, camera.forward) == (32, 24, 0.13)
    assert (config.field.length, config.field.width) == pytest.approx((4.0, 3.2))
    # clearance_share 0: the smallest clearance that keeps the ball off the robot
    assert config.ball.robot_clearance == pytest.approx((0.3**2 + 0.36**2) ** 0.5 / 2 + 0.11)
    assert rules == {"wall_policy": "keep", "memory": 40, "after_touch": "respawn"}
    _, whole = world_from_params({**POINT, "memory": 0})
    assert whole["memory"] is None


def test_the_default_point_is_the_library_default_world() -> None:
    # the point names the default world to within its rounding (a millimetre) ...
    near, rules = world_from_params(DEFAULT_POINT)
    default = WorldConfig()
    assert near.camera == default.camera
    assert near.field.width == pytest.approx(default.field.width, abs=1e-3)
    assert near.ball.robot_clearance == pytest.approx(default.ball.robot_clearance, abs=1e-3)
    assert near != default  # 3.57 * 0.94 is not 3.3558 in floats, 0.55501 is not 0.555
    # ... and the finals of the default run the library's own numbers and rules
    assert world_of(DEFAULT_POINT) == (default, rules)
    assert world_of(POINT) == world_from_params(POINT)


def test_the_default_point_lies_in_the_space() -> None:
    # a new study starts from it (scripts/world_search.py), so Optuna must accept it
    assert set(DEFAULT_POINT) == set(SPACE)
    for name, spec in SPACE.items():
        value = DEFAULT_POINT[name]
        if spec[0] == "float":
            assert spec[1] <= value <= spec[2], name
        else:
            assert value in spec[1], name


def test_every_corner_of_the_space_is_a_valid_world() -> None:
    lows = {k: (v[1] if v[0] == "float" else v[1][0]) for k, v in SPACE.items()}
    highs = {k: (v[2] if v[0] == "float" else v[1][-1]) for k, v in SPACE.items()}
    for corner in (lows, highs):
        config, _ = world_from_params(corner)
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
