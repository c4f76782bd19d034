"""Blue corner markers: colour threshold, connected components, centres ordered to the sheet corners."""

from __future__ import annotations

import cv2
import numpy as np

from assets.errors import CpgdrawError

CORNERS = ("bottom-left", "bottom-right", "top-right", "top-left")  # sheet (0,0), (W,0), (W,H), (0,H)


def blue_mask(image_rgb: np.ndarray) -> np.ndarray:
    """Saturated blue pixels (OpenCV hue 95-135 of 180, saturation and value high enough)."""
    hsv = cv2.cvtColor(image_rgb, cv2.COLOR_RGB2HSV)
    return cv2.inRange(hsv, (95, 110, 50), (135, 255, 255)) > 0


def find_markers(image_rgb: np.ndarray, min_area_frac: float = 2e-5, relative_area: float = 0.25) -> np.ndarray:
    """Centres (4, 2) in image pixels (x right, y down), ordered bottom-left, bottom-right, top-right, top-left.

    The sheet's bottom edge (the robot's side) is assumed nearest the bottom of the image, as in every
    view from the robot's camera and any upright photo. ValueError says how many blobs were found, and where.
    """
    mask = blue_mask(image_rgb).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))  # drop noise specks
    n, _, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    areas = stats[1:, cv2.CC_STAT_AREA]
    # markers are the big blobs: at least min_area_frac of the image and a quarter of the largest blob
    min_area = max(4.0, min_area_frac * mask.size, relative_area * (areas.max() if len(areas) else 0))
    keep = [i for i in range(1, n) if stats[i, cv2.CC_STAT_AREA] >= min_area]
    centres = centroids[keep]
    if len(centres) != 4:
        where = ", ".join(f"({x:.0f}, {y:.0f})" for x, y in centres) or "nowhere"
        raise CpgdrawError(f"found {len(centres)} blue markers (need 4, one per sheet corner) at {where}")
    return order_corners(centres)


def order_corners(centres: np.ndarray) -> np.ndarray:
    """Order 4 points counter-clockwise on the sheet starting at its bottom-left corner."""
    centres = np.asarray(centres, dtype=float)
    mid = centres.mean(axis=0)
    # image y points down, so counter-clockwise on the sheet is clockwise in image coordinates
    angles = np.arctan2(-(centres[:, 1] - mid[1]), centres[:, 0] - mid[0])
    ring = centres[np.argsort(angles)]  # counter-clockwise as seen on the sheet
    # the bottom edge: the consecutive pair with the largest mean image y; bottom-left comes first
    k = int(np.argmax([(ring[i, 1] + ring[(i + 1) % 4, 1]) for i in range(4)]))
    return np.roll(ring, -k, axis=0)
