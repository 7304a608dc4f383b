"""berkeley: touch teaches vision.

A robot that bumps into things learns, from touch alone, which visual feature matters
(correlation with a discounted tactile stimulus, eq. 1), how to cut it into a few states
(ChiMerge, eq. 2), and then learns to reach the ball on those states (Q-learning, eq. 3).

The public names below are imported lazily, so ``import berkeley`` stays quick and a
notebook that only needs ChiMerge never loads the simulator. ``berkeley.chimerge`` and
``berkeley.paper`` are modules (``from berkeley.chimerge import chimerge``); the others
are the functions and classes of the modules named beside them in ``_EXPORTS``.
``ARCHITECTURE.md`` maps the paper's sections and equations to the modules.
``import berkeley`` also registers the task with Gymnasium, as ``import ale_py`` or
``import minigrid`` do::

    import gymnasium
    import berkeley

    env = gymnasium.make("berkeley/BallReach-v0")  # berkeley.env is imported only now

The paper, Kerber's ChiMerge and Watkins and Dayan's Q-learning are cited in
:mod:`berkeley.paper`.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

ENV_ID = "berkeley/BallReach-v0"  # the task's Gymnasium id (berkeley.env.BallReachEnv)
MAX_EPISODE_STEPS = 100  # the registration's time limit (gymnasium.wrappers.TimeLimit)

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    # the world
    "WorldConfig": "config",
    "FieldConfig": "config",
    "BallConfig": "config",
    "RobotConfig": "config",
    "PinholeConfig": "config",
    "PanoramaConfig": "config",
    "PhysicsConfig": "config",
    "ACTIONS": "config",
    "World": "world",
    "Bumper": "bumper",
    "make_camera": "cameras.base",
    "PinholeCamera": "cameras.pinhole",
    "PanoramicCamera": "cameras.panoramic",
    "render_topdown": "topdown",
    "blob_features": "features",
    "look": "cameras.base",
    "FEATURE_IDS": "features",
    "FEATURE_NAMES": "features",
    "BallReachEnv": "env",
    # the analysis
    "discounted_stimulus": "stimulus",
    "stimulus_class": "stimulus",
    "stimulus_classes": "stimulus",
    "pearson_r": "selection",
    "select_features": "selection",
    "select_from_summary": "selection",
    "chimerge": "chimerge",  # the module: eq. (2) is berkeley.chimerge.chimerge
    "ChiMerge": "chimerge",
    "pair_chi2": "chimerge",
    "ChiMergeResult": "chimerge",
    "QLearner": "qlearning",
    "q_update": "qlearning",
    "IntervalStates": "states",
    "train": "qlearning",
    "evaluate": "qlearning",
    "random_policy": "qlearning",
    # the experiment
    "run_experiment": "experiment",
    "Dataset": "experiment",
    "learn_to_reach": "reaching",
    "reproduce": "reproduce",
    "paper": "paper",
}

__all__ = sorted(_EXPORTS)


def _register_env() -> None:
    """Register ``berkeley/BallReach-v0`` by its entry point, once.

    The entry point is a string, so Gymnasium imports :mod:`berkeley.env` (and with it
    pymunk and OpenCV) only when an environment is made. A second call (a reloaded
    package, say) leaves the registry alone: Gymnasium warns when an id is overridden.
    """
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(
            id=ENV_ID,
            entry_point="berkeley.env:BallReachEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
        )


_register_env()


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'berkeley' has no attribute {name!r}")
    module = importlib.import_module(f"berkeley.{_EXPORTS[name]}")
    value = module if name == _EXPORTS[name] else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
