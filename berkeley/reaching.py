"""Behaviour learning (section 4.3): Q-learning to reach the ball on a constructed state.

A *state space* is a mapping from feature ids to interval lower bounds, e.g. the
paper's ``{"f3": table4.bounds}`` (red area's ChiMerge intervals alone), or one that
adds where the ball is horizontally, ``{"f3": ..., "f1": ...}`` (both from
:func:`berkeley.states.state_spaces`). The environment is
:class:`berkeley.env.BallReachEnv` seen through :class:`berkeley.states.IntervalStates`
(:func:`berkeley.states.make_env`).

The paper gives no learning parameters. Ours (:class:`ReachSettings`): reward 1 for a
ball touch and 0 otherwise, gamma 0.9 (the stimulus's own discount), alpha 0.2, 1,000
episodes of at most 100 actions, exploration decaying linearly from epsilon 0.3 to 0.01
over the episodes. Chosen on the paper's state. The decay, because a constant epsilon
can leave a learning seed on a greedy table that misses the ball from many starts in a
world a little harder than the default (the world search's neighbour, a smaller ball
margin), while in the default world both meet the targets: the decay costs nothing
where the constant rate already works. The 1,000 episodes are a margin over fewer.
``benchmarks/bench_reach_settings.py`` prints both comparisons (a constant epsilon,
600 episodes), each against these defaults in the same run and beside the targets
(:data:`MIN_SUCCESS_EACH`, :data:`MIN_SUCCESS`).
Success is reaching the ball within 100 actions from each of a fixed set of start
seeds, under the greedy policy.

The direct path
---------------
Training and evaluation step :class:`berkeley.states.IntervalTask`: the task's core
(:class:`berkeley.task.ReachTask`, which the environment and the experiment's random
walk step too) with the state worked out from the env's observation as the wrapper
works it out, without a ``Box`` observation or an ``info`` dict per step. The tests
hold it equal to the environment path bit for bit (the same Q table, the same
evaluation). The random baseline does not look at all: its policy ignores what it
would see.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from joblib import Parallel, delayed

from berkeley._validate import (
    check_instance,
    check_int,
    check_n_jobs,
    check_seed,
    check_unit_interval,
)
from berkeley.config import ACTIONS, WorldConfig
from berkeley.qlearning import Evaluation, QLearner, evaluate, random_policy, train
from berkeley.states import IntervalTask, StateSpace
from berkeley.stimulus import GAMMA

# The paper's claim of section 4.3 as targets on the paper's own state (berkeley.report,
# the world search): greedy success averaged over the learning seeds, on each seed, and
# the mean actions to the ball as a share of the random policy's from the same starts.
MIN_SUCCESS = 0.95
MIN_SUCCESS_EACH = 0.90
MAX_ACTIONS_SHARE = 1 / 3


@dataclass(frozen=True)
class ReachSettings:
    """Q-learning and evaluation parameters (the paper leaves them open); checked.

    Attributes
    ----------
    episodes : int >= 1
        Training episodes per run.
    alpha, gamma, epsilon : float in [0, 1]
        Learning rate and discount of eq. (3) (gamma: the stimulus's own, section 3.1),
        exploration probability.
    max_steps : int >= 1
        Actions per episode, in training and evaluation.
    eval_starts : int >= 1
        Greedy evaluation from this many fixed starts ...
    eval_offset : int >= 0
        ... whose reset seeds are ``eval_offset .. eval_offset + eval_starts - 1``,
        unseen in training.
    epsilon_final : float in [0, 1] or None
        Exploration decays linearly from ``epsilon`` to this over the episodes
        (:func:`berkeley.qlearning.train`); ``None``: constant ``epsilon``.
    """

    episodes: int = 1000
    alpha: float = 0.2
    gamma: float = GAMMA
    epsilon: float = 0.3
    max_steps: int = 100
    eval_starts: int = 200
    eval_offset: int = 1_000_000
    epsilon_final: float | None = 0.01

    def __post_init__(self) -> None:
        for name in ("episodes", "max_steps", "eval_starts"):
            object.__setattr__(self, name, check_int(name, getattr(self, name), minimum=1))
        for name in ("alpha", "gamma", "epsilon"):
            object.__setattr__(self, name, check_unit_interval(name, getattr(self, name)))
        object.__setattr__(self, "eval_offset", check_seed("eval_offset", self.eval_offset))
        if self.epsilon_final is not None:
            final = check_unit_interval("epsilon_final", self.epsilon_final)
            object.__setattr__(self, "epsilon_final", final)

    def starts(self) -> list[int]:
        """The evaluation's start seeds: ``eval_offset .. eval_offset + eval_starts - 1``."""
        return list(range(self.eval_offset, self.eval_offset + self.eval_starts))


@dataclass(frozen=True)
class ReachResult:
    """One training run: its learning curve, the greedy evaluation, the learned table.

    Attributes
    ----------
    name : str
        The state space's name.
    seed : int
        The run's seed (exploration and training starts).
    successes_during_training, episode_lengths : numpy.ndarray
        Per training episode: whether it touched the ball, and its length.
    success_rate : float
        Greedy success from :meth:`ReachSettings.starts`.
    eval_lengths : numpy.ndarray
        Per evaluation start: the greedy episode's length.
    q : numpy.ndarray
        The learned table, states x actions.
    """

    name: str
    seed: int
    successes_during_training: np.ndarray
    episode_lengths: np.ndarray
    success_rate: float
    eval_lengths: np.ndarray
    q: np.ndarray


@dataclass(frozen=True)
class Episode:
    """One greedy episode: the poses and ball positions before and after each action."""

    poses: list[tuple[float, float, float]]
    balls: list[tuple[float, float]]
    actions: list[int]
    touched: bool


def learn_to_reach(
    config: WorldConfig, name: str, space: StateSpace, seed: int, settings: ReachSettings
) -> ReachResult:
    """Train Q-learning (eq. 3) on ``space`` with ``seed``, then evaluate it greedily.

    Parameters
    ----------
    config : WorldConfig
        The world.
    name : str
        A name for the state space, kept in the result.
    space : StateSpace
        Feature id -> interval lower bounds (:func:`berkeley.states.state_spaces`).
    seed : int >= 0
        Seeds the learner's exploration and the training episodes' starts.
    settings : ReachSettings
        Episodes, rates and the evaluation's starts.

    Returns
    -------
    ReachResult
    """
    seed = check_seed("seed", seed)
    settings = check_instance("settings", settings, ReachSettings)
    task = IntervalTask(config, space, settings.max_steps)  # one world: training, then the test
    learner = QLearner(
        task.n_states,
        len(ACTIONS),
        alpha=settings.alpha,
        gamma=settings.gamma,
        epsilon=settings.epsilon,
        seed=seed,
    )
    curve = train(task, learner, settings.episodes, seed=seed, epsilon_final=settings.epsilon_final)
    evaluation = evaluate(task, learner.policy(), settings.starts(), max_steps=settings.max_steps)
    return ReachResult(
        name=name,
        seed=seed,
        successes_during_training=np.asarray(curve.successes, dtype=bool),
        episode_lengths=np.asarray(curve.lengths),
        success_rate=float(evaluation.success_rate),
        eval_lengths=np.asarray(evaluation.lengths),
        q=learner.q.copy(),
    )


def greedy_episode(
    config: WorldConfig, space: StateSpace, q: np.ndarray, start: int, max_steps: int = 100
) -> Episode:
    """Follow the greedy policy of ``q`` from start seed ``start`` (the paper's Figure 5).

    Parameters
    ----------
    config : WorldConfig
        The world.
    space : StateSpace
        The state space ``q`` was learned on.
    q : numpy.ndarray
        A Q table of shape (states, 5).
    start : int >= 0
        The reset seed of the episode.
    max_steps : int >= 1
        The episode's step limit.

    Returns
    -------
    Episode
    """
    task = IntervalTask(config, space, max_steps)
    start = check_seed("start", start)
    q = np.asarray(q)
    if q.shape != (task.n_states, len(ACTIONS)) or not np.issubdtype(q.dtype, np.number):
        raise ValueError(
            f"q must be a table of numbers of shape ({task.n_states}, {len(ACTIONS)}) "
            f"(states x actions), got {q.dtype} array of shape {q.shape}"
        )
    state, _ = task.reset(seed=start)
    world = task.world
    episode = Episode([world.pose], [world.ball_xy], [], touched=False)
    for _ in range(max_steps):
        action = int(np.argmax(q[state]))
        state, _, terminated, truncated, _ = task.step(action)
        episode.poses.append(world.pose)
        episode.balls.append(world.ball_xy)
        episode.actions.append(action)
        if terminated or truncated:
            return dataclasses.replace(episode, touched=bool(terminated))
    return episode


def random_baseline(
    config: WorldConfig, space: StateSpace, settings: ReachSettings, seed: int = 0
) -> Evaluation:
    """Uniformly random actions from the same fixed starts as the greedy evaluation.

    The state space only shapes what the policy is shown; a random policy ignores it.
    One stream of actions, seeded by ``seed``, runs through the starts in turn.

    Parameters
    ----------
    config : WorldConfig
        The world.
    space : StateSpace
        Any state space (it does not change the result).
    settings : ReachSettings
        ``max_steps`` and the evaluation's starts.
    seed : int >= 0
        Seeds the random actions.

    Returns
    -------
    Evaluation
        ``.success_rate`` and, per start, ``.lengths`` (a start that never reaches the
        ball counts ``max_steps``). The policy never looks, so no camera frame is drawn
        and the records carry no states (``record.states == ()``).
    """
    seed = check_seed("seed", seed)
    settings = check_instance("settings", settings, ReachSettings)
    task = IntervalTask(config, space, settings.max_steps, sees=False)
    policy = random_policy(len(ACTIONS), seed)
    walk = evaluate(task, policy, settings.starts(), max_steps=settings.max_steps)
    return Evaluation(tuple(dataclasses.replace(r, states=()) for r in walk.records))


def mean_actions(lengths: Sequence[int] | np.ndarray) -> float:
    """The mean number of actions to the ball over the starts; a start that never
    reached it counts its full ``max_steps``, so this is a lower bound of the mean
    time to the ball, the same way for every policy compared on the same starts."""
    return float(np.mean(np.asarray(lengths, dtype=float)))


def compare_state_spaces(
    config: WorldConfig,
    spaces: Mapping[str, StateSpace],
    seeds: Sequence[int],
    settings: ReachSettings,
    n_jobs: int | None = None,
    progress: bool = False,
) -> dict[str, list[ReachResult]]:
    """Every state space trained with every seed (in parallel through joblib).

    Parameters
    ----------
    config : WorldConfig
        The world.
    spaces : mapping of str to StateSpace
        The state spaces, by name.
    seeds : sequence of int
        One run per seed (each >= 0) and state space.
    settings : ReachSettings
        As for :func:`learn_to_reach`.
    n_jobs : int >= 1 or None
        Worker processes (default: the machine's cores, at most one per run, as the
        experiment's). Changes the speed only.
    progress : bool
        Show a progress bar of the finished runs (``tqdm.auto``: a widget in
        JupyterLab, a line in a terminal). Changes what is shown only.

    Returns
    -------
    dict of str to list of ReachResult
        Per state space, one result per seed in the order of ``seeds``.
    """
    if not isinstance(spaces, Mapping) or not spaces:
        raise ValueError(
            f"spaces must be a non-empty mapping of name to state space, got {spaces!r}"
        )
    seeds = [check_seed(f"seeds[{i}]", s) for i, s in enumerate(seeds)]
    if not seeds:
        raise ValueError("seeds must hold at least one seed")
    n_jobs = check_n_jobs("n_jobs", n_jobs)
    jobs = [(name, space, s) for name, space in spaces.items() for s in seeds]
    runs = Parallel(n_jobs=n_jobs or min(len(jobs), os.cpu_count() or 1), return_as="generator")(
        delayed(learn_to_reach)(config, name, space, s, settings) for name, space, s in jobs
    )
    if progress:
        from tqdm.auto import tqdm

        runs = tqdm(runs, total=len(jobs), desc="training runs", unit="run")
    out: dict[str, list[ReachResult]] = {name: [] for name in spaces}
    for run in runs:
        out[run.name].append(run)
    return out


def settings_dict(settings: ReachSettings) -> dict[str, Any]:
    """The settings as JSON-ready data (for results.json)."""
    return asdict(settings)
