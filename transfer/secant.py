"""A sample-efficient acquisition beside the paper's GA: Broyden's secant method on the two signed alphas.

A line is its displacement d = l (cos theta, sin theta). Near a start, d(alpha*) is smooth and nearly
linear, so two probe strokes give a Jacobian J = dd/dalpha* for every line from that start, and each line
then needs a few Newton steps alpha <- alpha + J^-1 (d_desired - d), J refined by Broyden's rank-one
update from each step's own stroke. No kinematic model: only drawn lines, as the camera measures them.
All lines from a start are stepped together, one batch of strokes per iteration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.measure import wrap_deg
from cpgdraw.envs.simulator import ALPHA_MAX


@dataclass(frozen=True)
class SecantConfig:
    probe_alpha: float = 0.025  # the probes (a, 0) and (0, a): moderate strokes of a few cm
    max_iterations: int = 12
    angle_tol_deg: float = 1.0
    length_tol_mm: float = 0.5
    max_step: float = 0.03  # a Newton step larger than this (in alpha) is shortened: the map is not linear far out


@dataclass(frozen=True)
class SecantResult:
    alpha_star: np.ndarray  # (n, 2)
    angle_error_deg: np.ndarray  # (n,) of the best stroke of each line, as measured
    length_error_mm: np.ndarray
    strokes_per_line: np.ndarray  # (n,) strokes each line used, the probes shared out
    strokes: int  # all strokes, probes included
    converged: np.ndarray  # (n,) within both tolerances


def displacement(angle_deg, length_mm) -> np.ndarray:
    a = np.radians(np.asarray(angle_deg, float))
    return np.asarray(length_mm, float)[..., None] * np.stack([np.cos(a), np.sin(a)], axis=-1)


def acquire_secant(executor, start_mm, targets: np.ndarray, config: SecantConfig = SecantConfig(), alpha0=None):
    """Signed alphas for the lines `targets` (n, 2) = (angle_deg, length_mm) from one start.

    executor: a transfer.learning.StrokeExecutor. alpha0 (n, 2): a first guess (e.g. alphas learned earlier
    on the same robot); without it the probes' Jacobian gives the first guess.
    """
    targets = np.atleast_2d(np.asarray(targets, dtype=float))
    if np.any(targets[:, 1] <= 0):
        raise CpgdrawError("target lengths must be > 0 mm")
    start = np.asarray(start_mm, dtype=float)
    n, used = len(targets), 0
    a = config.probe_alpha
    probe_angle, probe_length = executor.execute(start, np.array([[a, 0.0], [0.0, a]]))
    used += 2
    J0 = displacement(probe_angle, probe_length).T / a  # columns: dd/dalpha_SR, dd/dalpha_ER
    if abs(np.linalg.det(J0)) < 1e-9:
        raise CpgdrawError("the probe strokes drew no usable lines from this start (is the pen on the sheet?)")
    J = np.repeat(J0[None], n, 0)
    want = displacement(targets[:, 0], targets[:, 1])
    alpha = np.linalg.solve(J0, want.T).T if alpha0 is None else np.asarray(alpha0, float).copy()
    alpha = np.clip(alpha, -ALPHA_MAX, ALPHA_MAX)
    best_alpha, best_score = alpha.copy(), np.full(n, np.inf)
    best_err = np.full((n, 2), np.inf)
    per_line = np.full(n, 2.0 / n)
    last_alpha, last_d, last_drawn = None, None, None
    todo = np.arange(n)
    for _ in range(config.max_iterations):
        angle, length = executor.execute(start, alpha[todo], aims=targets[todo])
        used += len(todo)
        per_line[todo] += 1
        d = displacement(angle, length)
        drawn = length > 0  # a stroke the robot did not draw (too fast for it) or that laid no ink says nothing
        err_a = np.asarray(wrap_deg(angle - targets[todo, 0]))
        err_l = length - targets[todo, 1]
        score = np.maximum(np.abs(err_a) / config.angle_tol_deg, np.abs(err_l) / config.length_tol_mm)
        better = (score < best_score[todo]) & drawn
        idx = todo[better]
        best_alpha[idx], best_score[idx] = alpha[idx], score[better]
        best_err[idx] = np.column_stack([err_a, err_l])[better]
        if last_alpha is not None:  # Broyden's update from the step just taken
            da, dd = alpha[todo] - last_alpha, d - last_d
            denom = np.sum(da * da, axis=1)
            ok = (denom > 1e-14) & drawn & last_drawn
            corr = (dd - np.einsum("nij,nj->ni", J[todo], da)) / np.where(ok, denom, 1.0)[:, None]
            J[todo[ok]] += np.einsum("ni,nj->nij", corr[ok], da[ok])
        keep = score > 1.0
        if not keep.any():
            break
        todo, d, drawn = todo[keep], d[keep], drawn[keep]
        last_alpha, last_d, last_drawn = alpha[todo].copy(), d, drawn
        lost = todo[~drawn]  # back halfway to the best action so far (or shrink it: too fast means too large)
        known = np.isfinite(best_score[lost])[:, None]
        alpha[lost] = np.where(known, 0.5 * (alpha[lost] + best_alpha[lost]), 0.7 * alpha[lost])
        seen = todo[drawn]
        step = np.einsum("nij,nj->ni", np.linalg.pinv(J[seen]), want[seen] - d[drawn])  # pinv: singular J stays
        size = np.linalg.norm(step, axis=1, keepdims=True)
        step *= np.minimum(1.0, config.max_step / np.maximum(size, 1e-12))
        alpha[seen] = np.clip(alpha[seen] + step, -ALPHA_MAX, ALPHA_MAX)
    return SecantResult(best_alpha, best_err[:, 0], best_err[:, 1], per_line, used, best_score <= 1.0)
