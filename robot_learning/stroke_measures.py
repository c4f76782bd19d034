"""What the robot measures of one learning stroke, from its camera's ink and its encoders (sheet mm).

A line's ends (the ink's end caps, or the encoders through an arm model) and its signed chord deviations at
1/4, 1/2, 3/4; an arc's circle (geometric least-squares fit). `planned_path` is a stroke's path as planned,
which `robot_learning.board` uses to place strokes apart on the board.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.assets.geometry import fit_circle
from cpgdraw.envs.measure import LineMeasure, wrap_deg
from cpgdraw.perception.stroke_meter import SeenStroke

DEVIATION_AT = (0.25, 0.5, 0.75)  # as envs.measure: where along the chord the deviation is read


@dataclass(frozen=True)
class Stroke:
    """One learning stroke as the robot measured it (sheet mm)."""

    start_mm: np.ndarray
    end_mm: np.ndarray
    deviation_mm: np.ndarray  # (3,) at 1/4, 1/2, 3/4 of the chord, +: left of start -> end; NaN: not seen
    points_mm: np.ndarray  # the ink the camera saw
    seen_ends_mm: np.ndarray  # (2, 2) the ends of the camera's ink (its end caps), whatever measured start_mm
    visible: bool = True  # placed where the camera sees all of it (not among old ink)

    @property
    def length_mm(self) -> float:
        return float(np.linalg.norm(self.end_mm - self.start_mm))

    @property
    def angle_deg(self) -> float:
        d = self.end_mm - self.start_mm
        return float(wrap_deg(np.degrees(np.arctan2(d[1], d[0])))) if self.length_mm > 0 else 0.0


@dataclass(frozen=True)
class SeenArc:
    """One arc stroke as the robot measured it (sheet mm); NaN where nothing measured it."""

    start_mm: np.ndarray
    end_mm: np.ndarray
    centre_mm: np.ndarray
    radius_mm: float


def ink_ends(seen: SeenStroke) -> tuple[np.ndarray, np.ndarray]:
    """The pen path's ends in the seen ink: along the ink's principal axis half an ink width in from its
    extremes, across it where the ink's end caps are (so a bowed stroke's chord is its ends', not its axis')."""
    pts = seen.points_mm
    if seen.length_mm <= 0 or len(pts) < 4:
        return seen.start_mm, seen.end_mm
    axis = (seen.end_mm - seen.start_mm) / seen.length_mm
    t = (pts - seen.start_mm) @ axis
    ends = []
    for anchor, near in ((seen.start_mm, t <= np.min(t) + 0.8), (seen.end_mm, t >= np.max(t) - 0.8)):
        cap = pts[near]
        across = (cap - anchor) - np.outer((cap - anchor) @ axis, axis)
        ends.append(anchor + np.mean(across, axis=0))
    return ends[0], ends[1]


def planned_path(aim) -> tuple[np.ndarray, np.ndarray]:
    """A stroke's planned path from its start, (n, 2) mm every ~0.4 mm, and the length along it (n,): aim is
    (angle_deg, length_mm) of a straight line, or the path itself as (k, 2) offsets from the start."""
    a = np.asarray(aim, dtype=float)
    if a.shape == (2,):
        length = max(float(a[1]), 1.0)
        t = np.linspace(0.0, length, max(3, int(length / 0.4)))
        return t[:, None] * np.array([np.cos(np.radians(a[0])), np.sin(np.radians(a[0]))]), t
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(a, axis=0), axis=1))])
    t = np.linspace(0.0, max(s[-1], 1e-6), max(3, int(s[-1] / 0.4)))
    return np.column_stack([np.interp(t, s, a[:, 0]), np.interp(t, s, a[:, 1])]), t


def chord_deviations(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed distances (3,) of ink points from the chord a -> b at 1/4, 1/2, 3/4 (+: left of a -> b): the
    median across-chord offset of the points within 0.5 mm (along the chord) of each station."""
    out = np.full(len(DEVIATION_AT), np.nan)
    length = float(np.linalg.norm(b - a))
    if length <= 0 or len(points) < 4:
        return out
    d = (b - a) / length
    rel = points - a
    along, cross = rel @ d, rel[:, 1] * d[0] - rel[:, 0] * d[1]
    for k, f in enumerate(DEVIATION_AT):
        near = np.abs(along - f * length) <= 0.5
        out[k] = float(np.median(cross[near])) if near.any() else np.nan
    return out


def stroke_of(seen: SeenStroke, visible: bool, encoder_ends=None) -> Stroke:
    """A stroke's measure: ends from the encoders when given, else from the camera's ink; deviations from the
    camera's ink against the camera's own chord, when the stroke was placed where the camera sees it all."""
    a, b = ink_ends(seen)
    deviation = chord_deviations(seen.points_mm, a, b) if visible else np.full(len(DEVIATION_AT), np.nan)
    seen_ends = np.array([a, b], dtype=float)
    if encoder_ends is not None:
        a, b = (np.asarray(e, float) for e in encoder_ends)
    elif not visible:
        a = b = np.asarray(seen.start_mm, float)  # nothing measured the stroke
    return Stroke(np.asarray(a, float), np.asarray(b, float), deviation, seen.points_mm, seen_ends, visible)


def seen_circle(points_mm: np.ndarray) -> tuple[np.ndarray, float]:
    """The circle (centre (2,), radius mm) of an arc's seen ink: the geometric least-squares fit (distances
    to the circle), started from Kasa's algebraic one, which a short, thick band of ink pulls inwards."""
    pts = np.asarray(points_mm, dtype=float)
    centre, radius = fit_circle(pts)
    from scipy.optimize import least_squares  # here: scipy.optimize is a quarter second of every start

    fit = least_squares(lambda x: np.linalg.norm(pts - x[:2], axis=1) - x[2], [*centre, radius])
    return fit.x[:2], float(fit.x[2])


def seen_measure(strokes: list[Stroke]) -> LineMeasure:
    """The measured strokes as a LineMeasure (as envs.measure gives the simulator's); straightness is the
    largest chord deviation seen (NaN where unseen)."""
    dev = np.array([s.deviation_mm for s in strokes]).reshape(-1, 3)
    return LineMeasure(
        start_mm=np.array([s.start_mm for s in strokes]).reshape(-1, 2),
        end_mm=np.array([s.end_mm for s in strokes]).reshape(-1, 2),
        angle_deg=np.array([s.angle_deg for s in strokes]),
        length_mm=np.array([s.length_mm for s in strokes]),
        straightness_mm=np.abs(dev).max(axis=1) if len(dev) else np.zeros(0),
        deviation_mm=dev,
        n_inked=np.array([len(s.points_mm) for s in strokes]),
        traces=[s.points_mm for s in strokes],
    )
