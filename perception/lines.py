"""Straight lines from skeleton segments: split at slope changes, fit, snap to junctions, merge collinear."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from cpgdraw.perception.skeleton import Segment


@dataclass(frozen=True)
class Line:
    """A straight line on the sheet (mm, degrees in (-90, 90]: start is the left or lower end)."""

    start_mm: tuple[float, float]
    end_mm: tuple[float, float]

    @property
    def vector(self) -> np.ndarray:
        return np.subtract(self.end_mm, self.start_mm)

    @property
    def length_mm(self) -> float:
        return float(np.hypot(*self.vector))

    @property
    def angle_deg(self) -> float:
        return float(np.degrees(np.arctan2(self.vector[1], self.vector[0])))

    def to_dict(self) -> dict:
        return {
            "start_mm": list(self.start_mm),
            "end_mm": list(self.end_mm),
            "angle_deg": self.angle_deg,
            "length_mm": self.length_mm,
        }


def make_line(a, b) -> Line:
    """Undirected line with the conventional direction: angle in (-90, 90]."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    d = b - a
    if d[0] < 0 or (abs(d[0]) < 1e-12 and d[1] < 0):
        a, b = b, a
    return Line((float(a[0]), float(a[1])), (float(b[0]), float(b[1])))


@dataclass(frozen=True)
class LineConfig:
    """Tolerances in mm and degrees. split_mm: max deviation from a straight piece (Ramer-Douglas-Peucker
    on the pixel path, i.e. a split where the slope changes); merge_*: when two pieces are one line."""

    split_mm: float = 0.8
    min_length_mm: float = 2.0
    spur_mm: float = 1.5
    merge_angle_deg: float = 7.0
    merge_offset_mm: float = 0.8
    merge_gap_mm: float = 3.0


def fit_piece(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total-least-squares line through points (k, 2): endpoints = the first and last point projected."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    direction = vt[0]
    t = (points - centre) @ direction
    return centre + t[0] * direction, centre + t[-1] * direction


def project(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    return a + np.dot(p - a, d) / max(np.dot(d, d), 1e-12) * d


def segment_lines(seg: Segment, junctions_xy: np.ndarray, px_per_mm: float, cfg: LineConfig) -> list[np.ndarray]:
    """Straight pieces (2, 2) in pixel (x, y) of one skeleton segment."""
    pts = seg.pixels[:, ::-1].astype(np.float64)  # (row, col) -> (x, y)
    if len(pts) < 2:
        return []
    approx = cv2.approxPolyDP(pts.reshape(-1, 1, 2).astype(np.float32), cfg.split_mm * px_per_mm, seg.closed)
    verts = [int(np.argmin(np.linalg.norm(pts - v, axis=1))) for v in approx.reshape(-1, 2)]
    verts = sorted(set(verts) | ({0, len(pts) - 1} if not seg.closed else set()))
    pairs = list(zip(verts[:-1], verts[1:]))
    if seg.closed and len(verts) > 1:
        pairs.append((verts[-1], verts[0]))
    pieces = []
    for i, j in pairs:
        chunk = pts[i : j + 1] if i < j else np.vstack([pts[i:], pts[: j + 1]])
        if len(chunk) >= 2:
            pieces.append(np.array(fit_piece(chunk)))
    _meet_at_corners(pieces, seg.closed, cfg.merge_gap_mm * px_per_mm)
    # extend the pieces that end at a junction to the junction centre (thinning eats the last pixels)
    for k, node in ((0, seg.end_nodes[0]), (-1, seg.end_nodes[1])):
        if node >= 0 and pieces and not seg.closed:
            piece = pieces[0] if k == 0 else pieces[-1]
            end = 0 if k == 0 else 1
            piece[end] = project(junctions_xy[node], piece[0], piece[1])
    return pieces


def intersect(p: np.ndarray, q: np.ndarray) -> np.ndarray | None:
    """Intersection of the infinite lines through pieces p and q (None when nearly parallel)."""
    d1, d2 = p[1] - p[0], q[1] - q[0]
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) <= 0.2 * np.linalg.norm(d1) * np.linalg.norm(d2) or den == 0:  # under ~12 degrees apart
        return None
    t = ((q[0][0] - p[0][0]) * d2[1] - (q[0][1] - p[0][1]) * d2[0]) / den
    return p[0] + t * d1


def _meet_at_corners(pieces: list[np.ndarray], closed: bool, reach_px: float) -> None:
    """Consecutive pieces of one path meet at a corner: move both ends to their lines' intersection
    (thinning rounds a sharp corner off, which would shorten both lines)."""
    pairs = [(k, k + 1) for k in range(len(pieces) - 1)] + (
        [(len(pieces) - 1, 0)] if closed and len(pieces) > 2 else []
    )
    for a, b in pairs:
        x = intersect(pieces[a], pieces[b])
        if (
            x is not None
            and np.linalg.norm(x - pieces[a][1]) < reach_px
            and np.linalg.norm(x - pieces[b][0]) < reach_px
        ):
            pieces[a][1] = x
            pieces[b][0] = x


def close_corners(pieces: list[np.ndarray], reach_px: float) -> list[np.ndarray]:
    """Where an end of one piece lies near an end of another that is not collinear with it, the two lines
    meet at a corner: move both ends to the intersection (thinning and junction splitting cut corners)."""
    pieces = [p.copy() for p in pieces]
    for i in range(len(pieces)):
        for j in range(i + 1, len(pieces)):
            for ei in (0, 1):
                for ej in (0, 1):
                    if np.linalg.norm(pieces[i][ei] - pieces[j][ej]) > reach_px:
                        continue
                    x = intersect(pieces[i], pieces[j])
                    if (
                        x is not None
                        and max(np.linalg.norm(x - pieces[i][ei]), np.linalg.norm(x - pieces[j][ej])) < reach_px
                    ):
                        pieces[i][ei], pieces[j][ej] = x, x.copy()
    return pieces


def merge_collinear(pieces: list[np.ndarray], px_per_mm: float, cfg: LineConfig) -> list[np.ndarray]:
    """Join pieces that continue each other (the two halves of a line crossed at an X or T junction)."""
    pieces = [p.copy() for p in pieces]
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                joined = _try_join(pieces[i], pieces[j], px_per_mm, cfg)
                if joined is not None:
                    pieces[i] = joined
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return pieces


def _try_join(p: np.ndarray, q: np.ndarray, ppm: float, cfg: LineConfig) -> np.ndarray | None:
    dp, dq = p[1] - p[0], q[1] - q[0]
    cos = abs(np.dot(dp, dq)) / (np.linalg.norm(dp) * np.linalg.norm(dq) + 1e-12)
    if cos < np.cos(np.radians(cfg.merge_angle_deg)):
        return None
    long, short = (p, q) if np.linalg.norm(dp) >= np.linalg.norm(dq) else (q, p)
    d = (long[1] - long[0]) / np.linalg.norm(long[1] - long[0])
    normal = np.array([-d[1], d[0]])
    if np.max(np.abs((short - long[0]) @ normal)) > cfg.merge_offset_mm * ppm:
        return None
    t_long, t_short = np.sort((long - long[0]) @ d), np.sort((short - long[0]) @ d)
    gap = max(t_short[0] - t_long[1], t_long[0] - t_short[1])
    if gap > cfg.merge_gap_mm * ppm:
        return None
    t = np.concatenate([t_long, t_short])
    return np.array([long[0] + t.min() * d, long[0] + t.max() * d])
