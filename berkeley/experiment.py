"""The paper's experiment (section 4): random actions, cut into touch-ended series.

The robot takes ``n_actions`` uniformly random actions a1..a5. Before each action it
looks (camera image -> the nine blob features). An *action series* is the run of actions
since the last event; it ends

- with a **ball touch** (any bumper sensor on the ball during the action): a touch-ended
  series, kept. Its last action is a_0 and gets stimulus s_0 = 1, the one before s_1 = 0.9,
  and so on (section 3.1). The ball is then put at a new random place (the robot stays
  where it is; ``after_touch="leave"`` leaves the ball where the push sent it) and the
  next series begins;
- with a **wall touch**: the robot's wall reflex backs it off and turns it (see
  :mod:`berkeley.world`). With ``wall_policy="keep"`` (the default) the series simply
  goes on after the reflex until the ball is touched. With ``wall_policy="discard"`` it
  is dropped: it ended in a stimulus that says "heavy, does not give way" (Table 1),
  not "ball".

The robot remembers only its last ``memory`` frames: at a touch those get their
stimulus and older steps are forgotten (:func:`remember`). The paper's Table 4 holds
39 % of class-1 rows (t >= 22), so its series reached well past 22 steps: the memory
must reach at least that far. The defaults of these series rules are the default
scenario's (:data:`berkeley.scenario.DEFAULT`), chosen by the world search
(:mod:`berkeley.world_search`, notebook 06).

Row j of the dataset is the frame seen *before* action j of a touch-ended series, so the
row with ``steps_before_touch == 0`` is the last view before the touch.

The actions are split into a fixed number of independent *lives* (``LIVES``), each with
its own world and its own seed from :class:`numpy.random.SeedSequence`. The split never
depends on how many cores run them, so ``n_jobs`` changes the speed, not the numbers.
Lives run in parallel through joblib, so a bigger machine (or a Dask/Ray joblib backend)
runs them unchanged. Results are cached (:mod:`berkeley.cache`) under a key made of every
parameter that shapes them, of the code of the modules that simulate
(:data:`SIMULATION_MODULES`; their docstrings and comments left out) and of the versions
of pymunk, NumPy and OpenCV, so editing the simulation never reuses a stale dataset.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
import re
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pymunk
from joblib import Parallel, delayed
from tqdm.auto import tqdm

from berkeley import __version__, cache, paper
from berkeley._validate import (
    check_bool,
    check_choice,
    check_instance,
    check_int,
    check_n_jobs,
    check_seed,
)
from berkeley.cameras import camera_type
from berkeley.config import ACTIONS, WorldConfig
from berkeley.features import FEATURE_IDS, FEATURE_NAMES
from berkeley.scenario import AFTER_TOUCH_CHOICES, DEFAULT, WALL_POLICIES
from berkeley.stimulus import GAMMA, N_CLASSES, discounted_stimulus, stimulus_classes
from berkeley.task import ReachTask

LIVES = 8  # independent worlds the actions are split across (fixed: results never depend on n_jobs)
# The default series rules: the default scenario's (the paper leaves them open)
WALL_POLICY: str = DEFAULT.rules.wall_policy
MEMORY: int | None = DEFAULT.rules.memory
AFTER_TOUCH: str = DEFAULT.rules.after_touch
# The modules whose code shapes a dataset: their source is part of the cache key. Every
# berkeley module this one imports, directly or through another, is here (a test walks the
# imports), except `cache`, which only stores the result. A compiled kernel's source is
# its C file, hashed whether or not this install built it: the kernel and the Python path
# it stands in for give the same numbers bit for bit (their tests), so one dataset serves
# both. A module listed here that is not found is left out of the key.
SIMULATION_MODULES = (
    "_features_kernel",
    "_validate",
    "bumper",
    "cameras",
    "cameras._panorama_kernel",
    "cameras._pinhole_kernel",
    "cameras.base",
    "cameras.labels",
    "cameras.mount",
    "cameras.panoramic",
    "cameras.pinhole",
    "config",
    "experiment",
    "features",
    "paper",
    "robot",
    "scenario",
    "stimulus",
    "task",
    "world",
)


@dataclass(frozen=True)
class Dataset:
    """Every step of every touch-ended series, pooled (what eq. (1) correlates).

    Attributes
    ----------
    features : ndarray of float, shape (n, 9)
        f1..f9 of the frame before each action.
    series : ndarray of int, shape (n,)
        The series each row belongs to (unique across lives).
    steps_before_touch : ndarray of int, shape (n,)
        t in s_t = gamma^t (0 for the touching action).
    stimulus : ndarray of float, shape (n,)
        The discounted tactile stimulus s_t (:func:`berkeley.stimulus.discounted_stimulus`).
    classes : ndarray of int, shape (n,)
        The stimulus class 1..10 of each row.
    actions : ndarray of int, shape (n,)
        The action 0..4 taken after the frame.
    poses : ndarray of float, shape (n, 3)
        The robot's pose (x, y, theta) at the frame.
    balls : ndarray of float, shape (n, 2)
        The ball's position at the frame.
    touch_sensors : ndarray of bool, shape (n_series, n_sensors)
        Which sensors touched the ball, per series.
    n_actions, n_wall_series : int
        All actions taken; series discarded at a wall.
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
        n = check_int("n", n, minimum=1, maximum=len(self))
        seed = check_seed("seed", seed)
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
        """The dataset :meth:`to_arrays` stored, after checking every array is there with
        its shape and kind; a ``ValueError`` saying what is wrong otherwise."""
        _check_arrays(arrays)
        n_actions, n_wall = (int(v) for v in arrays["counts"])
        parts: dict[str, Any] = {name: arrays[name] for name in _ROW_ARRAYS | {"touch_sensors"}}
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


# name -> (columns of each row or None for one value per row, dtype kind: "f" float,
# "i" integer, "b" bool)
_ROW_LAYOUT = {
    "features": (len(FEATURE_IDS), "f"),
    "series": (None, "i"),
    "steps_before_touch": (None, "i"),
    "stimulus": (None, "f"),
    "classes": (None, "i"),
    "actions": (None, "i"),
    "poses": (3, "f"),
    "balls": (2, "f"),
}


def _check_arrays(arrays: dict[str, np.ndarray]) -> None:
    """What :meth:`Dataset.from_arrays` accepts: every array, consistent shapes and kinds."""
    missing = sorted((_ROW_ARRAYS | {"touch_sensors", "counts"}) - set(arrays))
    if missing:
        raise ValueError(f"dataset arrays: missing {', '.join(missing)}")
    n = len(arrays["series"])
    for name, (columns, kind) in _ROW_LAYOUT.items():
        array = arrays[name]
        shape = (n,) if columns is None else (n, columns)
        if array.shape != shape or array.dtype.kind != kind:
            raise ValueError(
                f"dataset arrays: {name} must have shape {shape} and dtype kind {kind!r}, "
                f"got {array.shape} {array.dtype}"
            )
    sensors, counts = arrays["touch_sensors"], arrays["counts"]
    n_series = len(np.unique(arrays["series"]))
    if sensors.ndim != 2 or len(sensors) != n_series or sensors.dtype.kind != "b":
        raise ValueError(
            f"dataset arrays: touch_sensors must be bool of shape ({n_series}, n_sensors), "
            f"got {sensors.shape} {sensors.dtype}"
        )
    if counts.shape != (2,) or counts.dtype.kind != "i":
        raise ValueError(f"dataset arrays: counts must be 2 ints, got {counts!r}")
    if n and not (1 <= arrays["classes"].min() and arrays["classes"].max() <= N_CLASSES):
        raise ValueError(f"dataset arrays: classes must lie in 1..{N_CLASSES}")


def run_experiment(
    n_actions: int = paper.RANDOM_ACTIONS,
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
    n_actions : int >= LIVES
        The number of random actions (the paper: 58,223, :data:`berkeley.paper.RANDOM_ACTIONS`).
    seed : int >= 0
        The seed every random draw comes from.
    config : WorldConfig or None
        The world; the built-in default if None.
    n_jobs : int >= 1 or None
        Parallel workers for the lives (default: the machine's cores, at most
        ``LIVES``). Changes the speed only.
    wall_policy : {"discard", "keep"}
        "discard": a wall touch ends and drops the series; "keep": it goes on.
    memory : int >= 1 or None
        The robot remembers only its last ``memory`` frames: at a touch, the steps
        t = 0 .. memory - 1 get their stimulus and older ones are forgotten (None: the
        whole series since the last event). See :func:`remember`.
    after_touch : {"respawn", "leave"}
        "respawn": the ball moves to a new random place; "leave": it stays where the
        push left it.
    use_cache : bool
        Reuse (and write) the cached result for these exact parameters and this code.
        A cache that cannot be written warns (:class:`berkeley.cache.CacheWarning`).
    progress : bool
        Show a tqdm bar over the lives.

    Returns
    -------
    Dataset
    """
    n_actions = check_int("n_actions", n_actions, minimum=LIVES)
    seed = check_seed("seed", seed)
    config = WorldConfig() if config is None else check_instance("config", config, WorldConfig)
    n_jobs = check_n_jobs("n_jobs", n_jobs)
    wall_policy = check_choice("wall_policy", wall_policy, WALL_POLICIES)
    memory = check_int("memory", memory, minimum=1, allow_none=True)
    after_touch = check_choice("after_touch", after_touch, AFTER_TOUCH_CHOICES)
    use_cache = check_bool("use_cache", use_cache)
    progress = check_bool("progress", progress)
    options = {"wall_policy": wall_policy, "memory": memory, "after_touch": after_touch}
    params = _params(n_actions, seed, config, options)
    hit = cache.load("experiment", params, parse=Dataset.from_arrays) if use_cache else None
    if hit is not None:
        return hit
    dataset = _run_lives(n_actions, seed, config, options, n_jobs, progress)
    if use_cache:
        cache.save("experiment", params, dataset.to_arrays())  # warns if it cannot
    return dataset


def code_hash() -> str:
    """SHA-256 of the code of :data:`SIMULATION_MODULES`, computed once per process.

    It follows behaviour, not bytes: each module's code without its docstrings, comments
    and layout (:func:`_code`), so editing a docstring keeps every cached dataset and
    editing a line of code drops them.
    """
    return _code_hash(SIMULATION_MODULES)


@functools.cache
def _code_hash(modules: tuple[str, ...]) -> str:
    digest = hashlib.sha256()
    for name in modules:
        source = _source(name)
        if source is not None:
            code = _code(source, c_source=_is_c(name))
            digest.update(f"{name}\0{len(code)}\0".encode())
            digest.update(code)
    return digest.hexdigest()[:16]


def _is_c(module: str) -> bool:
    path = _source_path(module)
    return path is not None and path.suffix == ".c"


def _source_path(module: str) -> Path | None:
    """The file of ``berkeley.<module>``: a package's ``__init__.py``, a module's ``.py``
    file, or a compiled kernel's ``.c`` file; None if there is none."""
    base = Path(__file__).parent.joinpath(*module.split("."))
    for path in (base / "__init__.py", base.with_suffix(".py"), base.with_suffix(".c")):
        if path.is_file():
            return path
    return None


def _source(module: str) -> bytes | None:
    """The source of ``berkeley.<module>`` as bytes (:func:`_source_path`), or None."""
    path = _source_path(module)
    return None if path is None else path.read_bytes()


# a C string or character literal (kept), or a comment (dropped)
_C_TOKENS = re.compile(rb'"(?:\\.|[^"\\])*"|\'(?:\\.|[^\'\\])*\'|/\*.*?\*/|//[^\n]*', re.S)


def _code(source: bytes, *, c_source: bool = False) -> bytes:
    """What of a module's source decides behaviour: its syntax tree without docstrings
    (``ast.dump``, which holds neither comments nor line numbers), or for C the text
    without comments, each line's whitespace runs collapsed and blank lines dropped."""
    if c_source:
        kept = _C_TOKENS.sub(lambda m: m[0] if m[0][:1] in b"\"'" else b" ", source)
        lines = (b" ".join(line.split()) for line in kept.splitlines())
        return b"\n".join(line for line in lines if line)
    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree).encode()


def library_versions() -> dict[str, str]:
    """The versions of the libraries that simulate and draw (pymunk, NumPy, OpenCV): a
    new release may move a contact or a pixel, so each is part of the cache key."""
    return {"numpy": np.__version__, "opencv": cv2.__version__, "pymunk": pymunk.version}


def _params(
    n_actions: int, seed: int, config: WorldConfig, options: dict[str, Any]
) -> dict[str, Any]:
    return {
        "berkeley": __version__,
        "code": code_hash(),  # editing the simulation changes the key, not only a release
        "libraries": library_versions(),
        "n_actions": n_actions,
        "seed": seed,
        "lives": LIVES,
        "gamma": GAMMA,
        **options,
        "world": config.to_dict(),
        "camera": camera_type(config).__qualname__,  # the model registered for config.camera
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
        delayed(run_life)(
            int(k), s, config, options["wall_policy"], options["after_touch"], options["memory"]
        )
        for k, s in zip(shares, seeds, strict=True)
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(tasks)
    lives = list(tqdm(results, total=LIVES, desc="lives", disable=not progress))
    return _pool(lives, n_actions, config.robot.n_sensors)


def run_life(
    n_actions: int,
    seed: np.random.SeedSequence | int,
    config: WorldConfig,
    wall_policy: str = WALL_POLICY,
    after_touch: str = AFTER_TOUCH,
    memory: int | None = MEMORY,
) -> dict[str, Any]:
    """One world's random walk: ``n_actions`` actions, touch-ended series kept.

    It steps the world as :class:`berkeley.env.BallReachEnv` does
    (:meth:`berkeley.world.World.step`) and sees what the environment sees
    (:func:`berkeley.cameras.look`). Before each action it notes the robot's pose and the
    ball's place; the features of those frames are worked out when a series is kept,
    at its touch, for the frames the robot still remembers (:func:`remember`). The
    image is a function of pose and ball alone, so these are the features the robot
    saw before each action, and frames that are thrown away are never drawn.

    Parameters
    ----------
    n_actions : int >= 0
        Actions to take.
    seed : numpy.random.SeedSequence or int
        Seeds the world's placements, the actions and the wall reflex.
    config : WorldConfig
        The world.
    wall_policy : {"discard", "keep"}
        See :func:`run_experiment`.
    after_touch : {"respawn", "leave"}
        See :func:`run_experiment`.
    memory : int >= 1 or None
        See :func:`run_experiment`.

    Returns
    -------
    dict
        ``"series"``: a list of per-series dicts of lists (features, actions, poses,
        balls, sensors); ``"n_wall"``: the number of series discarded at a wall.
    """
    n_actions = check_int("n_actions", n_actions, minimum=0)
    rng = np.random.default_rng(check_seed("seed", seed, generator=True))
    wall_policy = check_choice("wall_policy", wall_policy, WALL_POLICIES)
    after_touch = check_choice("after_touch", after_touch, AFTER_TOUCH_CHOICES)
    memory = None if memory is None else check_int("memory", memory, minimum=1)
    task = ReachTask(config)  # the step the env takes; no episode limit: one long life
    world = task.world
    task.reset(rng)
    kept: list[dict[str, Any]] = []
    current = _new_series()
    n_wall = 0
    for action in rng.integers(len(ACTIONS), size=n_actions):
        current["actions"].append(int(action))
        current["poses"].append(world.pose)
        current["balls"].append(world.ball_xy)
        result = task.step(int(action)).result
        if memory is not None and len(current["actions"]) >= 2 * memory:
            current = remember(current, memory)  # forget as it goes: bounded memory
        if result.touched_ball:
            current = remember(current, memory)
            frames = zip(current["poses"], current["balls"], strict=True)
            current["features"] = [task.features(pose, ball) for pose, ball in frames]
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


def _pool(lives: list[dict[str, Any]], n_actions: int, n_sensors: int) -> Dataset:
    """Stack the lives' series into one dataset with stimulus and classes (section 3.1)."""
    series = [s for life in lives for s in life["series"]]
    lengths = np.array([len(s["actions"]) for s in series], dtype=int)
    # t counts down to 0 at the touch within each series
    none = np.zeros(0)
    steps = np.concatenate([np.arange(n - 1, -1, -1) for n in lengths] or [none]).astype(int)
    stimulus = np.concatenate([discounted_stimulus(n) for n in lengths] or [none])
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


def _stack(parts: list[list[Any]], empty_shape: tuple[int, int]) -> np.ndarray:
    if not parts:
        return np.zeros(empty_shape)
    return np.concatenate([np.asarray(p, dtype=float) for p in parts])
