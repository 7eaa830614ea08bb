"""Segmentation by transitional statistics: counts → probabilities → boundary rules → scores."""
from .metrics import PRF, boundary_prf, gold_boundaries
from .rules import cut, paper_boundaries, paper_threshold
from .transitions import TransitionModel, count_transitions

__all__ = ["PRF", "TransitionModel", "boundary_prf", "count_transitions", "cut", "gold_boundaries",
           "paper_boundaries", "paper_threshold"]
