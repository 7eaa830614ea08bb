"""Any :class:`Domain` as a Gymnasium environment: the agent's view of the world, for users who bring
their own learners.  An action that is not applicable does nothing and costs the step reward."""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .base import Domain

GOAL_REWARD = 20.0
STEP_REWARD = -1.0


def domain_by_name(name: str) -> Domain:
    from .tabletop import TABLETOP

    known = {"tabletop": TABLETOP}
    if name not in known:
        raise KeyError(f"unknown domain {name!r}; known: {', '.join(known)}")
    return known[name]


class DomainEnv(gym.Env):
    """Discrete(n_states) observations, Discrete(n_primitives) actions; +20 on reaching the goal, −1
    otherwise; terminates at the goal (the step cap comes from Gymnasium's ``TimeLimit``)."""

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, domain: Domain | str = "tabletop", random_start: bool = False, render_mode=None):
        self.domain = domain_by_name(domain) if isinstance(domain, str) else domain
        self.random_start = random_start
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(self.domain.n_states)
        self.action_space = spaces.Discrete(self.domain.n_primitives)
        self._state = self.domain.start

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        start = (options or {}).get("start")
        if start is not None:
            self._state = self.domain.state_code(start)
        elif self.random_start:
            candidates = np.setdiff1d(np.arange(self.domain.n_states), [self.domain.goal])
            self._state = int(self.np_random.choice(candidates))
        else:
            self._state = self.domain.start
        return self._state, {"state_name": self.domain.state_names[self._state]}

    def step(self, action):
        action = int(action)
        if not self.action_space.contains(action):
            raise ValueError(f"action {action} outside {self.action_space}")
        nxt = int(self.domain.next_state[self._state, action])
        applicable = nxt >= 0
        if applicable:
            self._state = nxt
        terminated = self._state == self.domain.goal
        reward = GOAL_REWARD if terminated else STEP_REWARD
        info = {"state_name": self.domain.state_names[self._state], "applicable": applicable}
        return self._state, reward, terminated, False, info

    def render(self):
        if self.render_mode == "ansi":
            return self.domain.state_names[self._state]
        return None
