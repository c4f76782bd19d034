"""Coordination learning: GA acquisition of signed alphas (paper section 3).

Talks to the simulator only through the batched stroke interface of `envs`.
"""

from transfer.acquisition import Acquired, GAConfig, LineProblem, acquire_line, alpha_bounds, ik_guess, pick_final

__all__ = ["Acquired", "GAConfig", "LineProblem", "acquire_line", "alpha_bounds", "ik_guess", "pick_final"]
