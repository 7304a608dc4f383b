"""Tests of berkeley.qlearning: eq. (3), epsilon-greedy, the interval wrapper, train/evaluate.

Independent facts used: hand-computed updates; Q* of a small deterministic chain by value
iteration; binomial and chi-square tests of exploration frequencies (fixed seeds, so
each test is deterministic); the definition of an interval (bound_k <= v < bound_k+1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats
from stand_in_envs import ChainEnv, FeatureEnv

from berkeley.qlearning import (
    LearningCurve,
    QLearner,
    evaluate,
    q_update,
    random_policy,
    train,
)

P_MIN = 1e-3  # significance of the frequency tests (their seeds are fixed)


def chain_q_star(n: int, gamma: float) -> np.ndarray:
    """Q* of ChainEnv(n) by value iteration (the goal row stays 0: it is never left)."""
    Q = np.zeros((n, 2))
    for _ in range(10 * n):
        new = np.zeros_like(Q)
        for s in range(n - 1):
            for a, s2 in ((0, max(s - 1, 0)), (1, s + 1)):
                goal = s2 == n - 1
                new[s, a] = float(goal) + (0.0 if goal else gamma * Q[s2].max())
        Q = new
    return Q


# --- eq. (3): the update --------------------------------------------------------------


def test_q_update_hand_computation():
    Q = np.array([[0.0, 1.0], [2.0, 4.0]])
    # 0 + 0.5 * (1 + 0.5 * max(2, 4) - 0) = 1.5
    assert q_update(Q, 0, 0, 1.0, 1, alpha=0.5, gamma=0.5, done=False) == pytest.approx(1.5)
    # 1 + 0.1 * (-1 + 0.9 * max(1.5, 1) - 1) = 1 + 0.1 * (-0.65) = 0.935
    assert q_update(Q, 0, 1, -1.0, 0, alpha=0.1, gamma=0.9, done=False) == pytest.approx(0.935)
    np.testing.assert_allclose(Q, [[1.5, 0.935], [2.0, 4.0]])


def test_q_update_terminal_does_not_bootstrap():
    Q = np.array([[2.0, 0.0], [10.0, 10.0]])
    # 2 + 0.5 * (1 - 2) = 1.5; Q[1] (large) must not enter
    assert q_update(Q, 0, 0, 1.0, 1, alpha=0.5, gamma=0.9, done=True) == pytest.approx(1.5)


def test_q_update_alpha_one_gives_the_target():
    Q = np.array([[7.0, 0.0], [3.0, -1.0]])
    assert q_update(Q, 0, 0, 2.0, 1, alpha=1.0, gamma=0.5, done=False) == pytest.approx(3.5)
    assert q_update(Q, 0, 1, 2.0, 1, alpha=1.0, gamma=0.5, done=True) == pytest.approx(2.0)


def test_q_update_gamma_zero_and_alpha_zero():
    Q = np.array([[1.0, 0.0], [100.0, 100.0]])
    # gamma = 0: only the reward counts. 1 + 0.25 * (3 - 1) = 1.5
    assert q_update(Q, 0, 0, 3.0, 1, alpha=0.25, gamma=0.0, done=False) == pytest.approx(1.5)
    # alpha = 0: nothing moves
    assert q_update(Q, 0, 0, 3.0, 1, alpha=0.0, gamma=0.9, done=False) == pytest.approx(1.5)


def test_q_update_is_in_place_and_touches_one_entry():
    Q = np.arange(6, dtype=float).reshape(3, 2)
    before = Q.copy()
    same = Q
    new = q_update(Q, 2, 1, 1.0, 0, alpha=0.5, gamma=0.9, done=False)
    assert same is Q and Q[2, 1] == new
    changed = Q != before
    assert changed.sum() == 1 and changed[2, 1]


def test_learner_update_matches_q_update():
    learner = QLearner(3, 2, alpha=0.3, gamma=0.8, q_init=0.5)
    reference = np.full((3, 2), 0.5)
    for s, a, r, s2, done in [(0, 1, 1.0, 2, False), (2, 0, -1.0, 1, False), (1, 1, 2.0, 0, True)]:
        expected = q_update(reference, s, a, r, s2, alpha=0.3, gamma=0.8, done=done)
        assert learner.update(s, a, r, s2, done) == expected
    np.testing.assert_array_equal(learner.q, reference)


# --- epsilon-greedy -------------------------------------------------------------------


def test_epsilon_zero_is_always_greedy():
    learner = QLearner(2, 5, epsilon=0.0, seed=1)
    learner.q[1] = [0.0, 0.2, 0.9, 0.1, 0.3]
    assert {learner.act(1) for _ in range(500)} == {2}
    assert learner.greedy(1) == 2


def test_epsilon_zero_breaks_ties_at_random_among_the_best():
    learner = QLearner(1, 4, epsilon=0.0, seed=2)
    learner.q[0] = [1.0, 3.0, 3.0, 0.0]
    actions = np.array([learner.act(0) for _ in range(2000)])
    assert set(actions) == {1, 2}
    assert stats.binomtest(int((actions == 1).sum()), actions.size, 0.5).pvalue > P_MIN
    assert learner.greedy(0) == 1  # greedy(): lowest index
    assert learner.policy()[0] == 1


def test_epsilon_one_is_uniform():
    learner = QLearner(1, 5, epsilon=1.0, seed=3)
    learner.q[0] = [0.0, 0.0, 5.0, 0.0, 0.0]
    counts = np.bincount([learner.act(0) for _ in range(5000)], minlength=5)
    assert stats.chisquare(counts).pvalue > P_MIN


def test_epsilon_mixes_greedy_and_uniform():
    learner = QLearner(1, 5, epsilon=0.2, seed=4)
    learner.q[0] = [0.0, 0.0, 0.0, 1.0, 0.0]
    actions = np.array([learner.act(0) for _ in range(5000)])
    # P(greedy) = 1 - eps + eps / 5 = 0.84
    assert stats.binomtest(int((actions == 3).sum()), actions.size, 0.84).pvalue > P_MIN
    # the others share eps * 4 / 5 evenly
    assert stats.chisquare(np.bincount(actions, minlength=5)[[0, 1, 2, 4]]).pvalue > P_MIN


def test_act_is_reproducible_from_the_seed():
    a, b, c = (QLearner(1, 5, epsilon=0.5, seed=s) for s in (7, 7, 8))
    draws = [[learner.act(0) for _ in range(50)] for learner in (a, b, c)]
    assert draws[0] == draws[1] != draws[2]


def test_act_draws_as_written_out_by_hand():
    """act's documented rule, by hand on a copy of its generator: one uniform draw for
    explore-or-not, then a uniform action, or a uniform pick among the tied best."""
    learner = QLearner(6, 4, epsilon=0.3, seed=11)
    learner.q[:] = np.random.default_rng(0).integers(0, 3, size=(6, 4))  # many ties
    rng = np.random.default_rng(11)
    for s in np.random.default_rng(1).integers(0, 6, size=400):
        if rng.random() < 0.3:
            expected = int(rng.integers(4))
        else:
            best = np.flatnonzero(learner.q[s] == learner.q[s].max())
            expected = int(best[0] if best.size == 1 else rng.choice(best))
        assert learner.act(s) == expected


def test_policy_is_argmax_per_state():
    learner = QLearner(3, 3)
    learner.q[:] = [[0, 1, 0], [2, 2, 1], [0, 0, 5]]
    np.testing.assert_array_equal(learner.policy(), [1, 0, 2])


# --- learning: convergence, truncation, determinism -----------------------------------


def test_q_learning_converges_to_q_star_of_a_chain():
    n, gamma = 5, 0.9
    learner = QLearner(n, 2, alpha=0.5, gamma=gamma, epsilon=0.5, seed=0)
    train(ChainEnv(n), learner, episodes=400, seed=1, max_steps=50)
    q_star = chain_q_star(n, gamma)
    # the hand value: Q*(s, right) = gamma ** (n - 2 - s)
    np.testing.assert_allclose(q_star[: n - 1, 1], gamma ** np.arange(n - 2, -1, -1))
    np.testing.assert_allclose(learner.q, q_star, atol=1e-3)
    np.testing.assert_array_equal(learner.policy()[: n - 1], 1)


def test_truncation_by_max_steps_bootstraps():
    learner = QLearner(5, 2, alpha=0.5, gamma=0.9, epsilon=0.0, q_init=1.0, seed=0)
    curve = train(ChainEnv(5, start=0), learner, episodes=1, seed=0, max_steps=1)
    # one step from state 0, reward 0, truncated: 1 + 0.5 * (0 + 0.9 * 1 - 1) = 0.95
    assert curve.lengths.tolist() == [1] and curve.successes.tolist() == [False]
    assert sorted(learner.q[0]) == pytest.approx([0.95, 1.0])
    assert (learner.q[1:] == 1.0).all()


def test_truncation_by_the_env_bootstraps():
    learner = QLearner(5, 2, alpha=0.5, gamma=0.9, epsilon=0.0, q_init=1.0, seed=0)
    curve = train(ChainEnv(5, start=0, truncate_after=1), learner, episodes=1, seed=0)
    assert curve.lengths.tolist() == [1] and curve.successes.tolist() == [False]
    assert sorted(learner.q[0]) == pytest.approx([0.95, 1.0])


def test_termination_in_train_does_not_bootstrap():
    learner = QLearner(2, 2, alpha=0.5, gamma=0.9, epsilon=0.0, q_init=0.5, seed=0)
    learner.q[0] = [0.0, 0.5]  # greedy: right, onto the goal
    curve = train(ChainEnv(2, start=0), learner, episodes=1, seed=0)
    # 0.5 + 0.5 * (1 - 0.5) = 0.75 (bootstrapping would give 0.975)
    assert learner.q[0, 1] == pytest.approx(0.75)
    assert curve.successes.tolist() == [True] and curve.returns.tolist() == [1.0]


def test_train_is_deterministic_given_seeds():
    def run(learner_seed: int) -> tuple[QLearner, LearningCurve]:
        learner = QLearner(6, 2, alpha=0.2, epsilon=0.3, seed=learner_seed)
        return learner, train(ChainEnv(6), learner, episodes=60, seed=5, max_steps=30)

    (l1, c1), (l2, c2), (l3, _) = run(11), run(11), run(12)
    np.testing.assert_array_equal(l1.q, l2.q)
    for name in ("returns", "lengths", "successes", "seeds"):
        np.testing.assert_array_equal(getattr(c1, name), getattr(c2, name))
    assert not np.array_equal(l1.q, l3.q)  # the learner's seed does matter


def test_episode_seeds_do_not_depend_on_the_number_of_episodes():
    short = train(ChainEnv(), QLearner(5, 2, seed=0), episodes=5, seed=9, max_steps=5)
    long = train(ChainEnv(), QLearner(5, 2, seed=0), episodes=10, seed=9, max_steps=5)
    np.testing.assert_array_equal(short.seeds, long.seeds[:5])
    np.testing.assert_array_equal(short.lengths, long.lengths[:5])
    assert len(np.unique(long.seeds)) == 10


def test_learning_curve_fields_and_moving_average():
    learner = QLearner(5, 2, alpha=0.5, epsilon=0.5, seed=0)
    curve = train(ChainEnv(5), learner, episodes=30, seed=2, max_steps=8)
    assert len(curve) == 30 and curve.lengths.dtype.kind == "i"
    assert ((curve.lengths >= 1) & (curve.lengths <= 8)).all()
    np.testing.assert_array_equal(curve.returns, curve.successes.astype(float))
    hand = LearningCurve(
        np.array([1.0, 0.0, 1.0, 1.0]),
        np.array([3, 1, 2, 6]),
        np.array([True, False, True, True]),
        np.zeros(4, int),
    )
    np.testing.assert_allclose(hand.moving_average(2), [1.0, 0.5, 0.5, 1.0])
    np.testing.assert_allclose(hand.moving_average(3, of="lengths"), [3, 2, 2, 3])
    np.testing.assert_allclose(hand.moving_average(1, of="successes"), [1, 0, 1, 1])


def test_train_progress_bar_runs(capsys):
    curve = train(
        ChainEnv(), QLearner(5, 2, seed=0), episodes=3, seed=0, max_steps=5, progress=True
    )
    assert len(curve) == 3
    assert "Q-learning" in capsys.readouterr().err


# --- evaluate and the random baseline -------------------------------------------------


def test_evaluate_optimal_and_hopeless_policies():
    env = ChainEnv(6)
    right = evaluate(env, np.ones(6, dtype=int), starts=[0, 1, 2, 3], max_steps=20)
    assert right.success_rate == 1.0 and right.successes.all()
    for record in right.records:
        # from state s it takes n - 1 - s steps right, all actions right
        assert record.length == 5 - record.states[0] == len(record.actions)
        assert set(record.actions) == {1} and record.return_ == 1.0
        assert len(record.states) == record.length + 1
    left = evaluate(env, lambda s: 0, starts=3, max_steps=7)
    assert left.success_rate == 0.0
    assert [r.start for r in left.records] == [0, 1, 2]
    np.testing.assert_array_equal(left.lengths, 7)


def test_evaluate_same_starts_same_positions():
    env = ChainEnv(6)
    first = evaluate(env, lambda s: 1, starts=[4, 8, 15], max_steps=10)
    again = evaluate(env, lambda s: 0, starts=[4, 8, 15], max_steps=1)
    assert [r.states[0] for r in first.records] == [r.states[0] for r in again.records]


def test_env_truncation_counts_as_failure():
    result = evaluate(ChainEnv(6, start=0, truncate_after=2), lambda s: 1, starts=2, max_steps=50)
    assert result.success_rate == 0.0
    np.testing.assert_array_equal(result.lengths, 2)


def test_random_policy_is_seeded_and_uniform():
    p1, p2 = random_policy(5, 3), random_policy(5, 3)
    seq1 = [p1(0) for _ in range(3000)]
    assert seq1 == [p2(0) for _ in range(3000)]
    assert stats.chisquare(np.bincount(seq1, minlength=5)).pvalue > P_MIN
    env = ChainEnv(6)
    e1 = evaluate(env, random_policy(2, 1), starts=10, max_steps=30)
    e2 = evaluate(env, random_policy(2, 1), starts=10, max_steps=30)
    assert e1 == e2


# --- bad input ------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["alpha", "gamma", "epsilon"])
@pytest.mark.parametrize("value", [-0.1, 1.5, math.nan, math.inf])
def test_rates_outside_unit_interval(name, value):
    with pytest.raises(ValueError, match=name):
        QLearner(3, 2, **{name: value})
    learner = QLearner(3, 2)
    with pytest.raises(ValueError, match=name):
        setattr(learner, name, value)
    if name != "epsilon":
        rates = {"alpha": 0.1, "gamma": 0.9, name: value}
        with pytest.raises(ValueError, match=name):
            q_update(np.zeros((2, 2)), 0, 0, 1.0, 1, done=False, **rates)


@pytest.mark.parametrize("name", ["alpha", "gamma", "epsilon"])
def test_rates_must_be_numbers(name):
    with pytest.raises(TypeError, match=name):
        QLearner(3, 2, **{name: "0.5"})


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"n_states": 0, "n_actions": 2}, "n_states"),
        ({"n_states": 3, "n_actions": 0}, "n_actions"),
        ({"n_states": 3, "n_actions": -1}, "n_actions"),
    ],
)
def test_table_sizes(kwargs, name):
    with pytest.raises(ValueError, match=name):
        QLearner(**kwargs)


def test_states_and_actions_out_of_range():
    learner = QLearner(3, 2)
    for call, name in [
        (lambda: learner.act(3), "s"),
        (lambda: learner.greedy(-1), "s"),
        (lambda: learner.update(0, 2, 0.0, 1, False), "a"),
        (lambda: learner.update(0, 0, 0.0, 3, False), "s_next"),
        (lambda: q_update(np.zeros((3, 2)), 5, 0, 0.0, 0, 0.1, 0.9, False), "s"),
        (lambda: q_update(np.zeros((3, 2)), 0, 0, 0.0, -1, 0.1, 0.9, False), "s_next"),
    ]:
        with pytest.raises(ValueError, match=rf"^{name} must"):
            call()
    with pytest.raises(TypeError, match="s must"):
        learner.act(1.0)


def test_q_update_rejects_bad_tables_and_rewards():
    with pytest.raises(TypeError, match="floating"):
        q_update(np.zeros((2, 2), dtype=int), 0, 0, 1.0, 1, 0.5, 0.9, False)
    with pytest.raises(TypeError, match="Q must"):
        q_update([[0.0, 0.0]], 0, 0, 1.0, 0, 0.5, 0.9, False)
    with pytest.raises(ValueError, match="r must"):
        q_update(np.zeros((2, 2)), 0, 0, math.nan, 1, 0.5, 0.9, False)
    with pytest.raises(TypeError, match="done"):
        q_update(np.zeros((2, 2)), 0, 0, 1.0, 1, 0.5, 0.9, "no")


def test_train_and_evaluate_bad_input():
    env = ChainEnv(5)
    with pytest.raises(ValueError, match="learner's table"):
        train(env, QLearner(4, 2), episodes=1, seed=0)
    with pytest.raises(ValueError, match="episodes"):
        train(env, QLearner(5, 2), episodes=0, seed=0)
    with pytest.raises(ValueError, match="seed"):
        train(env, QLearner(5, 2), episodes=1, seed=-1)
    with pytest.raises(TypeError, match="observation_space"):
        train(FeatureEnv(), QLearner(5, 5), episodes=1, seed=0)
    with pytest.raises(ValueError, match="policy must"):
        evaluate(env, np.ones(4, dtype=int), starts=1)
    with pytest.raises(ValueError, match="policy returned"):
        evaluate(env, lambda s: 2, starts=1)
    with pytest.raises(ValueError, match="starts"):
        evaluate(env, lambda s: 1, starts=[])
    with pytest.raises(TypeError, match="starts must be an int >= 1, got True"):
        evaluate(env, lambda s: 1, starts=True)  # not the seeds 0 .. 0, nor "not iterable"
    with pytest.raises(ValueError, match="max_steps"):
        evaluate(env, lambda s: 1, starts=1, max_steps=0)
