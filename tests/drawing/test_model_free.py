"""The model-free pipeline: camera-measured strokes, the secant acquisition, the identified kinematic model."""

import numpy as np
import pytest

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.measure import PAPER_ANGLES_DEG
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.perception.homography import rectifier
from cpgdraw.perception.stroke_meter import line_of_mask
from cpgdraw.robot_learning.identify import PlanarArm, identify_arm
from cpgdraw.transfer.learning import SimulatorExecutor
from cpgdraw.transfer.secant import SecantConfig, acquire_secant


class LinearRobot:
    """A made-up robot whose lines are exactly d = A alpha (+ a bias): the secant method must solve it."""

    sheet_mm = (60.0, 60.0)

    def __init__(self):
        self.A = np.array([[-300.0, 120.0], [200.0, 350.0]])
        self.strokes = 0

    def execute(self, start, alphas, aims=None):
        d = np.atleast_2d(alphas) @ self.A.T
        self.strokes += len(d)
        return np.degrees(np.arctan2(d[:, 1], d[:, 0])), np.linalg.norm(d, axis=1)


def test_secant_solves_a_linear_robot_in_one_step_per_line():
    targets = np.array([(a, 15.0) for a in PAPER_ANGLES_DEG])
    r = acquire_secant(LinearRobot(), (30, 30), targets, SecantConfig(angle_tol_deg=0.01, length_tol_mm=0.01))
    assert r.converged.all() and r.strokes == 2 + 8  # two probes, then every line right the first time
    want = np.linalg.solve(
        LinearRobot().A, (15 * np.stack([np.cos(np.radians(targets[:, 0])), np.sin(np.radians(targets[:, 0]))]))
    )
    np.testing.assert_allclose(r.alpha_star, want.T, atol=1e-9)
    with pytest.raises(CpgdrawError):
        acquire_secant(LinearRobot(), (30, 30), np.array([[0.0, -1.0]]))


class CautiousRobot(LinearRobot):
    """The linear robot, but a stroke whose action is too large is not drawn (as a NAO's speed limit refuses it)."""

    def execute(self, start, alphas, aims=None):
        angle, length = super().execute(start, alphas)
        refused = np.abs(np.atleast_2d(alphas)).max(axis=1) > 0.05
        return np.where(refused, 0.0, angle), np.where(refused, 0.0, length)


def test_secant_steps_back_from_strokes_the_robot_would_not_draw():
    targets = np.array([(a, 15.0) for a in PAPER_ANGLES_DEG])
    config = SecantConfig(angle_tol_deg=0.01, length_tol_mm=0.01)
    plain = acquire_secant(LinearRobot(), (30, 30), targets, config)
    cautious = acquire_secant(CautiousRobot(), (30, 30), targets, config, alpha0=plain.alpha_star * 3)
    assert cautious.converged.all()  # every refused start was pulled back into what the robot draws
    np.testing.assert_allclose(cautious.alpha_star, plain.alpha_star, atol=1e-6)


def test_secant_on_the_simulated_nao_needs_a_few_strokes_per_line():
    targets = np.array([(a, 15.0) for a in PAPER_ANGLES_DEG])
    r = acquire_secant(SimulatorExecutor(StrokeSimulator()), (30, 30), targets)
    assert r.converged.all() and np.median(r.strokes_per_line) <= 4 and r.strokes < 60


def test_line_of_a_mask_is_the_pen_path_not_its_outline():
    rect = rectifier(np.array([[0, 240], [240, 240], [240, 0], [0, 0]], float), (60, 60), 4.0)
    mask = np.zeros((240, 240), bool)
    mask[118:122, 38:163] = True  # a round 1 mm pen drawn from x = 10 to 40 mm at y = 30 mm (ink 9.5 to 40.5)
    seen = line_of_mask(mask, rect, aimed_start_mm=(41, 30))
    np.testing.assert_allclose(seen.start_mm, [40.0, 30.0], atol=0.2)  # the end nearer the aim first
    np.testing.assert_allclose(seen.end_mm, [10.0, 30.0], atol=0.2)
    assert abs(seen.length_mm - 30.0) < 0.3 and abs(abs(seen.angle_deg) - 180.0) < 0.5


def test_identified_arm_recovers_a_known_arm():
    sheet = make_sheet()
    true_arm = PlanarArm(L1=0.108, L2=0.111, phi1=0.16, phi2=-0.09, shoulder=(0.001, 0.097))
    q = np.random.default_rng(1).uniform([0.2, -1.3], [0.8, -0.6], (80, 2))
    seen = sheet.to_sheet(true_arm.fk(q)) + np.random.default_rng(2).normal(0, 0.05, (80, 2))
    model, fit = identify_arm(seen, q, sheet)
    assert fit["fit_rms_mm"] < 0.1 < fit["nominal_rms_mm"]
    p = np.array([25.0, 30.0])
    np.testing.assert_allclose(model.pen_mm(model.joints_for(p)), p, atol=1e-6)
    np.testing.assert_allclose(sheet.to_sheet(true_arm.fk(model.joints_for(p))), p, atol=0.2)
