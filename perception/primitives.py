"""Circular arcs beside straight lines: the primitives a figure is cut into, from a skeleton path or an SVG.

A path (a polyline in sheet mm) is split recursively: a piece whose points lie within `line_tol_mm` of
their total-least-squares line is a line; one within `arc_tol_mm` of a fitted circle, of radius in
`radius_mm` and sweeping at least `min_sweep_deg`, is an arc; anything else is split at the point
farthest from its chord (a corner, or where the curvature changes) and each half tried again.
Neighbouring arcs of one circle are then joined. Geometry only: nothing here knows how arcs are drawn.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from cpgdraw.assets.geometry import fit_circle
from cpgdraw.perception.lines import Line, fit_piece, make_line


@dataclass(frozen=True)
class Arc:
    """A circular arc on the sheet: centre (mm), radius (mm), angle of its start about the centre (deg,
    CCW from +x) and signed sweep (deg, > 0 counter-clockwise); |sweep| = 360 is a full circle."""

    centre_mm: tuple[float, float]
    radius_mm: float
    start_deg: float
    sweep_deg: float

    def point_at(self, s) -> np.ndarray:
        a = np.radians(self.start_deg + self.sweep_deg * np.asarray(s, dtype=float))
        return np.asarray(self.centre_mm) + self.radius_mm * np.stack([np.cos(a), np.sin(a)], axis=-1)

    def points(self, n: int = 200) -> np.ndarray:
        return self.point_at(np.linspace(0.0, 1.0, n))

    @property
    def start_mm(self) -> np.ndarray:
        return self.point_at(0.0)

    @property
    def end_mm(self) -> np.ndarray:
        return self.point_at(1.0)

    @property
    def heading_deg(self) -> float:
        """Direction the pen leaves the start in."""
        return float((self.start_deg + np.sign(self.sweep_deg) * 90.0 + 180.0) % 360.0 - 180.0)

    @property
    def length_mm(self) -> float:
        return float(np.radians(abs(self.sweep_deg)) * self.radius_mm)

    @property
    def bow_mm(self) -> float:
        """How far the arc bows from its chord (its sagitta; the radius and more past a half circle)."""
        half = np.radians(min(abs(self.sweep_deg), 360.0)) / 2
        return float(self.radius_mm * (1 - np.cos(half)))

    @property
    def closed(self) -> bool:
        return abs(abs(self.sweep_deg) - 360.0) < 1e-6

    def reversed(self) -> Arc:
        return Arc(self.centre_mm, self.radius_mm, self.start_deg + self.sweep_deg, -self.sweep_deg)

    def target(self) -> tuple[float, float, float]:
        """(heading_deg, radius_mm, sweep_deg): the arc as a NaoDrawArc-v0 target from its start."""
        return (self.heading_deg, float(self.radius_mm), float(self.sweep_deg))

    def to_dict(self) -> dict:
        return {
            "kind": "arc",
            "centre_mm": list(self.centre_mm),
            "radius_mm": self.radius_mm,
            "start_deg": self.start_deg,
            "sweep_deg": self.sweep_deg,
            "start_mm": self.start_mm.tolist(),
            "end_mm": self.end_mm.tolist(),
        }


@dataclass(frozen=True)
class Dot:
    """A dot on the sheet (mm): a subpath shorter than DOT_MM, or a round-capped point (a smiley's eye), drawn
    by putting the pen down and lifting it where it is."""

    at_mm: tuple[float, float]

    @property
    def start_mm(self) -> np.ndarray:
        return np.asarray(self.at_mm, float)

    @property
    def end_mm(self) -> np.ndarray:
        return np.asarray(self.at_mm, float)

    @property
    def length_mm(self) -> float:
        return 0.0

    def to_dict(self) -> dict:
        return {"kind": "dot", "at_mm": list(self.at_mm)}


DOT_MM = 0.5  # a path shorter than this is a dot

Primitive = Line | Arc | Dot


def primitive_points(p: Primitive, n: int = 200) -> np.ndarray:
    """Dense points (n, 2) mm along a line or an arc (a dot: its point n times)."""
    if isinstance(p, Arc):
        return p.points(n)
    return np.linspace(p.start_mm, p.end_mm, n)


def primitive_dict(p: Primitive) -> dict:
    return p.to_dict() if isinstance(p, (Arc, Dot)) else {"kind": "line", **p.to_dict()}


@dataclass(frozen=True)
class ArcConfig:
    line_tol_mm: float = 0.3
    arc_tol_mm: float = 0.35
    radius_mm: tuple[float, float] = (4.5, 25.0)  # thinning rounds a sharp corner to a radius of ~3 mm
    min_sweep_deg: float = 30.0
    min_bow_mm: float = 0.8  # an arc bowing less from its chord is a line (a camera bends straight lines ~0.6 mm)
    min_piece_mm: float = 1.5
    # exact: the path is a file's own geometry (an SVG, a font), not a thinned picture's: every piece is kept
    # (a short one is a short stroke, never dropped), a line runs between the path's own points, and no line is
    # taken for a thinning bridge along an arc
    exact: bool = False


# a file's geometry (SVG paths, font strokes) cut into pieces within 0.1 mm of it (an arc within 0.08 mm of its
# points 0.2 mm apart: between them a polyline's corners lie up to 0.02 mm farther); arcs of 1-25 mm radius, any
# sweep (one under the arc map's 3 mm is drawn as a joint path: drawing.short), other curves cut into chords
EXACT = ArcConfig(line_tol_mm=0.1, arc_tol_mm=0.08, radius_mm=(1.0, 25.0), min_sweep_deg=0.0, min_bow_mm=0.0,
                  min_piece_mm=0.0, exact=True)  # fmt: skip


FULL_CIRCLE_SLACK_DEG = 45.0  # an arc this close to 360 deg is a circle (thinning eats its junction)
# a path that makes more than CORNER_SHARE of its turn within CORNER_WINDOW of its length (at least 1.5 mm) is a
# corner, not an arc: two lines meeting at 140 deg fit a circle within tolerance once thinning has rounded the
# corner, but an arc turns evenly (0.3 of its sweep in any 0.3 of it). Paths under 4 mm are not judged.
CORNER_SHARE, CORNER_WINDOW = 0.6, 0.3


def turn_concentration(pts: np.ndarray) -> float:
    """The largest share of a path's total turn made within any CORNER_WINDOW of its length (1: all in one
    place; 0 for a path under 4 mm or that turns by less than 10 deg)."""
    seg = np.diff(pts, axis=0)
    step = np.linalg.norm(seg, axis=1)
    keep = step > 1e-9
    if keep.sum() < 3:
        return 0.0
    seg, step = seg[keep], step[keep]
    s = np.concatenate([[0.0], np.cumsum(step)])
    if s[-1] < 4.0:
        return 0.0
    window_mm = max(1.5, CORNER_WINDOW * s[-1])
    k = max(1, int(np.searchsorted(s, 1.0)))  # headings over ~1 mm chords: the skeleton's pixel steps cancel
    heading = np.unwrap(np.arctan2(*(pts[k:] - pts[:-k])[:, ::-1].T)) if len(pts) > k + 2 else None
    if heading is None:
        return 0.0
    total = abs(heading[-1] - heading[0])
    if total < np.radians(10.0):
        return 0.0
    at = s[: len(heading)] + 0.5 * (s[k : k + len(heading)] - s[: len(heading)])
    j = np.searchsorted(at, at + window_mm)
    j = np.minimum(j, len(heading) - 1)
    return float(np.max(np.abs(heading[j] - heading)) / total)


def _as_arc(pts: np.ndarray, closed: bool, cfg: ArcConfig) -> Arc | None:
    centre, r = fit_circle(pts)
    if not (cfg.radius_mm[0] * (1 - 1e-9) <= r <= cfg.radius_mm[1] * (1 + 1e-9)):  # a 25 mm circle is one
        return None
    r = float(np.clip(r, *cfg.radius_mm))
    if np.max(np.abs(np.linalg.norm(pts - centre, axis=1) - r)) > cfg.arc_tol_mm:
        return None
    ang = np.unwrap(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
    if np.any(np.diff(ang) * np.sign(ang[-1] - ang[0]) < -0.3):  # turns back: not one arc
        return None
    sweep = float(np.degrees(ang[-1] - ang[0]))
    if closed or (not cfg.exact and abs(abs(sweep) - 360.0) < FULL_CIRCLE_SLACK_DEG):  # a loop, or nearly one
        sweep = float(360.0 * np.sign(sweep))
    if abs(sweep) < cfg.min_sweep_deg or abs(sweep) > 360.0 + 1e-6:
        return None
    return Arc((float(centre[0]), float(centre[1])), r, float(np.degrees(ang[0])), sweep)


def _line_dev(pts: np.ndarray) -> float:
    a, b = fit_piece(pts)
    d = b - a
    n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-12)
    return float(np.max(np.abs((pts - a) @ n)))


def _fits(pts: np.ndarray, cfg: ArcConfig) -> Primitive | None:
    """The piece as a line (preferred) or an arc, if it is one within tolerance."""
    if len(pts) < 2:
        return None
    if len(pts) < 4 or _line_dev(pts) <= cfg.line_tol_mm:
        if cfg.exact:
            return _chord(pts, cfg)
        a, b = fit_piece(pts)
        return make_line(a, b)
    return _as_arc(pts, False, replace(cfg, min_sweep_deg=0.0))


def _chord(pts: np.ndarray, cfg: ArcConfig) -> Line | None:
    """The straight line between a piece's own ends, if every point of it lies within line_tol_mm of that
    segment (not only of its line: a corner just past the end would be cut off)."""
    a, b = pts[0], pts[-1]
    d = b - a
    t = np.clip((pts - a) @ d / max(float(d @ d), 1e-24), 0.0, 1.0)
    off = np.linalg.norm(pts - (a + t[:, None] * d), axis=1)
    return make_line(a, b) if off.max() <= cfg.line_tol_mm else None


def _corner_lines(pts: np.ndarray, cfg: ArcConfig) -> list[Line]:
    """The two lines of a path that turns in one place: split where it is farthest from its chord."""
    chord = pts[-1] - pts[0]
    normal = np.array([-chord[1], chord[0]]) / max(np.linalg.norm(chord), 1e-12)
    k = int(np.clip(np.argmax(np.abs((pts - pts[0]) @ normal)), 2, len(pts) - 3))
    halves = (pts[: k + 1], pts[k:])
    return [make_line(*fit_piece(h)) for h in halves if _path_len(h) >= cfg.min_piece_mm]


def _split(pts: np.ndarray, cfg: ArcConfig) -> list[Primitive]:
    """Greedy growth: from the path's start, the longest piece that is a line or an arc, then on from its end."""
    out, i, n = [], 0, len(pts)
    while i < n - 1:
        lo, step = i + 1, 4
        while lo + step < n and _fits(pts[i : lo + step + 1], cfg) is not None:  # gallop, then bisect
            lo, step = lo + step, step * 2
        hi = min(lo + step, n - 1)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if _fits(pts[i : mid + 1], cfg) is not None else (lo, mid)
        if hi == n - 1 and _fits(pts[i:], cfg) is not None:
            lo = hi
        piece = _fits(pts[i : lo + 1], cfg)
        if cfg.exact:
            out.append(piece)
            i = lo
            continue
        if isinstance(piece, Arc) and (abs(piece.sweep_deg) < cfg.min_sweep_deg or piece.bow_mm < cfg.min_bow_mm):
            piece = make_line(*fit_piece(pts[i : lo + 1]))
        corner = isinstance(piece, Arc) and abs(piece.sweep_deg) < 120.0
        if corner and turn_concentration(pts[i : lo + 1]) > CORNER_SHARE:
            out += _corner_lines(pts[i : lo + 1], cfg)  # a rounded corner between two lines
        elif piece is not None and _path_len(pts[i : lo + 1]) >= cfg.min_piece_mm:
            out.append(piece)
        i = lo
    return out


def covered_by_arcs(line: Line, arcs: list[Arc], tol_mm: float) -> bool:
    """A line that runs along an arc (a bridge thinning made where two curves touch) adds nothing."""
    pts = primitive_points(line, 5)
    # along the arc itself, not anywhere on its circle: the rest of a curve whose arc was found only in part is
    # no bridge
    return any(np.all(_to_arc_mm(pts, a) <= tol_mm) for a in arcs) or (
        len(arcs) > 0
        and line.length_mm < 2 * tol_mm + 3.0
        and min(min(np.linalg.norm(a.points(100) - q, axis=1).min() for a in arcs) for q in pts[[0, -1]]) < tol_mm
    )


def _to_arc_mm(pts: np.ndarray, arc: Arc) -> np.ndarray:
    """Each point's distance to the arc (its points 0.25 mm apart or closer)."""
    on = arc.points(max(16, int(np.ceil(arc.length_mm / 0.25)) + 1))
    return np.min(np.linalg.norm(pts[:, None, :] - on[None], axis=2), axis=1)


def _path_len(pts: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def _join_arcs(prims: list[Primitive], cfg: ArcConfig, pts_of) -> list[Primitive]:
    """Consecutive arcs of one circle (a split inside a steady curvature) become one arc."""
    out: list[Primitive] = []
    for p in prims:
        if out and isinstance(p, Arc) and isinstance(out[-1], Arc):
            merged = _as_arc(np.vstack([pts_of(out[-1]), pts_of(p)]), False, cfg)
            if merged is not None and abs(merged.sweep_deg) >= abs(out[-1].sweep_deg):
                out[-1] = merged
                continue
        out.append(p)
    return out


def split_path(points_mm: np.ndarray, closed: bool = False, cfg: ArcConfig = ArcConfig()) -> list[Primitive]:
    """Lines and arcs of one path (k, 2) mm, in path order (a path shorter than DOT_MM: a Dot); closed: the path
    is a loop."""
    pts = np.asarray(points_mm, dtype=float).reshape(-1, 2)
    if len(pts) == 1 or _path_len(pts) < DOT_MM:
        return [Dot(tuple(float(v) for v in pts.mean(axis=0)))]
    if closed and len(pts) >= 8:
        whole = _as_arc(np.vstack([pts, pts[:1]]), True, cfg)
        if whole is not None:
            return [whole]
        # open the loop at its point farthest from its centroid: a corner where it has one (a D's)
        k = int(np.argmax(np.linalg.norm(pts - pts.mean(axis=0), axis=1)))
        pts = np.vstack([pts[k:], pts[: k + 1]])
    if cfg.exact:  # the greedy pieces are already the longest that fit; a join would test the arcs, not the path
        return _split(pts, cfg)
    prims = _join_arcs(_split(pts, cfg), cfg, lambda a: a.points(40) if isinstance(a, Arc) else primitive_points(a, 20))
    arcs = [p for p in prims if isinstance(p, Arc)]
    return [p for p in prims if isinstance(p, Arc) or not covered_by_arcs(p, arcs, 2 * cfg.arc_tol_mm)]


def tidy_lines(curve_lines: list[Line], arcs: list[Arc], cfg: ArcConfig = ArcConfig()) -> list[Line]:
    """Lines found on curved paths: collinear pieces joined (a loop opened on a line), bridges along arcs dropped."""
    from cpgdraw.perception.lines import LineConfig, merge_collinear

    pieces = [np.array([ln.start_mm, ln.end_mm]) for ln in curve_lines]
    merged = [make_line(*p) for p in merge_collinear(pieces, 1.0, LineConfig())]
    return [ln for ln in merged if not covered_by_arcs(ln, arcs, 2 * cfg.arc_tol_mm)]


def primitive_segments(prims, step_mm: float = 0.5) -> np.ndarray:
    """Every primitive as fine straight segments (m, 2, 2) mm, for metrics made for lines."""
    out = []
    for p in prims:
        if isinstance(p, Arc):
            pts = p.points(max(8, int(np.ceil(p.length_mm / step_mm)) + 1))
            out.append(np.stack([pts[:-1], pts[1:]], axis=1))
        elif isinstance(p, Dot):
            out.append(np.array([[p.at_mm, p.at_mm]], float))
        else:
            out.append(np.array([[p.start_mm, p.end_mm]]))
    return np.concatenate(out) if out else np.zeros((0, 2, 2))


def arc_as_chords(arc: Arc, chord_mm: float = 6.0) -> list[Line]:
    """An arc as a polyline of equal straight chords about chord_mm long (at least one)."""
    n = max(1, int(round(arc.length_mm / chord_mm)))
    pts = arc.point_at(np.linspace(0, 1, n + 1))
    return [make_line(a, b) for a, b in zip(pts[:-1], pts[1:])]
