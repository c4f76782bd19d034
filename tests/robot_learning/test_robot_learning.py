"""Learning on the robot itself: variants as real as a NAO, the board that keeps its ink, fine-tuning."""

import dataclasses

import numpy as np
import pytest

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing.shipped import default_calibration, default_map
from cpgdraw.envs import RobotSpec
from cpgdraw.envs.render import distort
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.perception.evaluate import resample_trace, worst_places
from cpgdraw.robot_learning.board import (
    LOOK_S,
    MOVE_S,
    WIPE_S,
    BoardExecutor,
    CountingRobot,
    PlacementConfig,
    RobotCost,
)
from cpgdraw.robot_learning.stroke_measures import chord_deviations
from cpgdraw.robots import CPGAction, SimRobot
from cpgdraw.transfer.fine_tune import FineTuneConfig, fine_tune


class ProtocolOnly:
    """A Robot that exposes the protocol's methods and nothing else: no attribute leads to the simulator."""

    __slots__ = ("sheet_mm", "camera_fovy_deg", "control_dt_s", "dry_run", "move_to", "pen_down", "pen_up", "stroke",
                 "joint_angles", "camera_image", "request_wipe", "close")  # fmt: skip

    def __init__(self, robot):
        self.sheet_mm, self.camera_fovy_deg = robot.sheet_mm, robot.camera_fovy_deg
        self.control_dt_s, self.dry_run = robot.control_dt_s, robot.dry_run
        for name in self.__slots__[4:]:
            method = getattr(robot, name)
            setattr(self, name, lambda *args, _m=method: _m(*args))  # no attribute of this object is the robot


# -- variants as real as a NAO ----------------------------------------------------------------------------
def test_nominal_robot_has_no_play_no_counts_no_distortion():
    spec = RobotSpec.nominal()
    assert spec.backlash_rad == (0.0, 0.0) and spec.encoder_steps == 0 and spec.lens_k1 == spec.lens_k2 == 0.0
    assert StrokeSimulator(robot=spec, nthread=1).model.nq == 6  # the scene as shipped: no rotor joints


def test_a_sampled_variant_has_what_a_nao_has():
    spec = RobotSpec.sample(3)
    assert spec.encoder_steps == 4096
    assert all(np.radians(0.05) <= b <= np.radians(0.3) for b in spec.backlash_rad)
    assert -0.05 <= spec.lens_k1 <= -0.01 and 0 <= spec.lens_k2 <= 0.02
    assert RobotSpec.sample(3) == spec  # same seed, same robot
    q = spec.quantise(np.array([0.3, -0.9]))
    assert np.allclose(q / (2 * np.pi / 4096), np.round(q / (2 * np.pi / 4096)))
    with pytest.raises(CpgdrawError, match="backlash"):
        dataclasses.replace(spec, backlash_rad=(-0.1, 0.0))


def test_gear_play_is_a_dead_band_between_rotor_and_link():
    play = dataclasses.replace(RobotSpec.nominal(), backlash_rad=(np.radians(0.3), np.radians(0.3)))
    sim, tight = StrokeSimulator(robot=play, nthread=1), StrokeSimulator(nthread=1)
    assert sim.model.nq == 8 and sim.model.ntendon == 2
    q = sim.sheet.joints_for(np.array([30.0, 30.0]))
    a = np.array([[0.02, 0.03]])
    loose, firm = sim.evaluate(q[None], a).measure, tight.evaluate(q[None], a).measure
    assert 0.01 < np.linalg.norm(loose.end_mm - firm.end_mm) < 2.0  # a fraction of a mm of play at the pen
    robot = SimRobot(robot=play)
    robot.move_to(q + 0.05)
    robot.move_to(q)  # coming back: the links trail their rotors by half the play
    robot.pen_down()
    assert np.allclose(robot.joint_angles() - q, np.radians(0.15), atol=np.radians(0.05))


def test_lens_distortion_bends_the_image_not_its_centre():
    image = np.zeros((480, 640, 3), np.uint8)
    image[:, 600:] = 255  # a bright band at the right edge
    assert distort(image, 0.0, 0.0, 43.7) is image
    bent = distort(image, -0.05, 0.0, 43.7)
    assert bent.shape == image.shape and bent[240, 320].sum() == 0
    edge = int(np.argmax(bent[240, :, 0] > 127))  # barrel distortion: the edge band moves inwards
    assert 594 <= edge <= 598
    assert not np.array_equal(bent, image)


def test_encoders_of_a_variant_count_whole_steps():
    robot = SimRobot(robot=RobotSpec.sample(1))
    robot.move_to((0.35, -0.96))
    robot.pen_down()
    q = robot.joint_angles() / (2 * np.pi / 4096)
    np.testing.assert_allclose(q, np.round(q), atol=1e-9)
    robot.close()


# -- the board and its costs ------------------------------------------------------------------------------
def test_cost_adds_strokes_moves_looks_and_wipes():
    cost = RobotCost(strokes=10, stroke_s=10.0, moves=20, looks=12, wipes=2)
    assert cost.robot_minutes == pytest.approx((10 + 20 * MOVE_S + 12 * LOOK_S + 2 * WIPE_S) / 60)
    assert (cost + cost).strokes == 20 and cost.to_dict()["robot_minutes"] == cost.robot_minutes


def test_counting_robot_counts_and_a_wipe_clears_the_ink():
    sim = SimRobot()
    robot = CountingRobot(sim)
    robot.move_to((0.35, -0.96))
    robot.pen_down()
    robot.stroke(CPGAction((-0.0284, 0.0343)))
    robot.pen_up()
    robot.camera_image()
    assert len(sim._ink) == 2  # the landing dot and the stroke: ink stays
    robot.request_wipe()
    assert sim._ink == [] and robot.cost.wipes == 1 and robot.cost.strokes == 1 and robot.cost.looks == 1
    robot.close()


@pytest.fixture(scope="module")
def nominal_board():
    sim = SimRobot()
    yield sim, BoardExecutor(ProtocolOnly(CountingRobot(sim)), default_calibration())
    sim.close()


def test_strokes_asked_from_one_start_are_placed_apart_and_measured_as_physics_drew_them(nominal_board):
    sim, board = nominal_board
    cmap = default_map()
    aim = (45.0, 25.0)
    for _ in range(3):  # the same line three times: each moved off the others' ink
        m = board.measure((25.0, 25.0), cmap.plan((25.0, 25.0), *aim)[None], np.array([aim]))
        truth = sim.last_stroke
        trace = np.asarray(truth["trace_mm"])
        assert np.linalg.norm((m.end_mm[0] - m.start_mm[0]) - (trace[-1] - trace[0])) < 0.8  # camera ends
        assert abs(m.angle_deg[0] - truth["angle_deg"]) < 1.5
    placed = np.array(board.placed_mm[-3:])
    assert len({tuple(np.round(p, 3)) for p in placed}) == 3 and np.all(np.linalg.norm(placed - 25.0, axis=1) < 7)


def test_a_full_board_with_no_wipe_left_is_measured_unseen():
    sim = SimRobot()
    board = BoardExecutor(CountingRobot(sim), default_calibration(), wipe_budget=0,
                          placement=PlacementConfig(max_shift_mm=0.0))  # fmt: skip
    a = default_map().plan((30.0, 30.0), 0.0, 15.0)[None]
    first = board.measure((30.0, 30.0), a, np.array([[0.0, 15.0]]), unseen=np.nan)
    again = board.measure((30.0, 30.0), a, np.array([[0.0, 15.0]]), unseen=np.nan)
    assert np.all(np.isfinite(first.deviation_mm)) and np.all(np.isnan(again.deviation_mm))
    assert board.unseen == 1 and board.wipes == 0
    sim.close()


def test_chord_deviations_of_a_known_bow():
    t = np.linspace(0, 1, 400)
    pts = np.column_stack([20 * t, 2.0 * np.sin(np.pi * t)])  # bows 2 mm to the left of (0,0) -> (20,0)
    d = chord_deviations(pts, np.array([0.0, 0.0]), np.array([20.0, 0.0]))
    np.testing.assert_allclose(d, [2 * np.sin(np.pi / 4), 2.0, 2 * np.sin(np.pi / 4)], atol=0.05)


def test_worst_places_of_an_offset_line():
    line = np.array([[[0.0, 0.0], [20.0, 0.0]]])
    ink = np.column_stack([np.linspace(0, 20, 9), np.full(9, 0.5)])
    assert len(resample_trace(ink)) == 81  # every 0.25 mm along the 20 mm trace
    worst = worst_places([ink], line)
    assert worst["p95_mm"] == pytest.approx(0.5, abs=1e-6) and worst["max_mm"] == pytest.approx(0.5, abs=1e-6)
    assert worst_places([], line)["max_mm"] == float("inf")


# -- fine-tuning through the protocol only ---------------------------------------------------------------
def test_fine_tuning_runs_on_a_robot_that_exposes_only_the_protocol():
    sim = SimRobot(robot=RobotSpec.sample(2))
    counting = CountingRobot(sim)
    board = BoardExecutor(ProtocolOnly(counting), default_calibration(), wipe_budget=1)
    prior = default_map()
    tuned, log = fine_tune(prior, board, FineTuneConfig(max_strokes=8, rounds=2), seed=0)
    assert counting.cost.strokes == 8 and sum(r["strokes"] for r in log["rounds"]) == 8
    np.testing.assert_array_equal(tuned.alphas, prior.alphas)  # the prior's neurons stay; corrections beside
    assert np.abs(tuned.corrections).max() > 0 and prior.corrections is None
    lines = [(a, n) for n in prior.lengths_mm for a in prior.angles_deg]
    assert any(not np.allclose(tuned.plan((30.0, 30.0), a, n), prior.plan((30.0, 30.0), a, n)) for a, n in lines)
    assert tuned.meta["fine_tuned"] and not prior.meta.get("fine_tuned")
    other = BoardExecutor(CountingRobot(SimRobot(robot=RobotSpec.sample(2))), default_calibration(), wipe_budget=1)
    again, _ = fine_tune(prior, other, FineTuneConfig(max_strokes=8, rounds=2), seed=0)
    np.testing.assert_allclose(again.corrections, tuned.corrections)  # same seed, same robot, same result
    sim.close()


def test_fine_tune_config_refuses_bad_budgets():
    with pytest.raises(CpgdrawError, match="max_strokes"):
        FineTuneConfig(max_strokes=0)
    with pytest.raises(CpgdrawError, match="rounds"):
        FineTuneConfig(max_strokes=3, rounds=5)


def test_a_fine_tuned_map_saves_its_corrections(tmp_path):
    from cpgdraw.transfer.coordination_map import CoordinationMap

    prior = default_map()
    tuned = CoordinationMap.from_dict(prior.to_dict())
    tuned.corrections = np.zeros_like(np.nan_to_num(prior.alphas))
    tuned.corrections[..., 0] = 0.001
    tuned.save(tmp_path / "map.json")
    again = CoordinationMap.load(tmp_path / "map.json")
    np.testing.assert_allclose(again.corrections, tuned.corrections)
    plan, base = again.plan((30.0, 30.0), 45.0, 25.0), prior.plan((30.0, 30.0), 45.0, 25.0)
    assert plan[0] == pytest.approx(base[0] + 0.001, abs=1e-9) and plan[1] == pytest.approx(base[1])
    assert again.straight_in_one((30.0, 30.0), -45.0, 39.0) == prior.straight_in_one((30.0, 30.0), -45.0, 39.0)
    with pytest.raises(CpgdrawError, match="corrections"):
        CoordinationMap.from_dict({**prior.to_dict(), "corrections": [[1.0]]})


# -- arc dynamics numbers through the protocol only -------------------------------------------------------
class NominalArm:
    """The arm model a perfect identification of the nominal NAO gives."""

    def pen_mm(self, q):
        from cpgdraw.envs.scene import make_sheet

        return make_sheet().pen_mm(np.asarray(q, float))


def test_arc_error_of_a_known_arc():
    from cpgdraw.envs.arc_measure import arc_points
    from cpgdraw.transfer.arc_fine_tune import arc_error

    target = (90.0, 10.0, -180.0)  # up, turning right: centre 10 mm right of the start, end 20 mm right
    start = np.array([20.0, 30.0])
    end = arc_points(start, *target, [1.0])[0]
    np.testing.assert_allclose(end, [40.0, 30.0], atol=1e-9)
    np.testing.assert_allclose(arc_error(start, end, [30.0, 30.0], 10.0, target), 0.0, atol=1e-9)
    r = arc_error(start, end + [0.5, 0.0], [30.2, 29.9], 10.3, target)
    np.testing.assert_allclose(r, [0.2, -0.1, 0.3, 0.5, 0.0], atol=1e-9)
    assert np.isnan(arc_error(start, [np.nan, np.nan], [30.0, 30.0], 10.0, target)[3:]).all()


def test_gauss_newton_step_uses_the_measured_rows_only():
    from cpgdraw.transfer.arc_fine_tune import PARAM_SCALE, ArcFineTuneConfig, gauss_newton_step

    config = ArcFineTuneConfig(damping=1e-9, max_step=10.0)
    J = np.diag([1.0, 2.0, 3.0, 4.0, 5.0])[:, :4] / PARAM_SCALE  # one unit of the box moves a row by 1-4 mm
    J[4, 0] = 1.0 / PARAM_SCALE[0]
    r = np.array([0.1, 0.2, 0.3, 0.4, np.nan])  # the fifth row unmeasured: it must not pull the step
    np.testing.assert_allclose(gauss_newton_step(J, r, config) / PARAM_SCALE, [-0.1, -0.1, -0.1, -0.1], atol=1e-6)
    assert not gauss_newton_step(J, np.full(5, np.nan), config).any()  # nothing measured: no change


def test_arc_fine_tuning_pulls_wrong_numbers_back_through_the_protocol_only():
    """On the nominal NAO the shipped numbers are right: start from wrong gains, the robot's arcs pull
    them back (the encoders through a perfect arm, the camera's circles)."""
    from cpgdraw.transfer.arc_fine_tune import ArcFineTuneConfig, fine_tune_arcs
    from cpgdraw.transfer.arc_map import ArcMap

    shipped = ArcMap.load_default()
    wrong = ArcMap.load_default()
    wrong.params = wrong.params + np.array([0.06, -0.05, 0.0, 0.0])
    sim = SimRobot()
    cal = default_calibration()
    board = BoardExecutor(ProtocolOnly(CountingRobot(sim)), cal, arm=NominalArm(), wipe_budget=2)
    tuned, log = fine_tune_arcs(wrong, board, cal.joints_for, ArcFineTuneConfig(max_strokes=12, rounds=2), seed=0)
    sim.close()
    gap_before = np.abs(wrong.params[:, :2] - shipped.params[:, :2]).mean()
    gap_after = np.abs(tuned.params[:, :2] - shipped.params[:, :2]).mean()
    assert gap_after < 0.6 * gap_before, (gap_before, gap_after)
    assert [r["arcs"] for r in log["rounds"]] == [6, 6] and board.strokes == 12
    assert all(r["seen"] >= 4 and np.isfinite(r["end_error_mm"]["mean"]) for r in log["rounds"])
    assert tuned.meta["fine_tuned"] and np.allclose(tuned.meta["prior_params"], wrong.params)


def test_arc_fine_tune_config_refuses_bad_budgets():
    from cpgdraw.transfer.arc_fine_tune import ArcFineTuneConfig

    with pytest.raises(CpgdrawError, match="max_strokes"):
        ArcFineTuneConfig(max_strokes=0)
    with pytest.raises(CpgdrawError, match="gain"):
        ArcFineTuneConfig(gain=0.0)


def test_the_datasheet_prior_spares_postures_and_skips_none_the_camera_would_have_used():
    from cpgdraw.robot_learning import calibrate
    from cpgdraw.robots import SimRobot

    runs = []
    for near in (None, 15.0):
        robot = SimRobot()
        runs.append(calibrate(robot, samples=10, seed=3, near_sheet_mm=near))
        robot.close()
    every, near = runs
    np.testing.assert_array_equal(every.joints_rad, near.joints_rad)  # the same postures seen, in the same order
    np.testing.assert_array_equal(every.positions_mm, near.positions_mm)
    assert near.marker_height_mm == every.marker_height_mm and near.postures_tried < every.postures_tried / 3
    robot = SimRobot()
    with pytest.raises(CpgdrawError, match=r"near_sheet_mm must be in \[0, 100\]"):
        calibrate(robot, samples=10, near_sheet_mm=-1.0)
    robot.close()
