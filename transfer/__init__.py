"""Coordination learning: GA acquisition (paper sec. 3), SOM + IDW transfer (sec. 4), the CoordinationMap.

Talks to the simulator only through the batched stroke interface of `envs` (StrokeSimulator).
"""

from cpgdraw.transfer.acquisition import (
    DEFAULT_STARTS_MM,
    Acquired,
    GAConfig,
    LineProblem,
    acquire_line,
    alpha_bounds,
    default_starts,
    ik_guess,
    pick_final,
)
from cpgdraw.transfer.coordination_map import CoordinationMap
from cpgdraw.transfer.idw import angle_idw, enclosing_triangle, idw
from cpgdraw.transfer.learning import METHODS, LearnConfig, Learner
from cpgdraw.transfer.som import SOM, SOMConfig

__all__ = [
    "DEFAULT_STARTS_MM",
    "METHODS",
    "SOM",
    "Acquired",
    "CoordinationMap",
    "GAConfig",
    "LearnConfig",
    "Learner",
    "LineProblem",
    "SOMConfig",
    "acquire_line",
    "alpha_bounds",
    "default_starts",
    "angle_idw",
    "enclosing_triangle",
    "idw",
    "ik_guess",
    "pick_final",
]
