"""A scenario: one world and the rules of its experiment, as one frozen, named object.

The paper leaves open the world it ran in (its section 4) and four rules of its
experiment: what a wall touch does to a series, how far back a touch reaches, where
the ball goes after a touch (:mod:`berkeley.experiment`) and which frames enter
Tables 2-4 (the frame rule, :mod:`berkeley.frames`). Each of them moves the tables, so
they are chosen together (by the world search, :mod:`berkeley.world_search`) and kept
together: a :class:`Scenario` holds the :class:`~berkeley.config.WorldConfig`, the
:class:`SeriesRules` and the frame rule.

Scenarios are *named* and stored whole, every field of the world written down, in
``berkeley/data/scenarios.json``. A name always means the same world: the exercises
and their graded cases use :data:`COURSE` by name (:func:`scenario`), so that a new
default world never silently changes what a student is asked. :data:`DEFAULT_NAME`
says which stored scenario is the library's default, :data:`DEFAULT`; the defaults of
:class:`~berkeley.config.WorldConfig`, of :func:`berkeley.experiment.run_experiment`
and of :func:`berkeley.frames.table_frames` are its parts (a test keeps
``WorldConfig()`` equal to ``DEFAULT.world``).

Changing the default world therefore means: the defaults in :mod:`berkeley.config`,
a new stored scenario (``scripts/pin_scenario.py NAME``, which stores ``WorldConfig()``
with the default's rules, or the rules its options give) and :data:`DEFAULT_NAME`.
The stored scenarios are never edited, only added.
"""

from __future__ import annotations

import dataclasses
import functools
import json
from dataclasses import dataclass
from importlib import resources
from typing import Any

from berkeley._validate import check_choice, check_instance, check_int, fail
from berkeley.config import (
    BallConfig,
    CameraConfig,
    FieldConfig,
    PhysicsConfig,
    RobotConfig,
    WorldConfig,
)

#: what a wall touch does to the series under way: dropped, or kept going
WALL_POLICIES: tuple[str, ...] = ("discard", "keep")
#: where the ball goes after a touch: a new random place, or where the push sent it
AFTER_TOUCH_CHOICES: tuple[str, ...] = ("respawn", "leave")
#: which frames enter Tables 2-4 (:mod:`berkeley.frames`): every one, or those with the ball
FRAME_RULES: tuple[str, ...] = ("all", "ball")

#: the library's default scenario, by name (a key of the stored scenarios)
DEFAULT_NAME = "claims-174"
#: the world the exercises and their graded cases are written for, by name
COURSE_NAME = "claims-174"

_STORE = "scenarios.json"  # in berkeley/data


@dataclass(frozen=True)
class SeriesRules:
    """How the random walk is cut into touch-ended series (:mod:`berkeley.experiment`).

    Attributes
    ----------
    wall_policy : {"discard", "keep"}
        "discard": a wall touch ends and drops the series; "keep": the series goes on.
    memory : int >= 1 or None
        The robot remembers its last ``memory`` frames; a touch credits only those
        (None: the whole series since the last event).
    after_touch : {"respawn", "leave"}
        "respawn": the ball moves to a new random place; "leave": it stays put.
    """

    wall_policy: str
    memory: int | None
    after_touch: str

    def __post_init__(self) -> None:
        check_choice("rules.wall_policy", self.wall_policy, WALL_POLICIES)
        memory = check_int("rules.memory", self.memory, minimum=1, allow_none=True)
        object.__setattr__(self, "memory", memory)
        check_choice("rules.after_touch", self.after_touch, AFTER_TOUCH_CHOICES)

    def as_kwargs(self) -> dict[str, Any]:
        """The rules as :func:`berkeley.experiment.run_experiment`'s keyword arguments."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Scenario:
    """A world, its series rules and its frame rule, under one name.

    Attributes
    ----------
    name : str
        What it is called (a key of the stored scenarios, or any label for one made
        here, e.g. a point of the world search).
    world : WorldConfig
        The field, ball, robot, camera and physics.
    rules : SeriesRules
        How the random walk is cut into series.
    frames : {"all", "ball"}
        The frame rule: which frames enter Tables 2-4.
    trial : int or None
        The world search's trial it was chosen from (a row of ``world_search.csv``).
    """

    name: str
    world: WorldConfig
    rules: SeriesRules
    frames: str
    trial: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            fail("name", "a non-empty string", self.name)
        check_instance("world", self.world, WorldConfig)
        check_instance("rules", self.rules, SeriesRules)
        check_choice("frames", self.frames, FRAME_RULES)
        check_int("trial", self.trial, minimum=0, allow_none=True)

    def replace(self, **changes: Any) -> Scenario:
        """A copy with some fields replaced (validated again), e.g. ``frames="all"``."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Every field as plain data (what ``scenarios.json`` stores)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scenario:
        """The scenario :meth:`to_dict` wrote. Every field must be there: a stored
        scenario never takes a missing value from today's defaults (a ``ValueError``
        names what is missing or unknown)."""
        _require_keys("scenario", data, {"name", "world", "rules", "frames", "trial"})
        world = data["world"]
        _require_keys("world", world, {"field", "ball", "robot", "camera", "physics"})
        camera = dict(world["camera"])
        return cls(
            name=data["name"],
            world=WorldConfig(
                field=_part(FieldConfig, world["field"], "world.field"),
                ball=_part(BallConfig, world["ball"], "world.ball"),
                robot=_part(RobotConfig, world["robot"], "world.robot"),
                camera=_part(_camera_config(camera.pop("model", None)), camera, "world.camera"),
                physics=_part(PhysicsConfig, world["physics"], "world.physics"),
            ),
            rules=_part(SeriesRules, data["rules"], "rules"),
            frames=data["frames"],
            trial=data["trial"],
        )


def _require_keys(name: str, data: Any, keys: set[str]) -> None:
    """A ``ValueError`` naming ``name`` unless ``data`` is a dict with exactly ``keys``."""
    if not isinstance(data, dict):
        fail(name, "a dict", data)
    missing, unknown = sorted(keys - data.keys()), sorted(data.keys() - keys)
    if missing or unknown:
        fail(name, f"every field and no other (missing {missing}, unknown {unknown})", data)


def _part(kind: type[Any], data: Any, name: str) -> Any:
    """One part of a stored scenario, every init field of ``kind`` given."""
    _require_keys(name, data, {f.name for f in dataclasses.fields(kind) if f.init})
    return kind(**data)


def _camera_config(model: Any) -> type[CameraConfig]:
    """The camera config class a stored ``model`` name names (``"pinhole"``, ...)."""
    models = {_model(kind): kind for kind in CameraConfig.__subclasses__()}
    if model not in models:
        fail("world.camera.model", f"one of {sorted(models)}", model)
    return models[model]


def _model(kind: type[CameraConfig]) -> str:
    """The ``model`` name a camera config writes into :meth:`WorldConfig.to_dict`."""
    return str(next(f.default for f in dataclasses.fields(kind) if f.name == "model"))


def stored() -> dict[str, Scenario]:
    """Every stored scenario (``berkeley/data/scenarios.json``), by name."""
    return dict(_stored())


@functools.cache
def _stored() -> dict[str, Scenario]:
    """The store, read once per process (scenarios are frozen; :func:`stored` copies the
    dict)."""
    text = (resources.files("berkeley") / "data" / _STORE).read_text(encoding="utf-8")
    return {name: Scenario.from_dict(data) for name, data in json.loads(text).items()}


def scenario(name: str = DEFAULT_NAME) -> Scenario:
    """The stored scenario called ``name`` (default: the library's, :data:`DEFAULT_NAME`).

    Examples
    --------
    >>> course = scenario(COURSE_NAME)
    >>> course.rules.memory, course.frames, course.world.camera.width_px
    (100, 'ball', 48)
    """
    known = _stored()
    if name not in known:
        fail("name", f"the name of a stored scenario, one of {sorted(known)}", name)
    return known[name]


#: the library's default scenario: ``WorldConfig()`` and the experiment's default rules
DEFAULT: Scenario = scenario(DEFAULT_NAME)
#: the scenario the exercises are written for (a new default leaves it unchanged)
COURSE: Scenario = scenario(COURSE_NAME)
