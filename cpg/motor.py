"""Pattern formation (eq 6), motor neurons (eq 7) and the signed-alpha motor program (eq 8).

Each joint has an extensor (E) and a flexor (F) chain RG -> PF -> MN. The signed alpha alpha* sets
both the PF slope (|alpha*| = alpha_PF) and the direction of the injected current
(sgn alpha* = sgn i_inj): alpha* > 0 injects +I into F and -I into E, so the joint moves in its positive
direction. The joint target is the start angle plus g (MN_F - MN_E).

The straight-line action (NaoDrawLine-v1) adds the temporal side of the coordination: two numbers that
say when and how fast each joint's CPG runs. rho is the log2 ratio of the elbow CPG's time scale to the
shoulder's (its RG time constants and pulse both scaled by 2^rho), delta the onset delay in seconds
between the two joints' current pulses (> 0: the elbow's pulse starts later, < 0: the shoulder's).
With rho = delta = 0 it is the paper's action exactly. Plateau strokes with one time course are straight
in joint space, so they bow on the board; retiming one joint against the other bends the joint path back.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.cpg.patterns import RGPattern
from cpgdraw.cpg.rhythm import RGConfig, rg_response


@dataclass(frozen=True)
class CPGConfig:
    """PF, MN and output constants (docs/design.md; the authors' MLMP-CPG values).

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
    return _offsets(alpha_star, v_plus, v_minus, config)


def _offsets(alpha_star: np.ndarray, v_plus: np.ndarray, v_minus: np.ndarray, config: CPGConfig) -> np.ndarray:
    """g (MN_F - MN_E) (eqs 6-8) from the potentials of the cells receiving +I and -I, (T,) or (n, T)."""
    positive = (alpha_star >= 0.0)[:, None]
    v_flexor = np.where(positive, v_plus, v_minus)  # the flexor gets +I when alpha* > 0 (eq 8)
    v_extensor = np.where(positive, v_minus, v_plus)
    slope = np.abs(alpha_star)[:, None]
    mn_f = motor_neuron(pattern_formation(slope, v_flexor, config.theta), config)
    mn_e = motor_neuron(pattern_formation(slope, v_extensor, config.theta), config)
    return config.gain * (mn_f - mn_e)


TIMING_STEP_S = 2e-4  # the RG response is sampled this finely for retimed joints, then interpolated


def retimed_offsets(
    alpha_star: np.ndarray,
    times: np.ndarray,
    onset_s: np.ndarray,
    time_scale: np.ndarray,
    pattern: str | RGPattern = "plateau",
    config: CPGConfig = CPGConfig(),
) -> np.ndarray:
    """Offsets (n, len(times)) of CPGs whose pulse starts at onset_s (n,) and whose RG runs time_scale (n,)
    times slower: V((t - onset) / scale), 0 before the onset. Rows without retiming are exact."""
    alpha_star, onset_s, time_scale = (
        np.asarray(v, dtype=float).reshape(-1) for v in (alpha_star, onset_s, time_scale)
    )
    warped = (onset_s != 0.0) | (time_scale != 1.0)
    out = np.empty((len(alpha_star), len(times)))
    out[~warped] = joint_offsets(alpha_star[~warped], times, pattern, config)  # each row computed once
    if warped.any():
        local = np.maximum(times[None, :] - onset_s[warped, None], 0.0) / time_scale[warped, None]
        horizon = np.ceil(local.max() + 1e-9)  # whole seconds, so that few grids enter the RG cache
        fine = np.arange(0.0, horizon + TIMING_STEP_S / 2, TIMING_STEP_S)
        v_plus, v_minus = (np.interp(local, fine, v) for v in rg_response(fine, pattern, config.rg))
        out[warped] = _offsets(alpha_star[warped], v_plus, v_minus, config)
    return out


def joint_targets(
    action: np.ndarray,
    q_start: np.ndarray,
    times: np.ndarray,
    pattern: str | RGPattern = "plateau",
    config: CPGConfig = CPGConfig(),
) -> np.ndarray:
    """Motor program of a population: targets of shape (n, len(times), 2) in radians.

    q_start (n, 2): the roll joints' start angles (LShoulderRoll, LElbowRoll). action (n, 2): the signed
    alphas alpha* (NaoDrawLine-v0; both CPGs driven by the same pulse, as in the paper), or (n, 4):
    alpha*, then rho (log2 of the elbow CPG's time scale over the shoulder's) and delta (s, the elbow's
    pulse onset after the shoulder's; negative: the shoulder's after the elbow's), NaoDrawLine-v1.
    """
    action = np.atleast_2d(np.asarray(action, dtype=float))
    q_start = np.atleast_2d(np.asarray(q_start, dtype=float))
    n = len(q_start)
    if q_start.shape[1] != 2 or action.shape not in ((n, 2), (n, 4)):
        raise CpgdrawError(
            f"action {action.shape} must be ({n}, 2) alphas or ({n}, 4) alphas, rho and delta "
            f"for q_start {q_start.shape}"
        )
    alpha = action[:, :2]
    if action.shape[1] == 2:
        offsets = joint_offsets(alpha.reshape(-1), times, pattern, config).reshape(n, 2, -1)
    else:
        rho, delta = action[:, 2], action[:, 3]
        onset = np.stack([np.maximum(-delta, 0.0), np.maximum(delta, 0.0)], axis=1)  # (n, joint)
        scale = np.stack([np.ones(n), 2.0**rho], axis=1)
        offsets = retimed_offsets(alpha.reshape(-1), times, onset.reshape(-1), scale.reshape(-1), pattern, config)
        offsets = offsets.reshape(n, 2, -1)
    return q_start[:, None, :] + offsets.transpose(0, 2, 1)
