"""Pattern formation (eq 6), motor neurons (eq 7) and the signed-alpha motor program (eq 8).

Each joint has an extensor (E) and a flexor (F) chain RG -> PF -> MN. The signed alpha alpha* sets
both the PF slope (|alpha*| = alpha_PF) and the direction of the injected current
(sgn alpha* = sgn i_inj): alpha* > 0 injects +I into F and -I into E, so the joint moves in its positive
direction. The joint target is the start angle plus g (MN_F - MN_E).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from assets.errors import CpgdrawError
from cpg.patterns import RGPattern
from cpg.rhythm import RGConfig, rg_response


@dataclass(frozen=True)
class CPGConfig:
    """PF, MN and output constants (DESIGN.md; the authors' MLMP-CPG values).

    theta: PF centre (psi_0 = 0, alpha_0 = 1, w_RG->PF = 1 in eq 6).
    xi, beta, w_pf_mn: MN slope, threshold and PF->MN weight (eq 7); sensory weight w = 0.
    gain: g in radians, the joint offset is g (MN_F - MN_E).
    """

    theta: float = 0.0
    xi: float = 5.0
    beta: float = 0.5
    w_pf_mn: float = 1.0
    gain: float = 5.0
    rg: RGConfig = field(default_factory=RGConfig)


def pattern_formation(alpha: np.ndarray, V: np.ndarray, theta: float = 0.0) -> np.ndarray:
    """Eq 6 with alpha_0 = 1 and w_RG->PF = 1: PF = 1 / (1 + exp(alpha (theta - V)))."""
    return 1.0 / (1.0 + np.exp(alpha * (theta - V)))


def motor_neuron(pf: np.ndarray, config: CPGConfig = CPGConfig()) -> np.ndarray:
    """Eq 7 with no sensory feedback: MN = 1 / (1 + exp(xi (beta - w_PF->MN PF / 2)))."""
    return 1.0 / (1.0 + np.exp(config.xi * (config.beta - config.w_pf_mn * pf / 2.0)))


def joint_offsets(
    alpha_star: np.ndarray,
    times: np.ndarray,
    pattern: str | RGPattern = "plateau",
    config: CPGConfig = CPGConfig(),
) -> np.ndarray:
    """Joint offset from the start angle in radians, shape (len(alpha_star), len(times)).

    alpha_star: 1-D array of signed alphas (eq 8), any number of them (a population).
    times: 1-D array of seconds, t = 0 at the onset of the current pulse.
    The RG potentials come from a cache, so the cost is one vectorised expression in alpha.
    """
    alpha_star = np.asarray(alpha_star, dtype=float)
    if alpha_star.ndim != 1:
        raise CpgdrawError(f"alpha_star must be 1-D, got shape {alpha_star.shape}")
    if not np.all(np.isfinite(alpha_star)):
        raise CpgdrawError("alpha_star must be finite")
    v_plus, v_minus = rg_response(times, pattern, config.rg)
    positive = (alpha_star >= 0.0)[:, None]
    v_flexor = np.where(positive, v_plus, v_minus)  # the flexor gets +I when alpha* > 0 (eq 8)
    v_extensor = np.where(positive, v_minus, v_plus)
    slope = np.abs(alpha_star)[:, None]
    mn_f = motor_neuron(pattern_formation(slope, v_flexor, config.theta), config)
    mn_e = motor_neuron(pattern_formation(slope, v_extensor, config.theta), config)
    return config.gain * (mn_f - mn_e)


def joint_targets(
    alpha_star: np.ndarray,
    q_start: np.ndarray,
    times: np.ndarray,
    pattern: str | RGPattern = "plateau",
    config: CPGConfig = CPGConfig(),
) -> np.ndarray:
    """Motor program of a population: targets of shape (n, len(times), n_joints) in radians.

    alpha_star and q_start have shape (n, n_joints); one CPG per joint, all driven by the same pulse
    (the paper starts both joints together; only the current's sign differs).
    """
    alpha_star = np.atleast_2d(np.asarray(alpha_star, dtype=float))
    q_start = np.atleast_2d(np.asarray(q_start, dtype=float))
    if alpha_star.shape != q_start.shape:
        raise CpgdrawError(f"alpha_star {alpha_star.shape} and q_start {q_start.shape} must have the same shape")
    n, n_joints = alpha_star.shape
    offsets = joint_offsets(alpha_star.reshape(-1), times, pattern, config)  # (n * n_joints, T)
    offsets = offsets.reshape(n, n_joints, -1).transpose(0, 2, 1)
    return q_start[:, None, :] + offsets
