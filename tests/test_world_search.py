"""The world search's shared parts (berkeley.world_search): the space, a point of it
as a world, the Pareto front."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from berkeley.world_search import SPACE, parameters_for, pareto_front, world_from_params

POINT = {
    "model": "panoramic", "wall_height": 0.4, "camera_share": 0.375, "width_px": 64,
    "height_px": 32, "vfov_deg": 90.0, "tilt_deg": 0.0, "forward": 0.1, "field_length": 4.0,
    "field_aspect": 0.8, "ball_wall_margin": 0.6, "clearance_share": 0.0,
    "wall_policy": "keep", "memory": 40, "after_touch": "respawn",
}  # fmt: skip


def test_a_point_becomes_the_world_it_names() -> None:
    config, rules = world_from_params(POINT)
    assert config.camera.model == "panoramic" and config.camera.height == pytest.approx(0.15)
    assert (config.field.length, config.field.width) == pytest.approx((4.0, 3.2))
    # clearance_share 0: the smallest clearance that keeps the ball off the robot
    assert config.ball.robot_clearance == pytest.approx((0.3**2 + 0.36**2) ** 0.5 / 2 + 0.11)
    assert rules == {"wall_policy": "keep", "memory": 40, "after_touch": "respawn"}
    _, whole = world_from_params({**POINT, "memory": 0})
    assert whole["memory"] is None


def test_every_corner_of_the_space_is_a_valid_world() -> None:
    lows = {k: (v[1] if v[0] == "float" else v[1][0]) for k, v in SPACE.items()}
    highs = {k: (v[2] if v[0] == "float" else v[1][-1]) for k, v in SPACE.items()}
    for model in ("panoramic", "pinhole"):
        for corner in (lows, highs):
            config, _ = world_from_params({**corner, "model": model})
            assert config.camera.model == model
            assert config.camera.height < config.field.wall_height


def test_each_model_has_its_own_camera_parameters() -> None:
    assert "vfov_deg" in parameters_for("panoramic") and "hfov_deg" not in parameters_for(
        "panoramic"
    )
    assert "hfov_deg" in parameters_for("pinhole") and "width_px" not in parameters_for("pinhole")
    with pytest.raises(ValueError, match="missing"):
        world_from_params({"model": "pinhole"})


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
