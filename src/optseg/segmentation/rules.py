"""Boundary rules: where does one high-level action end and the next begin?"""
from __future__ import annotations

import numpy as np

from .transitions import TransitionModel


def paper_threshold(model: TransitionModel) -> float:
    """Shim & Thomaz's threshold: the mean, over symbols with outgoing counts, of their most likely
    successor's probability (``mean_i max_j T_ij``).  Symbols never seen before another are left out of
    the mean: they have no "most frequent transition"."""
    observed = model.observed
    if not observed.any():
        raise ValueError("the model has no transitions: fit it on sequences of at least two symbols")
    return float(model.forward[observed].max(axis=1).mean())


def paper_boundaries(model: TransitionModel, sequence, threshold: float | None = None) -> np.ndarray:
    """``out[k]`` is True where a boundary falls between ``sequence[k]`` and ``sequence[k+1]``:
    ``T_ij < threshold`` (strictly; a transition exactly at the threshold binds)."""
    sequence = np.asarray(sequence, dtype=np.int64)
    threshold = paper_threshold(model) if threshold is None else threshold
    return model.forward[sequence[:-1], sequence[1:]] < threshold


def cut(sequence, boundaries) -> list[np.ndarray]:
    """Split ``sequence`` at the boundary flags (``len(boundaries) == len(sequence) - 1``)."""
    sequence = np.asarray(sequence)
    boundaries = np.asarray(boundaries, dtype=bool)
    if len(sequence) == 0:
        return []
    if len(boundaries) != len(sequence) - 1:
        raise ValueError("need one boundary flag between each pair of neighbours")
    return np.split(sequence, np.flatnonzero(boundaries) + 1)
