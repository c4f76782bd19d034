"""Matching perceived lines to true ones: endpoint and angle errors, missed and spurious lines."""

from __future__ import annotations

import numpy as np

from cpgdraw.perception.lines import Line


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


def _segment_distances(points: np.ndarray, lines_mm: np.ndarray, chunk_entries: int = 1_000_000) -> np.ndarray:
    """Distance (n,) of each point to the nearest of the segments (m, 2, 2), exactly; in chunks of points
    so that the (points, segments) temporaries stay under ~chunk_entries each (memory flat in n and m)."""
    if len(points) == 0 or len(lines_mm) == 0:
        return np.full(len(points), np.inf)
    a, b = lines_mm[:, 0][None], lines_mm[:, 1][None]  # (1, m, 2)
    d = b - a
    dd = np.maximum(np.sum(d * d, axis=2), 1e-12)
    step = max(1, chunk_entries // len(lines_mm))
    out = np.empty(len(points))
    for i in range(0, len(points), step):
        p = points[i : i + step, None]
        t = np.clip(np.sum((p - a) * d, axis=2) / dd, 0, 1)
        out[i : i + step] = np.min(np.linalg.norm(p - (a + t[..., None] * d), axis=2), axis=1)
    return out


def sample_lines(lines_mm: np.ndarray, step_mm: float = 0.25) -> np.ndarray:
    out = [np.linspace(a, b, max(2, int(np.ceil(np.linalg.norm(b - a) / step_mm)) + 1)) for a, b in lines_mm]
    return np.concatenate(out) if out else np.zeros((0, 2))


def drawing_metrics(ink_mm: np.ndarray, lines_mm: np.ndarray, tol_mm: float = 2.0) -> dict:
    """Ink (n, 2) against target lines (m, 2, 2): coverage = share of the lines (sampled every 0.25 mm)
    within tol of ink; precision = share of ink within tol of a line; chamfer = mean of the two mean
    nearest distances (ink -> lines, lines -> ink), all in mm."""
    from scipy.spatial import cKDTree

    ink_mm, lines_mm = (
        np.asarray(ink_mm, dtype=float).reshape(-1, 2),
        np.asarray(lines_mm, dtype=float).reshape(-1, 2, 2),
    )
    targets = sample_lines(lines_mm)
    if len(ink_mm) == 0:
        return {"coverage": 0.0, "precision": 0.0, "chamfer_mm": float("inf"), "tolerance_mm": tol_mm}
    line_to_ink, _ = cKDTree(ink_mm).query(targets)
    ink_to_line = _segment_distances(ink_mm, lines_mm)
    return {
        "coverage": float(np.mean(line_to_ink <= tol_mm)),
        "precision": float(np.mean(ink_to_line <= tol_mm)),
        "chamfer_mm": float(0.5 * (line_to_ink.mean() + ink_to_line.mean())),
        "tolerance_mm": tol_mm,
    }


def resample_trace(trace_mm: np.ndarray, step_mm: float = 0.25) -> np.ndarray:
    """A stroke's ink resampled every step_mm along its path, so that where the pen dwelt weighs no more."""
    pts = np.asarray(trace_mm, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return pts
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    if s[-1] <= 0:
        return pts[:1]
    at = np.linspace(0.0, s[-1], max(2, int(np.ceil(s[-1] / step_mm)) + 1))
    return np.column_stack([np.interp(at, s, pts[:, 0]), np.interp(at, s, pts[:, 1])])


def worst_places(traces: list, lines_mm: np.ndarray, step_mm: float = 0.25) -> dict:
    """p95 and max (mm) of both directions' distances, ink -> figure and figure -> ink, with the ink of each
    stroke resampled every step_mm along its trace: what a person sees first, beside the chamfer's mean."""
    from scipy.spatial import cKDTree

    lines_mm = np.asarray(lines_mm, dtype=float).reshape(-1, 2, 2)
    ink = [resample_trace(t, step_mm) for t in traces if len(t)]
    if not ink or len(lines_mm) == 0:
        return {"p95_mm": float("inf"), "max_mm": float("inf")}
    ink = np.concatenate(ink)
    line_to_ink, _ = cKDTree(ink).query(sample_lines(lines_mm, step_mm))
    both = np.concatenate([_segment_distances(ink, lines_mm), line_to_ink])
    return {"p95_mm": float(np.percentile(both, 95)), "max_mm": float(np.max(both))}


def ink_metrics(traces: list, ordered: list[bool], points_mm: np.ndarray, segments_mm: np.ndarray,
                tol_mm: float = 2.0, step_mm: float = 0.25) -> dict:  # fmt: skip
    """Every drawing report's measure: the ink of each stroke (time-ordered traces resampled every step_mm along
    them, so that where the pen dwelt weighs no more; a camera's unordered pixels as they are) against a figure
    given as points (its parts sampled <= step_mm apart) and segments (m, 2, 2, exact distances).
    coverage: share of the figure within tol of ink; precision: share of ink within tol of the figure; chamfer:
    mean of the two mean nearest distances; p95_mm, max_mm: of both directions' distances (mm)."""
    from scipy.spatial import cKDTree

    ink = [resample_trace(t, step_mm) if o else np.reshape(t, (-1, 2)) for t, o in zip(traces, ordered) if len(t)]
    points, segments = np.reshape(points_mm, (-1, 2)), np.reshape(segments_mm, (-1, 2, 2))
    if not ink or len(points) == 0:
        inf = float("inf")
        return {"coverage": 0.0, "precision": 0.0, "chamfer_mm": inf, "p95_mm": inf, "max_mm": inf,
                "tolerance_mm": tol_mm}  # fmt: skip
    ink = np.concatenate(ink)
    figure_to_ink, _ = cKDTree(ink).query(points)
    ink_to_figure = _segment_distances(ink, segments)
    both = np.concatenate([ink_to_figure, figure_to_ink])
    return {
        "coverage": float(np.mean(figure_to_ink <= tol_mm)),
        "precision": float(np.mean(ink_to_figure <= tol_mm)),
        "chamfer_mm": float(0.5 * (figure_to_ink.mean() + ink_to_figure.mean())),
        "p95_mm": float(np.percentile(both, 95)),
        "max_mm": float(np.max(both)),
        "tolerance_mm": tol_mm,
    }
