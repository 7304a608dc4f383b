"""The public API: each name resolves to its definition, and every public function
refuses bad input with an error that names the argument and says what is allowed.

The table below walks the library module by module (berkeley._validate's rule: a
``TypeError`` for the wrong kind of object, a ``ValueError`` for a wrong value; the
message starts with the argument's name). Module tests check the finer cases.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable

import numpy as np
import pytest

import berkeley
from berkeley import plotting
from berkeley.bumper import Bumper
from berkeley.cameras import PanoramicCamera, PinholeCamera, make_camera
from berkeley.chimerge import ChiMerge, chimerge, pair_chi2
from berkeley.config import PINHOLE_CAMERA, PanoramaConfig, RobotConfig, WorldConfig
from berkeley.env import BallReachEnv
from berkeley.experiment import run_experiment
from berkeley.features import blob_features, colour_masks, feature_table
from berkeley.qlearning import LearningCurve, QLearner, evaluate, q_update, random_policy, train
from berkeley.reaching import ReachSettings, learn_to_reach
from berkeley.reproduce import reproduce
from berkeley.selection import bootstrap_r, pearson_r, select_features, select_from_summary
from berkeley.states import IntervalStates, make_env
from berkeley.stimulus import discounted_stimulus, stimulus_class, stimulus_classes
from berkeley.topdown import render_topdown
from berkeley.world import World

CFG = WorldConfig()
PANORAMA = WorldConfig(camera=PanoramaConfig())
PIN = WorldConfig(camera=PINHOLE_CAMERA)
POSE, BALL = (1.0, 1.2, 0.0), (2.0, 1.2)
IMAGE = np.zeros((8, 8, 3), np.uint8)


@pytest.mark.parametrize("name", berkeley.__all__)
def test_every_public_name_is_its_modules_definition(name: str) -> None:
    module = importlib.import_module(f"berkeley.{berkeley._EXPORTS[name]}")
    value = getattr(berkeley, name)
    if name == module.__name__.rsplit(".", 1)[1]:
        assert value is module  # berkeley.chimerge, berkeley.paper: the modules
        return
    assert value is getattr(module, name)
    if callable(value) and hasattr(value, "__module__"):
        assert value.__module__ == module.__name__  # defined there, not passed through


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'chimerg'"):
        berkeley.chimerg  # noqa: B018


def _started_env() -> BallReachEnv:
    env = BallReachEnv(CFG, max_steps=5)
    env.reset(seed=0)
    return env


BAD: list[tuple[str, Callable[[], object], type[Exception], str]] = [
    # the world: config, world, bumper, camera, top-down view, features, env
    ("World config", lambda: World({}), TypeError, "config must be a WorldConfig"),
    ("World.place robot", lambda: World().place((1.0, "y", 0.0), BALL), ValueError, "robot"),
    ("World.place ball", lambda: World().place(POSE, (2.0,)), ValueError, "ball must be 2"),
    ("World.place rng", lambda: World().place(POSE, BALL, rng=3), TypeError, "rng"),
    ("World.reset rng", lambda: World().reset(0), TypeError, "rng must be"),
    ("World.step action", lambda: World().step(7), ValueError, "action must be"),
    ("Bumper robot", lambda: Bumper(None), TypeError, "robot must be a RobotConfig"),
    ("Bumper.sensor_at", lambda: Bumper(RobotConfig()).sensor_at(math.nan), ValueError, "y must"),
    ("Pinhole config", lambda: PinholeCamera(CFG.camera), TypeError, "config must be a WorldC"),
    (
        "Pinhole.render pose",
        lambda: PinholeCamera(PIN).render((1.0, 1.0), BALL),
        ValueError,
        "pose",
    ),
    (
        "Pinhole.render ball",
        lambda: PinholeCamera(PIN).render(POSE, (math.inf, 1)),
        ValueError,
        "ball_xy",
    ),
    ("Pinhole model", lambda: PinholeCamera(PANORAMA), ValueError, "make_camera"),
    (
        "PanoramicCamera.render pose",
        lambda: PanoramicCamera(PANORAMA).render((1.0,), BALL),
        ValueError,
        "pose",
    ),
    (
        "make_camera config",
        lambda: make_camera(CFG.camera),
        TypeError,
        "config must be a WorldConfig",
    ),
    ("render_topdown config", lambda: render_topdown(None, POSE, BALL), TypeError, "config"),
    ("render_topdown pose", lambda: render_topdown(CFG, "abc", BALL), ValueError, "pose"),
    (
        "render_topdown scale",
        lambda: render_topdown(CFG, POSE, BALL, scale_px_per_m=True),
        TypeError,
        "scale_px_per_m must be a real number in",
    ),
    (
        "render_topdown trajectory",
        lambda: render_topdown(CFG, POSE, BALL, [["a", "b"]]),
        ValueError,
        "trajectory",
    ),
    ("blob_features image", lambda: blob_features(IMAGE[..., 0]), ValueError, "image_bgr"),
    ("blob_features dtype", lambda: blob_features(IMAGE * 1.0), ValueError, "image_bgr"),
    ("colour_masks image", lambda: colour_masks([[0]]), ValueError, "image_bgr"),
    ("feature_table length", lambda: feature_table([1.0, 2.0]), ValueError, "values"),
    ("feature_table kind", lambda: feature_table(["a"] * 9), TypeError, "values must hold real"),
    ("BallReachEnv config", lambda: BallReachEnv(config={}), TypeError, "config"),
    ("BallReachEnv max_steps", lambda: BallReachEnv(max_steps=0), ValueError, "max_steps"),
    ("BallReachEnv observation", lambda: BallReachEnv(observation="x"), ValueError, "observation"),
    ("BallReachEnv render_mode", lambda: BallReachEnv(render_mode="topdown"), ValueError, "render"),
    ("BallReachEnv.step", lambda: _started_env().step(5), ValueError, "action"),
    # the stimulus and eq. (1)
    ("discounted_stimulus length", lambda: discounted_stimulus(0), ValueError, "length"),
    ("discounted_stimulus gamma", lambda: discounted_stimulus(3, "0.9"), TypeError, "gamma"),
    ("stimulus_class s", lambda: stimulus_class("x"), TypeError, "s must be a real number"),
    ("stimulus_classes s", lambda: stimulus_classes([0.5, 2.0]), ValueError, r"s must be in"),
    ("pearson_r x", lambda: pearson_r([1.0, np.nan], [1.0, 2.0]), ValueError, "x must be finite"),
    ("pearson_r y", lambda: pearson_r([1.0, 2.0], ["a", "b"]), TypeError, "y must hold real"),
    (
        "select_features features",
        lambda: select_features(np.zeros(5), np.arange(5.0), np.zeros(5)),
        ValueError,
        "features must be 2-D",
    ),
    (
        "select_features mode",
        lambda: select_features(np.eye(3), np.arange(3.0), np.zeros(3), mode="abs"),
        ValueError,
        "mode must be one of",
    ),
    (
        "select_from_summary r",
        lambda: select_from_summary({"f1": "x"}, {"f1": 1.0}),
        TypeError,
        r"r\['f1'\] must be a real number",
    ),
    (
        "bootstrap_r seed",
        lambda: bootstrap_r(np.eye(3), np.arange(3.0), [0, 1, 2], 2, seed=True),
        TypeError,
        "seed must be an int >= 0",
    ),
    # eq. (2)
    ("pair_chi2 counts", lambda: pair_chi2([1, -1], [1, 1]), ValueError, "counts_a"),
    (
        "chimerge significance",
        lambda: chimerge([1.0, 2], [1, 2], significance=2),
        ValueError,
        r"significance must be in \(0, 1\)",
    ),
    (
        "chimerge threshold",
        lambda: chimerge([1.0, 2], [1, 2], threshold="3"),
        TypeError,
        "threshold",
    ),
    ("chimerge values", lambda: chimerge([], []), ValueError, "values"),
    (
        "ChiMerge.fit empty",
        lambda: ChiMerge(empty="x").fit([[1.0], [2]], [1, 2]),
        ValueError,
        "empty",
    ),
    # eq. (3) and the states
    ("QLearner seed", lambda: QLearner(3, 2, seed=-1), ValueError, "seed must be an int >= 0"),
    ("QLearner seed bool", lambda: QLearner(3, 2, seed=True), TypeError, "seed must be"),
    ("QLearner n_states", lambda: QLearner(0, 2), ValueError, "n_states must be an int >= 1"),
    ("QLearner.update done", lambda: QLearner(3, 2).update(0, 0, 1.0, 1, "no"), TypeError, "done"),
    (
        "q_update alpha",
        lambda: q_update(np.zeros((2, 2)), 0, 0, 1.0, 1, alpha=2, gamma=0.9, done=False),
        ValueError,
        r"alpha must be in \[0, 1\]",
    ),
    ("train env", lambda: train(None, QLearner(2, 2), 1, seed=0), TypeError, "env must be"),
    ("evaluate env", lambda: evaluate(None, lambda s: 0, 1), TypeError, "env must be"),
    ("random_policy seed", lambda: random_policy(2, -1), ValueError, "seed must be an int >= 0"),
    (
        "moving_average window",
        lambda: LearningCurve(*[np.zeros(2)] * 4).moving_average(0),
        ValueError,
        "window",
    ),
    ("IntervalStates bounds", lambda: IntervalStates(BallReachEnv(), "f3"), TypeError, "bounds"),
    ("make_env max_steps", lambda: make_env(CFG, {"f3": [0.0]}, 0), ValueError, "max_steps"),
    # the experiment, reaching, reproduce
    ("run_experiment config", lambda: run_experiment(800, config={}), TypeError, "config"),
    ("run_experiment n_jobs", lambda: run_experiment(800, n_jobs=0), ValueError, "n_jobs"),
    ("run_experiment seed", lambda: run_experiment(800, seed=True), TypeError, "seed"),
    ("ReachSettings episodes", lambda: ReachSettings(episodes=0), ValueError, "episodes"),
    (
        "learn_to_reach seed",
        lambda: learn_to_reach(CFG, "f3", {"f3": [0.0]}, -1, ReachSettings()),
        ValueError,
        "seed",
    ),
    ("reproduce actions", lambda: reproduce(8, progress=False), ValueError, "actions must be"),
    ("reproduce seed", lambda: reproduce(1000, seed=-1, progress=False), ValueError, "seed"),
    (
        "reproduce scenario",
        lambda: reproduce(1000, scenario={}, progress=False),
        TypeError,
        "scenario",
    ),
    # plotting
    (
        "stimulus_histogram lengths",
        lambda: plotting.stimulus_histogram([1.0, 2.0], [1]),
        ValueError,
        "values and classes must have the same length",
    ),
    (
        "learning_curves curve",
        lambda: plotting.learning_curves({"a": [[1, 2], [3]]}),
        TypeError,
        "curves",
    ),
    (
        "paper_beside_ours values",
        lambda: plotting.paper_beside_ours({"f1": "x"}, {"f1": 1.0}),
        TypeError,
        "ours must hold real numbers",
    ),
    (
        "image_row captions",
        lambda: plotting.image_row([IMAGE], ["a", "b"]),
        ValueError,
        "images and captions must have the same length",
    ),
    ("threshold_player values", lambda: plotting.threshold_player(print, []), ValueError, "values"),
]


@pytest.mark.parametrize(("call", "error", "match"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_is_named_with_what_is_allowed(call, error, match) -> None:
    with pytest.raises(error, match=match):
        call()
