"""Behaviour learning on constructed states (section 4.3), at small sizes."""

from __future__ import annotations

import numpy as np

from berkeley.config import WorldConfig
from berkeley.reaching import (
    ReachSettings,
    greedy_episode,
    learn_to_reach,
    mean_actions,
    random_baseline,
)

CONFIG = WorldConfig()
SPACE = {"f3": [0.0, 1.0, 100.0, 300.0]}
SMALL = ReachSettings(episodes=30, eval_starts=10, max_steps=60)


def test_learning_is_deterministic_given_its_seed() -> None:
    a = learn_to_reach(CONFIG, "f3", SPACE, 0, SMALL)
    b = learn_to_reach(CONFIG, "f3", SPACE, 0, SMALL)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.success_rate == b.success_rate
    assert 0.0 <= a.success_rate <= 1.0
    assert a.q.shape == (len(SPACE["f3"]), 5)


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


def test_mean_actions_by_hand() -> None:
    assert mean_actions([3, 5, 100]) == 36.0
