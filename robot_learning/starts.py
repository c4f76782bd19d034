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

Filled from many strokes at once (`self_corrected`: the ends of hundreds of learning lines), the kernel also
chooses what it trusts, from the pairs alone: a camera's ink end now and then lands on the wrong blob (3-6 mm
off on the sampled variants, one pair in a hundred), and one such pair moves every start within sigma of it, so
pairs whose residual is far (3 robust sigmas, iterated) from what their neighbours predict without them are
dropped; and sigma is the one of SIGMAS_MM whose leave-one-out prediction of the kept pairs' residuals is best
(the calibration's error varies over a few mm on some robots, which a 12 mm kernel smooths away).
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


SIGMAS_MM = (4.0, 6.0, 8.0, 12.0, 16.0)  # the kernel reaches self_corrected chooses from


def loo_errors(points_mm, residuals_rad, keep, sigma_mm: float, prior_weight: float) -> np.ndarray:
    """|r_i - the kernel's prediction at p_i from the kept pairs other than i| (n,) rad: a pair held out."""
    d2 = np.sum((points_mm[:, None] - points_mm[None]) ** 2, axis=2)
    w = np.exp(-d2 / (2 * sigma_mm**2)) * keep[None]
    np.fill_diagonal(w, 0.0)
    predicted = (w @ residuals_rad) / (prior_weight + w.sum(axis=1, keepdims=True))
    return np.linalg.norm(residuals_rad - predicted, axis=1)


def self_corrected(calibration, points_mm, joints_rad, max_pairs: int = 1000, prior_weight: float = 0.3):
    """(an InkCorrectedCalibration filled with the trusted (ink, encoders) pairs, a report): outliers dropped
    and sigma chosen by leave-one-out over the pairs (module docstring); nothing but the pairs decides."""
    p, q = np.asarray(points_mm, float).reshape(-1, 2), np.asarray(joints_rad, float).reshape(-1, 2)
    ok = np.all(np.isfinite(p), axis=1) & np.all(np.isfinite(q), axis=1)
    p, q = p[ok][-max_pairs:], q[ok][-max_pairs:]
    report = {"pairs": int(len(p)), "kept": int(len(p)), "sigma_mm": StartCorrectionConfig().sigma_mm}
    keep, config = np.ones(len(p), bool), StartCorrectionConfig(max_pairs=max(max_pairs, 1))
    if len(p) >= 10:  # fewer: too few to judge one pair by its neighbours (every pair, the default reach)
        r = q - np.array([calibration.joints_for(point, extrapolate=True) for point in p])
        for _ in range(3):
            d = loo_errors(p, r, keep, 8.0, prior_weight)
            keep = d < 3 * 1.4826 * np.median(d[keep])
        cv = {s: float(np.sqrt(np.mean(loo_errors(p, r, keep, s, prior_weight)[keep] ** 2))) for s in SIGMAS_MM}
        sigma = min(cv, key=cv.get)
        config = StartCorrectionConfig(sigma, prior_weight, max_pairs)
        report.update(kept=int(keep.sum()), sigma_mm=sigma, loo_rms_rad=round(cv[sigma], 5))
    corrected = InkCorrectedCalibration(calibration, config)
    for point, joints in zip(p[keep], q[keep]):
        corrected.add(point, joints)
    return corrected, report
