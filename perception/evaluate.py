"""Matching perceived lines to true ones: endpoint and angle errors, missed and spurious lines."""

from __future__ import annotations

import numpy as np

from perception.lines import Line


def undirected_endpoint_error(a: np.ndarray, b: np.ndarray, line: Line) -> float:
    """Larger endpoint distance of the better of the two pairings (a line has no direction)."""
    s, e = np.array(line.start_mm), np.array(line.end_mm)
    return float(
        min(max(np.linalg.norm(s - a), np.linalg.norm(e - b)), max(np.linalg.norm(s - b), np.linalg.norm(e - a)))
    )


def match_lines(true_mm: np.ndarray, found: list[Line], tol_mm: float = 3.0) -> dict:
    """Greedy one-to-one matching by endpoint error; a true line with no match within tol_mm is missed,
    a found line matched to nothing is spurious. Errors are over matched pairs."""
    pairs = sorted(
        ((undirected_endpoint_error(a, b, f), i, j) for i, (a, b) in enumerate(true_mm) for j, f in enumerate(found)),
        key=lambda t: t[0],
    )
    used_t, used_f, endpoint, angle = set(), set(), [], []
    for err, i, j in pairs:
        if err > tol_mm or i in used_t or j in used_f:
            continue
        used_t.add(i)
        used_f.add(j)
        endpoint.append(err)
        d = true_mm[i][1] - true_mm[i][0]
        t_angle = np.degrees(np.arctan2(d[1], d[0]))
        diff = (found[j].angle_deg - t_angle + 90.0) % 180.0 - 90.0  # undirected
        angle.append(abs(diff))
    return {
        "missed": len(true_mm) - len(used_t),
        "spurious": len(found) - len(used_f),
        "endpoint_mm": np.array(endpoint),
        "angle_deg": np.array(angle),
    }
