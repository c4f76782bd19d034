"""Blue corner markers: an adaptive colour threshold, shape checks, sub-pixel centres ordered to the sheet corners.

Made to hold on real photos (perspective, rotation, uneven light, noise, JPEG): the far markers of a tilted
photo are small and dim, so blueness is measured independently of brightness, the threshold adapts to how
blue the scene's bluest pixels are, and blobs are kept by shape and by a low share of the largest blob's
area (a far marker can be 1/5 of a near one). Centres are the blobs' sub-pixel centroids: on 40 hard photos
the diagonals of cornerSubPix-refined corners (0.37 mm mean endpoint error) and a blueness-weighted
centroid (0.32 mm) both did worse than the plain centroid (0.29 mm); the markers are too small for corners.
"""

from __future__ import annotations

import cv2
import numpy as np

from cpgdraw.assets.errors import CpgdrawError

CORNERS = ("bottom-left", "bottom-right", "top-right", "top-left")  # sheet (0,0), (W,0), (W,H), (0,H)
HUE_RANGE = (95, 135)  # OpenCV hue (0..180) of blue


def blueness(image_rgb: np.ndarray) -> np.ndarray:
    """How blue each pixel is, 0..1: (B - max(R, G)) / B within the blue hues, 0 elsewhere. Brightness
    cancels out, so a marker in shadow scores as high as one in light."""
    rgb = image_rgb.astype(np.float32)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    hue = cv2.cvtColor(image_rgb, cv2.COLOR_RGB2HSV)[..., 0]
    in_hue = (hue >= HUE_RANGE[0]) & (hue <= HUE_RANGE[1]) & (b >= 20)
    return np.where(in_hue, (b - np.maximum(r, g)) / np.maximum(b, 1.0), 0.0).astype(np.float32)


def blue_mask(image_rgb: np.ndarray, score: np.ndarray | None = None) -> np.ndarray:
    """Pixels blue enough to be marker: above a threshold set from the bluest pixels seen (half of the
    99.9th percentile of the blue pixels' scores, at least 0.3), so dim and JPEG-washed markers pass."""
    score = blueness(image_rgb) if score is None else score
    blue = score[score > 0.15]
    top = float(np.percentile(blue, 99.9)) if blue.size >= 20 else 0.6
    return score >= max(0.3, 0.5 * top)


def pale_blue_mask(image_rgb: np.ndarray, strong: np.ndarray, score: np.ndarray | None = None) -> np.ndarray:
    """`strong` (a blue_mask) grown into the paler blue joined to it (0.3 of the bluest pixels' score, at least
    0.2): a far marker of a small JPEG photo is a few strong pixels in a washed-out blue blob."""
    score = blueness(image_rgb) if score is None else score
    blue = score[score > 0.15]
    top = float(np.percentile(blue, 99.9)) if blue.size >= 20 else 0.6
    n, labels = cv2.connectedComponents((score >= max(0.2, 0.3 * top)).astype(np.uint8), connectivity=8)
    seeded = np.zeros(n, bool)
    seeded[np.unique(labels[strong])] = True
    seeded[0] = False
    return seeded[labels] | strong


def _shape_ok(stats_row, contour_area: float) -> bool:
    """A marker seen in perspective: solid (it fills most of its rotated box) and not a sliver."""
    w, h = stats_row[cv2.CC_STAT_WIDTH], stats_row[cv2.CC_STAT_HEIGHT]
    return min(w, h) >= 2 and max(w, h) <= 5 * min(w, h) and contour_area > 0


def find_markers(
    image_rgb: np.ndarray, min_area_frac: float = 1.5e-5, relative_area: float = 0.04, sheet_mm=None
) -> np.ndarray:
    """Centres (4, 2) in image pixels (x right, y down), ordered bottom-left, bottom-right, top-right, top-left.

    A marker is a solid blue blob of at least min_area_frac of the image (and 4 pixels) and at least
    relative_area of the largest blue blob. The sheet's bottom edge (the robot's side) is assumed nearest
    the bottom of the image, as in every view from the robot's camera and any upright photo; with sheet_mm
    of a sheet far from square, it is the nearer of the two edges of its kind (a long edge when W > H: seen
    obliquely, a wide sheet's short edge can sit lower in the image than its near long edge).
    CpgdrawError says how many markers were found, and where.
    """
    score = blueness(image_rgb)
    strong = blue_mask(image_rgb, score)
    # blobs are found in the strong blue grown into the pale blue around it (a far, washed-out marker keeps
    # enough pixels: 4 of 48 hard 320 x 240 photos with the sheet at 40-55% of the frame were lost without),
    # but centred on their strong pixels (a pale fringe lies to the side the light and JPEG push it)
    mask = pale_blue_mask(image_rgb, strong, score).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))  # JPEG holes inside a marker
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    centroids = _strong_centroids(labels, strong, centroids)
    areas = stats[1:, cv2.CC_STAT_AREA]
    min_area = max(4.0, min_area_frac * mask.size, relative_area * (areas.max() if len(areas) else 0))
    keep = [i for i in range(1, n) if stats[i, cv2.CC_STAT_AREA] >= min_area and _shape_ok(stats[i], areas[i - 1])]
    if len(keep) != 4:
        where = ", ".join(f"({x:.0f}, {y:.0f})" for x, y in centroids[keep]) or "nowhere"
        raise CpgdrawError(f"found {len(keep)} blue markers (need 4, one per sheet corner) at {where}")
    return order_corners(centroids[keep], None if sheet_mm is None else float(sheet_mm[0]) / float(sheet_mm[1]))


def _strong_centroids(labels: np.ndarray, strong: np.ndarray, centroids: np.ndarray) -> np.ndarray:
    """Each blob's centroid over its strong pixels where it has at least 4, else over all of it."""
    out = centroids.copy()
    ys, xs = np.nonzero(strong)
    lab = labels[ys, xs]
    count = np.bincount(lab, minlength=len(out))
    sx, sy = np.bincount(lab, xs, len(out)), np.bincount(lab, ys, len(out))
    ok = count >= 4
    out[ok] = np.column_stack([sx[ok] / count[ok], sy[ok] / count[ok]])
    return out


def order_corners(centres: np.ndarray, aspect: float | None = None) -> np.ndarray:
    """Order 4 points counter-clockwise on the sheet starting at its bottom-left corner. aspect = W / H: if
    it is far from 1 (beyond 1.2 either way), the bottom edge is one of the edges of its kind (the longer
    pair in the image when W > H)."""
    centres = np.asarray(centres, dtype=float)
    mid = centres.mean(axis=0)
    # image y points down, so counter-clockwise on the sheet is clockwise in image coordinates
    angles = np.arctan2(-(centres[:, 1] - mid[1]), centres[:, 0] - mid[0])
    ring = centres[np.argsort(angles)]  # counter-clockwise as seen on the sheet
    # the bottom edge: the consecutive pair with the largest mean image y; bottom-left comes first
    low = np.array([ring[i, 1] + ring[(i + 1) % 4, 1] for i in range(4)])
    if aspect is not None and not (1 / 1.2 < aspect < 1.2):
        length = np.array([np.linalg.norm(ring[i] - ring[(i + 1) % 4]) for i in range(4)])
        long_pair = 0 if length[0] + length[2] > length[1] + length[3] else 1
        kind = long_pair if aspect > 1 else 1 - long_pair
        low[[(kind + 1) % 2, (kind + 1) % 2 + 2]] = -np.inf  # edges of the other kind cannot be the bottom
    k = int(np.argmax(low))
    return np.roll(ring, -k, axis=0)
