"""Homography (eq 13) from the camera image to a rectified sheet image, and eq 14 lengths."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Rectifier:
    """Maps the camera image onto a sheet image of px_per_mm; pixel (u, v) <-> sheet (u / ppm, H - v / ppm)."""

    H: np.ndarray  # 3 x 3, camera pixel -> rectified pixel
    sheet_mm: tuple[float, float]
    px_per_mm: float

    @property
    def size(self) -> tuple[int, int]:
        return int(round(self.sheet_mm[0] * self.px_per_mm)), int(round(self.sheet_mm[1] * self.px_per_mm))

    def warp(self, image: np.ndarray) -> np.ndarray:
        return cv2.warpPerspective(image, self.H, self.size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)

    def pixel_to_mm(self, uv: np.ndarray) -> np.ndarray:
        """Rectified pixel -> sheet mm (eq 14: projections scaled by the rectangle's size in pixels and mm)."""
        uv = np.asarray(uv, dtype=float)
        w_px, h_px = self.size
        x = uv[..., 0] / w_px * self.sheet_mm[0]
        y = (1.0 - uv[..., 1] / h_px) * self.sheet_mm[1]
        return np.stack([x, y], axis=-1)

    def camera_to_mm(self, xy: np.ndarray) -> np.ndarray:
        """Camera pixel(s) of points on the board plane -> sheet mm."""
        pts = cv2.perspectiveTransform(np.asarray(xy, dtype=np.float64).reshape(-1, 1, 2), self.H).reshape(-1, 2)
        return self.pixel_to_mm(pts).reshape(np.shape(xy))


def rectifier(corners_px: np.ndarray, sheet_mm: tuple[float, float], px_per_mm: float = 8.0) -> Rectifier:
    """Solve eq 13 from the 4 marker centres (ordered BL, BR, TR, TL) to the sheet rectangle's corners."""
    w, h = sheet_mm[0] * px_per_mm, sheet_mm[1] * px_per_mm
    dst = np.array([[0, h], [w, h], [w, 0], [0, 0]], dtype=np.float32)
    H = cv2.getPerspectiveTransform(np.asarray(corners_px, dtype=np.float32), dst)
    return Rectifier(H.astype(np.float64), (float(sheet_mm[0]), float(sheet_mm[1])), float(px_per_mm))
