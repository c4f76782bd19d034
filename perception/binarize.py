"""Ink mask of a rectified sheet image: dark strokes on lighter paper, robust to uneven light."""

from __future__ import annotations

import cv2
import numpy as np


def ink_mask(sheet_rgb: np.ndarray, px_per_mm: float, marker_mm: float = 6.0, darkness: float = 0.62) -> np.ndarray:
    """True where a pixel is much darker than the local paper.

    The paper's brightness is estimated by a grey closing (strokes removed) over ~4 mm, so a slow light
    gradient cancels out. The blue markers' areas at the corners are left out.
    """
    grey = cv2.cvtColor(sheet_rgb, cv2.COLOR_RGB2GRAY).astype(np.float32)
    k = int(2 * round(2.0 * px_per_mm) + 1)
    paper = cv2.morphologyEx(grey, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
    paper = cv2.GaussianBlur(paper, (0, 0), px_per_mm)
    mask = grey < darkness * np.maximum(paper, 1.0)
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
