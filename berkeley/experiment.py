"""The paper's experiment (section 4): random actions, cut into touch-ended series.

The robot takes ``n_actions`` uniformly random actions a1..a5. Before each action it
looks (camera image -> the nine blob features). An *action series* is the run of actions
since the last event; it ends

- with a **ball touch** (any bumper sensor on the ball during the action): a touch-ended
  series, kept. Its last action is a_0 and gets stimulus s_0 = 1, the one before s_1 = 0.9,
  and so on (section 3.1). The ball is then put at a new random place (the robot stays
  where it is) and the next series begins;
- with a **wall touch**: the robot's wall reflex backs it off and turns it (see
  :mod:`berkeley.world`). With ``wall_policy="discard"`` (the default) the series is
  dropped: it ended in a stimulus that says "heavy, does not give way" (Table 1), not
  "ball", so its frames say nothing about the distance to the ball. With
  ``wall_policy="keep"`` the series simply goes on after the reflex until the ball is
  touched (notebook 06 compares the two).

Row j of the dataset is the frame seen *before* action j of a touch-ended series, so the
row with ``steps_before_touch == 0`` is the last view before the touch.

The actions are split into a fixed number of independent *lives* (``LIVES``), each with
its own world and its own seed from :class:`numpy.random.SeedSequence`. The split never
depends on how many cores run them, so ``n_jobs`` changes the speed, not the numbers.
Lives run in parallel through joblib, so a bigger machine (or a Dask/Ray joblib backend)
runs them unchanged. Results are cached (:mod:`berkeley.cache`) under a key made of every
parameter that shapes them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from joblib import Parallel, delayed
from tqdm.auto import tqdm

from berkeley import __version__, cache
from berkeley.camera import make_camera
from berkeley.config import ACTIONS, WorldConfig
from berkeley.features import FEATURE_IDS, FEATURE_NAMES, blob_features
from berkeley.stimulus import stimulus_classes
from berkeley.world import World

PAPER_ACTIONS = 58_223  # section 4.1
GAMMA = 0.9  # the discount of the tactile stimulus, s_t = 0.9^t
LIVES = 8  # independent worlds the actions are split across (fixed: results never depend on n_jobs)
WALL_POLICIES = ("discard", "keep")
AFTER_TOUCH_CHOICES = ("respawn", "leave")
# The default series rules (the paper leaves them open; chosen by the world search,
# scripts/search_world.py, shown in notebook 06):
WALL_POLICY = "discard"
MEMORY: int | None = None
AFTER_TOUCH = "respawn"


@dataclass(frozen=True)
class Dataset:
    """Every step of every touch-ended series, pooled (what eq. (1) correlates).

    Attributes
    ----------
    features : (n, 9) float array, f1..f9 of the frame before each action.
    series : (n,) int, the series each row belongs to (unique across lives).
    steps_before_touch : (n,) int, t in s_t = gamma^t (0 for the touching action).
    stimulus : (n,) float, the discounted tactile stimulus s_t.
    classes : (n,) int, the stimulus class 1..10 of each row.
    actions : (n,) int, the action 0..4 taken after the frame.
    poses : (n, 3) float, the robot's pose (x, y, theta) at the frame.
    balls : (n, 2) float, the ball's position at the frame.
    touch_sensors : (n_series, 16) bool, which sensors touched the ball, per series.
    n_actions, n_wall_series : ints, all actions taken; series discarded at a wall.
    """

    features: np.ndarray
    series: np.ndarray
    steps_before_touch: np.ndarray
    stimulus: np.ndarray
    classes: np.ndarray
    actions: np.ndarray
    poses: np.ndarray
    balls: np.ndarray
    touch_sensors: np.ndarray
    n_actions: int
    n_wall_series: int

    feature_ids: tuple[str, ...] = FEATURE_IDS
    feature_names: tuple[str, ...] = FEATURE_NAMES

    @property
    def n_series(self) -> int:
        """The number of touch-ended series (the paper: 459)."""
        return len(self.touch_sensors)

    def __len__(self) -> int:
        return len(self.series)

    def feature(self, feature_id: str) -> np.ndarray:
        """The column of one feature, by id ("f3") or name ("red area")."""
        if feature_id in self.feature_ids:
            return self.features[:, self.feature_ids.index(feature_id)]
        if feature_id in self.feature_names:
            return self.features[:, self.feature_names.index(feature_id)]
        raise ValueError(
            f"feature_id must be one of {self.feature_ids} or {self.feature_names}, "
            f"got {feature_id!r}"
        )

    def sample(self, n: int, seed: int) -> Dataset:
        """``n`` rows drawn uniformly without replacement (seeded), in their original order."""
        if not 0 < n <= len(self):
            raise ValueError(f"n must be in [1, {len(self)}], got {n!r}")
        rows = np.sort(np.random.default_rng(seed).choice(len(self), size=n, replace=False))
        return self._rows(rows)

    def where(self, mask: np.ndarray) -> Dataset:
        """The rows where ``mask`` is true (e.g. ``ds.feature("f3") > 0``: ball in view)."""
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (len(self),):
            raise ValueError(f"mask must have shape ({len(self)},), got {mask.shape}")
        return self._rows(np.flatnonzero(mask))

    def _rows(self, rows: np.ndarray) -> Dataset:
        per_row = {f.name for f in fields(self)} & _ROW_ARRAYS
        parts = {name: getattr(self, name)[rows] for name in per_row}
        return Dataset(
            **parts,
            touch_sensors=self.touch_sensors,
            n_actions=self.n_actions,
            n_wall_series=self.n_wall_series,
        )

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Everything as named arrays (what the cache stores)."""
        out = {name: getattr(self, name) for name in _ROW_ARRAYS | {"touch_sensors"}}
        out["counts"] = np.array([self.n_actions, self.n_wall_series])
        return out

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> Dataset:
        n_actions, n_wall = (int(v) for v in arrays["counts"])
        parts = {name: arrays[name] for name in _ROW_ARRAYS | {"touch_sensors"}}
        return cls(**parts, n_actions=n_actions, n_wall_series=n_wall)


_ROW_ARRAYS = {
    "features",
    "series",
    "steps_before_touch",
    "stimulus",
    "classes",
    "actions",
    "poses",
    "balls",
}


def run_experiment(
    n_actions: int = PAPER_ACTIONS,
    *,
    seed: int = 0,
    config: WorldConfig | None = None,
    n_jobs: int | None = None,
    wall_policy: str = WALL_POLICY,
    memory: int | None = MEMORY,
    after_touch: str = AFTER_TOUCH,
    use_cache: bool = True,
    progress: bool = False,
) -> Dataset:
    """Take ``n_actions`` random actions and return the touch-ended series, pooled.

    Parameters
    ----------
    n_actions : the number of random actions (the paper: 58,223).
    seed : the seed every random draw comes from.
    config : the world; the built-in default if None.
    n_jobs : parallel workers for the lives (default: the machine's cores, at most
        ``LIVES``). Changes the speed only.
    wall_policy : "discard" (a wall touch ends and drops the series) or "keep".
    memory : the robot remembers only its last ``memory`` frames: at a touch, the
        steps t = 0 .. memory - 1 get their stimulus and older ones are forgotten
        (None: the whole series since the last event). See :func:`remember`.
    after_touch : "respawn" (the ball moves to a new random place) or "leave" (it
        stays where the push left it).
    use_cache : reuse (and write) the cached result for these exact parameters.
    progress : show a tqdm bar over the lives.
    """
    if not isinstance(n_actions, (int, np.integer)) or n_actions < LIVES:
        raise ValueError(f"n_actions must be an int >= {LIVES}, got {n_actions!r}")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}")
    if wall_policy not in WALL_POLICIES:
        raise ValueError(f"wall_policy must be one of {WALL_POLICIES}, got {wall_policy!r}")
    if memory is not None and (not isinstance(memory, (int, np.integer)) or memory < 1):
        raise ValueError(f"memory must be None or an int >= 1, got {memory!r}")
    if after_touch not in AFTER_TOUCH_CHOICES:
        raise ValueError(f"after_touch must be one of {AFTER_TOUCH_CHOICES}, got {after_touch!r}")
    config = config or WorldConfig()
    options = {"wall_policy": wall_policy, "memory": memory, "after_touch": after_touch}
    params = _params(int(n_actions), int(seed), config, options)
    if use_cache and (hit := cache.load("experiment", params)) is not None:
        return Dataset.from_arrays(hit)
    dataset = _run_lives(int(n_actions), int(seed), config, options, n_jobs, progress)
    if use_cache:
        cache.save("experiment", params, dataset.to_arrays())
    return dataset


def _params(
    n_actions: int, seed: int, config: WorldConfig, options: dict[str, Any]
) -> dict[str, Any]:
    return {
        "berkeley": __version__,  # a release that changes the simulation changes the key
        "n_actions": n_actions,
        "seed": seed,
        "lives": LIVES,
        "gamma": GAMMA,
        **options,
        "world": config.to_dict(),
    }


def _run_lives(
    n_actions: int,
    seed: int,
    config: WorldConfig,
    options: dict[str, Any],
    n_jobs: int | None,
    progress: bool,
) -> Dataset:
    shares = np.full(LIVES, n_actions // LIVES)
    shares[: n_actions % LIVES] += 1
    seeds = np.random.SeedSequence(seed).spawn(LIVES)
    jobs = n_jobs or min(LIVES, os.cpu_count() or 1)
    tasks = (
        delayed(run_life)(int(k), s, config, options["wall_policy"], options["after_touch"])
        for k, s in zip(shares, seeds, strict=True)
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(tasks)
    lives = list(tqdm(results, total=LIVES, desc="lives", disable=not progress))
    return _pool(lives, n_actions, config.robot.n_sensors, options["memory"])


def run_life(
    n_actions: int,
    seed: np.random.SeedSequence | int,
    config: WorldConfig,
    wall_policy: str = "discard",
    after_touch: str = "respawn",
) -> dict:
    """One world's random walk: ``n_actions`` actions, touch-ended series kept.

    Returns a dict of per-series lists (features, actions, poses, balls, sensors) and
    the number of series discarded at a wall.
    """
    rng = np.random.default_rng(seed)
    world, camera = World(config), make_camera(config)
    world.reset(rng)
    kept: list[dict[str, Any]] = []
    current = _new_series()
    n_wall = 0
    for action in rng.integers(len(ACTIONS), size=n_actions):
        pose, ball = world.pose, world.ball_xy
        current["features"].append(blob_features(camera.render(pose, ball)))
        current["actions"].append(int(action))
        current["poses"].append(pose)
        current["balls"].append(ball)
        result = world.step(int(action))
        if result.touched_ball:
            current["sensors"] = result.ball_sensors.copy()
            kept.append(current)
            if after_touch == "respawn":
                world.respawn_ball()
            current = _new_series()
        elif result.touched_wall:
            n_wall += 1
            if wall_policy == "discard":
                current = _new_series()
    return {"series": kept, "n_wall": n_wall}


def _new_series() -> dict[str, Any]:
    return {"features": [], "actions": [], "poses": [], "balls": []}


def remember(series: dict[str, Any], memory: int | None) -> dict[str, Any]:
    """The part of a touch-ended series the robot still remembers at the touch.

    The paper leaves open how far back a touch reaches. A robot with a memory of the
    last ``memory`` frames credits only those (t = 0 .. memory - 1); older steps of a
    long walk are forgotten, so that a series is what the robot could have recorded
    rather than everything since the last event. ``None`` keeps the whole series.
    """
    if memory is None:
        return series
    return {k: (v[-memory:] if isinstance(v, list) else v) for k, v in series.items()}


def _pool(lives: list[dict], n_actions: int, n_sensors: int, memory: int | None) -> Dataset:
    """Stack the lives' series into one dataset with stimulus and classes (section 3.1)."""
    series = [remember(s, memory) for life in lives for s in life["series"]]
    lengths = np.array([len(s["actions"]) for s in series], dtype=int)
    # t counts down to 0 at the touch within each series
    steps = np.concatenate([np.arange(n - 1, -1, -1) for n in lengths]) if len(series) else []
    steps = np.asarray(steps, dtype=int)
    stimulus = GAMMA ** steps.astype(float)
    return Dataset(
        features=_stack([s["features"] for s in series], (0, len(FEATURE_IDS))),
        series=np.repeat(np.arange(len(series)), lengths),
        steps_before_touch=steps,
        stimulus=stimulus,
        classes=stimulus_classes(stimulus) if len(steps) else np.zeros(0, dtype=int),
        actions=np.concatenate([s["actions"] for s in series]).astype(int)
        if series
        else np.zeros(0, dtype=int),
        poses=_stack([s["poses"] for s in series], (0, 3)),
        balls=_stack([s["balls"] for s in series], (0, 2)),
        touch_sensors=np.array([s["sensors"] for s in series], dtype=bool).reshape(-1, n_sensors),
        n_actions=n_actions,
        n_wall_series=sum(life["n_wall"] for life in lives),
    )


def _stack(parts: list[list], empty_shape: tuple[int, int]) -> np.ndarray:
    if not parts:
        return np.zeros(empty_shape)
    return np.concatenate([np.asarray(p, dtype=float) for p in parts])
