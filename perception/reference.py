"""The figure as given: what a drawing is scored against, never our own reading of it.

A `Reference` is the figure's geometry on the sheet (mm) as its source gives it, in parts (a subpath of an SVG,
a true line or arc of a built-in figure, one connected stroke of a picture's skeleton), each sampled at most
`STEP_MM` apart, with the segments (m, 2, 2) that measure distances to it exactly (a dot is a zero-length
segment). Its kinds:

  "svg"        an SVG file's own shapes, sampled from the file by svgelements (not the lines and arcs parsed)
  "font"       a text's glyph strokes as its Hershey font gives them (`perception.hershey`)
  "figure"     a built-in figure's true lines and arcs
  "skeleton"   a picture's or photo's dark strokes, thinned (not the lines perception fitted to them)
  "primitives" lines and arcs handed over directly: they are the figure

`not_drawn` names the parts that the strokes to be drawn leave out (a dot the parser dropped, a line too short
to draw), so that a drawing says what it did not draw and its metrics count it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from cpgdraw.perception.binarize import ink_mask
from cpgdraw.perception.evaluate import _segment_distances, ink_metrics, sample_lines
from cpgdraw.perception.skeleton import skeletonize

STEP_MM = 0.25
KINDS = ("svg", "font", "figure", "skeleton", "primitives")


@dataclass(frozen=True)
class Reference:
    kind: str
    parts: tuple[np.ndarray, ...] = field(repr=False)  # each (k, 2) sheet mm, points <= STEP_MM apart
    segments: np.ndarray = field(repr=False)  # (m, 2, 2) sheet mm
    lengths: tuple[float, ...] = ()  # each part's length, mm (0 for a dot)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"a reference's kind is one of {', '.join(KINDS)}, got {self.kind!r}")

    @property
    def points(self) -> np.ndarray:
        return np.concatenate(self.parts) if self.parts else np.zeros((0, 2))

    @classmethod
    def from_segments(cls, segments, kind: str = "figure") -> Reference:
        """Each segment (m, 2, 2) one part (a figure's true lines, or a curve's fine chords)."""
        seg = np.asarray(segments, float).reshape(-1, 2, 2)
        lengths = tuple(float(v) for v in np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1))
        return cls(kind, tuple(sample_lines(s[None], STEP_MM) for s in seg), seg, lengths)

    @classmethod
    def from_polylines(cls, polylines: list, kind: str) -> Reference:
        """Each polyline (k, 2) one part; a single point is a dot."""
        parts, segs, lengths = [], [], []
        for p in polylines:
            p = np.asarray(p, float).reshape(-1, 2)
            if len(p) == 0:
                continue
            s = np.stack([p[:-1], p[1:]], axis=1) if len(p) > 1 else np.stack([p, p], axis=1)
            parts.append(sample_lines(s, STEP_MM))
            segs.append(s)
            lengths.append(_length(s))
        return cls(kind, tuple(parts), np.concatenate(segs) if segs else np.zeros((0, 2, 2)), tuple(lengths))

    def scaled(self, factor: float) -> Reference:
        """The same figure scaled about the sheet's corner (a picture fitted to a smaller sheet)."""
        f = float(factor)
        return Reference(self.kind, tuple(p * f for p in self.parts), self.segments * f,
                         tuple(v * f for v in self.lengths))  # fmt: skip

    def measure(self, traces: list, ordered: bool | list[bool] = True, tol_mm: float = 2.0) -> dict:
        """Ink (a list of strokes' traces) against this figure: `perception.evaluate.ink_metrics`, the measure
        of every report (ordered: time-ordered traces, resampled along them; else a camera's pixels)."""
        flags = [ordered] * len(traces) if isinstance(ordered, bool) else list(ordered)
        return ink_metrics(traces, flags, self.points, self.segments, tol_mm=tol_mm)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "parts": len(self.parts), "length_mm": float(sum(self.lengths))}


def _length(segments: np.ndarray) -> float:
    return float(np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1).sum()) if len(segments) else 0.0


def skeleton_reference(mask: np.ndarray, pixel_to_mm, px_mm: float) -> Reference:
    """The thinned dark strokes of an ink mask (rows down), one part per connected stroke, each pixel a point
    (pixel_to_mm: (k, 2) (u, v) pixels -> sheet mm; px_mm: a pixel's size, mm)."""
    skel = skeletonize(mask)
    n, labels = cv2.connectedComponents(skel.astype(np.uint8), connectivity=8)
    parts = []
    for k in range(1, n):
        v, u = np.nonzero(labels == k)
        parts.append(pixel_to_mm(np.column_stack([u, v]).astype(float)))
    pts = np.concatenate(parts) if parts else np.zeros((0, 2))
    lengths = tuple(len(p) * px_mm for p in parts)
    return Reference("skeleton", tuple(parts), np.stack([pts, pts], axis=1), lengths)


def picture_reference(picture: np.ndarray, sheet_mm) -> Reference:
    """The skeleton of a flat picture's dark strokes (the picture covers the sheet: pixel (u, v) of a w x h
    picture is sheet point (u W / w, (1 - v / h) H))."""
    h, w = picture.shape[:2]
    sx, sy = float(sheet_mm[0]) / w, float(sheet_mm[1]) / h
    mask = ink_mask(np.ascontiguousarray(picture[..., :3]), px_per_mm=1.0 / sx)
    to_mm = lambda uv: np.column_stack([uv[:, 0] * sx, float(sheet_mm[1]) - uv[:, 1] * sy])  # noqa: E731
    return skeleton_reference(mask, to_mm, sx)


def not_drawn(reference: Reference, drawn_segments, tol_mm: float = 0.5, min_mm: float = 0.5) -> list[str]:
    """The parts of the figure the planned strokes leave out, each named: a dot, or a stretch of at least min_mm
    farther than tol_mm from every stroke to be drawn (drawn_segments (m, 2, 2), the plan's, not the ink)."""
    drawn = np.asarray(drawn_segments, float).reshape(-1, 2, 2)
    out = []
    for k, (part, length) in enumerate(zip(reference.parts, reference.lengths)):
        off = part[_segment_distances(part, drawn) > tol_mm] if len(drawn) else part
        if not len(off):
            continue
        where = np.round(off.mean(axis=0), 1).tolist()
        missing = length * len(off) / len(part)
        if length < min_mm and len(off) == len(part):
            out.append(f"part {k} of the figure, a dot at {where} mm, is not drawn")
        elif missing >= min_mm:
            out.append(f"part {k} of the figure: {missing:.1f} of its {length:.1f} mm, near {where} mm, is not drawn")
    return out
