"""NaoDrawLine-v1: the retimed CPG, chord deviations, the straightening refinement, v1 maps (issue 13)."""

import numpy as np
import pytest

from cpgdraw import cpg
from cpgdraw.robots.protocol import CPGAction

T = np.arange(500) * 0.002


def test_zero_timing_is_the_papers_action_exactly():
    a = np.array([[0.05, -0.03], [-0.2, 0.1]])
    q0 = np.array([[0.1, -0.5], [0.3, -0.9]])
    v1 = cpg.joint_targets(np.column_stack([a, np.zeros((2, 2))]), q0, T)
    assert np.array_equal(v1, cpg.joint_targets(a, q0, T))


def test_delta_delays_one_joint_and_rho_slows_the_elbow():
    q0 = np.zeros((1, 2))
    base = cpg.joint_targets(np.array([[0.1, 0.1]]), q0, T)[0]
    late = cpg.joint_targets(np.array([[0.1, 0.1, 0.0, 0.05]]), q0, T)[0]  # the elbow's pulse 50 ms later
    assert np.allclose(late[:25, 1], 0.0) and np.allclose(late[:, 0], base[:, 0])
    assert np.allclose(late[100:, 1], base[75:-25, 1], atol=1e-4)
    early = cpg.joint_targets(np.array([[0.1, 0.1, 0.0, -0.05]]), q0, T)[0]  # the shoulder's later instead
    assert np.allclose(early[:25, 0], 0.0) and np.allclose(early[:, 1], base[:, 1])
    slow = cpg.joint_targets(np.array([[0.1, 0.1, 1.0, 0.0]]), q0, T)[0]  # elbow CPG at half speed
    assert np.allclose(slow[::2][:250, 1], base[:250, 1], atol=1e-4)


def test_bad_actions_are_refused():
    with pytest.raises(ValueError, match="alphas, rho and delta"):
        cpg.joint_targets(np.zeros((1, 3)), np.zeros((1, 2)), T)
    with pytest.raises(ValueError, match="2 .v0. or 4 .v1."):
        CPGAction.from_action([0.1, 0.1, 0.0])
    with pytest.raises(ValueError, match="timing"):
        CPGAction((0.1, 0.1), timing=(np.nan, 0.0))
    assert CPGAction.from_action([0.1, 0.2, 0.3, 0.01]).action.tolist() == [0.1, 0.2, 0.3, 0.01]
