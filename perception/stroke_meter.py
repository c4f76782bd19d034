"""One stroke measured from the camera: the ink it added between two images of the sheet (no thinning).

The robot looks before and after a stroke; the pixels that darkened by more than `darken` grey levels, seen
through the markers' homography (eq 13) on a coarse rectified sheet, are that stroke's ink. Its ends are the
extremes along the ink's principal axis, moved in by half the ink's width (measured from the blob: area
over length), so the line is the pen's path, not its outline.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from cpgdraw.perception.homography import Rectifier
from cpgdraw.perception.markers import find_markers


@dataclass(frozen=True)
class SeenStroke:
    start_mm: np.ndarray  # (2,) the end nearer the start the robot aimed at
    end_mm: np.ndarray
    angle_deg: float
    length_mm: float
    points_mm: np.ndarray  # (k, 2) the ink pixels' centres, sheet mm
    # whether each end lies clear of the ink seen before: a stroke that starts or ends on older ink (a corner of a
    # figure) shows no new ink there, so its seen end is short of the pen's and says nothing of where it was
    start_clear: bool = True
    end_clear: bool = True


class StrokeMeter:
    """Measures successive strokes from camera images of the sheet taken with the arm out of view."""

    def __init__(
        self, blank_image: np.ndarray, sheet_mm, px_per_mm: float = 4.0, darken: float = 45.0, margin_mm: float = 0.0
    ):
        """margin_mm: also see the board this far around the sheet (the homography holds on the whole plane)."""
        markers = find_markers(blank_image, sheet_mm=sheet_mm)
        self.rect: Rectifier = board_rectifier(markers, sheet_mm, px_per_mm, margin_mm)
        self.margin_mm = margin_mm
        self.darken = darken
        self.before = self._grey(blank_image)
        self.blank = self.before

    def _grey(self, image: np.ndarray) -> np.ndarray:
        sheet = self.rect.warp(image)
        return cv2.GaussianBlur(cv2.cvtColor(sheet, cv2.COLOR_RGB2GRAY).astype(np.float32), (3, 3), 0)

    def measure(self, after_image: np.ndarray, aimed_start_mm, advance: bool = True) -> SeenStroke:
        """The stroke added since the last image; `advance`: this image becomes the next one's before."""
        grey, before = self._grey(after_image), self.before
        mask = (before - grey) > self.darken
        if advance:
            self.before = grey

        def old(window: tuple[slice, slice]) -> np.ndarray:  # the ink of the strokes before, where it is asked
            return (self.blank[window] - before[window]) > self.darken

        seen = line_of_mask(mask, self.rect, np.asarray(aimed_start_mm, float) + self.margin_mm)
        clear = [not _near(old, mask.shape, self.rect, p) for p in (seen.start_mm, seen.end_mm)]
        shift = -self.margin_mm  # the rectified frame starts margin_mm before the sheet's corner
        return SeenStroke(seen.start_mm + shift, seen.end_mm + shift, seen.angle_deg, seen.length_mm,
                          seen.points_mm + shift, *clear)  # fmt: skip


OLD_INK_CLEARANCE_MM = 2.0  # an end this close to older ink may be hidden by it (1 mm let 1.5-2.2 mm errors through)


def _near(mask_at, shape, rect: Rectifier, p_mm, radius_mm: float = OLD_INK_CLEARANCE_MM) -> bool:
    """Whether any pixel of a mask (of `shape`, `mask_at(window)` its pixels in a window) lies within radius_mm of
    sheet point p_mm (rectified frame): the mask made only around p."""
    u, v = p_mm[0] * rect.px_per_mm, (rect.sheet_mm[1] - p_mm[1]) * rect.px_per_mm
    r = radius_mm * rect.px_per_mm
    h, w = shape
    u0, u1, v0, v1 = (int(np.clip(x, 0, n)) for x, n in ((u - r, w), (u + r + 1, w), (v - r, h), (v + r + 1, h)))
    vs, us = np.nonzero(mask_at((slice(v0, v1), slice(u0, u1))))
    return bool(np.any((us + u0 - u) ** 2 + (vs + v0 - v) ** 2 <= r * r))


def board_rectifier(corners_px: np.ndarray, sheet_mm, px_per_mm: float, margin_mm: float) -> Rectifier:
    """The sheet's homography (eq 13) onto a rectified image of the sheet plus margin_mm of board around it;
    its pixel_to_mm is in that larger frame (subtract margin_mm for sheet mm)."""
    w, h = (float(v) for v in sheet_mm)
    m = margin_mm * px_per_mm
    dst = np.array([[m, h * px_per_mm + m], [w * px_per_mm + m, h * px_per_mm + m], [w * px_per_mm + m, m], [m, m]])
    H = cv2.getPerspectiveTransform(np.asarray(corners_px, np.float32), dst.astype(np.float32))
    return Rectifier(H.astype(np.float64), (w + 2 * margin_mm, h + 2 * margin_mm), float(px_per_mm))


def line_of_mask(mask: np.ndarray, rect: Rectifier, aimed_start_mm) -> SeenStroke:
    """The straight line through an ink mask on the rectified sheet (length 0 if there is no ink)."""
    aimed = np.asarray(aimed_start_mm, dtype=float)
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return SeenStroke(aimed, aimed, 0.0, 0.0, np.zeros((0, 2)))
    box = mask[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]  # the new ink's bounding box: a few % of the sheet
    n, labels, stats, _ = cv2.connectedComponentsWithStats(box.astype(np.uint8), connectivity=8)
    keep = np.zeros(n, bool)
    keep[1:] = stats[1:, cv2.CC_STAT_AREA] >= 3  # single noisy pixels are not ink
    ys, xs = np.nonzero(keep[labels])
    ys, xs = ys + rows[0], xs + cols[0]
    if len(xs) < 4:
        return SeenStroke(aimed, aimed, 0.0, 0.0, np.zeros((0, 2)))
    pts = rect.pixel_to_mm(np.column_stack([xs, ys]).astype(float) + 0.0)
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre, full_matrices=False)
    axis = vt[0]
    t = (pts - centre) @ axis
    extent = float(t.max() - t.min())
    width = min(len(pts) / rect.px_per_mm**2 / max(extent, 1e-6), extent / 2)
    a = centre + (t.min() + width / 2) * axis
    b = centre + (t.max() - width / 2) * axis
    if np.linalg.norm(b - aimed) < np.linalg.norm(a - aimed):
        a, b = b, a
    d = b - a
    return SeenStroke(a, b, float(np.degrees(np.arctan2(d[1], d[0]))), float(np.linalg.norm(d)), pts)
