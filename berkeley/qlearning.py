"""Tabular Q-learning on the states that touch taught: eq. (3) of the paper.

The paper's last step (section 4.2) learns to reach the ball with Watkins' Q-learning on
a state space cut from the selected feature by ChiMerge (eq. 2). This module holds the
pieces, each usable on its own:

- :func:`q_update`, eq. (3) on one transition;
- :class:`QLearner`, a Q table with seeded epsilon-greedy exploration;
- :class:`IntervalStates`, a Gymnasium observation wrapper that turns the nine blob
  features (f1..f9) into one discrete state through interval bounds;
- :func:`train` and :func:`evaluate`, episodes and fixed-start greedy tests that return
  learning curves and success rates; :func:`random_policy` is the baseline.

Conventions, decided here because the paper leaves them open:

- A *terminated* transition (the ball was touched) does not bootstrap: its target is the
  reward alone. A *truncated* episode (a step limit) is not an end of the task, so its
  last update bootstraps from ``s_next`` as any other step does.
- :meth:`QLearner.act` breaks ties among greedy actions at random, from the learner's own
  generator, so untried states are not biased towards a1. :meth:`QLearner.greedy` and
  :meth:`QLearner.policy` break ties by the lowest action index, so an evaluated policy
  is a fixed table.
- Everything random draws from a caller-passed seed: the learner's exploration from its
  ``seed``, the episodes' start positions from ``train``'s ``seed`` (one reset seed per
  episode, from :class:`numpy.random.SeedSequence`). Same seeds, same Q table.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any

import gymnasium
import numpy as np

# The blob features in the order of the observation vector (section 4.1).
DEFAULT_FEATURE_IDS: tuple[str, ...] = tuple(f"f{i}" for i in range(1, 10))

Policy = Callable[[int], int]


# --- validation (private; shared helpers may later move to berkeley._validate) ---------


def _unit_interval(value: Any, name: str) -> float:
    """``value`` as a float in [0, 1], or an error naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{name} must be a number in [0, 1], got {value!r}")
    if not 0.0 <= value <= 1.0:  # also rejects NaN
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return float(value)


def _finite(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{name} must be a finite number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def _count(value: Any, name: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise TypeError(f"{name} must be an int >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")
    return int(value)


def _index(value: Any, name: str, size: int) -> int:
    """``value`` as an int in ``range(size)``: a state or an action."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise TypeError(f"{name} must be an int in [0, {size - 1}], got {value!r}")
    if not 0 <= value < size:
        raise ValueError(f"{name} must be in [0, {size - 1}], got {value!r}")
    return int(value)


def _q_table(Q: Any) -> np.ndarray:
    if not isinstance(Q, np.ndarray) or Q.ndim != 2 or Q.size == 0:
        raise TypeError(f"Q must be a non-empty 2-D numpy array (states x actions), got {Q!r}")
    if not np.issubdtype(Q.dtype, np.floating):
        # an integer table would silently truncate every update
        raise TypeError(f"Q must have a floating dtype (updated in place), got {Q.dtype}")
    return Q


def _discrete_size(space: Any, name: str) -> int:
    """The ``n`` of a ``Discrete`` space that starts at 0."""
    if not isinstance(space, gymnasium.spaces.Discrete) or int(space.start) != 0:
        raise TypeError(f"{name} must be a gymnasium Discrete space starting at 0, got {space}")
    return int(space.n)


# --- eq. (3) --------------------------------------------------------------------------


def _apply_update(
    Q: np.ndarray, s: int, a: int, r: float, s_next: int, alpha: float, gamma: float, done: bool
) -> float:
    """Eq. (3) without checks: the one place the update is written."""
    target = r if done else r + gamma * Q[s_next].max()
    Q[s, a] += alpha * (target - Q[s, a])
    return float(Q[s, a])


def q_update(
    Q: np.ndarray,
    s: int,
    a: int,
    r: float,
    s_next: int,
    alpha: float,
    gamma: float,
    done: bool,
) -> float:
    r"""One Q-learning step, eq. (3), in place on ``Q``.

    .. math::

        Q(s_t, a_t) \leftarrow Q(s_t, a_t)
            + \alpha \left( r_t + \gamma \max_b Q(s_{t+1}, b) - Q(s_t, a_t) \right)

    When ``done`` (the episode *terminated*: the ball was touched) the bootstrap term
    :math:`\gamma \max_b Q(s_{t+1}, b)` is dropped, since no return follows the end of
    the task. A truncated episode is not ``done`` (see :func:`train`).

    Parameters
    ----------
    Q : ndarray of float, shape (n_states, n_actions)
        The Q table, modified in place.
    s, a : int
        The state :math:`s_t` and the action :math:`a_t` taken in it.
    r : float
        The reward :math:`r_t`.
    s_next : int
        The state :math:`s_{t+1}` reached.
    alpha : float in [0, 1]
        The learning rate :math:`\alpha`.
    gamma : float in [0, 1]
        The discount :math:`\gamma`.
    done : bool
        Whether the transition terminated the episode.

    Returns
    -------
    float
        The new value of ``Q[s, a]``.

    Examples
    --------
    >>> Q = np.array([[0.0, 1.0], [2.0, 4.0]])
    >>> q_update(Q, 0, 0, r=1.0, s_next=1, alpha=0.5, gamma=0.5, done=False)
    1.5
    """
    Q = _q_table(Q)
    n_states, n_actions = Q.shape
    s = _index(s, "s", n_states)
    a = _index(a, "a", n_actions)
    s_next = _index(s_next, "s_next", n_states)
    r = _finite(r, "r")
    alpha = _unit_interval(alpha, "alpha")
    gamma = _unit_interval(gamma, "gamma")
    if not isinstance(done, (bool, np.bool_)):
        raise TypeError(f"done must be a bool, got {done!r}")
    return _apply_update(Q, s, a, r, s_next, alpha, gamma, bool(done))


# --- the learner ----------------------------------------------------------------------


class QLearner:
    """A Q table with seeded epsilon-greedy exploration, learning by eq. (3).

    Parameters
    ----------
    n_states, n_actions : int >= 1
        Size of the table: rows are states, columns actions (a1..a5 are columns 0..4).
    alpha, gamma, epsilon : float in [0, 1]
        Learning rate and discount of eq. (3); exploration probability of :meth:`act`.
        They may be changed later (e.g. a decaying epsilon); they are checked again.
    q_init : float
        Initial value of every entry. A value above the largest possible return
        ("optimistic" initialisation) makes the greedy choice itself explore.
    seed : int, numpy.random.Generator or None
        Seed of the generator that :meth:`act` draws from. ``None`` draws fresh entropy
        (not reproducible).

    Attributes
    ----------
    q : ndarray of float, shape (n_states, n_actions)
        The Q table.
    """

    def __init__(
        self,
        n_states: int,
        n_actions: int,
        *,
        alpha: float = 0.1,
        gamma: float = 0.9,
        epsilon: float = 0.1,
        q_init: float = 0.0,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self.n_states = _count(n_states, "n_states")
        self.n_actions = _count(n_actions, "n_actions")
        self.alpha = alpha
        self.gamma = gamma
        self.epsilon = epsilon
        self.q = np.full((self.n_states, self.n_actions), _finite(q_init, "q_init"))
        self.rng = np.random.default_rng(seed)

    # alpha, gamma and epsilon are checked whenever they are set
    @property
    def alpha(self) -> float:
        """Learning rate of eq. (3), in [0, 1]."""
        return self._alpha

    @alpha.setter
    def alpha(self, value: float) -> None:
        self._alpha = _unit_interval(value, "alpha")

    @property
    def gamma(self) -> float:
        """Discount of eq. (3), in [0, 1]."""
        return self._gamma

    @gamma.setter
    def gamma(self, value: float) -> None:
        self._gamma = _unit_interval(value, "gamma")

    @property
    def epsilon(self) -> float:
        """Probability that :meth:`act` picks a uniformly random action, in [0, 1]."""
        return self._epsilon

    @epsilon.setter
    def epsilon(self, value: float) -> None:
        self._epsilon = _unit_interval(value, "epsilon")

    def act(self, s: int) -> int:
        """An epsilon-greedy action in state ``s``.

        With probability ``epsilon`` a uniformly random action (any of them, the greedy
        one included); otherwise a greedy one, ties broken uniformly at random. All
        draws come from the learner's generator.
        """
        s = _index(s, "s", self.n_states)
        if self.rng.random() < self._epsilon:
            return int(self.rng.integers(self.n_actions))
        row = self.q[s]
        best = np.flatnonzero(row == row.max())
        return int(best[0] if best.size == 1 else self.rng.choice(best))

    def greedy(self, s: int) -> int:
        """The greedy action in state ``s``; ties go to the lowest action index."""
        s = _index(s, "s", self.n_states)
        return int(np.argmax(self.q[s]))

    def update(self, s: int, a: int, r: float, s_next: int, done: bool) -> float:
        """Eq. (3) on one transition (see :func:`q_update`); returns the new ``Q[s, a]``."""
        s = _index(s, "s", self.n_states)
        a = _index(a, "a", self.n_actions)
        s_next = _index(s_next, "s_next", self.n_states)
        r = _finite(r, "r")
        return _apply_update(self.q, s, a, r, s_next, self._alpha, self._gamma, bool(done))

    def policy(self) -> np.ndarray:
        """The greedy action of every state, shape (n_states,); ties to the lowest index."""
        return np.argmax(self.q, axis=1)

    def __repr__(self) -> str:
        return (
            f"QLearner(n_states={self.n_states}, n_actions={self.n_actions}, "
            f"alpha={self._alpha}, gamma={self._gamma}, epsilon={self._epsilon})"
        )


# --- features -> state ----------------------------------------------------------------


def _as_bounds(value: Any, name: str) -> np.ndarray:
    """Strictly increasing finite lower bounds; a ChiMerge result gives its ``.bounds``."""
    bounds = np.asarray(getattr(value, "bounds", value), dtype=float)
    if bounds.ndim != 1 or bounds.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of lower bounds")
    if not np.all(np.isfinite(bounds)):
        raise ValueError(f"{name} must be finite, got {bounds.tolist()}")
    if np.any(np.diff(bounds) <= 0):
        raise ValueError(f"{name} must be strictly increasing, got {bounds.tolist()}")
    return bounds


def _parse_bounds(
    bounds: Mapping[str, Sequence[float]] | Sequence[tuple[int, Sequence[float]]],
    feature_ids: Sequence[str],
) -> list[tuple[int, np.ndarray]]:
    """``[(feature index, bounds), ...]`` in the given order, from either spelling."""
    if isinstance(bounds, Mapping):
        pairs = []
        for key, value in bounds.items():
            if key not in feature_ids:
                raise ValueError(f"bounds: unknown feature {key!r}; expected one of {feature_ids}")
            pairs.append((feature_ids.index(key), value))
    else:
        pairs = list(bounds)
    if not pairs:
        raise ValueError("bounds must name at least one feature")
    parsed = []
    for item in pairs:
        if not (isinstance(item, tuple) and len(item) == 2):
            raise TypeError(f"bounds items must be (feature index, bounds) pairs, got {item!r}")
        index = _index(item[0], "bounds feature index", len(feature_ids))
        parsed.append((index, _as_bounds(item[1], f"bounds[{feature_ids[index]!r}]")))
    indices = [index for index, _ in parsed]
    if len(set(indices)) != len(indices):
        raise ValueError(f"bounds names a feature twice: {[feature_ids[i] for i in indices]}")
    return parsed


class IntervalStates(gymnasium.ObservationWrapper):
    """Observe one discrete state: the intervals that the chosen features fall in.

    Each chosen feature is cut at its interval lower bounds (ChiMerge's ``.bounds``,
    eq. 2): a value ``v`` lies in interval ``searchsorted(bounds, v, side="right") - 1``,
    so a value equal to a bound opens that bound's interval, and a value below the
    first bound (unseen while the bounds were learned) joins interval 0. With several
    features the state is the mixed-radix number of their interval indices, the first
    feature the most significant digit (``numpy.ravel_multi_index``): with f3 in 3
    intervals and f1 in 2, state = 2 * i3 + i1.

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
        Names of the observation's entries, in order.

    Raises
    ------
    TypeError
        If the env's observation space is not a 1-D ``Box``.
    ValueError
        On unknown or repeated features, bounds that are empty, non-finite or not
        strictly increasing, and (at run time) a chosen feature that is NaN or infinite.
    """

    def __init__(
        self,
        env: gymnasium.Env,
        bounds: Mapping[str, Sequence[float]] | Sequence[tuple[int, Sequence[float]]],
        feature_ids: Sequence[str] = DEFAULT_FEATURE_IDS,
    ) -> None:
        super().__init__(env)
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

    @property
    def n_states(self) -> int:
        """Number of product states: the product of the interval counts."""
        return math.prod(self.dims)

    def state_of(self, features: Sequence[float] | np.ndarray) -> int:
        """The state of one feature vector (f1..f9)."""
        x = np.asarray(features, dtype=float)
        if x.shape != (len(self.feature_ids),):
            raise ValueError(f"features must have shape ({len(self.feature_ids)},), got {x.shape}")
        digits = []
        for index, bounds in zip(self.features, self.bounds, strict=True):
            value = x[index]
            if not math.isfinite(value):
                raise ValueError(f"feature {self.feature_ids[index]} is {value}, not finite")
            digits.append(max(int(np.searchsorted(bounds, value, side="right")) - 1, 0))
        return int(np.ravel_multi_index(digits, self.dims))

    def decode(self, state: int) -> tuple[int, ...]:
        """The interval index of each chosen feature in ``state`` (inverse of the product)."""
        state = _index(state, "state", self.n_states)
        return tuple(int(i) for i in np.unravel_index(state, self.dims))

    def observation(self, observation: np.ndarray) -> int:
        """Gymnasium's hook: the wrapped env's feature vector -> its state."""
        return self.state_of(observation)


# --- training and evaluation ----------------------------------------------------------


@dataclass(frozen=True)
class LearningCurve:
    """What :func:`train` saw, one entry per episode.

    Attributes
    ----------
    returns : ndarray of float
        Undiscounted sum of rewards of each episode.
    lengths : ndarray of int
        Steps taken in each episode.
    successes : ndarray of bool
        Whether the episode terminated (the ball was touched) rather than truncated.
    seeds : ndarray of int
        The ``env.reset`` seed of each episode.
    """

    returns: np.ndarray
    lengths: np.ndarray
    successes: np.ndarray
    seeds: np.ndarray

    def __len__(self) -> int:
        return len(self.returns)

    def moving_average(self, window: int, of: str = "returns") -> np.ndarray:
        """Trailing mean of ``of`` over the last ``window`` episodes, one per episode.

        The first ``window - 1`` entries average the episodes so far, so the curve is as
        long as the run and episode ``k`` of the curve is episode ``k`` of training.

        Parameters
        ----------
        window : int >= 1
        of : {"returns", "lengths", "successes"}
        """
        window = _count(window, "window")
        if of not in ("returns", "lengths", "successes"):
            raise ValueError(f"of must be 'returns', 'lengths' or 'successes', got {of!r}")
        values = np.asarray(getattr(self, of), dtype=float)
        sums = np.cumsum(np.concatenate(([0.0], values)))
        ends = np.arange(1, values.size + 1)
        starts = np.maximum(ends - window, 0)
        return (sums[ends] - sums[starts]) / (ends - starts)


def _episode_seeds(seed: int, episodes: int) -> np.ndarray:
    """Reset seeds, one per episode; episode k's seed does not depend on ``episodes``."""
    seed = _count(seed, "seed", minimum=0)
    return np.random.SeedSequence(seed).generate_state(episodes).astype(np.int64)


def _check_spaces(env: gymnasium.Env, n_states: int, n_actions: int) -> None:
    n_obs = _discrete_size(env.observation_space, "env.observation_space")
    n_act = _discrete_size(env.action_space, "env.action_space")
    if (n_obs, n_act) != (n_states, n_actions):
        raise ValueError(
            f"env has {n_obs} states x {n_act} actions but the learner's table is "
            f"{n_states} x {n_actions}"
        )


def _progress(iterable: Any, enabled: bool, desc: str) -> Any:
    if not enabled:
        return iterable
    from tqdm.auto import tqdm  # only when asked: keeps import light

    return tqdm(iterable, desc=desc)


def train(
    env: gymnasium.Env,
    learner: QLearner,
    episodes: int,
    *,
    seed: int,
    max_steps: int | None = None,
    progress: bool = False,
) -> LearningCurve:
    """Run Q-learning episodes: act epsilon-greedily, update by eq. (3) after each step.

    Episode ``k`` starts from ``env.reset(seed=seeds[k])``, the seeds drawn from
    ``numpy.random.SeedSequence(seed)``; with the learner's own seed this makes a run
    reproducible, and the first ``k`` episodes of a longer run the same as a shorter one.

    An episode ends when the env terminates (a success: the update does not bootstrap)
    or truncates, or after ``max_steps`` steps. Truncation, by the env or by
    ``max_steps``, is a time limit and not the end of the task: the last update
    bootstraps from ``s_next`` like every other.

    Parameters
    ----------
    env : gymnasium.Env
        With ``Discrete`` observations and actions matching ``learner.q``'s shape, e.g.
        ``IntervalStates(BallReachEnv(...), bounds)``.
    learner : QLearner
        Updated in place.
    episodes : int >= 1
    seed : int >= 0
        Seed of the episodes' reset seeds.
    max_steps : int >= 1 or None
        A step limit of train's own; ``None`` relies on the env's truncation (an env
        that never ends an episode then never returns).
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    LearningCurve
    """
    if not isinstance(learner, QLearner):
        raise TypeError(f"learner must be a QLearner, got {type(learner).__name__}")
    episodes = _count(episodes, "episodes")
    limit = math.inf if max_steps is None else _count(max_steps, "max_steps")
    _check_spaces(env, learner.n_states, learner.n_actions)
    seeds = _episode_seeds(seed, episodes)
    returns = np.zeros(episodes)
    lengths = np.zeros(episodes, dtype=np.int64)
    successes = np.zeros(episodes, dtype=bool)
    for k in _progress(range(episodes), progress, "Q-learning"):
        s, _ = env.reset(seed=int(seeds[k]))
        terminated = truncated = False
        while not (terminated or truncated) and lengths[k] < limit:
            a = learner.act(s)
            s_next, r, terminated, truncated, _ = env.step(a)
            learner.update(s, a, float(r), s_next, done=bool(terminated))
            returns[k] += r
            lengths[k] += 1
            s = s_next
        successes[k] = terminated
    return LearningCurve(returns, lengths, successes, seeds)


@dataclass(frozen=True)
class EpisodeRecord:
    """One evaluation episode: where it started and what happened."""

    start: int  # the env.reset seed
    success: bool  # terminated (the ball was touched) within max_steps
    length: int
    return_: float
    states: tuple[int, ...]  # s_0 .. s_length
    actions: tuple[int, ...]  # a_0 .. a_(length-1)


@dataclass(frozen=True)
class Evaluation:
    """Results of :func:`evaluate`: one record per start, and their summary."""

    records: tuple[EpisodeRecord, ...]

    @property
    def successes(self) -> np.ndarray:
        """Whether each start reached the ball within ``max_steps`` (bool array)."""
        return np.array([r.success for r in self.records], dtype=bool)

    @property
    def lengths(self) -> np.ndarray:
        """Steps taken from each start (int array)."""
        return np.array([r.length for r in self.records], dtype=np.int64)

    @property
    def success_rate(self) -> float:
        """Fraction of the starts that reached the ball."""
        return float(self.successes.mean())


def _as_policy(policy: Policy | np.ndarray, n_states: int) -> Policy:
    if callable(policy):
        return policy
    table = np.asarray(policy)
    if table.shape != (n_states,) or not np.issubdtype(table.dtype, np.integer):
        raise ValueError(
            f"policy must be a callable or an int array of shape ({n_states},), "
            f"got {table.dtype} array of shape {table.shape}"
        )
    return lambda s: int(table[s])


def _run_episode(env: gymnasium.Env, policy: Policy, start: int, max_steps: int) -> EpisodeRecord:
    n_actions = int(env.action_space.n)
    s, _ = env.reset(seed=start)
    states, actions, total = [int(s)], [], 0.0
    terminated = truncated = False
    while not (terminated or truncated) and len(actions) < max_steps:
        a = policy(s)
        if isinstance(a, bool) or not isinstance(a, Integral) or not 0 <= a < n_actions:
            raise ValueError(
                f"policy returned {a!r} in state {s}; expected an int action "
                f"in [0, {n_actions - 1}]"
            )
        s, r, terminated, truncated, _ = env.step(int(a))
        states.append(int(s))
        actions.append(int(a))
        total += float(r)
    return EpisodeRecord(
        start, bool(terminated), len(actions), total, tuple(states), tuple(actions)
    )


def evaluate(
    env: gymnasium.Env,
    policy: Policy | np.ndarray,
    starts: Sequence[int] | int,
    *,
    max_steps: int = 100,
) -> Evaluation:
    """Run a fixed policy from fixed starts and count how often it reaches the ball.

    Each start is a reset seed: ``env.reset(seed=start)``, so two policies evaluated
    on the same starts face the same positions. Nothing learns here.

    Parameters
    ----------
    env : gymnasium.Env
        With ``Discrete`` observations and actions.
    policy : callable or ndarray
        ``policy(state) -> action``, or a table of one action per state such as
        :meth:`QLearner.policy`.
    starts : sequence of int, or int
        The reset seeds; an int ``n`` means seeds ``0 .. n - 1``.
    max_steps : int >= 1
        An episode that has not terminated after this many steps (or that the env
        truncated) is a failure.

    Returns
    -------
    Evaluation
    """
    n_states = _discrete_size(env.observation_space, "env.observation_space")
    _discrete_size(env.action_space, "env.action_space")
    max_steps = _count(max_steps, "max_steps")
    if isinstance(starts, Integral) and not isinstance(starts, bool):
        starts = range(_count(starts, "starts"))
    seeds = [_count(start, "starts entries", minimum=0) for start in starts]
    if not seeds:
        raise ValueError("starts must hold at least one seed")
    act = _as_policy(policy, n_states)
    return Evaluation(tuple(_run_episode(env, act, seed, max_steps) for seed in seeds))


def random_policy(n_actions: int, seed: int | np.random.Generator | None) -> Policy:
    """A policy that ignores the state and picks a uniformly random action: the baseline.

    Its generator is seeded once, so each call draws the next action of one stream:
    make a fresh policy with the same seed to repeat an evaluation.
    """
    n_actions = _count(n_actions, "n_actions")
    rng = np.random.default_rng(seed)

    def policy(s: int) -> int:
        return int(rng.integers(n_actions))

    return policy
