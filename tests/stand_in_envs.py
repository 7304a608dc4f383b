"""Small stand-in environments for the Q-learning and state tests (no simulator).

``ChainEnv`` has a Q* that value iteration gives by hand; ``FeatureEnv`` looks like
``BallReachEnv`` to a wrapper (nine features, five actions) but ends by a fixed chance.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces


class ChainEnv(gymnasium.Env):
    """States 0..n-1 in a row; action 0 steps left (0 stays put), 1 steps right.

    Stepping onto the last state gives reward 1 and terminates. Starts are drawn from
    ``np_random`` over the non-goal states unless ``start`` fixes one; the env truncates
    after ``truncate_after`` steps if given.
    """

    def __init__(self, n: int = 5, start: int | None = None, truncate_after: int | None = None):
        self.n, self.start, self.truncate_after = n, start, truncate_after
        self.observation_space = spaces.Discrete(n)
        self.action_space = spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = self.start if self.start is not None else int(self.np_random.integers(self.n - 1))
        self.t = 0
        return self.s, {}

    def step(self, action):
        self.s = min(self.s + 1, self.n - 1) if action == 1 else max(self.s - 1, 0)
        self.t += 1
        terminated = self.s == self.n - 1
        truncated = self.truncate_after is not None and self.t >= self.truncate_after
        return self.s, float(terminated), terminated, truncated, {}


class FeatureEnv(gymnasium.Env):
    """Stand-in for BallReachEnv: 9 random features in [0, 10), 5 actions.

    "Touching the ball" is f3 >= 9 (reward 1, terminated); truncated after 20 steps.
    """

    def __init__(self):
        self.observation_space = spaces.Box(0.0, 10.0, shape=(9,), dtype=np.float64)
        self.action_space = spaces.Discrete(5)

    def _obs(self):
        return self.np_random.uniform(0.0, 10.0, size=9)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self._obs(), {}

    def step(self, action):
        self.t += 1
        obs = self._obs()
        terminated = bool(obs[2] >= 9.0)
        return obs, float(terminated), terminated, self.t >= 20, {}
