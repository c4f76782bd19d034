"""Arc geometry and what a curved stroke drew: the fitted circle, its sweep, chamfer to the target arc.

A target arc is given relative to its start, the way a line is (angle, length): heading_deg is the
direction the pen leaves the start in (sheet frame, x right, y away from the robot, degrees CCW),
radius_mm its radius, sweep_deg the angle it turns through, > 0 counter-clockwise (centre on the left
of the heading), < 0 clockwise. |sweep| = 360 is a full circle back to the start.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.assets.geometry import fit_circle, swept_deg

RADIUS_RANGE_MM = (3.0, 25.0)
MAX_SWEEP_DEG = 360.0
N_SAMPLES = 24  # the drawn arc is compared with the target at this many equal arc-length fractions


def validate_arc(target) -> np.ndarray:
    """(heading_deg, radius_mm, sweep_deg) as floats; ValueError (CpgdrawError) with the valid ranges."""
    t = np.asarray(target, dtype=float).reshape(-1)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise CpgdrawError(f"arc target must be finite (heading_deg, radius_mm, sweep_deg), got {target!r}")
    lo, hi = RADIUS_RANGE_MM
    if not lo <= t[1] <= hi:
        raise CpgdrawError(f"arc radius must be in [{lo}, {hi}] mm, got {t[1]}")
    if not 0 < abs(t[2]) <= MAX_SWEEP_DEG:
        raise CpgdrawError(f"arc sweep must be in [-{MAX_SWEEP_DEG}, {MAX_SWEEP_DEG}] deg and not 0, got {t[2]}")
    return t


def arc_points(start_mm, heading_deg: float, radius_mm: float, sweep_deg: float, s) -> np.ndarray:
    """Points (len(s), 2) at fractions s in [0, 1] of the arc."""
    s = np.asarray(s, dtype=float)
    e = np.radians(heading_deg)
    tangent = np.array([np.cos(e), np.sin(e)])
    normal = np.sign(sweep_deg) * np.array([-tangent[1], tangent[0]])
    theta = np.radians(abs(sweep_deg)) * s
    return (
        np.asarray(start_mm, dtype=float)
        + radius_mm * np.sin(theta)[:, None] * tangent
        + radius_mm * (1.0 - np.cos(theta))[:, None] * normal
    )


def resample(points: np.ndarray, n: int) -> np.ndarray:
    """n points at equal arc-length fractions of a polyline (k, 2)."""
    if len(points) < 2:
        return np.repeat(np.atleast_2d(points[:1]) if len(points) else np.zeros((1, 2)), n, axis=0)
    step = np.hypot(*np.diff(points, axis=0).T)
    along = np.concatenate([[0.0], np.cumsum(step)])
    if along[-1] <= 0:
        return np.repeat(points[:1], n, axis=0)
    s = np.linspace(0.0, along[-1], n)
    return np.stack([np.interp(s, along, points[:, k]) for k in range(2)], axis=1)


def _nearest_mm(points: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """Each query's distance to its nearest point (scipy.spatial imported here: a quarter second of every start)."""
    from scipy.spatial import cKDTree

    return cKDTree(points).query(queries)[0]


def chamfer_mm(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric mean nearest-point distance between two dense point sets."""
    return float((_nearest_mm(b, a).mean() + _nearest_mm(a, b).mean()) / 2)


@dataclass(frozen=True)
class ArcMeasure:
    """What n curved strokes drew. samples: (n, N_SAMPLES, 2) ink at equal arc-length fractions."""

    centre_mm: np.ndarray
    radius_mm: np.ndarray
    sweep_deg: np.ndarray
    chamfer_mm: np.ndarray  # to the target arc from the requested start (NaN without targets)
    max_deviation_mm: np.ndarray  # farthest ink from the target arc
    samples: np.ndarray
    n_inked: np.ndarray


def measure_arcs(tip_mm: np.ndarray, inked: np.ndarray, starts_mm=None, targets=None) -> ArcMeasure:
    """Measure strokes tip_mm (n, T, 2) with ink masks (n, T); targets (n, 3) arcs from starts_mm (n, 2)."""
    n = len(tip_mm)
    out = {k: np.full(n, np.nan) for k in ("radius", "sweep", "chamfer", "maxdev")}
    centres, samples = np.full((n, 2), np.nan), np.zeros((n, N_SAMPLES, 2))
    counts = inked.sum(axis=1)
    for i in range(n):
        ink = tip_mm[i][inked[i]]
        if len(ink) < 3:
            continue
        samples[i] = resample(ink, N_SAMPLES)
        centres[i], out["radius"][i] = fit_circle(ink)
        out["sweep"][i] = swept_deg(ink, centres[i])
        if targets is not None:
            want = arc_points(starts_mm[i], *targets[i], np.linspace(0, 1, 400))
            out["chamfer"][i] = chamfer_mm(ink, want)
            out["maxdev"][i] = float(_nearest_mm(want, ink).max())
    return ArcMeasure(centres, out["radius"], out["sweep"], out["chamfer"], out["maxdev"], samples, counts)


FRACTIONS = np.linspace(0.0, 1.0, N_SAMPLES)


def arc_residual(tip_mm: np.ndarray, inked: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(n, 2 N_SAMPLES) mm: the ink's samples minus the target arc's, anchored at the stroke's start."""
    m = measure_arcs(tip_mm, inked)
    out = np.empty((len(targets), 2 * N_SAMPLES))
    for i, t in enumerate(targets):
        start = tip_mm[i, 0]
        out[i] = (m.samples[i] - arc_points(start, *t, FRACTIONS)).reshape(-1) if m.n_inked[i] >= 3 else 1e3
    return out
