"""What a drawing is scored against, and how: the figure as given (`perception.reference`), the parts of it no
stroke is planned for, and the one measure of every report (`figure_metrics`) on each stroke's ink: the
physics' trace where the robot is simulated (evaluation only), else what its camera saw."""

from __future__ import annotations

import numpy as np

from cpgdraw.drawing.seeing import Picture, Primitives
from cpgdraw.perception import Perception, primitive_segments
from cpgdraw.perception.reference import Reference, not_drawn, picture_reference, skeleton_reference


def reference_of(figure, seen: Perception, sheet_mm) -> Reference:
    """The figure as given, when no reference was: a Primitives' own (an SVG file's geometry) or its items; a
    Picture's dark strokes, thinned; a Photo's or the sheet's, thinned as the camera saw them."""
    if isinstance(figure, Primitives):
        return figure.reference or Reference.from_segments(primitive_segments(figure.items), "primitives")
    if isinstance(figure, Picture):
        return picture_reference(np.asarray(figure.image), sheet_mm)
    rect = seen.rectifier
    return skeleton_reference(seen.skeleton, rect.pixel_to_mm, float(sheet_mm[0]) / seen.skeleton.shape[1])


# how far from every stroke to be drawn, and over how much of it, a part of the figure is named as not drawn:
# a thinned picture's corners and ends have spurs of about the line's half width
_NOT_DRAWN = {"svg": {"tol_mm": 0.5, "min_mm": 0.5}, "font": {"tol_mm": 0.5, "min_mm": 0.5},
              "figure": {"tol_mm": 0.5, "min_mm": 0.5},
              "primitives": {"tol_mm": 0.5, "min_mm": 0.5}, "skeleton": {"tol_mm": 1.0, "min_mm": 1.5}}  # fmt: skip


def parts_not_drawn(reference: Reference, seen: Perception) -> list[str]:
    """The warnings naming each part of the figure that none of the perceived (or parsed) lines and arcs
    covers: what perception or a parser dropped (what the drawing then skips is named where it is skipped)."""
    return not_drawn(reference, primitive_segments(seen.primitives), **_NOT_DRAWN[reference.kind])


LANDS_OFF_MM = 1.0  # a stroke whose start or end lands farther off is named in the summary


def ink_of(stroke: dict) -> tuple[list, bool, dict]:
    """(a stroke's ink, whether it is time-ordered, the record its end errors are in): the physics' trace
    where the robot is simulated (evaluation only), else what the camera saw (unordered pixels)."""
    truth = stroke.get("truth")
    if truth is not None:
        return truth["trace_mm"], True, truth
    return stroke["trace_mm"], False, stroke


def _or_nan(v) -> float:
    return float("nan") if v is None else float(v)


def figure_metrics(strokes: list[dict], reference: Reference, probes: list[dict] = ()) -> dict:
    """Every report's measure of a drawing against the figure as given (`perception.evaluate.ink_metrics`:
    coverage, precision, chamfer, p95 and max from the ink resampled every 0.25 mm along each stroke), the
    strokes' start and end errors (mean, max, and how many land more than LANDS_OFF_MM off). A part of the
    figure that was not drawn counts against coverage and the worst places, as the figure is the reference. The
    probes' ink (dots put down to see where the pen lands) counts with the strokes'; their ends do not."""
    inks = [ink_of(s) for s in strokes]
    laid = inks + [ink_of(p) for p in probes]
    out = reference.measure([t for t, _, _ in laid], [o for _, o, _ in laid])
    ends = np.array([[_or_nan(r.get("start_error_mm")), _or_nan(r.get("end_error_mm"))] for _, _, r in inks],
                    float).reshape(-1, 2)  # fmt: skip
    for k, name in enumerate(("start", "end")):
        e = ends[np.isfinite(ends[:, k]), k]
        out[f"{name}_error_mm"] = {"mean": float(e.mean()) if len(e) else float("nan"),
                                   "max": float(e.max()) if len(e) else float("nan")}  # fmt: skip
    out["strokes_off"] = int(np.sum(np.nan_to_num(ends, nan=0.0).max(axis=1) > LANDS_OFF_MM)) if len(ends) else 0
    return out
