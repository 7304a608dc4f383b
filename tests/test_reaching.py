"""Behaviour learning on constructed states (section 4.3), at small sizes.

Independent facts used: greedy episodes stepped one by one on the env (not through
``evaluate``); a random walk written out by hand on the bare ``BallReachEnv``; Fisher's
exact test of two success counts; Q-learning written out by hand (the learner's checked
``act`` and ``update``) on the registered, checked env ``gymnasium.make(ENV_ID)`` seen
through ``IntervalStates``, which the direct path must match bit for bit.
"""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from scipy import stats

from berkeley.config import ACTIONS, WorldConfig
from berkeley.env import ENV_ID, BallReachEnv
from berkeley.qlearning import QLearner
from berkeley.reaching import (
    ReachSettings,
    compare_state_spaces,
    greedy_episode,
    learn_to_reach,
    mean_actions,
    random_baseline,
)
from berkeley.states import IntervalStates, make_env

CONFIG = WorldConfig()
SPACE = {"f3": [0.0, 1.0, 100.0, 300.0]}
SMALL = ReachSettings(episodes=30, eval_starts=10, max_steps=60)


def test_learning_is_deterministic_given_its_seed() -> None:
    a = learn_to_reach(CONFIG, "f3", SPACE, 0, SMALL)
    b = learn_to_reach(CONFIG, "f3", SPACE, 0, SMALL)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.success_rate == b.success_rate
    assert a.q.shape == (len(SPACE["f3"]), 5)
    assert not np.array_equal(a.q, learn_to_reach(CONFIG, "f3", SPACE, 1, SMALL).q)


def _env_path(space: dict, seed: int, settings: ReachSettings) -> dict:
    """learn_to_reach by hand on the checked env: gymnasium.make (its env checker, order
    enforcing and time limit), IntervalStates, the learner's checked act and update, one
    env for training and then the greedy test, as learn_to_reach documents."""
    env = gymnasium.make(ENV_ID, max_steps=settings.max_steps, max_episode_steps=settings.max_steps)
    env = IntervalStates(env, space)
    learner = QLearner(
        env.n_states,
        len(ACTIONS),
        alpha=settings.alpha,
        gamma=settings.gamma,
        epsilon=settings.epsilon,
        seed=seed,
    )
    reset_seeds = np.random.SeedSequence(seed).generate_state(settings.episodes)
    # exploration decays linearly from epsilon to epsilon_final over the episodes
    epsilons = np.linspace(settings.epsilon, settings.epsilon_final, settings.episodes)
    lengths = []
    for reset_seed, epsilon in zip(reset_seeds, epsilons, strict=True):
        learner.epsilon = float(epsilon)
        s, _ = env.reset(seed=int(reset_seed))
        steps, terminated, truncated = 0, False, False
        while not (terminated or truncated):
            a = learner.act(s)
            s_next, r, terminated, truncated, _ = env.step(a)
            learner.update(s, a, r, s_next, done=terminated)
            s, steps = s_next, steps + 1
        lengths.append(steps)
    policy = learner.policy()
    tests = []
    for start in settings.starts():
        s, info = env.reset(seed=start)
        poses, terminated, truncated = [info["pose"]], False, False
        while not (terminated or truncated):
            s, _, terminated, truncated, info = env.step(int(policy[s]))
            poses.append(info["pose"])
        tests.append((bool(terminated), poses))
    return {"q": learner.q, "lengths": lengths, "tests": tests}


@pytest.mark.parametrize("space", [SPACE, {**SPACE, "f1": [0.0, 20.0, 40.0]}])
def test_the_direct_path_learns_what_the_env_path_learns(space) -> None:
    """learn_to_reach steps World and look itself, the state from the features; the
    checked env path must give the same Q table bit for bit and the same evaluation."""
    settings = ReachSettings(episodes=25, eval_starts=8, max_steps=50)
    run = learn_to_reach(CONFIG, "direct", space, 4, settings)
    by_env = _env_path(space, 4, settings)
    assert run.q.tobytes() == by_env["q"].tobytes()  # bit for bit
    assert run.episode_lengths.tolist() == by_env["lengths"]
    assert run.success_rate == np.mean([touched for touched, _ in by_env["tests"]])
    assert run.eval_lengths.tolist() == [len(poses) - 1 for _, poses in by_env["tests"]]
    assert 0 < run.successes_during_training.sum() < settings.episodes  # both ends occur
    assert len(np.unique(run.q)) > len(space)  # the table learned, it is not still zeros
    start = settings.starts()[0]
    episode = greedy_episode(CONFIG, space, run.q, start, settings.max_steps)
    assert episode.poses == by_env["tests"][0][1]  # the same walk, pose for pose


def test_the_direct_path_sees_the_wrappers_states_step_by_step() -> None:
    """The direct task's state after every step of a random walk is the state that
    make_env's wrapper computes from the env's float32 observation."""
    from berkeley.states import IntervalTask

    # f1 (the ball's x, a centroid) cut finely, so a rounding slip would show
    space = {"f1": np.arange(0.0, CONFIG.camera.width_px, 0.75).tolist(), "f3": [0.0, 1.0, 30.0]}
    task, env = IntervalTask(CONFIG, space, 40), make_env(CONFIG, space, 40)
    rng = np.random.default_rng(2)
    seen = set()
    for start in range(4):
        assert task.reset(seed=start)[0] == env.reset(seed=start)[0]
        for action in rng.integers(len(ACTIONS), size=40):
            ours, theirs = task.step(int(action)), env.step(int(action))
            assert ours[:4] == theirs[:4]
            seen.add(ours[0])
            if ours[2] or ours[3]:
                break
    assert len(seen) > 20  # many states were met


def test_the_success_rate_is_that_of_the_greedy_episodes() -> None:
    run = learn_to_reach(CONFIG, "f3", SPACE, 0, SMALL)
    episodes = [greedy_episode(CONFIG, SPACE, run.q, s, SMALL.max_steps) for s in SMALL.starts()]
    assert run.success_rate == np.mean([e.touched for e in episodes])
    np.testing.assert_array_equal(run.eval_lengths, [len(e.actions) for e in episodes])


def test_a_greedy_episode_follows_the_table_and_ends_at_a_touch() -> None:
    run = learn_to_reach(CONFIG, "f3", SPACE, 0, SMALL)
    start = SMALL.starts()[0]
    episode = greedy_episode(CONFIG, SPACE, run.q, start, max_steps=60)
    assert len(episode.poses) == len(episode.balls) == len(episode.actions) + 1
    assert episode.touched or len(episode.actions) == 60  # ends at a touch or the limit
    again = greedy_episode(CONFIG, SPACE, run.q, start, max_steps=60)
    assert again.actions == episode.actions
    always_a3 = np.zeros_like(run.q)
    always_a3[:, 2] = 1.0
    straight = greedy_episode(CONFIG, SPACE, always_a3, start, max_steps=5)
    assert set(straight.actions) <= {2}


def test_the_random_baseline_repeats_and_its_lengths_say_when_it_touched() -> None:
    walk = random_baseline(CONFIG, SPACE, SMALL)
    again = random_baseline(CONFIG, SPACE, SMALL)
    np.testing.assert_array_equal(walk.lengths, again.lengths)
    assert walk.success_rate == again.success_rate
    # an episode shorter than the limit can only have ended by touching the ball
    np.testing.assert_array_equal(walk.successes[walk.lengths < 60], True)
    np.testing.assert_array_equal(walk.lengths[~walk.successes], 60)
    assert mean_actions(walk.lengths) == np.mean(walk.lengths)
    assert {r.states for r in walk.records} == {()}  # it never looks, so it records no state


def test_mean_actions_by_hand() -> None:
    assert mean_actions([3, 5, 100]) == 36.0


def _random_walk(settings: ReachSettings, seed: int) -> tuple[list[bool], list[int]]:
    """The random baseline by hand: one action stream, the bare env, each start in turn."""
    rng = np.random.default_rng(seed)
    env = BallReachEnv(CONFIG, max_steps=settings.max_steps)
    touched, lengths = [], []
    for start in settings.starts():
        env.reset(seed=start)
        steps, terminated, truncated = 0, False, False
        while not (terminated or truncated) and steps < settings.max_steps:
            _, _, terminated, truncated, _ = env.step(int(rng.integers(len(ACTIONS))))
            steps += 1
        touched.append(bool(terminated))
        lengths.append(steps)
    return touched, lengths


def test_the_random_baseline_is_a_random_walk_from_the_same_starts() -> None:
    walk = random_baseline(CONFIG, SPACE, SMALL)
    touched, lengths = _random_walk(SMALL, seed=0)
    np.testing.assert_array_equal(walk.successes, touched)
    np.testing.assert_array_equal(walk.lengths, lengths)
    other_space = {"f1": [0.0, 40.0]}  # a random policy ignores the state it is shown
    np.testing.assert_array_equal(random_baseline(CONFIG, other_space, SMALL).lengths, lengths)
    touched, _ = _random_walk(SMALL, seed=3)
    assert random_baseline(CONFIG, SPACE, SMALL, seed=3).success_rate == np.mean(touched)


@pytest.fixture(scope="module")
def paper_space() -> dict[str, list[float]]:
    """The paper's state on the default world: f3's ChiMerge intervals (eq. 2) on a
    Table-4-sized sample of a short run (20,000 actions, seed 0), "no ball" first."""
    from berkeley.chimerge import chimerge
    from berkeley.experiment import run_experiment
    from berkeley.frames import table_frames
    from berkeley.reproduce import table4_sample
    from berkeley.states import state_spaces

    sample = table4_sample(table_frames(run_experiment(20_000, seed=0, use_cache=False)))
    table4 = chimerge(sample.feature("f3"), sample.classes, classes=range(1, 11))
    return state_spaces("f3", table4, CONFIG)["f3 (paper)"]


def test_q_learning_on_the_papers_state_beats_the_random_policy(paper_space) -> None:
    """The paper's headline (section 4.3), on the paper's own state: Q-learning on f3's
    intervals alone learns to reach the ball far more often, and faster, than random
    actions do, from the same 50 unseen starts.

    The intervals are ChiMerge's on the default world's Table 4 sample of a short run
    (only the frames with the ball, so "no ball in view", [0, 1), comes first): the default forward
    camera sees the ball only ahead, so f3's interval and its absence are enough to
    steer. Seeded: three learners of 200 episodes (at most 60 actions each), with the
    library's decaying exploration.
    """
    settings = ReachSettings(episodes=200, eval_starts=50, max_steps=60)
    space = paper_space
    assert space["f3"][:2] == [0.0, 1.0] and len(space["f3"]) >= 8  # no ball, then the intervals
    runs = [learn_to_reach(CONFIG, "f3 (paper)", space, seed, settings) for seed in range(3)]
    rates = [run.success_rate for run in runs]
    walk = random_baseline(CONFIG, space, settings, seed=0)
    n = settings.eval_starts
    learned_hits, random_hits = round(sum(rates) * n), round(walk.success_rate * n)
    table = [[learned_hits, 3 * n - learned_hits], [random_hits, n - random_hits]]
    assert min(rates) >= 0.9
    assert np.mean(rates) - walk.success_rate >= 0.3
    assert stats.fisher_exact(table, alternative="greater").pvalue < 1e-6
    learned_actions = np.mean([run.eval_lengths.mean() for run in runs])
    assert learned_actions <= walk.lengths.mean() / 2


def test_compare_state_spaces_runs_every_space_with_every_seed() -> None:
    spaces = {"a": SPACE, "b": {"f3": [0.0, 50.0]}}
    tiny = ReachSettings(episodes=3, eval_starts=2, max_steps=10)
    runs = compare_state_spaces(CONFIG, spaces, [0, 1], tiny, n_jobs=1)
    assert {name: [r.seed for r in rs] for name, rs in runs.items()} == {"a": [0, 1], "b": [0, 1]}
    alone = learn_to_reach(CONFIG, "b", spaces["b"], 1, tiny)
    np.testing.assert_array_equal(runs["b"][1].q, alone.q)


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: ReachSettings(episodes=0), ValueError, "episodes must be an int >= 1"),
        (lambda: ReachSettings(alpha=2), ValueError, r"alpha must be in \[0, 1\]"),
        (lambda: ReachSettings(epsilon="0.1"), TypeError, "epsilon"),
        (lambda: ReachSettings(eval_offset=-5), ValueError, "eval_offset"),
        (lambda: learn_to_reach(CONFIG, "f3", SPACE, -1, SMALL), ValueError, "seed must be"),
        (lambda: learn_to_reach(CONFIG, "f3", SPACE, 0, {}), TypeError, "settings must be"),
        (lambda: random_baseline(CONFIG, SPACE, SMALL, seed=True), TypeError, "seed must be"),
        (lambda: greedy_episode(CONFIG, SPACE, np.zeros((3, 5)), 0), ValueError, "q must be"),
        (lambda: greedy_episode(CONFIG, SPACE, np.zeros((4, 5)), -1), ValueError, "start"),
        (lambda: compare_state_spaces(CONFIG, {}, [0], SMALL), ValueError, "spaces"),
        (lambda: compare_state_spaces(CONFIG, {"a": SPACE}, [], SMALL), ValueError, "seeds"),
        (lambda: compare_state_spaces(CONFIG, {"a": SPACE}, [-1], SMALL), ValueError, "seeds"),
        (
            lambda: compare_state_spaces(CONFIG, {"a": SPACE}, [0], SMALL, n_jobs=0),
            ValueError,
            "n_jobs must be None or an int >= 1",
        ),
    ],
)
def test_bad_arguments_are_named(call, error, match) -> None:
    with pytest.raises(error, match=match):
        call()
