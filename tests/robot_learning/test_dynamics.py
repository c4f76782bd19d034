"""The robot's dynamics learned from its own strokes (robot_learning.dynamics): the model, the residuals, the gate."""

from __future__ import annotations

import numpy as np
import pytest

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing.shipped import default_calibration, default_map
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.robot_learning.board import BoardExecutor, CountingRobot
from cpgdraw.robot_learning.dynamics import THETA_NOMINAL, DynamicsConfig, Samples, learn_dynamics, rms, spec_of
from cpgdraw.robots.sim_robot import SimRobot
from cpgdraw.studies.mismatch import MismatchConfig, default_planner
from cpgdraw.transfer.rehearse import Rehearsal
from tests.robot_learning.test_robot_learning import ProtocolOnly

# a weak shoulder, a heavy elbow gear train, dry friction and play: theta as robot_learning.dynamics defines it
THETA_WEAK = np.array([-0.3, 0.0, 0.0, 0.3, 2.0, 2.0, 2.0, 2.0, 0.35])


def test_the_nominal_theta_is_the_nominal_nao():
    assert spec_of(THETA_NOMINAL).is_nominal
    spec = spec_of(THETA_WEAK)
    assert spec.servo_gain_scale[0] == pytest.approx(np.exp(-0.3)) and spec.friction_nm == (0.02, 0.02)
    assert spec.link_scale == (1.0, 1.0) and spec.joint_offset_rad == (0.0, 0.0)  # the kinematics stay nominal


def _samples(theta, n: int = 8) -> Samples:
    """Strokes of the default map drawn in a simulator of `theta`, sensed exactly (no camera noise)."""
    cmap, cal = default_map(), default_calibration()
    rng = np.random.default_rng(3)
    starts = rng.uniform(18.0, 42.0, (n, 2))
    aims = np.column_stack([rng.uniform(-180.0, 180.0, n), rng.uniform(10.0, 20.0, n)])
    actions = np.array([cmap.plan(s, *a) for s, a in zip(starts, aims)])
    q0 = cal.joints_for(starts)
    sim = StrokeSimulator(make_sheet(DEFAULT_SHEET_MM), robot=spec_of(theta), nthread=2)
    batch = sim.run(sim.settle(q0), q0, actions)
    sim.close()
    ends = np.stack([batch.measure.start_mm, batch.measure.end_mm], axis=1)
    return Samples(q0, actions, batch.final_qroll, batch.measure.deviation_mm, q0, ends)


def test_the_residuals_vanish_at_the_dynamics_that_drew_the_strokes():
    samples = _samples(THETA_WEAK)
    assert rms(THETA_WEAK, samples, DEFAULT_SHEET_MM) < 1e-6
    assert rms(THETA_NOMINAL, samples, DEFAULT_SHEET_MM) > 1.0  # the nominal model ends and bows elsewhere
    both = samples + samples
    assert len(both) == 16 and rms(THETA_WEAK, both, DEFAULT_SHEET_MM) < 1e-6


def test_a_stroke_the_camera_could_not_see_is_judged_by_its_encoders_alone():
    s = _samples(THETA_WEAK, 4)
    hidden = Samples(s.q_start, s.action, s.q_end, np.full_like(s.deviation_mm, np.nan), s.q_down, s.seen_ends_mm)
    assert rms(THETA_WEAK, hidden, DEFAULT_SHEET_MM) < 1e-6
    assert rms(THETA_NOMINAL, hidden, DEFAULT_SHEET_MM) > 0.5


def test_a_rehearsal_runs_in_the_simulator_of_the_learned_dynamics():
    spec = spec_of(THETA_WEAK)
    rehearsal = Rehearsal(DEFAULT_SHEET_MM, robot=spec)
    assert rehearsal.sim.robot == spec and Rehearsal(DEFAULT_SHEET_MM).sim.robot.is_nominal
    rehearsal.close()


def test_bad_budgets_and_drawers_are_refused():
    with pytest.raises(CpgdrawError, match="rounds"):
        DynamicsConfig(rounds=0)
    with pytest.raises(CpgdrawError, match="lengths_mm"):
        DynamicsConfig(lengths_mm=(20.0, 10.0))
    with pytest.raises(CpgdrawError, match="unknown drawer"):
        MismatchConfig(drawers=("draw_default", "draw_best"))


@pytest.mark.slow  # ~15 s: 3 rounds of 6 strokes on a simulated NAO, two small fits
def test_on_the_nominal_nao_learning_never_keeps_a_model_worse_than_its_prior():
    sim = SimRobot()
    robot = CountingRobot(sim)
    cal = default_calibration()
    executor = BoardExecutor(ProtocolOnly(robot), cal, wipe_budget=2)
    config = DynamicsConfig(rounds=3, strokes_per_round=6, max_fits=3, noise_floor=0.0)
    learned = learn_dynamics(executor, lambda spec: default_planner(cal, spec), config, seed=1)
    sim.close()
    assert learned.strokes == sum(r["strokes"] for r in learned.rounds) <= 18 and robot.cost.strokes == learned.strokes
    for r in learned.rounds[1:]:  # each fit judged on strokes it never saw, against the model it would replace
        assert "candidate_rms" in r and r["kept_candidate"] == (r["candidate_rms"] < r["kept_rms"])
    judged = [r for r in learned.rounds if r.get("kept_candidate")]
    if learned.identified:  # kept only where the robot's own held-out measure said it paid
        assert judged and judged[-1]["candidate_rms"] < judged[-1]["kept_rms"]
    else:
        assert not judged and np.array_equal(learned.theta, THETA_NOMINAL)
    assert learned.to_dict()["strokes"] == learned.strokes


def test_the_learning_strokes_ends_correct_the_calibration_where_the_camera_saw_them():
    from cpgdraw.robot_learning.dynamics import LearnedDynamics

    cal = default_calibration()
    p = np.array([[20.0, 30.0], [40.0, 30.0]])
    dq = np.radians([0.3, -0.2])
    q = cal.joints_for(p) + dq
    nan = np.full((1, 2, 2), np.nan)
    ends = np.concatenate([p[None], nan])  # the second stroke was hidden by old ink: it teaches nothing
    samples = Samples(np.zeros((2, 2)), np.zeros((2, 4)), np.stack([q[1], q[1]]), np.zeros((2, 3)),
                      np.stack([q[0], q[0]]), ends)  # fmt: skip
    points, joints = samples.pairs()
    assert np.allclose(points, p) and np.allclose(joints, q)
    corrected = LearnedDynamics(THETA_NOMINAL, 2, samples=samples).self_calibrated(cal)
    assert corrected.pairs == 2
    shift = corrected.joints_for(p[0]) - cal.joints_for(p[0])
    assert np.allclose(shift / dq, shift[0] / dq[0]) and 0.6 < shift[0] / dq[0] < 1.0  # toward what the ink said


def test_the_self_calibration_drops_a_wrong_blob_and_chooses_its_reach_from_the_pairs():
    from cpgdraw.robot_learning.starts import InkCorrectedCalibration, StartCorrectionConfig, self_corrected

    cal, rng = default_calibration(), np.random.default_rng(0)
    p = rng.uniform(8.0, 52.0, (300, 2))
    field = lambda x: np.radians(0.15) * np.stack([np.sin(x[..., 0] / 4.0), np.cos(x[..., 1] / 4.0)], -1)  # noqa: E731
    q = cal.joints_for(p) + field(p) + rng.normal(0.0, np.radians(0.02), (300, 2))
    q[:5] += np.radians(2.0)  # five ink ends seen on the wrong blob
    corrected, report = self_corrected(cal, p, q)
    assert report["pairs"] == 300 and report["kept"] <= 295 and report["sigma_mm"] < 12.0
    naive = InkCorrectedCalibration(cal, StartCorrectionConfig(max_pairs=1000))
    for point, joints in zip(p, q):
        naive.add(point, joints)
    grid = np.stack(np.meshgrid(np.linspace(12, 48, 7), np.linspace(12, 48, 7)), -1).reshape(-1, 2)
    error = lambda c: np.abs(c.joints_for(grid) - cal.joints_for(grid) - field(grid)).mean()  # noqa: E731
    assert error(corrected) < 0.5 * error(naive)
