"""Learning on a robot whose model nobody knows: strokes placed by the calibration, measured by the camera.

`CameraExecutor` is the learner's only access to a simulated variant: a start is put where the robot's own
calibration MLP says (never by inverse kinematics), every stroke is looked at with the bottom camera and
measured from the ink it added, and every stroke is counted (on a real NAO each costs ~2 s).
"""

from __future__ import annotations

import time

import numpy as np

from drawing.robot import REST_RAD
from envs.kinematics import ROLL_HIGH, ROLL_LOW
from envs.render import SceneRenderer
from envs.simulator import StrokeSimulator
from perception.calibration import Calibration
from perception.stroke_meter import StrokeMeter

CAMERA_SIZE = (640, 480)


class CameraExecutor:
    """Executes batches of CPG strokes on a simulated robot and measures each from its camera image.

    Implements transfer.learning.StrokeExecutor. The simulator runs a batch in one multi-threaded rollout
    (as a real robot would run them one after the other); each stroke's ink is then laid on the wiped board
    and the camera looks, with the arm out of view; the stroke's line is what the camera saw.
    """

    def __init__(self, sim: StrokeSimulator, calibration: Calibration, board_margin_mm: float = 15.0):
        self.sim, self.calibration = sim, calibration
        self.sheet_mm = (sim.sheet.width_mm, sim.sheet.height_mm)
        self.renderer = SceneRenderer(sim.model, sim.sheet, *CAMERA_SIZE)
        noise = sim.robot.image_noise
        self._rng = np.random.default_rng([11, sim.robot.seed or 0]) if noise > 0 else None
        self.meter = StrokeMeter(self._look(), self.sheet_mm, margin_mm=board_margin_mm)
        self.board_margin_mm = board_margin_mm
        self.strokes = 0
        self.camera_s = 0.0  # time spent looking and measuring

    def _look(self) -> np.ndarray:
        image = self.renderer.render_pose(REST_RAD, "nao_bottom", 12.0)
        if self._rng is None:
            return image
        return np.clip(image + self._rng.normal(0, self.sim.robot.image_noise, image.shape), 0, 255).astype(np.uint8)

    def start_joints(self, start_mm) -> np.ndarray:
        return np.clip(self.calibration.joints_for(np.asarray(start_mm, float)), ROLL_LOW, ROLL_HIGH)

    def run(self, start_mm, alphas: np.ndarray):
        """Draw the strokes from one start; returns the seen strokes (perception.stroke_meter.SeenStroke)."""
        alphas = np.atleast_2d(np.asarray(alphas, dtype=float))
        q = np.repeat(self.start_joints(start_mm)[None], len(alphas), 0)
        batch = self.sim.evaluate(q, alphas, record=True)
        self.strokes += len(alphas)
        t0, seen = time.perf_counter(), []
        for tip, inked in zip(batch.tip_mm, batch.inked):
            # the board is wiped between learning strokes: strokes from one start overlap at their beginning,
            # and ink laid over ink does not darken it, so the camera would miss where the new one starts
            self.renderer.clear_ink()
            self.renderer.paint_ink(tip, inked)
            seen.append(self.meter.measure(self._look(), start_mm, advance=False))
        self.camera_s += time.perf_counter() - t0
        return seen

    def execute(self, start_mm, alphas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        seen = self.run(start_mm, alphas)
        return np.array([s.angle_deg for s in seen]), np.array([s.length_mm for s in seen])

    def reachable(self, start_mm, ends_mm: np.ndarray, margin_rad: float = 0.08) -> np.ndarray:
        """A line can be learned if its end is on the board where the camera measures it (the sheet and
        board_margin_mm around it, less 2 mm) and, by the calibration's (extrapolated) joints, within the
        joint limits with margin_rad to spare: no kinematic model, only what this robot learned of itself."""
        ends = np.atleast_2d(ends_mm)
        m = self.board_margin_mm - 2.0
        seen = np.all((ends >= -m) & (ends <= np.array(self.sheet_mm) + m), axis=1)
        q = self.calibration.joints_for(ends, extrapolate=True)
        in_limits = np.all((q >= ROLL_LOW + margin_rad) & (q <= ROLL_HIGH - margin_rad), axis=1)
        return seen & in_limits

    def close(self) -> None:
        self.renderer.close()
