"""extract_lines: camera image of the sheet -> straight lines in sheet mm (paper 5.1-5.2)."""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception.binarize import ink_mask, paper_ratio
from cpgdraw.perception.homography import Rectifier, rectifier
from cpgdraw.perception.lines import Line, LineConfig, close_corners, make_line, merge_collinear, segment_lines
from cpgdraw.perception.markers import find_markers
from cpgdraw.perception.primitives import Arc, ArcConfig, Dot, covered_by_arcs, split_path, tidy_lines
from cpgdraw.perception.refine import refine_lines
from cpgdraw.perception.skeleton import segments, skeletonize


@dataclass
class Perception:
    """Every intermediate result, for plots and debugging."""

    markers_px: np.ndarray
    rectifier: Rectifier
    sheet_rgb: np.ndarray
    ink: np.ndarray
    skeleton: np.ndarray
    lines: list[Line] = field(default_factory=list)
    arcs: list[Arc] = field(default_factory=list)
    dots: list[Dot] = field(default_factory=list)

    @property
    def primitives(self) -> list:
        return [*self.lines, *self.arcs, *self.dots]


MAX_SHEET_MM = 400.0  # at 8 px/mm a 3200 px rectified sheet; larger ones cost minutes and gigabytes
MAX_IMAGE_PX = 8192  # the longest image side perceived
MAX_RECTIFIED_PX = 1600  # the rectified sheet's longest side: 8 px/mm up to 200 mm sheets, coarser beyond
# ink_mask's hysteresis: the lines' ends are found in it (a line's end fades to grey). Thinned from it instead of
# the dark ink, a 320 x 240 photo's 1-2 px lines did no better (45/48 photos either way, sheet at 40-55% of the
# frame) and the robot camera's small arcs joined their neighbours
FAINT_INK = 0.8
MAX_INK_SHARE = 0.3  # a line drawing covers a small part of its sheet; more is noise or a dark picture


def check_image(image_rgb) -> np.ndarray:
    image = np.asarray(image_rgb)
    if image.ndim != 3 or image.shape[2] not in (3, 4) or image.shape[0] < 16 or image.shape[1] < 16:
        raise CpgdrawError(f"expected an RGB image of at least 16 x 16 pixels, got shape {image.shape}")
    if max(image.shape[:2]) > MAX_IMAGE_PX:
        raise CpgdrawError(f"the image is {image.shape[1]} x {image.shape[0]} px; at most {MAX_IMAGE_PX} px a side")
    if image.dtype != np.uint8:
        raise CpgdrawError(f"expected an 8-bit RGB image, got dtype {image.dtype}")
    return np.ascontiguousarray(image[..., :3])


def perceive(
    image_rgb,
    sheet_mm=DEFAULT_SHEET_MM,
    px_per_mm: float = 8.0,
    config: LineConfig = LineConfig(),
    arcs: ArcConfig | None = ArcConfig(),
) -> Perception:
    """Markers -> homography (eq 13) -> rectified sheet -> ink -> thinning -> segments -> lines (eq 14),
    and circular arcs where a segment curves steadily (arcs=None: lines only, as the paper)."""
    image = check_image(image_rgb)
    w, h = (float(v) for v in sheet_mm)
    if not (0 < w <= MAX_SHEET_MM and 0 < h <= MAX_SHEET_MM):  # also refuses nan and inf
        raise CpgdrawError(f"sheet_mm must be two sizes in (0, {MAX_SHEET_MM:g}] mm, got {sheet_mm}")
    px_per_mm = min(px_per_mm, MAX_RECTIFIED_PX / max(w, h))  # a large sheet is rectified more coarsely
    markers = find_markers(image, sheet_mm=(w, h))
    source = source_px_per_mm(markers, (w, h))
    arcs = None if arcs is None else for_resolution(arcs, source)
    rect = rectifier(markers, (w, h), px_per_mm)
    sheet = rect.warp(image)
    ratio = paper_ratio(sheet, px_per_mm)
    ink, skel = _bridged(ink_mask(sheet, px_per_mm, ratio=ratio), px_per_mm, source)
    whole = ink_mask(sheet, px_per_mm, faint=FAINT_INK, ratio=ratio)
    if ink.mean() > MAX_INK_SHARE:
        raise CpgdrawError(
            f"{100 * ink.mean():.0f}% of the sheet reads as ink: not a line drawing (dark paper, or no sheet in view?)"
        )
    skel = skeletonize(ink) if skel is None else skel
    segs, junctions_rc = segments(skel)
    junctions_xy = junctions_rc[:, ::-1] if len(junctions_rc) else np.zeros((0, 2))
    spur = config.spur_mm * px_per_mm
    segs = [s for s in segs if not (len(s.pixels) < spur and -1 in s.end_nodes)]  # thinning's spurs at line ends
    segs, found_arcs, curve_lines = _curved_segments(segs, rect, arcs)
    pieces = [p for s in segs for p in segment_lines(s, junctions_xy, px_per_mm, config)]
    pieces = merge_collinear(pieces, px_per_mm, config)
    pieces = close_corners(pieces, config.merge_gap_mm * px_per_mm)
    if found_arcs:  # a bridge thinning made where two curves touch is no line: it goes before it is refitted
        tol = 2 * (arcs or ArcConfig()).arc_tol_mm
        pieces = [p for p in pieces if not covered_by_arcs(make_line(*rect.pixel_to_mm(p)), found_arcs, tol)]
    pieces = refine_lines(pieces, ink, whole, px_per_mm)  # to the ink itself: ends, T-junctions
    lines = []
    for p in pieces:
        a, b = rect.pixel_to_mm(p)  # eq 14: pixel projections scaled by the sheet rectangle's size
        line = make_line(a, b)
        if line.length_mm >= config.min_length_mm:
            lines.append(line)
    if found_arcs:  # lines that only bridge two arcs go; pieces of one line on a curved path join
        lines = tidy_lines(lines + curve_lines, found_arcs, arcs)
        lines = [ln for ln in lines if ln.length_mm >= config.min_length_mm]
    lines.sort(key=lambda ln: (-ln.length_mm, ln.start_mm))
    found_arcs.sort(key=lambda a: (-a.length_mm, a.centre_mm))
    return Perception(markers, rect, sheet, ink, skel, lines, found_arcs)


# a thinned stroke of a coarse photo wanders by about this share of the photo's own pixel from the true curve
# (a 320 x 240 photo with the sheet at 40-55% of the frame: 1.7-2.6 px per mm)
COARSE_TOL_PX = 0.75  # 0.5 left 10 of 162 hard photos under 0.95 coverage, 0.75 and 1.0 one (a T)


def source_px_per_mm(markers_px: np.ndarray, sheet_mm) -> float:
    """The photo's own resolution on the sheet: its 4 markers' mean side length in pixels over the sheet's in mm
    (markers in order around the sheet)."""
    m = np.asarray(markers_px, float).reshape(4, 2)
    sides = np.linalg.norm(m - np.roll(m, -1, axis=0), axis=1)
    w, h = (float(v) for v in sheet_mm)
    return float(np.mean(sides / np.array([w, h, w, h]))) if len(sides) == 4 else float("inf")


COARSE_PX_PER_MM = 3.0  # a photo coarser than this on the sheet has its stroke's gaps bridged
BRIDGE_PX = 2.5  # source pixels (1.0 and 1.5 left more of the thin curves in dashes)
THIN_PX = 2.0  # bridged always, 1.2 mm strokes at 40-55% of the frame fell from 21 to 17 of 24


def _bridged(ink: np.ndarray, px_per_mm: float, source_px_per_mm: float) -> tuple[np.ndarray, np.ndarray | None]:
    """The ink mask with a coarse photo's gaps closed where its strokes are thin: JPEG blocks break a stroke under
    THIN_PX of the photo's own pixels wide into dashes, which would thin into pieces too short to be lines or arcs;
    a closing over BRIDGE_PX of the photo's pixels joins them (wider strokes stay whole, and are left alone).
    With it the mask's skeleton where it was thinned to tell and is left as it was (else None)."""
    if not source_px_per_mm < COARSE_PX_PER_MM or not ink.any():
        return ink, None
    skel = skeletonize(ink)
    width_px = ink.sum() / max(1, int(skel.sum())) / px_per_mm * source_px_per_mm
    if width_px >= THIN_PX:
        return ink, skel
    k = int(2 * round(0.5 * BRIDGE_PX * px_per_mm / source_px_per_mm) + 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    return cv2.morphologyEx(ink.astype(np.uint8), cv2.MORPH_CLOSE, kernel) > 0, None


def for_resolution(arcs: ArcConfig, px_per_mm: float) -> ArcConfig:
    """The arc tolerances for a photo of this resolution on the sheet: never finer than COARSE_TOL_PX of its pixel."""
    from dataclasses import replace

    if not np.isfinite(px_per_mm) or px_per_mm <= 0:
        return arcs
    tol = COARSE_TOL_PX / px_per_mm
    return replace(arcs, line_tol_mm=max(arcs.line_tol_mm, tol), arc_tol_mm=max(arcs.arc_tol_mm, tol))


def _curved_segments(segs: list, rect: Rectifier, arcs: ArcConfig | None) -> tuple[list, list[Arc], list[Line]]:
    """Split each segment into lines and arcs; segments with an arc leave the line pipeline. Returns the
    straight segments, the arcs and the lines of the curved segments (sheet mm)."""
    straight, found_arcs, curve_lines = [], [], []
    for s in segs:
        prims = [] if arcs is None else split_path(rect.pixel_to_mm(s.pixels[:, ::-1].astype(float)), s.closed, arcs)
        if not any(isinstance(p, Arc) for p in prims):
            straight.append(s)
            continue
        found_arcs += [p for p in prims if isinstance(p, Arc)]
        curve_lines += [p for p in prims if not isinstance(p, Arc)]
    return straight, found_arcs, curve_lines


def perceive_pattern(pattern_rgb, sheet_mm=DEFAULT_SHEET_MM, arcs: ArcConfig | None = ArcConfig()) -> Perception:
    """Perceive a flat picture that covers the sheet (no camera): put it on a page with its 4 markers."""
    from cpgdraw.perception.patterns import with_markers

    page, _ = with_markers(check_image(pattern_rgb), sheet_mm)
    return perceive(page, sheet_mm, arcs=arcs)


EDGE_MM = 1.0  # a perceived end this close to the edge: the ink runs on past the sheet


def check_lines(p: Perception, sheet_mm) -> None:
    """No lines, arcs or dots, or one that runs to the sheet's edge (it leaves the sheet) -> CpgdrawError."""
    if not p.lines and not p.arcs and not p.dots:
        raise CpgdrawError("no lines or arcs found on the sheet (is the figure dark on light paper?)")
    w, h = sheet_mm
    for i, dot in enumerate(p.dots):
        if np.any(np.asarray(dot.at_mm) < EDGE_MM) or np.any(np.asarray(dot.at_mm) > np.array([w, h]) - EDGE_MM):
            raise CpgdrawError(f"dot {i} at {np.round(dot.at_mm, 1).tolist()} mm lies off the {w:g} x {h:g} mm sheet")
    for i, line in enumerate(p.lines):
        for x, y in (line.start_mm, line.end_mm):
            if x < EDGE_MM or y < EDGE_MM or x > w - EDGE_MM or y > h - EDGE_MM:
                raise CpgdrawError(
                    f"line {i} from {np.round(line.start_mm, 1).tolist()} to "
                    f"{np.round(line.end_mm, 1).tolist()} mm runs off the {w:g} x {h:g} mm sheet"
                )
    for i, arc in enumerate(p.arcs):
        pts = arc.points(90)
        if np.any(pts < EDGE_MM) or np.any(pts > np.array([w, h]) - EDGE_MM):
            raise CpgdrawError(
                f"arc {i} (centre {np.round(arc.centre_mm, 1).tolist()} mm, radius {arc.radius_mm:.1f} mm) "
                f"runs off the {w:g} x {h:g} mm sheet"
            )


def extract_lines(image_rgb, sheet_mm=DEFAULT_SHEET_MM) -> list[Line]:
    """Straight lines (start_mm, end_mm, angle_deg, length_mm) of a camera image of the sheet.

    ValueError for an image without exactly 4 blue markers, or that is not an 8-bit RGB image.
    """
    return perceive(image_rgb, sheet_mm).lines
