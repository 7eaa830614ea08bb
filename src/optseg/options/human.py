"""Options from human-like segmentation (Sec. IV-C): segment the demonstrations with the aggregate model;
each segment of two or more primitives, seen often enough, becomes a :class:`SequenceOption`."""
from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np

from ..domains.tabletop import HIGH_LEVEL
from ..logs import DemoLog
from ..segmentation import TransitionModel, paper_boundaries, paper_threshold
from .option import SequenceOption

DEFAULT_MIN_SUPPORT = 2


def high_level_label(action_ids) -> str:
    """Which of Table III's high-level actions (or Destroy) a primitive-number sequence is, else ``other``.

    >>> high_level_label([1, 2]), high_level_label((11, 8)), high_level_label([2, 1])
    ('Stack', 'Exchange', 'other')
    """
    action_ids = tuple(int(a) for a in action_ids)
    for name, variants in HIGH_LEVEL.items():
        if any(action_ids == ids for ids, _ in variants):
            return name
    return "other"


def demonstrated_segments(log: DemoLog, model: TransitionModel | None = None) -> list[tuple[int, int]]:
    """Row ranges ``[start, stop)`` of the segments the paper's rule finds, cut also around NonMotion rows:
    a non-primitive can never be part of an option an agent executes."""
    if not log.has_states:
        raise ValueError("options need state_before and state_after on every row")
    model = model or TransitionModel.fit(log.sequences(), log.domain.n_actions)
    threshold = paper_threshold(model)
    primitive = log.action < log.domain.n_primitives
    ranges = []
    cuts = log.offsets
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        actions = log.action[lo:hi]
        split = np.zeros(hi - lo + 1, dtype=bool)
        split[[0, -1]] = True
        split[1:-1] = paper_boundaries(model, actions, threshold)
        split[:-1] |= ~primitive[lo:hi]
        split[1:] |= ~primitive[lo:hi]
        edges = np.flatnonzero(split)
        ranges += [(lo + a, lo + b) for a, b in zip(edges[:-1], edges[1:]) if primitive[lo + a]]
    return ranges


def extract_options(log: DemoLog, model: TransitionModel | None = None,
                    min_support: int = DEFAULT_MIN_SUPPORT) -> list[SequenceOption]:
    """Deduplicate segments on (initial state, primitive sequence); keep those seen ``min_support`` times.

    Vision noise can end the same (state, sequence) in different states; the option terminates in the most
    frequent one (ties: the lowest state index).  Sorted by label, then support (descending), then state.
    """
    if min_support < 1:
        raise ValueError("min_support must be at least 1")
    ends: dict[tuple, Counter] = defaultdict(Counter)
    for start, stop in demonstrated_segments(log, model):
        if stop - start < 2:
            continue
        key = (int(log.state_before[start]), tuple(int(a) for a in log.action[start:stop]))
        ends[key][int(log.state_after[stop - 1])] += 1
    ids = log.domain.action_ids
    options = []
    for (state, actions), counter in ends.items():
        support = sum(counter.values())
        if support >= min_support:
            end = min(counter, key=lambda s: (-counter[s], s))
            options.append(SequenceOption(state, actions, end, high_level_label(ids[a] for a in actions), support))
    order = {name: k for k, name in enumerate([*HIGH_LEVEL, "other"])}
    return sorted(options, key=lambda o: (order[o.label], -o.support, o.initial_state, o.actions))


def count_by_label(options) -> dict[str, int]:
    counts = {name: 0 for name in [*HIGH_LEVEL, "other"]}
    for o in options:
        counts[o.label] = counts.get(o.label, 0) + 1
    return counts
