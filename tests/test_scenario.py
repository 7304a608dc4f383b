"""Scenarios (berkeley.scenario): the world, the series rules and the frame rule as one
named, stored object, the library's defaults derived from it, and the course world
that the exercises keep when the default moves."""

from __future__ import annotations

import importlib.util
import inspect
import json
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import ROOT

from berkeley import experiment, frames, reproduce, scenario
from berkeley.config import PanoramaConfig, WorldConfig
from berkeley.scenario import COURSE, DEFAULT, Scenario, SeriesRules, stored
from berkeley.world_search import SPACE, world_from_params

PIN = ROOT / "scripts" / "pin_scenario.py"


def _default(function, name: str):
    return inspect.signature(function).parameters[name].default


def test_the_library_defaults_are_the_default_scenario() -> None:
    # config.py's defaults and the stored default must agree: change both together
    assert WorldConfig() == DEFAULT.world
    rules = {k: _default(experiment.run_experiment, k) for k in DEFAULT.rules.as_kwargs()}
    assert rules == DEFAULT.rules.as_kwargs()
    assert {k: _default(experiment.run_life, k) for k in rules} == rules
    assert _default(frames.table_frames, "frames") == DEFAULT.frames
    assert _default(reproduce.run, "scenario") is DEFAULT
    assert DEFAULT.name == scenario.DEFAULT_NAME


def test_the_course_world_is_stored_whole() -> None:
    # the exercises' world, by name, with the numbers they were written for
    course = scenario.scenario(scenario.COURSE_NAME)
    assert course == COURSE
    camera = course.world.camera
    assert (camera.model, camera.width_px, camera.height_px) == ("pinhole", 48, 36)
    assert (camera.hfov_deg, camera.height, camera.tilt_deg) == (119.61, 0.168, 9.3)
    assert (course.world.field.length, course.world.field.width) == (4.43, 3.9427)
    assert course.rules == SeriesRules(wall_policy="keep", memory=100, after_touch="respawn")
    assert course.frames == "ball"


def test_a_stored_scenario_takes_nothing_from_todays_defaults() -> None:
    # a field missing from the store is an error, not today's default filled in
    data = DEFAULT.to_dict()
    del data["world"]["ball"]["mass"]
    with pytest.raises(ValueError, match=r"world\.ball must be every field.*'mass'"):
        Scenario.from_dict(data)
    data = DEFAULT.to_dict()
    data["rules"]["patience"] = 3
    with pytest.raises(ValueError, match=r"rules must be every field.*unknown \['patience'\]"):
        Scenario.from_dict(data)
    data = DEFAULT.to_dict()
    data["world"]["camera"]["model"] = "fisheye"
    with pytest.raises(ValueError, match=r"world\.camera\.model must be one of"):
        Scenario.from_dict(data)


def test_every_stored_scenario_reads_back_as_written() -> None:
    text = (ROOT / "berkeley" / "data" / "scenarios.json").read_text(encoding="utf-8")
    for name, data in json.loads(text).items():
        assert stored()[name].to_dict() == data
        assert data["name"] == name


def test_a_panorama_scenario_round_trips() -> None:
    world = DEFAULT.replace(name="all round", world=WorldConfig(camera=PanoramaConfig()))
    back = Scenario.from_dict(json.loads(json.dumps(world.to_dict())))
    assert back == world and isinstance(back.world.camera, PanoramaConfig)


POINTS = st.fixed_dictionaries(
    {
        name: st.floats(spec[1], spec[2]) if spec[0] == "float" else st.sampled_from(spec[1])
        for name, spec in SPACE.items()
    }
)


@settings(max_examples=40, deadline=None)
@given(POINTS)
def test_every_point_of_the_search_round_trips_through_the_store(point) -> None:
    world = world_from_params(point, name="p")
    assert Scenario.from_dict(json.loads(json.dumps(world.to_dict()))) == world


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: SeriesRules("stop", 10, "respawn"), "rules.wall_policy must be one of"),
        (lambda: SeriesRules("keep", 0, "respawn"), "rules.memory must be"),
        (lambda: SeriesRules("keep", 10, "vanish"), "rules.after_touch must be one of"),
        (lambda: DEFAULT.replace(frames="some"), "frames must be one of 'all', 'ball'"),
        (lambda: DEFAULT.replace(name=""), "name must be a non-empty string"),
        (lambda: DEFAULT.replace(trial=-1), "trial must be"),
        (lambda: scenario.scenario("nowhere"), r"name must be the name of a stored scenario"),
        (lambda: reproduce.run(1000, scenario="nowhere", progress=False), "stored scenario"),
    ],
)
def test_bad_scenarios_are_refused_by_name(make, message) -> None:
    with pytest.raises(ValueError, match=message):
        make()


def test_a_scenario_is_not_a_world() -> None:
    with pytest.raises(TypeError, match="world must be a WorldConfig"):
        Scenario(name="x", world={}, rules=DEFAULT.rules, frames="ball")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="scenario must be a Scenario"):
        reproduce.run(1000, scenario=WorldConfig(), progress=False)  # type: ignore[arg-type]


def _pin_script():
    spec = importlib.util.spec_from_file_location("pin_scenario", PIN)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_pinning_stores_what_the_library_does_today() -> None:
    today = _pin_script().current("next", trial=None)
    assert today == DEFAULT.replace(name="next", trial=None)


def test_pinning_takes_the_rules_its_options_give() -> None:
    # a new default's rules are given here (the experiment's defaults follow DEFAULT)
    pinned = _pin_script().current("next", trial=7, memory=None, frames="all")
    assert pinned.rules == SeriesRules(wall_policy="keep", memory=None, after_touch="respawn")
    assert (pinned.frames, pinned.trial, pinned.world) == ("all", 7, WorldConfig())


def test_a_stored_scenario_is_never_overwritten() -> None:
    done = subprocess.run(
        [sys.executable, str(PIN), scenario.DEFAULT_NAME], capture_output=True, text=True
    )
    assert done.returncode != 0 and "is stored already" in done.stderr
