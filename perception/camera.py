"""Camera geometry from the sheet markers: pose by PnP, rays to planes above the board, colour blobs."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from cpgdraw.assets.errors import CpgdrawError


@dataclass(frozen=True)
class CameraPose:
    """Pinhole camera (intrinsics K) with pose R, t mapping sheet-frame mm to camera coordinates."""

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray

    @property
    def centre_mm(self) -> np.ndarray:
        return (-self.R.T @ self.t).ravel()

    def ray_to_height(self, pixel, height_mm: float) -> np.ndarray:
        """Sheet (x, y) mm where the ray through `pixel` meets the plane z = height_mm above the board."""
        d = self.R.T @ np.linalg.solve(self.K, np.array([pixel[0], pixel[1], 1.0]))
        c = self.centre_mm
        s = (height_mm - c[2]) / d[2]
        return (c + s * d)[:2]


def intrinsics(image_size: tuple[int, int], fovy_deg: float) -> np.ndarray:
    w, h = image_size
    f = (h / 2) / np.tan(np.radians(fovy_deg) / 2)
    return np.array([[f, 0, w / 2], [0, f, h / 2], [0, 0, 1.0]])


def camera_pose(corners_px: np.ndarray, sheet_mm, image_size, fovy_deg: float) -> CameraPose:
    """Pose from the 4 marker centres (BL, BR, TR, TL) at the sheet corners (z = 0) with known intrinsics."""
    w, h = sheet_mm
    obj = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]], dtype=np.float64)
    K = intrinsics(image_size, fovy_deg)
    ok, rvec, tvec = cv2.solvePnP(obj, np.asarray(corners_px, dtype=np.float64), K, None, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise CpgdrawError("could not solve the camera pose from the four markers")
    return CameraPose(K, cv2.Rodrigues(rvec)[0], tvec.reshape(3, 1))


def red_mask(image_rgb: np.ndarray) -> np.ndarray:
    hsv = cv2.cvtColor(image_rgb, cv2.COLOR_RGB2HSV)
    return (cv2.inRange(hsv, (0, 120, 60), (8, 255, 255)) | cv2.inRange(hsv, (172, 120, 60), (180, 255, 255))) > 0


def find_red_blob(image_rgb: np.ndarray, min_area: int = 12) -> np.ndarray | None:
    """Centroid (x, y) in pixels of the largest red blob, or None."""
    mask = red_mask(image_rgb).astype(np.uint8)
    n, _, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n <= 1:
        return None
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return centroids[k] if stats[k, cv2.CC_STAT_AREA] >= min_area else None
