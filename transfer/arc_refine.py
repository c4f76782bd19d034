"""Refinement of arc actions (NaoDrawArc-v0) on the drawn ink: Levenberg-Marquardt with Broyden updates.

As `straighten` does for lines, but the residual is the whole drawn path: the ink at N_SAMPLES equal
arc-length fractions against the target arc's points at the same fractions, the target anchored where
the stroke really started (the CPG moves the pen from wherever it is; it cannot move the start). The
Jacobian comes from one probe stroke per action component (all arcs of a batch in one rollout), later
steps update it by Broyden's rule from their own strokes. Nothing here knows the arm: only drawn arcs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.cpg.arc import ArcProgram, arc_targets
from cpgdraw.envs.arc_measure import ArcMeasure, arc_residual, measure_arcs


@dataclass(frozen=True)
class ArcRefineConfig:
    """max_trials: refinement strokes per arc after the probes; tol_mm: stop when the RMS residual is below."""

    max_trials: int = 8
    tol_mm: float = 0.15
    probe_step: float = 0.004  # finite-difference step of every alpha
    max_step: float = 0.05  # the largest change of any alpha in one step
    damping: float = 1e-3  # Levenberg's damping, relative to the Jacobian's scale
    alpha_max: float = 0.4


@dataclass(frozen=True)
class RefinedArcs:
    action: np.ndarray  # (n, action_dim) best action of every arc
    rms_mm: np.ndarray  # (n,) RMS residual of the best stroke
    initial_rms_mm: np.ndarray  # (n,) of the first stroke
    trials: np.ndarray  # (n,) strokes spent, probes included
    measure: ArcMeasure  # of the best strokes


def draw_arcs(sim, states, q_start, actions, program: ArcProgram) -> tuple[np.ndarray, np.ndarray]:
    """Ink (n, T, 2) mm and masks (n, T) of arc actions from settled states."""
    batch = sim.run_targets(states, arc_targets(actions, q_start, sim.times, program), record=True)
    return batch.tip_mm, batch.inked


def refine_arcs(sim, q_start, targets, actions, program: ArcProgram = ArcProgram(), config=ArcRefineConfig()):
    """Refine actions (n, dim) for target arcs (n, 3) drawn from joint starts q_start (n, 2)."""
    q_start, targets = np.atleast_2d(q_start).astype(float), np.atleast_2d(targets).astype(float)
    x = np.clip(np.atleast_2d(actions).astype(float), -config.alpha_max, config.alpha_max)
    n, dim = x.shape
    states = sim.settle(q_start)
    r = arc_residual(*draw_arcs(sim, states, q_start, x, program), targets)
    # probes: every component of every arc nudged once, in one rollout
    probe = np.repeat(x[:, None, :], dim, axis=1) + config.probe_step * np.eye(dim)[None]
    rp = arc_residual(
        *draw_arcs(sim, np.repeat(states, dim, 0), np.repeat(q_start, dim, 0), probe.reshape(-1, dim), program),
        np.repeat(targets, dim, 0),
    ).reshape(n, dim, -1)
    J = ((rp - r[:, None, :]) / config.probe_step).transpose(0, 2, 1)  # (n, residual, dim)
    best_x, best_rms = x.copy(), _rms(r)
    initial = best_rms.copy()
    trials = np.full(n, 1 + dim)
    for _ in range(config.max_trials):
        active = best_rms > config.tol_mm
        if not active.any():
            break
        step = np.zeros_like(x)
        for i in np.flatnonzero(active):
            A = J[i]
            H = A.T @ A
            step[i] = -np.linalg.solve(H + config.damping * np.trace(H) / dim * np.eye(dim), A.T @ r[i])
            step[i] *= min(1.0, config.max_step / max(np.abs(step[i]).max(), 1e-12))
        x_new = np.clip(x + step, -config.alpha_max, config.alpha_max)
        idx = np.flatnonzero(active)
        r_new = arc_residual(*draw_arcs(sim, states[idx], q_start[idx], x_new[idx], program), targets[idx])
        trials[idx] += 1
        for k, i in enumerate(idx):
            dx, dr = x_new[i] - x[i], r_new[k] - r[i]
            if dx @ dx > 0:
                J[i] += np.outer(dr - J[i] @ dx, dx) / (dx @ dx)  # Broyden's update
            rms = _rms(r_new[k : k + 1])[0]
            if rms < best_rms[i]:
                best_rms[i], best_x[i] = rms, x_new[i]
            x[i], r[i] = x_new[i], r_new[k]
    tip, inked = draw_arcs(sim, states, q_start, best_x, program)
    starts = tip[:, 0]
    return RefinedArcs(best_x, best_rms, initial, trials, measure_arcs(tip, inked, starts, targets))


def _rms(r: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(r.reshape(len(r), -1, 2) ** 2 * 2, axis=(1, 2)))
