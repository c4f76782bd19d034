"""The baseline a roboticist would pick on an unknown robot: IK with a kinematic model identified on it.

The planar two-link model of the NAO arm in the drawing posture (envs.kinematics) has six numbers: the two
link lengths, their fixed angular offsets (which absorb the encoders' zero offsets) and the shoulder's
position. They are fitted by least squares to the same observations the calibration uses: the pen seen by
the camera over the sheet at postures whose encoder angles are known.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.envs import kinematics as K
from cpgdraw.envs.scene import SheetFrame


@dataclass(frozen=True)
class PlanarArm:
    """l_gripper-plane kinematics: lengths L1, L2 (m), offsets phi1, phi2 (rad), shoulder (x, y) torso m."""

    L1: float = K.L1
    L2: float = K.L2
    phi1: float = K.PHI1
    phi2: float = K.PHI2
    shoulder: tuple[float, float] = (float(K.SHOULDER_POS[0]), float(K.SHOULDER_POS[1]))

    def fk(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, float)
        a1, a2 = q[..., 0] + self.phi1, q[..., 0] + q[..., 1] + self.phi2
        x = self.shoulder[0] + self.L1 * np.cos(a1) + self.L2 * np.cos(a2)
        y = self.shoulder[1] + self.L1 * np.sin(a1) + self.L2 * np.sin(a2)
        return np.stack([x, y], axis=-1)

    def ik(self, xy: np.ndarray) -> np.ndarray:
        """Roll angles for torso (x, y), the elbow-negative branch; NaN out of reach or joint limits."""
        xy = np.asarray(xy, float)
        dx, dy = xy[..., 0] - self.shoulder[0], xy[..., 1] - self.shoulder[1]
        cos_t2 = (dx**2 + dy**2 - self.L1**2 - self.L2**2) / (2 * self.L1 * self.L2)
        with np.errstate(invalid="ignore"):
            t2 = -np.arccos(cos_t2)
            t1 = np.arctan2(dy, dx) - np.arctan2(self.L2 * np.sin(t2), self.L1 + self.L2 * np.cos(t2))
        q = np.stack([t1 - self.phi1, t2 - self.phi2 + self.phi1], axis=-1)
        q[..., 0] = (q[..., 0] + np.pi) % (2 * np.pi) - np.pi
        ok = (np.abs(cos_t2) <= 1) & np.all((q >= K.ROLL_LOW) & (q <= K.ROLL_HIGH), axis=-1)
        return np.where(ok[..., None], q, np.nan)


@dataclass(frozen=True)
class ArmModel:
    """A kinematic model on a sheet: what ik_line and the IK drawer need (`joints_for`, `pen_mm`)."""

    arm: PlanarArm
    sheet: SheetFrame

    def joints_for(self, p_mm) -> np.ndarray:
        return self.arm.ik(self.sheet.to_torso(p_mm))

    def pen_mm(self, q) -> np.ndarray:
        return self.sheet.to_sheet(self.arm.fk(q))


def identify_arm(positions_mm: np.ndarray, joints_rad: np.ndarray, sheet: SheetFrame) -> tuple[ArmModel, dict]:
    """Least-squares fit of the six planar parameters to (pen seen on the sheet, encoder angles) pairs."""
    target = np.asarray(positions_mm, float)
    q = np.asarray(joints_rad, float)
    start = PlanarArm()

    def arm_of(p) -> PlanarArm:
        return PlanarArm(p[0], p[1], p[2], p[3], (p[4], p[5]))

    def residual(p) -> np.ndarray:
        return (sheet.to_sheet(arm_of(p).fk(q)) - target).ravel()

    x0 = np.array([start.L1, start.L2, start.phi1, start.phi2, *start.shoulder])
    from scipy.optimize import least_squares  # here: scipy.optimize is a quarter second of every start

    fit = least_squares(residual, x0, x_scale=[0.01, 0.01, 0.05, 0.05, 0.01, 0.01])
    rms = float(np.sqrt(np.mean(residual(fit.x) ** 2) * 2))
    nominal_rms = float(np.sqrt(np.mean(residual(x0) ** 2) * 2))
    return ArmModel(arm_of(fit.x), sheet), {"fit_rms_mm": rms, "nominal_rms_mm": nominal_rms, "params": fit.x.tolist()}
