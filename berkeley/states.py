"""Intervals as states: what Q-learning sees of the world (section 4.2 of the paper).

This is the paper's central step. Touch picks the feature that matters (eq. 1,
:mod:`berkeley.selection`), ChiMerge cuts it into intervals whose stimulus classes differ
(eq. 2, :mod:`berkeley.chimerge`), and those intervals *are* the states on which
Q-learning (eq. 3, :mod:`berkeley.qlearning`) learns to reach the ball. Here:

- :class:`IntervalStates`, a Gymnasium observation wrapper that turns the nine blob
  features f1..f9 of each camera frame into one discrete state;
- :func:`state_spaces`, the two state spaces ``berkeley reproduce`` compares: the
  paper's (the selected feature's intervals alone) and one that adds the ball's side;
- :func:`make_env`, the reaching task (:class:`berkeley.env.BallReachEnv`) seen through
  a state space, and :class:`IntervalTask`, the same task on its core
  (:class:`berkeley.task.ReachTask`), which the learner steps.

A *state space* (:data:`StateSpace`) maps feature ids to the ascending lower bounds of
their intervals, e.g. ``{"f3": table4.bounds}``. A value ``v`` lies in interval ``i``
when ``bounds[i] <= v < bounds[i + 1]``, the convention of
:meth:`berkeley.chimerge.ChiMergeResult.interval_of` (the tests hold the two lookups
equal); a value below the first bound (unseen while the bounds were learned) joins
interval 0. The lookup runs at every step of every episode, so it is written once,
unchecked, in :class:`_StateCode`, which the wrapper calls after its checks.
Notebook ``05_qlearning`` trains on these states.

References
----------
The paper, sections 4.1 and 4.2; Kerber's ChiMerge (both cited in :mod:`berkeley.paper`).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np
from numpy.typing import ArrayLike

from berkeley._validate import check_instance, check_int
from berkeley.chimerge import ChiMergeResult
from berkeley.config import ACTIONS, WorldConfig
from berkeley.env import BallReachEnv
from berkeley.features import AREAS, FEATURE_IDS
from berkeley.task import ReachTask

StateSpace = Mapping[str, Sequence[float]]
"""Feature id -> ascending interval lower bounds, e.g. ``{"f3": [0.0, 12.0, 40.0]}``."""

Bounds = Mapping[str, Sequence[float]] | Sequence[tuple[int, Sequence[float]]]


def _as_bounds(value: Any, name: str) -> np.ndarray:
    """Strictly increasing finite lower bounds; a ChiMerge result gives its ``.bounds``."""
    try:
        bounds = np.asarray(getattr(value, "bounds", value), dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a sequence of numbers, got {value!r}") from None
    if bounds.ndim != 1 or bounds.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of lower bounds")
    if not np.all(np.isfinite(bounds)):
        raise ValueError(f"{name} must be finite, got {bounds.tolist()}")
    if np.any(np.diff(bounds) <= 0):
        raise ValueError(f"{name} must be strictly increasing, got {bounds.tolist()}")
    return bounds


def _parse_bounds(bounds: Bounds, feature_ids: Sequence[str]) -> list[tuple[int, np.ndarray]]:
    """``[(feature index, bounds), ...]`` in the given order, from either spelling."""
    if isinstance(bounds, Mapping):
        pairs = []
        for key, value in bounds.items():
            if key not in feature_ids:
                raise ValueError(f"bounds: unknown feature {key!r}; expected one of {feature_ids}")
            pairs.append((feature_ids.index(key), value))
    elif isinstance(bounds, (str, bytes)) or not isinstance(bounds, Sequence):
        raise TypeError(
            f"bounds must be a mapping {{feature id: bounds}} or a sequence of "
            f"(feature index, bounds) pairs, got {type(bounds).__name__}"
        )
    else:
        pairs = list(bounds)
    if not pairs:
        raise ValueError("bounds must name at least one feature")
    parsed = []
    for item in pairs:
        if not (isinstance(item, tuple) and len(item) == 2):
            raise TypeError(f"bounds items must be (feature index, bounds) pairs, got {item!r}")
        index = check_int("bounds feature index", item[0], minimum=0, maximum=len(feature_ids) - 1)
        parsed.append((index, _as_bounds(item[1], f"bounds[{feature_ids[index]!r}]")))
    indices = [index for index, _ in parsed]
    if len(set(indices)) != len(indices):
        raise ValueError(f"bounds names a feature twice: {[feature_ids[i] for i in indices]}")
    return parsed


class IntervalStates(gymnasium.ObservationWrapper, gymnasium.utils.RecordConstructorArgs):
    """Observe one discrete state: the intervals that the chosen features fall in.

    Each chosen feature is cut at its interval lower bounds (ChiMerge's ``.bounds``,
    eq. 2): a value ``v`` lies in interval ``i`` when ``bounds[i] <= v < bounds[i + 1]``,
    so a value equal to a bound opens that bound's interval, and a value below the
    first bound (unseen while the bounds were learned) joins interval 0. With several
    features the state is the mixed-radix number of their interval indices, the first
    feature the most significant digit (``numpy.ravel_multi_index``): with f3 in 3
    intervals and f1 in 2, state = 2 * i3 + i1.

    The constructor's arguments are recorded (``gymnasium.utils.RecordConstructorArgs``),
    so the wrapper is part of ``env.spec`` and ``gymnasium.make(env.spec)`` rebuilds it.

    Parameters
    ----------
    env : gymnasium.Env
        An env whose observation is a 1-D feature vector (a ``Box``), e.g.
        ``BallReachEnv``: index 0..8 are f1..f9.
    bounds : mapping or sequence of pairs
        Per chosen feature, the ascending lower bounds of its intervals, either
        ``{"f3": [...], ...}`` (names from ``feature_ids``; the mapping's order is the
        feature order) or ``[(2, [...]), ...]`` (indices into the observation). A
        ChiMerge result may stand for its ``.bounds``.
    feature_ids : sequence of str
        Names of the observation's entries, in order (default f1..f9).

    Attributes
    ----------
    features : tuple of int
        The observation index of each chosen feature, in digit order.
    bounds : tuple of numpy.ndarray
        Each chosen feature's lower bounds.
    dims : tuple of int
        Each chosen feature's number of intervals.

    Raises
    ------
    TypeError
        If the env's observation space is not a 1-D ``Box``, or ``bounds`` is neither
        spelling.
    ValueError
        On unknown or repeated features, bounds that are empty, non-finite or not
        strictly increasing, and (at run time) a chosen feature that is NaN or infinite.

    Examples
    --------
    f3 (the red area, in pixels) cut into three intervals: no ball, far, near.

    >>> from berkeley.env import BallReachEnv
    >>> env = IntervalStates(BallReachEnv(max_steps=20), {"f3": [0.0, 10.0, 50.0]})
    >>> env.observation_space
    Discrete(3)
    >>> features = [40.0, 30.0, 12.0, 40.0, 45.0, 2000.0, 40.0, 10.0, 500.0]
    >>> env.state_of(features)  # f3 = 12 lies in [10, 50)
    1
    >>> state, info = env.reset(seed=0)
    >>> env.observation_space.contains(state)
    True
    """

    def __init__(
        self,
        env: gymnasium.Env,
        bounds: Bounds,
        feature_ids: Sequence[str] = FEATURE_IDS,
    ) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(
            self, bounds=bounds, feature_ids=tuple(feature_ids)
        )
        gymnasium.ObservationWrapper.__init__(self, env)
        space = env.observation_space
        if not isinstance(space, gymnasium.spaces.Box) or len(space.shape) != 1:
            raise TypeError(f"env.observation_space must be a 1-D Box, got {space}")
        self.feature_ids = tuple(feature_ids)
        if len(self.feature_ids) != space.shape[0]:
            raise ValueError(
                f"feature_ids must name the {space.shape[0]} observation entries, "
                f"got {len(self.feature_ids)}"
            )
        parsed = _parse_bounds(bounds, self.feature_ids)
        self.features: tuple[int, ...] = tuple(index for index, _ in parsed)
        self.bounds: tuple[np.ndarray, ...] = tuple(b for _, b in parsed)
        self.dims: tuple[int, ...] = tuple(b.size for b in self.bounds)
        self.observation_space = gymnasium.spaces.Discrete(self.n_states)
        self._code = _StateCode(self.features, self.bounds)

    @property
    def n_states(self) -> int:
        """Number of product states: the product of the interval counts."""
        return math.prod(self.dims)

    def state_of(self, features: Sequence[float] | np.ndarray) -> int:
        """The state of one feature vector (f1..f9)."""
        try:
            x = np.asarray(features, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"features must be numbers, got {features!r}") from None
        if x.shape != (len(self.feature_ids),):
            raise ValueError(f"features must have shape ({len(self.feature_ids)},), got {x.shape}")
        values = x.tolist()
        for index in self.features:
            if not math.isfinite(values[index]):
                raise ValueError(
                    f"feature {self.feature_ids[index]} is {values[index]}, not finite"
                )
        return self._code(values)

    def decode(self, state: int) -> tuple[int, ...]:
        """The interval index of each chosen feature in ``state`` (inverse of the product)."""
        state = check_int("state", state, minimum=0, maximum=self.n_states - 1)
        return tuple(int(i) for i in np.unravel_index(state, self.dims))

    def observation(self, observation: np.ndarray) -> int:
        """Gymnasium's hook: the wrapped env's feature vector -> its state."""
        return self.state_of(observation)


class _StateCode:
    """The state of a feature vector, unchecked: the arithmetic of :class:`IntervalStates`.

    Interval ``i`` of a feature holds ``bounds[i] <= v < bounds[i + 1]`` (a value below
    the first bound joins interval 0), and the state is the mixed-radix number of the
    features' interval indices, the first feature the most significant digit. Built
    once and called per step by :class:`IntervalStates` (after its checks) and by the
    reaching task's direct path (:mod:`berkeley.reaching`), so both compute the state
    the same way.

    Parameters
    ----------
    features : sequence of int
        The index of each chosen feature in the feature vector, in digit order.
    bounds : sequence of 1-D arrays
        Each chosen feature's strictly increasing lower bounds.

    Examples
    --------
    >>> code = _StateCode((2, 0), ([0.0, 10.0, 50.0], [0.0, 80.0]))
    >>> code([100.0, 0.0, 20.0])  # f3 in interval 1 of 3, f1 in interval 1 of 2
    3
    """

    def __init__(self, features: Sequence[int], bounds: Sequence[ArrayLike]) -> None:
        lists = [np.asarray(b, dtype=float).tolist() for b in bounds]
        dims = [len(b) for b in lists]
        strides = [math.prod(dims[k + 1 :]) for k in range(len(dims))]
        self._digits = tuple(zip(features, lists, strides, strict=True))

    def __call__(self, values: Sequence[float]) -> int:
        """The state of ``values`` (indexable by feature index; finite where chosen)."""
        state = 0
        for index, bounds, stride in self._digits:
            interval = bisect_right(bounds, values[index]) - 1
            state += stride * (interval if interval > 0 else 0)
        return state


def state_spaces(
    chosen: str, table4: ChiMergeResult | Sequence[float] | np.ndarray, config: WorldConfig
) -> dict[str, dict[str, list[float]]]:
    """The two state spaces ``berkeley reproduce`` compares, by name.

    The paper's: the selected feature's ChiMerge intervals alone. And one that adds
    where the ball is horizontally: f1 (red x) cut into the left, centre and right
    thirds of the image. An absent ball has f1 at the image centre and area 0
    (:mod:`berkeley.features`).

    Where only the frames with the ball entered Table 4 (:mod:`berkeley.frames`), an
    area's intervals start above 0, and a frame without the ball would fall into the
    smallest balls' interval. It gets a state of its own instead (a bound at 0 is put
    first): seeing no ball is what the robot knows then, and the policy must be free to
    turn until one comes into view.

    Parameters
    ----------
    chosen : str
        The selected feature's id, e.g. ``"f3"``.
    table4 : ChiMergeResult or sequence of float
        ChiMerge's intervals of ``chosen`` (eq. 2, Table 4), or their lower bounds.
    config : WorldConfig
        The world; its image width places the thirds.

    Returns
    -------
    dict
        ``{name: state space}``, the paper's first.
    """
    if chosen not in FEATURE_IDS:
        raise ValueError(f"chosen must be one of {FEATURE_IDS}, got {chosen!r}")
    bounds = _as_bounds(table4, "table4")
    width = check_instance("config", config, WorldConfig).camera.width_px
    if chosen in AREAS and bounds[0] > 0:
        bounds = np.concatenate([[0.0], bounds])  # "no ball / colour in view": its own state
    paper_state = {chosen: bounds.tolist()}
    with_side = {**paper_state, "f1": [0.0, width / 3, 2 * width / 3]}
    return {f"{chosen} (paper)": paper_state, f"{chosen} + ball side (f1)": with_side}


def _space_code(space: StateSpace) -> tuple[_StateCode, int]:
    """A state space's coder and its number of states, checked as :class:`IntervalStates`
    checks them (the same parse, the same errors)."""
    if not isinstance(space, Mapping):
        raise TypeError(f"space must be a mapping of feature id to bounds, got {space!r}")
    parsed = _parse_bounds(dict(space), FEATURE_IDS)
    bounds = [b for _, b in parsed]
    return _StateCode([index for index, _ in parsed], bounds), math.prod(b.size for b in bounds)


class IntervalTask(gymnasium.Env[int | np.integer, int | np.integer]):
    """The reaching task's core (:class:`berkeley.task.ReachTask`) seen through the
    intervals of ``space``: the learner's discrete task, without the round trip.

    The same task step for step as ``make_env(config, space, max_steps)``:
    ``reset(seed=...)`` seeds ``np_random`` and resets the core from it, as
    :class:`berkeley.env.BallReachEnv` does; a step is the core's; the state is that of
    the env's observation (:meth:`ReachTask.observation`, float32) by the wrapper's own
    arithmetic (:class:`_StateCode`). No ``Box`` observation, trajectory or ``info`` is
    made per step (``info`` is empty). With ``sees=False`` nothing is drawn and the state
    is always 0: for a policy that ignores its state (the random baseline).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self, config: WorldConfig, space: StateSpace, max_steps: int, *, sees: bool = True
    ) -> None:
        self._code, self.n_states = _space_code(space)
        max_steps = check_int("max_steps", max_steps, minimum=1)
        self.core = ReachTask(config, max_steps, sees=sees)
        self.world = self.core.world
        self.action_space = gymnasium.spaces.Discrete(len(ACTIONS))
        self.observation_space = gymnasium.spaces.Discrete(self.n_states)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self.core.reset(self.np_random)
        return self._state(), {}

    def step(self, action: int | np.integer) -> tuple[int, float, bool, bool, dict[str, Any]]:
        _, reward, terminated, truncated = self.core.step(action)  # checks the action
        return self._state(), reward, terminated, truncated, {}

    def _state(self) -> int:
        if self.core.camera is None:
            return 0
        return self._code(self.core.observation().tolist())  # as the env observes


def make_env(config: WorldConfig, space: StateSpace, max_steps: int) -> IntervalStates:
    """The reaching task seen through the intervals of ``space``.

    Parameters
    ----------
    config : WorldConfig
        The world.
    space : StateSpace
        Feature id -> interval lower bounds (see :func:`state_spaces`).
    max_steps : int
        The episode's step limit, >= 1 (the env then truncates).

    Returns
    -------
    IntervalStates
        ``BallReachEnv(config, max_steps)`` with discrete states.
    """
    if not isinstance(space, Mapping):
        raise TypeError(f"space must be a mapping of feature id to bounds, got {space!r}")
    max_steps = check_int("max_steps", max_steps, minimum=1)
    return IntervalStates(BallReachEnv(config, max_steps=max_steps), dict(space))
