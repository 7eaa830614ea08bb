"""Counts of which symbol follows which, within sequences, and the probabilities made from them.

Sequences are integer codes ``0 … n_symbols-1``.  A pair is never counted across the edge between two
sequences: the last action of one participant does not "lead to" the first action of the next.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def flatten(sequences) -> tuple[np.ndarray, np.ndarray]:
    """Concatenate sequences into one code array plus offsets (sequence ``k`` is ``codes[off[k]:off[k+1]]``)."""
    sequences = [np.asarray(seq, dtype=np.int64) for seq in sequences]
    lengths = np.array([len(seq) for seq in sequences], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    codes = np.concatenate(sequences) if sequences else np.zeros(0, dtype=np.int64)
    return codes, offsets


def count_transitions(sequences, n_symbols: int) -> np.ndarray:
    """``counts[i, j]`` = number of times ``j`` directly follows ``i`` inside a sequence."""
    codes, offsets = flatten(sequences)
    if len(codes) and (codes.min() < 0 or codes.max() >= n_symbols):
        raise ValueError(f"symbol codes must lie in 0..{n_symbols - 1}")
    within = np.ones(max(len(codes) - 1, 0), dtype=bool)
    edges = offsets[1:-1] - 1            # pair (last of k, first of k+1) starts here
    within[edges[(edges >= 0) & (edges < len(within))]] = False
    pair = codes[:-1][within] * n_symbols + codes[1:][within]
    return np.bincount(pair, minlength=n_symbols * n_symbols).reshape(n_symbols, n_symbols)


@dataclass(frozen=True)
class TransitionModel:
    """Transition counts and the forward transitional probabilities ``T[i, j] = P(j follows i)``.

    A symbol with no outgoing count has an all-zero row: nothing is known to bind it to what follows.
    """

    counts: np.ndarray

    @classmethod
    def fit(cls, sequences, n_symbols: int) -> TransitionModel:
        return cls(count_transitions(sequences, n_symbols))

    @property
    def n_symbols(self) -> int:
        return self.counts.shape[0]

    @property
    def observed(self) -> np.ndarray:
        """Symbols with at least one outgoing transition."""
        return self.counts.sum(axis=1) > 0

    @property
    def forward(self) -> np.ndarray:
        totals = self.counts.sum(axis=1, keepdims=True)
        return np.divide(self.counts, totals, out=np.zeros(self.counts.shape), where=totals > 0)

    def __add__(self, other: TransitionModel) -> TransitionModel:
        return TransitionModel(self.counts + other.counts)
