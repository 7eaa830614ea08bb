"""optseg — discover options from demonstrations by human-like action segmentation.

>>> from optseg import TABLETOP
>>> TABLETOP.n_states, TABLETOP.n_primitives
(36, 17)
"""
from .domains import TABLETOP, Domain, register_envs

__version__ = "0.1.0"

register_envs()

__all__ = ["Domain", "TABLETOP", "register_envs", "__version__"]
