"""Refinement of straight-line actions (NaoDrawLine-v1): Gauss-Newton on the drawn line, model-free.

The paper's refinement (eq 12) steers the angle from lines drawn nearby in angle; with four action
components (two alphas, rho and delta) and a third aim (a straight path), a line is instead refined on
its own residual: where its end landed against the desired end, and how far the ink passed from its chord
at 1/4, 1/2 and 3/4 of it. The Jacobian of that residual comes from four probe strokes per line (each
action component nudged once, all lines of a start in one batch), later steps refine it by Broyden's
update from their own strokes. Nothing here knows the arm: only drawn lines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.envs.episode import action_bounds
from cpgdraw.envs.measure import LineMeasure, wrap_deg
from cpgdraw.transfer.secant import displacement


@dataclass(frozen=True)
class StraightenConfig:
    """Tolerances and step sizes. deviation_weight: 1 mm off the chord counts as this many mm of end error."""

    max_trials: int = 10
    angle_tol_deg: float = 1.0
    length_tol_mm: float = 0.5
    straight_tol_mm: float = 0.1
    deviation_weight: float = 2.0
    scale: tuple[float, ...] = (0.01, 0.01, 0.1, 0.005)  # a typical change of alpha, alpha, rho, delta (s)
    probe_step: float = 0.3  # finite-difference step, in units of `scale`
    max_step: float = 3.0  # a Gauss-Newton step longer than this (units of `scale`) is shortened
    damping: float = 1e-3  # Levenberg's damping, relative to the Jacobian's scale
    # timing (rho, delta) costs this many mm per unit of `scale`: of the many timings that straighten a line,
    # the smallest, so that neighbouring starts learn similar ones and the map interpolates between them
    timing_weight: float = 0.05
    # a line stops after this many steps in a row that drew it no better (None: only at max_trials or tolerance)
    patience: int | None = None


@dataclass(frozen=True)
class Straightened:
    action: np.ndarray  # (n, 4) the best action of every line
    angle_deg: np.ndarray  # (n,) of the best stroke, as measured
    length_mm: np.ndarray
    straightness_mm: np.ndarray
    trials: np.ndarray  # (n,) refinement strokes of each line, probes included
    initial: LineMeasure  # the first strokes, before any refinement
    trace_angle_error_deg: list  # per line: the angle error of its first stroke and of every refinement step
    trace_length_error_mm: list
    jacobian: np.ndarray | None = None  # (n, 5, k) each line's last d residual / d action (NaN: not refined)


def score(m: LineMeasure, targets: np.ndarray, config: StraightenConfig) -> np.ndarray:
    """Error in units of the tolerances (<= 1: done): the worst of angle, length and straightness."""
    a = np.abs(wrap_deg(m.angle_deg - targets[:, 0])) / config.angle_tol_deg
    ln = np.abs(m.length_mm - targets[:, 1]) / config.length_tol_mm
    return np.maximum.reduce([a, ln, m.straightness_mm / config.straight_tol_mm])


def residual(m: LineMeasure, targets: np.ndarray, config: StraightenConfig) -> np.ndarray:
    """(n, 5) in mm: drawn minus desired displacement (2), and the weighted chord deviations (3)."""
    d = displacement(m.angle_deg, m.length_mm) - displacement(targets[:, 0], targets[:, 1])
    return np.column_stack([d, config.deviation_weight * m.deviation_mm])


def straighten(
    measure,
    start_mm,
    targets: np.ndarray,
    actions: np.ndarray,
    refine: np.ndarray,
    config: StraightenConfig,
    jacobians: np.ndarray | None = None,
    probe_ahead: bool = False,
) -> Straightened:
    """Refine the actions (n, 4) of lines `targets` (n, 2) = (angle_deg, length_mm) from one start.

    measure(start_mm, actions, aims) -> LineMeasure: draws the strokes meant as lines aims (an executor's
    `measure`). refine (n,)
    bool: lines to refine (others are drawn once and logged, e.g. those the arm cannot finish).
    jacobians (n, 5, k): the lines' Jacobians from an earlier refinement of nearly these lines (`Straightened.
    jacobian`), used instead of probing where all are finite (a warm start: the k probe strokes saved).
    probe_ahead: the probe strokes of every line to refine measured in one batch with the first strokes, before
    it is known which lines need them (for a `measure` with a core to spare: the probes run beside the first
    strokes, not after them); the same result, the probes of a line drawn well at once discarded uncounted.
    """
    targets = np.atleast_2d(np.asarray(targets, dtype=float))
    actions = np.array(actions, dtype=float)
    bound, k = action_bounds(actions.shape[1]), actions.shape[1]
    n = len(targets)
    warm = jacobians is not None and np.all(np.isfinite(np.asarray(jacobians, float)[refine]))
    ahead = np.flatnonzero(refine) if probe_ahead and not warm else np.array([], int)
    first, probed = _first_and_probes(measure, start_mm, targets, actions, ahead, config, bound)
    best, best_m = actions.copy(), first
    best_score = score(first, targets, config)
    trials = np.zeros(n, dtype=int)
    trace_a = [[float(v)] for v in wrap_deg(first.angle_deg - targets[:, 0])]
    trace_l = [[float(v)] for v in first.length_mm - targets[:, 1]]
    todo = np.flatnonzero(refine & (best_score > 1.0))
    dims = 2 + first.deviation_mm.shape[1]  # the residual's: displacement and chord deviations
    known = np.full((n, dims, actions.shape[1]), np.nan) if jacobians is None else np.array(jacobians, dtype=float)
    if len(todo):
        if np.all(np.isfinite(known[todo])):
            J = known[todo]
        else:
            if probed is None or not np.all(np.isin(todo, ahead)):
                probed = measure(start_mm, _probes(actions[todo], config, bound), np.repeat(targets[todo], k, axis=0))
                rows = np.arange(len(todo) * k)
            else:  # the todo lines' probes, in the batch measured with the first strokes
                rows = (np.searchsorted(ahead, todo)[:, None] * k + np.arange(k)).reshape(-1)
            J = _jacobians(_rows(probed, rows), targets[todo], actions[todo], _rows(first, todo), config, bound)
            trials[todo] += k
            known[todo] = J
        current, r_now = actions[todo].copy(), residual(_rows(first, todo), targets[todo], config)
        lines, stale = todo, np.zeros(n, dtype=int)
        while len(lines) and trials[lines].max() < config.max_trials:
            step = _gauss_newton(J, r_now, current, config)
            proposal = np.clip(current + step, -bound, bound)
            m = measure(start_mm, proposal, targets[lines])
            trials[lines] += 1
            for j, i in enumerate(lines):
                trace_a[i].append(float(wrap_deg(m.angle_deg[j] - targets[i, 0])))
                trace_l[i].append(float(m.length_mm[j] - targets[i, 1]))
            r_new, s_new = residual(m, targets[lines], config), score(m, targets[lines], config)
            J = _broyden(J, proposal - current, r_new - r_now)
            known[lines] = J
            better = s_new < best_score[lines]
            idx = lines[better]
            best[idx], best_score[idx] = proposal[better], s_new[better]
            best_m = _merge(best_m, m, idx, better)
            current, r_now = proposal, r_new
            stale[lines] = np.where(better, 0, stale[lines] + 1)
            keep = best_score[lines] > 1.0
            if config.patience is not None:
                keep &= stale[lines] < config.patience
            lines, current, r_now, J = lines[keep], current[keep], r_now[keep], J[keep]
    return Straightened(
        best, best_m.angle_deg, best_m.length_mm, best_m.straightness_mm, trials, first, trace_a, trace_l, known
    )


def _probes(actions: np.ndarray, config: StraightenConfig, bound: np.ndarray) -> np.ndarray:
    """The forward-difference probe actions (n * k, k) of lines' actions (n, k): each component nudged once."""
    n, k = actions.shape
    h = config.probe_step * np.asarray(config.scale[:k])
    probes = np.repeat(actions[:, None, :], k, axis=1) + np.eye(k)[None] * h
    return np.clip(probes, -bound, bound).reshape(n * k, k)


def _first_and_probes(measure, start_mm, targets, actions, ahead, config, bound):
    """The first strokes' measure, and with lines `ahead` also those lines' probes' from the same batch (the
    first strokes' rows first; None without)."""
    if not len(ahead):
        return measure(start_mm, actions, targets), None
    n, k = actions.shape
    both = measure(start_mm, np.concatenate([actions, _probes(actions[ahead], config, bound)]),
                   np.concatenate([targets, np.repeat(targets[ahead], k, axis=0)]))  # fmt: skip
    return _rows(both, np.arange(n)), _rows(both, np.arange(n, n + len(ahead) * k))


def _jacobians(m: LineMeasure, targets, actions, first: LineMeasure, config, bound) -> np.ndarray:
    """d residual / d action (n, 5, k) by forward differences, from the probes' measure m (n * k rows) and the
    first strokes' (n rows)."""
    n, k = actions.shape
    probes = _probes(actions, config, bound)
    r0 = residual(first, targets, config)
    r = residual(m, np.repeat(targets, k, axis=0), config).reshape(n, k, -1)
    step = (probes.reshape(n, k, k) - actions[:, None, :])[:, np.arange(k), np.arange(k)]  # (n, k), clip-aware
    return np.transpose((r - r0[:, None, :]) / np.where(step == 0, 1.0, step)[..., None], (0, 2, 1))


def _gauss_newton(J: np.ndarray, r: np.ndarray, action: np.ndarray, config: StraightenConfig) -> np.ndarray:
    """Levenberg-damped least-squares steps -(J^T J + mu I)^-1 J^T r for every line, in units of
    `config.scale` (so that a second and a slope compare) and length-limited there. The residual is
    extended by timing_weight times the timing components (their Jacobian is that weight exactly)."""
    k = J.shape[2]
    scale = np.asarray(config.scale[:k])
    reg = np.zeros((k - 2, k))
    reg[:, 2:] = config.timing_weight * np.eye(k - 2)
    J = np.concatenate([J * scale, np.broadcast_to(reg, (len(J), k - 2, k))], axis=1)
    r = np.concatenate([r, (action / scale) @ reg.T], axis=1)
    JtJ = np.einsum("nij,nik->njk", J, J)
    mu = config.damping * np.trace(JtJ, axis1=1, axis2=2)[:, None, None] / J.shape[2]
    step = -np.linalg.solve(JtJ + mu * np.eye(J.shape[2]), np.einsum("nij,ni->nj", J, r)[..., None])[..., 0]
    size = np.linalg.norm(step, axis=1, keepdims=True)
    return step * np.minimum(1.0, config.max_step / np.maximum(size, 1e-12)) * scale


def _broyden(J: np.ndarray, da: np.ndarray, dr: np.ndarray) -> np.ndarray:
    """Broyden's rank-one update of each line's Jacobian from the step taken and the residual's change."""
    denom = np.sum(da * da, axis=1)
    ok = denom > 1e-14
    corr = (dr - np.einsum("nij,nj->ni", J, da)) / np.where(ok, denom, 1.0)[:, None]
    return J + np.where(ok[:, None, None], np.einsum("ni,nj->nij", corr, da), 0.0)


def _rows(m: LineMeasure, idx: np.ndarray) -> LineMeasure:
    return LineMeasure(
        m.start_mm[idx], m.end_mm[idx], m.angle_deg[idx], m.length_mm[idx], m.straightness_mm[idx],
        m.deviation_mm[idx], m.n_inked[idx], [m.traces[i] for i in idx],
    )  # fmt: skip


def _merge(into: LineMeasure, m: LineMeasure, idx: np.ndarray, better: np.ndarray) -> LineMeasure:
    """`into` with rows idx replaced by m's rows where `better`."""
    fields = {}
    for name in ("start_mm", "end_mm", "angle_deg", "length_mm", "straightness_mm", "deviation_mm", "n_inked"):
        a = getattr(into, name).copy()
        a[idx] = getattr(m, name)[better]
        fields[name] = a
    traces = list(into.traces)
    for i, j in zip(idx, np.flatnonzero(better)):
        traces[i] = m.traces[j]
    return LineMeasure(traces=traces, **fields)
