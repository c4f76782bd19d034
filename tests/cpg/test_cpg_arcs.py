"""Curves (issue 14): arc motor programs, NaoDrawArc-v0, arc primitives from images and SVG, arc maps."""

import numpy as np
import pytest

from cpgdraw import envs  # noqa: F401  (registers the envs)
from cpgdraw.cpg.arc import ArcProgram, arc_targets, fit_arc_action

TIMES = np.arange(800) * 0.002


def test_arc_program_zero_action_holds_and_fit_recovers_a_program():
    program = ArcProgram()
    q0 = np.array([[0.4, -1.0]])
    still = arc_targets(np.zeros((1, program.action_dim)), q0, TIMES, program)
    assert np.allclose(still, q0[:, None, :])
    action = np.random.default_rng(0).normal(scale=0.01, size=program.action_dim)
    want = arc_targets(action[None], q0, TIMES, program)[0] - q0[0]
    fitted = fit_arc_action(want, TIMES, program)
    got = arc_targets(fitted[None], q0, TIMES, program)[0] - q0[0]
    assert np.abs(got - want).max() < 1e-4
    with pytest.raises(ValueError, match="arc action must have shape"):
        arc_targets(np.zeros((1, 3)), q0, TIMES, program)
