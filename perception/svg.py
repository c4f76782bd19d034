"""SVG input: the paths of a drawing (lines, arcs, Bezier curves) straight into lines and arcs, no camera.

The SVG's viewBox covers the sheet as a PNG does: its top-left corner is the sheet's far-left corner
(x right, y down in the SVG; x right, y away from the robot on the sheet). Every visible shape (stroked or
filled: an icon set's invisible frame is not part of the figure) is sampled every `SAMPLE_MM` and split by
`perception.primitives.split_path` with `EXACT`: a circular arc comes out as one arc, a curve that is not
circular (a Bezier) as arcs and lines each within 0.1 mm of it, a subpath shorter than 0.5 mm as a dot;
nothing is dropped. Parsing (paths, shapes, transforms, viewBox) is svgelements'.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception.primitives import EXACT, ArcConfig, Primitive, split_path

SAMPLE_MM = 0.2


def _subpaths(shape) -> list[tuple[list, bool]]:
    """(segments, closed) of each subpath of an svgelements shape."""
    import svgelements as se

    out, current, closed = [], [], False
    for seg in se.Path(shape):
        if isinstance(seg, se.Move):
            if current:
                out.append((current, closed))
            current, closed = [], False
        elif isinstance(seg, se.Close):
            if seg.start is not None and seg.end is not None and seg.start != seg.end:
                current.append(se.Line(seg.start, seg.end))
            closed = True
        else:
            current.append(seg)
    if current:
        out.append((current, closed))
    return out


def _visible(shape) -> bool:
    """The shape leaves a mark: it is stroked, or filled (its outline is drawn). An icon set's invisible frame
    (stroke and fill "none", Tabler's 24 x 24 square) and hidden shapes are not part of the figure."""
    painted = any(c is not None and c.value is not None and c.alpha > 0 for c in (shape.stroke, shape.fill))
    return painted and shape.values.get("visibility", "visible") != "hidden" and shape.values.get("display") != "none"


def _has_size(path: Path) -> bool:
    """The root element names its extent: a viewBox, or both width and height (svgelements would assume one)."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return True  # svgelements has parsed it; its own reading stands
    return "viewBox" in root.attrib or {"width", "height"} <= set(root.attrib)


ASPECT_TOLERANCE = 0.02  # as perception.images.check_aspect
MAX_PATH_SHEETS = 20.0  # paths longer in all than this many sheet perimeters lie far outside the viewBox


@dataclass(frozen=True)
class SvgLimits:
    """How much of an SVG is read, checked from its segments' lengths and counts before anything is sampled
    (sampling and fitting cost ~0.1 s per 1,000 mm and per 100 subpaths): a file over them is refused.
    max_sheets: the paths' total length on the sheet, in sheet perimeters (20: 4.8 m on the 60 x 60 sheet);
    max_subpaths, max_segments: counts over the whole file. `cpgdraw serve-web` takes tighter ones."""

    max_sheets: float = MAX_PATH_SHEETS
    max_subpaths: int = 5000
    max_segments: int = 50_000


class SvgTooLarge(CpgdrawError):
    """An SVG over its `SvgLimits`: what it would cost, not what it is, is the trouble."""


def read_svg(path: str | Path, sheet_mm, config: ArcConfig = EXACT, limits: SvgLimits = SvgLimits()) -> list[Primitive]:
    """Lines, arcs and dots (sheet mm) of every visible path and shape of an SVG file, within 0.1 mm of its
    geometry (`perception.primitives.EXACT`); CpgdrawError if it has none, if its
    viewport has another aspect than the sheet (it is never stretched, as a PNG is not); SvgTooLarge if its
    paths are longer or more than `limits` allow (checked before they are sampled)."""
    svg, scale, h_mm, max_mm = _parsed(Path(path), sheet_mm, limits)
    try:
        prims = _primitives(svg, scale, h_mm, max_mm, config, path, limits)
    except CpgdrawError:
        raise
    except (OverflowError, ValueError, ZeroDivisionError) as e:
        raise CpgdrawError(f"{path} has coordinates cpgdraw cannot use ({e})") from None
    if not prims:
        raise CpgdrawError(f"{path} has no paths or shapes to draw")
    return prims


def _parsed(path: Path, sheet_mm, limits: SvgLimits = SvgLimits()):
    """(the parsed SVG, the scale from its viewport to sheet mm, the sheet's height, the longest path allowed)."""
    try:
        import svgelements as se
    except ImportError as e:  # a declared dependency; only a broken install lacks it
        raise CpgdrawError("reading SVG needs svgelements (pip install svgelements)") from e
    path = Path(path)
    if not path.exists():
        raise CpgdrawError(f"{path} does not exist")
    try:
        svg = se.SVG.parse(str(path), reify=True)
    except Exception as e:  # svgelements raises many kinds on malformed XML
        raise CpgdrawError(f"{path} is not a readable SVG file: {e}") from None
    if not _has_size(path):
        raise CpgdrawError(f"{path} has no viewBox, nor width and height: what part of it covers the sheet is unknown")
    # coordinates are in the viewport (width x height; the viewBox fills it, or is it)
    width, height = float(svg.width), float(svg.height)
    if not (width > 0 and height > 0):
        raise CpgdrawError(f"{path} has an empty viewport ({width:g} x {height:g})")
    w_mm, h_mm = (float(v) for v in sheet_mm)
    if not (np.isfinite(width) and np.isfinite(height)):
        raise CpgdrawError(f"{path} has a viewport of {width:g} x {height:g}: not finite")
    if abs((width / height) / (w_mm / h_mm) - 1.0) > ASPECT_TOLERANCE:
        raise CpgdrawError(
            f"{path} is {width:g} x {height:g} (aspect {width / height:.3f}) but the sheet is {w_mm:g} x {h_mm:g} mm "
            f"(aspect {w_mm / h_mm:.3f}); give --sheet-mm in the drawing's aspect, or change its viewBox"
        )
    return svg, np.array([w_mm / width, -h_mm / height]), h_mm, 2 * (w_mm + h_mm) * limits.max_sheets


def _primitives(svg, scale, h_mm: float, max_mm: float, config: ArcConfig, path, limits: SvgLimits) -> list[Primitive]:
    prims: list[Primitive] = []
    for mm, closed in _sampled(svg, scale, h_mm, max_mm, path, limits):
        prims += split_path(mm, closed, config)  # a dot is a Dot
    return prims


def _measured(svg, scale: np.ndarray, max_mm: float, path, limits: SvgLimits) -> list:
    """[(segments, closed, [length mm of each])] of every visible subpath, its lengths and counts within
    `limits`: SvgTooLarge (nothing sampled yet) if not."""
    import svgelements as se

    out, total_mm, segments_seen = [], 0.0, 0
    for shape in svg.elements():
        if not isinstance(shape, se.Shape) or not _visible(shape):
            continue
        for segments, closed in _subpaths(shape):
            segments_seen += len(segments)
            if len(out) >= limits.max_subpaths or segments_seen > limits.max_segments:
                raise SvgTooLarge(f"{path} has over {limits.max_subpaths} subpaths or {limits.max_segments} "
                                  "segments: more than cpgdraw reads from one file")  # fmt: skip
            lengths = [float(seg.length() or 0.0) * float(np.abs(scale).max()) for seg in segments]
            total_mm += sum(lengths)
            if not (np.isfinite(total_mm) and total_mm <= max_mm):
                raise SvgTooLarge(f"{path}: its paths are over {max_mm:g} mm long on the sheet, more than a "
                                  "figure on it can be: its coordinates lie far outside the viewBox, or it is "
                                  "too large a drawing")  # fmt: skip
            out.append((segments, closed, lengths))
    return out


def _sampled(svg, scale: np.ndarray, h_mm: float, max_mm: float, path,
             limits: SvgLimits = SvgLimits()) -> list[tuple[np.ndarray, bool]]:  # fmt: skip
    """(points (k, 2) sheet mm every <= SAMPLE_MM, closed) of every subpath of every shape, sampled by
    svgelements once all are measured; a zero-length subpath (a dot) is its one point."""
    out = []
    for segments, closed, lengths in _measured(svg, scale, max_mm, path, limits):
        pts = []
        for seg, length_mm in zip(segments, lengths):
            n = max(2, int(np.ceil(length_mm / SAMPLE_MM)) + 1)
            xy = np.array([[p.x, p.y] for p in (seg.point(v) for v in np.linspace(0.0, 1.0, n))], dtype=float)
            pts.append(xy if not pts else xy[1:])
        if not pts:
            continue
        mm = np.vstack(pts) * scale + [0.0, h_mm]
        if len(mm) > 2 and np.linalg.norm(mm[0] - mm[-1]) < 1e-6:
            mm, closed = mm[:-1], True  # a path that ends where it began is a loop, with or without a "z"
        if np.ptp(mm, axis=0).max() < 1e-9:
            mm = mm[:1]  # a dot
        out.append((mm, closed))
    return out


def svg_reference(path: str | Path, sheet_mm, limits: SvgLimits = SvgLimits()):
    """The SVG's own geometry on the sheet (`perception.reference.Reference`, kind "svg"): every subpath of
    every shape as svgelements samples it from the file (closed ones closed), dots as points; what a drawing
    of it is scored against, whatever the parser made of it."""
    from cpgdraw.perception.reference import Reference

    svg, scale, h_mm, max_mm = _parsed(Path(path), sheet_mm, limits)
    parts = [np.vstack([mm, mm[:1]]) if closed and len(mm) > 2 else mm
             for mm, closed in _sampled(svg, scale, h_mm, max_mm, path, limits)]  # fmt: skip
    return Reference.from_polylines(parts, "svg")
