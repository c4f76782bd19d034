"""Inverse Distance Weighting: over start points (eq 11) and over drawn angles (eq 12). Pure functions."""

from __future__ import annotations

import itertools

import numpy as np

from cpgdraw.envs.measure import wrap_deg


def idw(points: np.ndarray, values: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Eq 11: sum w_i a_i / sum w_i with w_i = 1 / d(p, i); exact at a node."""
    points, p = np.atleast_2d(points), np.asarray(p, dtype=float)
    d = np.linalg.norm(points - p, axis=1)
    hit = d < 1e-12
    if hit.any():
        return np.asarray(values[np.argmax(hit)], dtype=float)
    w = 1.0 / d
    return np.tensordot(w / w.sum(), values, axes=1)


def triangle_area(a, b, c) -> float:
    return 0.5 * abs((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))


def in_triangle(p, a, b, c, eps: float = 1e-9) -> bool:
    """Point-in-triangle by the signs of the three edge cross products (edges included)."""

    def cross(o, u, v):
        return (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])

    d1, d2, d3 = cross(a, b, p), cross(b, c, p), cross(c, a, p)
    has_neg = (d1 < -eps) or (d2 < -eps) or (d3 < -eps)
    has_pos = (d1 > eps) or (d2 > eps) or (d3 > eps)
    return not (has_neg and has_pos) and triangle_area(a, b, c) > eps


def enclosing_triangle(p, weights: np.ndarray, trained: np.ndarray, neighbours) -> tuple[int, int, int] | None:
    """The smallest-area triangle of trained neurons containing p: the nearest trained neuron plus two of its
    trained grid neighbours. `neighbours(v)` gives v's grid neighbours. None when no such triangle holds p."""
    idx = np.flatnonzero(trained)
    if len(idx) < 3:
        return None
    u = int(idx[np.argmin(np.linalg.norm(weights[idx] - p, axis=1))])
    near = [int(v) for v in neighbours(u) if trained[v]]
    best, best_area = None, np.inf
    for v, w in itertools.combinations(near, 2):
        if in_triangle(p, weights[u], weights[v], weights[w]):
            area = triangle_area(weights[u], weights[v], weights[w])
            if area < best_area:
                best, best_area = (u, v, w), area
    return best


def angle_idw(target_deg: float, drawn_deg: np.ndarray, alphas: np.ndarray) -> np.ndarray | None:
    """Eq 12: interpolate alphas between the drawn lines just below and just above the target angle,
    w_i = 1 / |e(theta, theta_i)|. Exact when a drawn angle equals the target. None without a bracket."""
    drawn_deg = np.asarray(drawn_deg, dtype=float)
    e = wrap_deg(drawn_deg - target_deg)  # signed error of each drawn line w.r.t. the target
    if np.any(np.abs(e) < 1e-12):
        return np.asarray(alphas[np.argmin(np.abs(e))], dtype=float)
    below, above = np.flatnonzero(e < 0), np.flatnonzero(e > 0)
    if len(below) == 0 or len(above) == 0:
        return None
    b = below[np.argmax(e[below])]  # closest from below
    a = above[np.argmin(e[above])]  # closest from above
    w_b, w_a = 1.0 / abs(e[b]), 1.0 / abs(e[a])
    return (w_b * alphas[b] + w_a * alphas[a]) / (w_b + w_a)
