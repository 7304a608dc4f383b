"""The world search: what it varies, how a point of it becomes a world, and its table.

The paper leaves the world open (its section 4): the camera, the field,
what happens at walls and after a touch, how far back a touch reaches. The search
(``scripts/world_search.py``, Optuna's TPE sampler) chooses them by how closely the
random walk earns the paper's pattern and fingerprints (:mod:`berkeley.fidelity`).
This module holds the parts the script, the tests and notebook 06 share:

- :data:`SPACE`, every parameter and its range (a forward pinhole camera; the frame
  rule :data:`FRAMES`);
- :func:`world_from_params`, a point of the space as a scenario (a ``WorldConfig``, the
  experiment's series rules and the frame rule, :mod:`berkeley.scenario`), and
  :func:`point_of`, a scenario as a point (the default world's place in the space);
- :func:`load_table` and :func:`pareto_front`, the search's tables as package data
  (``berkeley/data/world_search.csv``, ``berkeley/data/world_finals.csv``; the earlier
  search of the panorama, ``panorama_search.csv`` and ``panorama_finals.csv``).

The search's objectives are the two shortfalls of :meth:`berkeley.fidelity.Fidelity.shortfalls`
(Table 3, the fingerprints, with the image's width against Table 2, :func:`width_shortfall`).
The paper's claims are its constraints, in this order: the paper's state reaches the ball
(:func:`reach_shortfall`), and the rule of eq. (1) selects f3 alone with f2 rejected for
its small variation (:func:`selection_shortfall`), on our data and on the paper's own
Tables 2-3 read at the world's image size. A world that misses a claim is infeasible,
however close its fingerprints.
"""

from __future__ import annotations

import csv
import math
from importlib import resources
from typing import Any

from berkeley import paper
from berkeley.config import BallConfig, FieldConfig, PinholeConfig, RobotConfig, WorldConfig
from berkeley.reaching import MAX_ACTIONS_SHARE, MIN_SUCCESS
from berkeley.scenario import Scenario, SeriesRules
from berkeley.selection import (
    MIN_VARIATION,
    SelectionResult,
    paper_scales,
    select_from_summary,
)

# name -> ("float", low, high) | ("choice", options). The camera is a forward pinhole:
# the search of the panorama (berkeley/data/panorama_search.csv) found worlds with every
# fingerprint but one, on which the paper's state cannot steer (notebook 06).
SPACE: dict[str, tuple[Any, ...]] = {
    "wall_height": ("float", 0.25, 1.0),  # m
    "camera_share": ("float", 0.15, 0.95),  # camera height as a share of the wall's
    "hfov_deg": ("float", 40.0, 150.0),  # the pinhole's horizontal field of view
    "tilt_deg": ("float", -10.0, 45.0),  # the axis's downward pitch
    "forward": ("float", 0.0, 0.15),  # m ahead of the robot's centre (0.15: its front)
    # image, width x height px: at least 35 rows, or the paper's own f2 passes the variation
    # rule on its Table 2 (sqrt(2.9) / 34 > 0.05) and the rule cannot reproduce its selection
    "res": ("choice", ("48x36", "56x42", "64x48", "72x54", "80x60")),
    "field_length": ("float", 2.5, 6.0),  # m
    "field_aspect": ("float", 0.6, 1.0),  # width / length
    "ball_wall_margin": ("float", 0.15, 1.0),  # m (at most 40 % of the field's width)
    "clearance_share": ("float", 0.0, 1.0),  # the ball's clearance, across its valid range
    "wall_policy": ("choice", ("discard", "keep")),
    "memory": ("choice", (0, 20, 30, 40, 50, 60, 80, 100, 150)),  # 0: the whole series
    "after_touch": ("choice", ("respawn", "leave")),
}
#: the frame rule of this search (:mod:`berkeley.frames`): a forward camera sees the ball
#: in about half its frames, so only "ball" can give Table 4's small first interval
FRAMES = "ball"
GOAL_HEIGHT = 0.25  # m, the default goal, lowered to 60 % of a lower wall


def world_from_params(p: dict[str, Any], name: str = "point") -> Scenario:
    """The scenario one point of :data:`SPACE` names: its world, its series rules
    (``wall_policy``, ``memory``, ``after_touch``; ``memory`` 0 is the whole series)
    and the search's frame rule :data:`FRAMES`. Raises ``ValueError`` for a point that
    is no valid world.
    """
    missing = [key for key in SPACE if key not in p]
    if missing:
        raise ValueError(f"p must give every parameter of the search space, missing {missing}")
    length, wall = float(p["field_length"]), float(p["wall_height"])
    field = FieldConfig(
        length=length,
        width=length * float(p["field_aspect"]),
        wall_height=wall,
        goal_height=min(GOAL_HEIGHT, 0.6 * wall),
    )
    width_px, height_px = _resolution(p["res"])
    camera = PinholeConfig(
        width_px=width_px,
        height_px=height_px,
        hfov_deg=float(p["hfov_deg"]),
        tilt_deg=float(p["tilt_deg"]),
        height=float(p["camera_share"]) * wall,
        forward=float(p["forward"]),
    )
    margin = min(float(p["ball_wall_margin"]), 0.4 * field.width)
    low, high = _clearance_range(field, margin)
    clearance = low + float(p["clearance_share"]) * (high - low)
    ball = BallConfig(wall_margin=margin, robot_clearance=clearance)
    rules = SeriesRules(
        wall_policy=str(p["wall_policy"]),
        memory=int(p["memory"]) or None,
        after_touch=str(p["after_touch"]),
    )
    world = WorldConfig(field=field, ball=ball, camera=camera)
    return Scenario(name=name, world=world, rules=rules, frames=FRAMES)


def point_of(scenario: Scenario, digits: int = 4) -> dict[str, Any]:
    """Where a scenario sits in :data:`SPACE`: the inverse of :func:`world_from_params`,
    its shares rounded to ``digits`` decimals (so ``world_from_params(point_of(s))`` is
    ``s`` to within about 1e-4 of each length).

    Raises ``ValueError`` for a scenario outside the space (a camera that is no pinhole).

    >>> from berkeley.scenario import DEFAULT
    >>> point = point_of(DEFAULT)
    >>> point["res"], point["camera_share"], point["field_aspect"], point["memory"]
    ('48x36', 0.3, 0.89, 100)
    """
    world, rules = scenario.world, scenario.rules
    camera, field, ball = world.camera, world.field, world.ball
    if not isinstance(camera, PinholeConfig):
        raise ValueError(f"scenario must have a pinhole camera, got {type(camera).__name__}")
    low, high = _clearance_range(field, ball.wall_margin)
    share = (ball.robot_clearance - low) / (high - low) if high > low else 0.0
    point = {
        "wall_height": field.wall_height,
        "camera_share": camera.height / field.wall_height,
        "hfov_deg": camera.hfov_deg,
        "tilt_deg": camera.tilt_deg,
        "forward": camera.forward,
        "res": f"{camera.width_px}x{camera.height_px}",
        "field_length": field.length,
        "field_aspect": field.width / field.length,
        "ball_wall_margin": ball.wall_margin,
        "clearance_share": share,
        "wall_policy": rules.wall_policy,
        "memory": rules.memory or 0,
        "after_touch": rules.after_touch,
    }
    return {k: round(v, digits) if isinstance(v, float) else v for k, v in point.items()}


def _resolution(text: str) -> tuple[int, int]:
    """``"80x60"`` -> ``(80, 60)``."""
    try:
        width, height = (int(part) for part in str(text).split("x"))
    except ValueError:
        raise ValueError(f"res must be 'WIDTHxHEIGHT' in pixels, got {text!r}") from None
    return width, height


def _clearance_range(field: FieldConfig, margin: float) -> tuple[float, float]:
    """The ball's valid clearances from the robot (``WorldConfig`` checks the same)."""
    robot = RobotConfig()
    low = math.hypot(robot.length, robot.width) / 2 + BallConfig.radius
    free = math.hypot(field.length - 2 * margin, field.width - 2 * margin) / 2
    return low, max(low, 0.98 * free)


def reach_shortfall(success: float, actions: float, random_actions: float) -> float:
    """How far the paper's state misses reaching (0 when met): greedy ``success`` below
    95 % and mean ``actions`` to the ball above a third of the random policy's
    ``random_actions``, each in units of its own target.

    Examples
    --------
    >>> reach_shortfall(1.0, 20.0, 75.0)
    0.0
    >>> round(reach_shortfall(0.5, 50.0, 75.0), 3)  # 0.45 / 0.95 + 25 / 25
    1.474
    """
    need = random_actions * MAX_ACTIONS_SHARE
    return max(0.0, MIN_SUCCESS - success) / MIN_SUCCESS + max(0.0, actions - need) / need


#: f3's r must clear the threshold by this much on every seed: a world whose selection
#: rides on the threshold would lose it on the next seed
SELECTION_MARGIN = 0.02


def selection_shortfall(selection: SelectionResult, margin: float = SELECTION_MARGIN) -> float:
    """How far the rule's selection misses the paper's (0 when met), in units of r and
    of the variation: f3's r at least ``margin`` above the threshold, f2's variation
    under the minimum (the paper's reason for dropping it), no feature but f3 selected.

    Examples
    --------
    >>> from berkeley.selection import select_from_summary
    >>> from berkeley.paper import TABLE2, TABLE3
    >>> selection_shortfall(select_from_summary(TABLE3, TABLE2, scale=paper_scales((64, 48))))
    0.0
    >>> small = select_from_summary(TABLE3, TABLE2, scale=paper_scales((32, 24)))
    >>> small.selected, round(selection_shortfall(small), 4)  # f2: 0.0710 - 0.05 + 0.005 + 0.1
    (['f2', 'f3'], 0.126)
    """
    rows = {row.id: row for row in selection.rows}
    f3, f2 = rows["f3"], rows["f2"]
    short = max(0.0, selection.r_threshold + margin - f3.r) if not math.isnan(f3.r) else 1.0
    short += max(0.0, MIN_VARIATION - f3.variation) if not math.isnan(f3.variation) else 0.0
    if not f2.variation < MIN_VARIATION:  # NaN (no scale) counts as not rejected
        short += (f2.variation - MIN_VARIATION if not math.isnan(f2.variation) else 0.0) + 0.005
    others = [row for row in selection.rows if row.selected and row.id != "f3"]
    return short + 0.1 * len(others)


def paper_selection(image_size: tuple[int, int]) -> SelectionResult:
    """The rule on the paper's own Tables 3 (r) and 2 (variance), read as if its image
    were ``image_size`` (:func:`berkeley.selection.paper_scales`)."""
    return select_from_summary(paper.TABLE3, paper.TABLE2, scale=paper_scales(image_size))


def width_shortfall(red_x_variance: float) -> float:
    """How far red x's variance (px^2) is outside 2x of Table 2's 271.8 (0 inside), in
    doublings: the image's width against the paper's (a uniform centroid over W pixels
    has variance W^2 / 12).

    >>> width_shortfall(271.8), width_shortfall(135.9 / 2)
    (0.0, 1.0)
    """
    if not red_x_variance > 0:
        return 10.0
    return max(0.0, abs(math.log2(red_x_variance / paper.TABLE2["f1"])) - 1.0)


def feasible(row: dict[str, Any]) -> bool:
    """Whether a row of the screen (``world_search.csv``) meets the paper's claims: the
    rule selects f3 alone on both screening seeds (:func:`selection_shortfall` 0), the
    paper's tables at its image size select f3 alone, and the paper's state reached the
    ball in the screen (:func:`reach_shortfall` 0; a world never screened for reaching,
    an empty cell, is not feasible).

    >>> feasible({"selection_shortfall": 0.0, "paper_selected": "f3", "reach_shortfall": 0.0})
    True
    >>> feasible({"selection_shortfall": 0.0, "paper_selected": "f3", "reach_shortfall": None})
    False
    """
    reached = row.get("reach_shortfall")
    return (
        row.get("selection_shortfall") == 0
        and row.get("paper_selected") == "f3"
        and reached is not None
        and reached <= 0
    )


def load_table(name: str = "world_search.csv") -> list[dict[str, Any]]:
    """A table the search wrote as package data, with numbers as numbers."""
    text = (resources.files("berkeley") / "data" / name).read_text(encoding="utf-8")
    return [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(text.splitlines())]


def pareto_front(rows: list[dict[str, Any]], keys: tuple[str, str]) -> list[dict[str, Any]]:
    """The rows no other row beats on both ``keys`` (smaller is better), sorted by the first.

    Examples
    --------
    >>> rows = [{"a": 1, "b": 3}, {"a": 2, "b": 2}, {"a": 3, "b": 3}, {"a": 3, "b": 1}]
    >>> [(r["a"], r["b"]) for r in pareto_front(rows, ("a", "b"))]
    [(1, 3), (2, 2), (3, 1)]
    """
    a, b = keys
    front = [
        row
        for row in rows
        if not any(
            o[a] <= row[a] and o[b] <= row[b] and (o[a], o[b]) != (row[a], row[b]) for o in rows
        )
    ]
    return sorted(front, key=lambda row: (row[a], row[b]))


def chosen_trial(finals: list[dict[str, Any]]) -> int:
    """The finalist the library's default world comes from: the most targets met on its
    worst seed, then on average, then the smaller trial number."""
    by_trial: dict[int, list[int]] = {}
    for row in finals:
        by_trial.setdefault(int(row["trial"]), []).append(int(row["targets_met"]))
    return min(by_trial, key=lambda t: (-min(by_trial[t]), -sum(by_trial[t]) / len(by_trial[t]), t))


def _number(text: str) -> Any:
    if text == "":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text
