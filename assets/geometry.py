"""Circle geometry shared by perception (arcs in a figure) and the simulator's measures (arcs in the ink)."""

from __future__ import annotations

import numpy as np


def fit_circle(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle (Kasa's algebraic fit) through points (k, 2): centre (2,), radius."""
    points = np.asarray(points, dtype=float)
    x, y = points[:, 0], points[:, 1]
    A = np.stack([x, y, np.ones_like(x)], axis=1)
    (a, b, c), *_ = np.linalg.lstsq(A, x**2 + y**2, rcond=None)
    centre = np.array([a / 2, b / 2])
    return centre, float(np.sqrt(max(c + centre @ centre, 0.0)))


def swept_deg(points: np.ndarray, centre: np.ndarray) -> float:
    """Signed angle (deg, > 0 counter-clockwise) a polyline turns through about centre."""
    ang = np.unwrap(np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0]))
    return float(np.degrees(ang[-1] - ang[0]))
