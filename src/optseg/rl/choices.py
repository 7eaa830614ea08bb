"""What an agent may choose in each state — its primitives plus its options — as compact arrays that the
compiled kernels read without a Python object per step."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..options.option import PolicyOption, SequenceOption

OPEN_LOOP, CLOSED_LOOP = 0, 1


@dataclass(frozen=True)
class ChoiceSet:
    """Choice ``c < n_actions`` is primitive ``c``; choice ``n_actions + o`` is option ``o``.

    ``available[s, c]``: may ``c`` start in ``s``.  For option ``o``: ``kind[o]`` (open or closed loop);
    open loop plays ``sequence[o, :length[o]]``; closed loop plays ``policy[o, s]`` until ``subgoal[o]`` or a
    state outside ``members[o]``.
    """

    n_actions: int
    available: np.ndarray
    kind: np.ndarray
    sequence: np.ndarray
    length: np.ndarray
    policy: np.ndarray
    members: np.ndarray
    subgoal: np.ndarray

    @property
    def n_options(self) -> int:
        return len(self.kind)

    @property
    def n_choices(self) -> int:
        return self.n_actions + self.n_options


def build_choices(options, n_states: int, n_actions: int) -> ChoiceSet:
    """Arrays for ``options`` (any mix of :class:`SequenceOption` and :class:`PolicyOption`)."""
    options = list(options)
    n = len(options)
    longest = max([len(o.actions) for o in options if isinstance(o, SequenceOption)], default=1)
    available = np.zeros((n_states, n_actions + n), dtype=np.bool_)
    available[:, :n_actions] = True
    kind = np.zeros(n, dtype=np.int32)
    sequence = np.zeros((n, longest), dtype=np.int32)
    length = np.zeros(n, dtype=np.int32)
    policy = np.zeros((n, n_states), dtype=np.int32)
    members = np.zeros((n, n_states), dtype=np.bool_)
    subgoal = np.full(n, -1, dtype=np.int32)
    for o, option in enumerate(options):
        if isinstance(option, SequenceOption):
            if max(option.actions) >= n_actions:
                raise ValueError(f"option {o} uses an action the agent does not have")
            kind[o] = OPEN_LOOP
            sequence[o, :len(option.actions)] = option.actions
            length[o] = len(option.actions)
            available[option.initial_state, n_actions + o] = True
        elif isinstance(option, PolicyOption):
            kind[o] = CLOSED_LOOP
            policy[o] = option.policy_map
            members[o] = option.initiation_set
            subgoal[o] = option.subgoal
            available[:, n_actions + o] = option.initiation_set
            available[option.subgoal, n_actions + o] = False
        else:
            raise TypeError(f"not an option: {option!r}")
    return ChoiceSet(n_actions, available, kind, sequence, length, policy, members, subgoal)
