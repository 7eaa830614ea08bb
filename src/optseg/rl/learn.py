"""One learning run — an MDP, a choice set, γ and parameters → curves — as a plain function of a seed."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels
from .choices import ChoiceSet, build_choices
from .mdp import TabularMDP


@dataclass(frozen=True)
class LearningParams:
    """Q-learning set-up.  Defaults and why:

    - ``alpha = 0.1``: the model is almost deterministic, so a small constant step converges without
      averaging away the rare noisy transitions too slowly;
    - ``epsilon = 0.1``: the usual exploration rate; the greedy evaluation is separate and noise-free;
    - ``q_init = 0.0``: with −1 per step every untried choice looks better than a tried one, which is
      systematic exploration for free (optimism without a tuned constant);
    - ``episodes = 500`` as the paper's x-axis; ``cap = 100`` primitive steps per training episode (the
      farthest state is 9 steps from the goal); ``eval_cap = 50`` for the greedy return.
    """

    alpha: float = 0.1
    epsilon: float = 0.1
    q_init: float = 0.0
    episodes: int = 500
    cap: int = 100
    eval_cap: int = 50

    def __post_init__(self):
        if not 0 < self.alpha <= 1 or not 0 <= self.epsilon <= 1:
            raise ValueError("need 0 < alpha <= 1 and 0 <= epsilon <= 1")
        if self.episodes < 1 or self.cap < 1 or self.eval_cap < 1:
            raise ValueError("episodes, cap and eval_cap must be positive")


@dataclass(frozen=True)
class LearningRun:
    Q: np.ndarray
    returns: np.ndarray      # greedy expected return after each episode
    steps: np.ndarray        # primitive environment steps of each episode
    visits: np.ndarray       # (episodes, states) visit counts, when asked for


def model_arrays(mdp: TabularMDP):
    """Sparse successors plus their cumulative probabilities within each (s, a), summed in the same order
    as a per-pair ``np.cumsum`` — one vector step per successor position instead of a loop over pairs."""
    ptr, succ, prob = mdp.successors
    cum = prob.copy()
    starts, lengths = ptr[:-1], np.diff(ptr)
    for k in range(1, int(lengths.max(initial=1))):
        at = starts[lengths > k] + k
        cum[at] = cum[at - 1] + prob[at]
    return ptr, succ, prob, cum


def run_learning(mdp: TabularMDP, choices: ChoiceSet | None, gamma: float, seed: int,
                 params: LearningParams = LearningParams(), start_pool=None, evaluate_from: int | None = None,
                 goal: int | None = None, count_visits: bool = False) -> LearningRun:
    """Q-learning (``choices`` of primitives only) or SMDP Q-learning (primitives plus options).

    Episodes start uniformly in ``start_pool`` (default: every non-goal state); after each, the greedy
    policy's expected return from ``evaluate_from`` (default: the MDP's start; ``-1`` to skip).
    """
    if not 0 <= gamma <= 1:
        raise ValueError("gamma must lie in [0, 1]")
    goal = mdp.goal if goal is None else goal
    choices = choices or build_choices([], mdp.n_states, mdp.n_actions)
    if start_pool is None:
        start_pool = np.setdiff1d(np.arange(mdp.n_states), [goal])
    start_pool = np.asarray(start_pool, dtype=np.int64)
    reward = np.full(mdp.n_states, mdp.step_reward)
    reward[goal] = mdp.goal_reward
    ptr, succ, prob, cum = model_arrays(mdp)
    c = choices
    evaluate_from = mdp.start if evaluate_from is None else evaluate_from
    Q, returns, steps, visits = kernels.smdp_q_learning(
        ptr, succ, cum, reward, goal, c.n_actions, c.available, c.kind, c.sequence, c.length, c.policy, c.members,
        c.subgoal, float(gamma), params.alpha, params.epsilon, params.q_init, params.episodes, params.cap,
        start_pool, evaluate_from, params.eval_cap, prob, np.int64(seed), count_visits)
    return LearningRun(Q, returns, steps, visits)
