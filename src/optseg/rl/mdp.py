"""Tabular MDPs: from a domain's tables, or estimated from demonstrations (Sec. V-C)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..domains import Domain
from ..logs import DemoLog

GOAL_REWARD = 20.0
STEP_REWARD = -1.0
UNOBSERVED = ("no-effect", "domain")


@dataclass(frozen=True)
class TabularMDP:
    """``P[s, a, s']`` over the agent's primitives; reward depends on the next state only (+20 entering the
    goal, −1 otherwise); the goal is terminal.  ``observed[s, a]`` marks pairs seen in the data."""

    P: np.ndarray
    start: int
    goal: int
    observed: np.ndarray
    goal_reward: float = GOAL_REWARD
    step_reward: float = STEP_REWARD

    def __post_init__(self):
        rows = self.P.sum(axis=2)
        if not np.allclose(rows, 1.0):
            raise ValueError("every P[s, a, :] must sum to 1")

    @property
    def n_states(self) -> int:
        return self.P.shape[0]

    @property
    def n_actions(self) -> int:
        return self.P.shape[1]

    @property
    def reward_next(self) -> np.ndarray:
        """Reward for arriving in each state."""
        r = np.full(self.n_states, self.step_reward)
        r[self.goal] = self.goal_reward
        return r

    @property
    def successors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sparse ``P``: for pair ``k = s * A + a``, successors ``state[ptr[k]:ptr[k+1]]`` with ``prob``;
        their cumulative sums sample a successor in one pass."""
        flat = self.P.reshape(-1, self.n_states)
        nz = flat > 0
        ptr = np.concatenate([[0], np.cumsum(nz.sum(axis=1))]).astype(np.int64)
        state = np.nonzero(nz)[1].astype(np.int32)
        return ptr, state, flat[nz].astype(np.float64)

    @classmethod
    def from_domain(cls, domain: Domain) -> TabularMDP:
        """The true, deterministic world; an inapplicable action leaves the state unchanged."""
        S, A = domain.n_states, domain.n_primitives
        nxt = domain.next_state[:, :A]
        target = np.where(nxt >= 0, nxt, np.arange(S)[:, None])
        P = np.zeros((S, A, S))
        P[np.arange(S)[:, None], np.arange(A)[None, :], target] = 1.0
        return cls(P, domain.start, domain.goal, nxt >= 0)

    @classmethod
    def from_log(cls, log: DemoLog, unobserved: str = "no-effect") -> TabularMDP:
        """Maximum-likelihood ``P`` from counts of (state_before, action, state_after) over the log.

        An (s, a) never seen gets ``unobserved``: ``"no-effect"`` (stays in s — the agent learns nothing it
        was not shown) or ``"domain"`` (the domain's true effect, or no effect where not applicable).
        NonMotion rows are not agent actions and are left out.
        """
        if unobserved not in UNOBSERVED:
            raise ValueError(f"unobserved must be one of {UNOBSERVED}")
        if not log.has_states:
            raise ValueError("estimating P needs state_before and state_after on every row")
        domain = log.domain
        S, A = domain.n_states, domain.n_primitives
        keep = log.action < A
        counts = np.zeros((S, A, S))
        np.add.at(counts, (log.state_before[keep], log.action[keep], log.state_after[keep]), 1.0)
        totals = counts.sum(axis=2)
        seen = totals > 0
        fallback = cls.from_domain(domain).P if unobserved == "domain" else np.broadcast_to(
            np.eye(S)[:, None, :], (S, A, S))
        P = np.where(seen[:, :, None], counts / np.maximum(totals, 1.0)[:, :, None], fallback)
        return cls(P, domain.start, domain.goal, seen)
