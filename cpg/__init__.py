"""MLMP-CPG (Nassour et al. 2014) as used in the paper: rhythm generation, pattern formation, motor neurons.

Knows nothing of MuJoCo: it turns signed alphas into joint-offset trajectories.
"""

from cpgdraw.cpg.arc import ArcProgram, arc_targets, fit_arc_action
from cpgdraw.cpg.motor import CPGConfig, joint_offsets, joint_targets, motor_neuron, pattern_formation, retimed_offsets
from cpgdraw.cpg.patterns import PATTERNS, RGPattern, get_pattern
from cpgdraw.cpg.rhythm import RGConfig, rg_response

__all__ = [
    "ArcProgram",
    "arc_targets",
    "fit_arc_action",
    "CPGConfig",
    "PATTERNS",
    "RGConfig",
    "RGPattern",
    "get_pattern",
    "joint_offsets",
    "joint_targets",
    "motor_neuron",
    "pattern_formation",
    "retimed_offsets",
    "rg_response",
]
