"""Tabular Q-learning on the states that touch taught: eq. (3) of the paper.

The paper's last step (section 4.2) learns to reach the ball with Watkins' Q-learning on
a state space cut from the selected feature by ChiMerge (eq. 2). This module holds the
pieces, each usable on its own:

- :func:`q_update`, eq. (3) on one transition;
- :class:`QLearner`, a Q table with seeded epsilon-greedy exploration;
- :func:`train` and :func:`evaluate`, episodes and fixed-start greedy tests that return
  learning curves and success rates; :func:`random_policy` is the baseline.

The states themselves (ChiMerge's intervals of the selected feature, turned into one
discrete observation) are :mod:`berkeley.states`.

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

References
----------
The paper, section 4.2, eq. (3); Watkins and Dayan's Q-learning (both cited in
:mod:`berkeley.paper`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium
import numpy as np

from berkeley._validate import (
    check_bool,
    check_instance,
    check_int,
    check_real,
    check_seed,
    check_unit_interval,
)

Policy = Callable[[int], int]


# --- checks of this module's own objects (the generic ones are berkeley._validate's) ---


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
    s = check_int("s", s, minimum=0, maximum=n_states - 1)
    a = check_int("a", a, minimum=0, maximum=n_actions - 1)
    s_next = check_int("s_next", s_next, minimum=0, maximum=n_states - 1)
    r = check_real("r", r)
    alpha = check_unit_interval("alpha", alpha)
    gamma = check_unit_interval("gamma", gamma)
    done = check_bool("done", done)
    return _apply_update(Q, s, a, r, s_next, alpha, gamma, done)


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
        self.n_states = check_int("n_states", n_states, minimum=1)
        self.n_actions = check_int("n_actions", n_actions, minimum=1)
        self.alpha = alpha
        self.gamma = gamma
        self.epsilon = epsilon
        self.q = np.full((self.n_states, self.n_actions), check_real("q_init", q_init))
        self.rng = np.random.default_rng(check_seed("seed", seed, generator=True, allow_none=True))

    # alpha, gamma and epsilon are checked whenever they are set
    @property
    def alpha(self) -> float:
        """Learning rate of eq. (3), in [0, 1]."""
        return self._alpha

    @alpha.setter
    def alpha(self, value: float) -> None:
        self._alpha = check_unit_interval("alpha", value)

    @property
    def gamma(self) -> float:
        """Discount of eq. (3), in [0, 1]."""
        return self._gamma

    @gamma.setter
    def gamma(self, value: float) -> None:
        self._gamma = check_unit_interval("gamma", value)

    @property
    def epsilon(self) -> float:
        """Probability that :meth:`act` picks a uniformly random action, in [0, 1]."""
        return self._epsilon

    @epsilon.setter
    def epsilon(self, value: float) -> None:
        self._epsilon = check_unit_interval("epsilon", value)

    def act(self, s: int) -> int:
        """An epsilon-greedy action in state ``s``.

        With probability ``epsilon`` a uniformly random action (any of them, the greedy
        one included); otherwise a greedy one, ties broken uniformly at random. All
        draws come from the learner's generator.
        """
        return self._act(check_int("s", s, minimum=0, maximum=self.n_states - 1))

    def _act(self, s: int) -> int:
        """:meth:`act` on a state already checked (the training loop's own call)."""
        rng = self.rng
        if rng.random() < self._epsilon:
            return int(rng.integers(self.n_actions))
        row = self.q[s].tolist()
        top = max(row)
        best = [a for a, value in enumerate(row) if value == top]
        return best[0] if len(best) == 1 else int(rng.choice(best))

    def greedy(self, s: int) -> int:
        """The greedy action in state ``s``; ties go to the lowest action index."""
        s = check_int("s", s, minimum=0, maximum=self.n_states - 1)
        return int(np.argmax(self.q[s]))

    def update(self, s: int, a: int, r: float, s_next: int, done: bool) -> float:
        """Eq. (3) on one transition (see :func:`q_update`); returns the new ``Q[s, a]``."""
        s = check_int("s", s, minimum=0, maximum=self.n_states - 1)
        a = check_int("a", a, minimum=0, maximum=self.n_actions - 1)
        s_next = check_int("s_next", s_next, minimum=0, maximum=self.n_states - 1)
        r = check_real("r", r)
        done = check_bool("done", done)
        return _apply_update(self.q, s, a, r, s_next, self._alpha, self._gamma, done)

    def policy(self) -> np.ndarray:
        """The greedy action of every state, shape (n_states,); ties to the lowest index."""
        return np.argmax(self.q, axis=1)

    def __repr__(self) -> str:
        return (
            f"QLearner(n_states={self.n_states}, n_actions={self.n_actions}, "
            f"alpha={self._alpha}, gamma={self._gamma}, epsilon={self._epsilon})"
        )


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
        window = check_int("window", window, minimum=1)
        if of not in ("returns", "lengths", "successes"):
            raise ValueError(f"of must be 'returns', 'lengths' or 'successes', got {of!r}")
        values = np.asarray(getattr(self, of), dtype=float)
        sums = np.cumsum(np.concatenate(([0.0], values)))
        ends = np.arange(1, values.size + 1)
        starts = np.maximum(ends - window, 0)
        return (sums[ends] - sums[starts]) / (ends - starts)


def _episode_seeds(seed: int, episodes: int) -> np.ndarray:
    """Reset seeds, one per episode; episode k's seed does not depend on ``episodes``."""
    seed = check_seed("seed", seed)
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
    epsilon_final: float | None = None,
    progress: bool = False,
) -> LearningCurve:
    """Run Q-learning episodes: act epsilon-greedily, update by eq. (3) after each step.

    With ``epsilon_final``, exploration decays linearly over the episodes, from the
    learner's ``epsilon`` in the first to ``epsilon_final`` in the last (the learner
    keeps ``epsilon_final`` afterwards): wide exploration while the table is empty, few
    random actions once it holds the way to the ball.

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
    epsilon_final : float in [0, 1] or None
        The exploration of the last episode (linear decay); ``None``: constant.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    LearningCurve
    """
    check_instance("env", env, gymnasium.Env)
    check_instance("learner", learner, QLearner)
    episodes = check_int("episodes", episodes, minimum=1)
    limit = math.inf if max_steps is None else check_int("max_steps", max_steps, minimum=1)
    _check_spaces(env, learner.n_states, learner.n_actions)
    seeds = _episode_seeds(seed, episodes)
    epsilons = _epsilon_schedule(learner.epsilon, epsilon_final, episodes)
    returns = np.zeros(episodes)
    lengths = np.zeros(episodes, dtype=np.int64)
    successes = np.zeros(episodes, dtype=bool)
    for k in _progress(range(episodes), progress, "Q-learning"):
        learner.epsilon = float(epsilons[k])
        returns[k], lengths[k], successes[k] = _train_episode(env, learner, int(seeds[k]), limit)
    return LearningCurve(returns, lengths, successes, seeds)


def _epsilon_schedule(start: float, final: float | None, episodes: int) -> np.ndarray:
    """Each episode's epsilon: ``start`` throughout, or a line from ``start`` to ``final``.

    >>> _epsilon_schedule(0.3, 0.0, 4).round(2).tolist()
    [0.3, 0.2, 0.1, 0.0]
    """
    if final is None:
        return np.full(episodes, start)
    final = check_unit_interval("epsilon_final", final)
    return np.linspace(start, final, episodes) if episodes > 1 else np.array([final])


def _train_episode(
    env: gymnasium.Env, learner: QLearner, seed: int, limit: float
) -> tuple[float, int, bool]:
    """One episode of :func:`train`: ``(return, length, terminated)``.

    The spaces were checked once by :func:`train`; here each state the env gives is
    checked against the table (a cheap range test), the rest is eq. (3) unchecked.
    """
    n_states, update = learner.n_states, _apply_update
    q, alpha, gamma = learner.q, learner.alpha, learner.gamma
    s = _state(env.reset(seed=seed)[0], n_states)
    total, length, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated) and length < limit:
        a = learner._act(s)
        s_next, r, terminated, truncated, _ = env.step(a)
        s_next, r, terminated = _state(s_next, n_states), float(r), bool(terminated)
        update(q, s, a, r, s_next, alpha, gamma, terminated)
        total += r
        length += 1
        s = s_next
    return total, length, terminated


def _state(s: Any, n_states: int) -> int:
    """An env's state as an int index into the table, checked (a clear error, not a
    wrong row: numpy would read ``Q[-1]`` for a state of -1)."""
    if type(s) is not int or not 0 <= s < n_states:
        s = check_int("state", s, minimum=0, maximum=n_states - 1)
    return s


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
    n_actions = _discrete_size(env.action_space, "env.action_space")
    s, _ = env.reset(seed=start)
    states, actions, total = [int(s)], list[int](), 0.0
    terminated = truncated = False
    while not (terminated or truncated) and len(actions) < max_steps:
        a = policy(s)
        try:
            check_int("action", a, minimum=0, maximum=n_actions - 1)
        except (TypeError, ValueError) as err:
            raise ValueError(f"policy returned {a!r} in state {s}: {err}") from None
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
    check_instance("env", env, gymnasium.Env)
    n_states = _discrete_size(env.observation_space, "env.observation_space")
    _discrete_size(env.action_space, "env.action_space")
    max_steps = check_int("max_steps", max_steps, minimum=1)
    if isinstance(starts, (int, np.integer)):  # a bool too, which check_int refuses
        starts = range(check_int("starts", starts, minimum=1))
    seeds = [check_seed(f"starts[{i}]", start) for i, start in enumerate(starts)]
    if not seeds:
        raise ValueError("starts must hold at least one seed")
    act = _as_policy(policy, n_states)
    return Evaluation(tuple(_run_episode(env, act, seed, max_steps) for seed in seeds))


def random_policy(n_actions: int, seed: int | np.random.Generator | None) -> Policy:
    """A policy that ignores the state and picks a uniformly random action: the baseline.

    Its generator is seeded once, so each call draws the next action of one stream:
    make a fresh policy with the same seed to repeat an evaluation.
    """
    n_actions = check_int("n_actions", n_actions, minimum=1)
    rng = np.random.default_rng(check_seed("seed", seed, generator=True, allow_none=True))

    def policy(s: int) -> int:
        return int(rng.integers(n_actions))

    return policy
