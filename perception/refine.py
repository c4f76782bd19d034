"""Lines refitted to the ink itself, not its skeleton: the places a person looks at first are a line's ends.

Thinning pulls a skeleton toward a junction and rounds its free ends off, so a line fitted to the skeleton
is tilted by a few tenths of a millimetre where another line meets it, stops short of a T-junction (the stem
of a T, the bar of an H, 0.7 mm) and ends where the skeleton happened to stop. Here each line is refitted to
the ink pixels within a band around it (total least squares: the band is symmetric about the stroke's centre
line, so its centre is found to a fraction of a pixel), leaving out the ink near the other lines; an end that
lies near another line's body is moved onto that line (a T-junction); a free end is put half the stroke's
width inside the last ink along the line (a pen's round end).
"""

from __future__ import annotations

import numpy as np


def refine_lines(
    pieces: list[np.ndarray], dark: np.ndarray, whole: np.ndarray, px_per_mm: float, reach_mm: float = 1.5
) -> list:
    """Pieces (2, 2) in rectified pixels (x, y): their lines refitted to the `dark` ink (the clearly dark pixels:
    a blur's grey fringe lies to one side where light falls unevenly), their free ends found in the `whole` ink
    (faint parts included: a thin line's end fades to grey). Masks: the rectified sheet, True = ink."""
    dark_px, whole_px = _pixels(dark), _pixels(whole)
    if len(dark_px) == 0 or not pieces:
        return pieces
    widths = [_stroke_width_px(p, _near(dark_px, p, 2.0 * px_per_mm), 2.0 * px_per_mm) for p in pieces]
    out = [_refit(p, k, pieces, _near(dark_px, p, w), w) for k, (p, w) in enumerate(zip(pieces, widths))]
    reach = reach_mm * px_per_mm
    return [_snap_ends(p, k, out, _near(whole_px, p, 2.0 * w), w, reach) for k, (p, w) in enumerate(zip(out, widths))]


def _near(ink: np.ndarray, p: np.ndarray, pad: float) -> np.ndarray:
    """The ink pixels (`_pixels`: rows in order) in line p's bounding box grown by pad and a pixel: all that its
    band can hold, in their order, so that each line asks only them."""
    low, high = p.min(axis=0) - pad - 1.0, p.max(axis=0) + pad + 1.0
    ys = ink[:, 1]
    rows = ink[np.searchsorted(ys, low[1], side="left") : np.searchsorted(ys, high[1], side="right")]
    return rows[(rows[:, 0] >= low[0]) & (rows[:, 0] <= high[0])]


def _pixels(mask: np.ndarray) -> np.ndarray:
    ys, xs = np.nonzero(mask)
    return np.column_stack([xs, ys]).astype(float)


def _stroke_width_px(p: np.ndarray, ink: np.ndarray, half_band: float) -> float:
    """A line's stroke width: its ink pixels within half_band of its middle 60% over that length."""
    u, normal, n = _frame(p)
    rel = ink - p[0]
    t, d = rel @ u, rel @ normal
    count = np.sum((np.abs(d) <= half_band) & (t > 0.2 * n) & (t < 0.8 * n))
    return float(np.clip(count / max(0.6 * n, 1.0), 1.0, 2 * half_band))


def _frame(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    d = p[1] - p[0]
    n = float(np.linalg.norm(d))
    u = d / max(n, 1e-12)
    return u, np.array([-u[1], u[0]]), n


def _refit(p: np.ndarray, k: int, pieces: list, ink: np.ndarray, width: float) -> np.ndarray:
    """The line through the ink in its band, away from its ends and from the other lines; same extent."""
    u, normal, n = _frame(p)
    rel = ink - p[0]
    t, d = rel @ u, rel @ normal
    near = np.flatnonzero((np.abs(d) <= width) & (t > 1.5 * width) & (t < n - 1.5 * width))
    for j, q in enumerate(pieces):  # only the band's pixels are asked how far they are from the other lines
        if j != k and len(near) and not _apart(ink[near], q, 1.5 * width):
            near = near[_distance_to_segment(ink[near], q) > 1.5 * width]
    pts = ink[near]
    if len(pts) < 10 or np.ptp(pts @ u) < 3 * width:  # too little ink of its own: keep the skeleton's fit
        return p.copy()
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre, full_matrices=False)
    v = vt[0] if vt[0] @ u >= 0 else -vt[0]
    return np.array([centre + ((p[0] - centre) @ v) * v, centre + ((p[1] - centre) @ v) * v])


def _snap_ends(p: np.ndarray, k: int, lines: list, ink: np.ndarray, width: float, reach: float) -> np.ndarray:
    """Each end: onto the line whose body it touches (a T or a corner), else to the ink's own end."""
    p = p.copy()
    for e in (0, 1):
        target = _junction(p, e, k, lines, reach)
        p[e] = target if target is not None else _free_end(p, e, ink, width)
    return p


def _junction(p: np.ndarray, e: int, k: int, lines: list, reach: float) -> np.ndarray | None:
    """Where line p, extended, meets another line that end e lies near (within reach of its body)."""
    best = None
    for j, q in enumerate(lines):
        if j == k or _apart(p[e][None], q, reach) or _distance_to_segment(p[e][None], q)[0] > reach:
            continue
        x = _intersection(p, q)
        if x is None or np.linalg.norm(x - p[e]) > reach or _distance_to_segment(x[None], q)[0] > reach:
            continue
        if best is None or np.linalg.norm(x - p[e]) < np.linalg.norm(best - p[e]):
            best = x
    return best


def _free_end(p: np.ndarray, e: int, ink: np.ndarray, width: float) -> np.ndarray:
    """Half the stroke's width inside the farthest ink on the line beyond (or near) end e."""
    u, normal, n = _frame(p)
    rel = ink - p[0]
    t, d = rel @ u, rel @ normal
    if e == 0:
        band = (np.abs(d) <= 0.5 * width) & (t < 2 * width) & (t > -1.5 * width)
        return p[0] + (t[band].min() + 0.5 * width) * u if band.any() else p[0]
    band = (np.abs(d) <= 0.5 * width) & (t > n - 2 * width) & (t < n + 1.5 * width)
    return p[0] + (t[band].max() - 0.5 * width) * u if band.any() else p[1]


def _intersection(p: np.ndarray, q: np.ndarray) -> np.ndarray | None:
    """The infinite lines' crossing, None when they are within ~12 deg of parallel."""
    d1, d2 = p[1] - p[0], q[1] - q[0]
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) <= 0.2 * np.linalg.norm(d1) * np.linalg.norm(d2):
        return None
    s = ((q[0][0] - p[0][0]) * d2[1] - (q[0][1] - p[0][1]) * d2[0]) / den
    return p[0] + s * d1


def _apart(points: np.ndarray, q: np.ndarray, gap: float) -> bool:
    """Whether every point lies farther than gap from segment q: their bounding boxes are (a bound from below on
    each distance, with a margin for rounding), so that the distances need not be computed."""
    below = np.maximum(points.min(axis=0) - q.max(axis=0), 0.0)
    above = np.maximum(q.min(axis=0) - points.max(axis=0), 0.0)
    return float(np.hypot(*np.maximum(below, above))) > gap + 1e-6


def _distance_to_segment(points: np.ndarray, q: np.ndarray) -> np.ndarray:
    d = q[1] - q[0]
    s = np.clip((points - q[0]) @ d / max(float(d @ d), 1e-12), 0.0, 1.0)
    return np.linalg.norm(points - (q[0] + s[:, None] * d), axis=1)
