"""Ink mask of a rectified sheet image: dark strokes on lighter paper, robust to uneven light."""

from __future__ import annotations

import cv2
import numpy as np


def paper_ratio(sheet_rgb: np.ndarray, px_per_mm: float) -> np.ndarray:
    """Each pixel's grey over the local paper's (float32): the paper's brightness estimated by a grey closing
    (strokes removed) over ~4 mm, so a slow light gradient cancels out."""
    grey = cv2.cvtColor(sheet_rgb, cv2.COLOR_RGB2GRAY)
    k = int(2 * round(2.0 * px_per_mm) + 1)
    # a closing only takes maxima and minima: on 8-bit grey the same values as on its floats, in a third of the time
    paper = cv2.morphologyEx(grey, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
    paper = cv2.GaussianBlur(paper.astype(np.float32), (0, 0), px_per_mm)
    return grey.astype(np.float32) / np.maximum(paper, 1.0)


def ink_mask(
    sheet_rgb: np.ndarray,
    px_per_mm: float,
    marker_mm: float = 6.0,
    darkness: float = 0.62,
    faint: float | None = None,
    ratio: np.ndarray | None = None,
) -> np.ndarray:
    """True where a pixel is much darker than the local paper (under `darkness` of it: `paper_ratio`), or a
    little darker (under `faint`, if given) and joined to such a pixel. The blue markers' areas at the corners
    are left out. ratio: the sheet's `paper_ratio` if known (two masks of one sheet: the closing once)."""
    ratio = paper_ratio(sheet_rgb, px_per_mm) if ratio is None else ratio
    # hysteresis: faint ink (a 1-2 px line of a low-resolution photo, blurred to a grey) is kept where it joins
    # clearly dark ink, so thin lines stay whole without letting in the paper's noise
    strong, weak = ratio < darkness, ratio < (faint or darkness)
    n, labels = cv2.connectedComponents(weak.astype(np.uint8), connectivity=8)
    seeded = np.zeros(n, bool)
    seeded[np.unique(labels[strong])] = True
    seeded[0] = False
    mask = seeded[labels]
    r = int(np.ceil((marker_mm / 2 + 1.0) * px_per_mm))
    h, w = mask.shape
    for cy, cx in ((0, 0), (0, w), (h, 0), (h, w)):
        mask[max(0, cy - r) : cy + r, max(0, cx - r) : cx + r] = False
    mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)) > 0
    return remove_specks(mask, min_area=int((0.8 * px_per_mm) ** 2))


def remove_specks(mask: np.ndarray, min_area: int) -> np.ndarray:
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    keep = np.zeros(n, bool)
    keep[1:] = stats[1:, cv2.CC_STAT_AREA] >= min_area
    return keep[labels]
