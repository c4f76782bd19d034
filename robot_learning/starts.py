"""Starts corrected from the ink: the calibration's error learned, while drawing, from where strokes landed.

The calibration (paper 5.3) maps a sheet point to joint angles from the pen's red band seen by the camera: a
marker above the tip, seen at an angle, so its error (0.37 mm RMS on the nominal NAO) is smooth over the sheet
and the same from stroke to stroke. Every stroke then measures it for free: the encoders read the joints at
pen-down and at the stroke's end, and the ink (the simulator's trace, or the camera's view of the board through
the sheet's markers, with no band and no height) says where the tip was then. Each such pair gives the
calibration's residual in joint space, r = q_read - calibration(p_ink), at p_ink; the next starts (and arc
paths) add a kernel-weighted mean of the residuals near them, shrunk toward zero where there are few:

    dq(p) = sum_i w_i r_i / (w_0 + sum_i w_i),   w_i = exp(-|p - p_i|^2 / (2 sigma^2))

so a drawing's first stroke starts where the calibration says, and its later ones where the ink says.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.assets.errors import CpgdrawError


@dataclass(frozen=True)
class StartCorrectionConfig:
    """sigma_mm: how far one pair's residual reaches; prior_weight: w_0, the weight of 'no correction'
    (a pair at the point itself has weight 1); max_pairs: the oldest pairs are dropped beyond it."""

    sigma_mm: float = 12.0
    prior_weight: float = 0.3
    max_pairs: int = 400

    def __post_init__(self):
        if not (self.sigma_mm > 0 and self.prior_weight > 0 and self.max_pairs >= 1):
            raise CpgdrawError("sigma_mm and prior_weight must be > 0 and max_pairs >= 1")


class InkCorrectedCalibration:
    """A calibration (anything with `joints_for` and `meta`) plus the residuals the ink has shown.

    Points are in the calibration's own sheet frame. `add(p_mm, q_rad)`: the tip was at p_mm (ink) with the
    encoders reading q_rad."""

    def __init__(self, calibration, config: StartCorrectionConfig = StartCorrectionConfig()):
        self.calibration = calibration
        self.config = config
        self.meta = calibration.meta
        self._points: list[np.ndarray] = []
        self._residuals: list[np.ndarray] = []

    @property
    def pairs(self) -> int:
        return len(self._points)

    @property
    def points_mm(self) -> np.ndarray:
        """Where the pairs' ink was (n, 2) mm, in the calibration's frame."""
        return np.array(self._points).reshape(-1, 2)

    def add(self, p_mm, q_rad) -> None:
        p, q = np.asarray(p_mm, float).reshape(2), np.asarray(q_rad, float).reshape(2)
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(q))):
            return  # a stroke that laid no ink, or a dry run: nothing learned
        self._points.append(p)
        self._residuals.append(q - self.calibration.joints_for(p, extrapolate=True))
        if len(self._points) > self.config.max_pairs:
            del self._points[0], self._residuals[0]

    def correction_rad(self, p_mm) -> np.ndarray:
        """dq (..., 2) rad to add at points p_mm (..., 2)."""
        p = np.asarray(p_mm, float)
        if not self._points:
            return np.zeros_like(p)
        pts, res = np.array(self._points), np.array(self._residuals)
        d2 = np.sum((p.reshape(-1, 1, 2) - pts[None]) ** 2, axis=2)
        w = np.exp(-d2 / (2 * self.config.sigma_mm**2))
        dq = (w @ res) / (self.config.prior_weight + w.sum(axis=1, keepdims=True))
        return dq.reshape(p.shape)

    def joints_for(self, start_mm, extrapolate: bool = False) -> np.ndarray:
        q = self.calibration.joints_for(start_mm, extrapolate=extrapolate)
        return q + self.correction_rad(start_mm)
