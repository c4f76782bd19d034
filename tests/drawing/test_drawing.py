"""The drawing library: the Robot protocol, SimRobot, motor programs, draw_figure, the calibration procedure."""

import pathlib
import re

import numpy as np
import pytest

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing import draw_figure, ik_line, order_strokes
from cpgdraw.drawing.figure import Drawer
from cpgdraw.drawing.seeing import Photo
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.perception import make_line
from cpgdraw.perception.patterns import figure_lines, hard_photo, render_pattern
from cpgdraw.robot_learning.calibrate import _new_dot
from cpgdraw.robots import CPGAction, FilmConfig, JointTrajectory, Robot, SimRobot

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_sim_robot_is_a_robot_and_its_stroke_is_the_env_stroke():
    robot = SimRobot()
    assert isinstance(robot, Robot)
    sim = StrokeSimulator(nthread=1)
    q = sim.sheet.joints_for(np.array([25.0, 30.0]))
    alpha = np.array([-0.03, 0.035])
    expected = sim.evaluate(q[None], alpha[None])
    robot.move_to(q)
    robot.pen_down()
    log = robot.stroke(CPGAction(tuple(alpha)))
    assert log.commands == 1 and log.duration_s == 1.0
    np.testing.assert_array_equal(robot.last_stroke["trace_mm"], expected.measure.traces[0])
    np.testing.assert_allclose(robot.joint_angles(), expected.final_qroll[0])
    robot.close()


def test_robot_refuses_what_a_nao_cannot_do():
    robot = SimRobot()
    with pytest.raises(CpgdrawError, match="LShoulderRoll \\[-0.3142, 1.3265\\]"):
        robot.move_to((2.0, -0.5))
    with pytest.raises(CpgdrawError, match="pen_down"):
        robot.stroke(CPGAction((0.01, 0.01)))
    robot.pen_down()
    with pytest.raises(CpgdrawError, match="lift the pen"):
        robot.move_to((0.3, -0.9))
    with pytest.raises(CpgdrawError, match="finite"):
        CPGAction((np.nan, 0.0))
    robot.close()


def test_joint_trajectory_holds_each_command_until_the_next():
    program = JointTrajectory(np.array([0.0, 0.1]), np.array([[1.0, -1.0], [2.0, -2.0]]), 1.0, 2)
    got = program.targets(np.zeros(2), np.array([0.0, 0.05, 0.1, 0.5]))
    np.testing.assert_array_equal(got, [[1, -1], [1, -1], [2, -2], [2, -2]])
    late = JointTrajectory(np.array([0.2]), np.array([[1.0, -1.0]]), 1.0, 1)
    np.testing.assert_array_equal(late.targets(np.array([5.0, 6.0]), np.array([0.0, 0.3])), [[5, 6], [1, -1]])


def test_ik_baseline_draws_a_straight_line_with_many_commands():
    robot = SimRobot()
    plan = ik_line(robot.sim.sheet, (20.0, 20.0), (40.0, 40.0))
    assert plan.commands == 15
    robot.move_to(robot.sim.sheet.joints_for(np.array([20.0, 20.0])))
    robot.pen_down()
    assert robot.stroke(plan.program).commands == 15
    s = robot.last_stroke
    assert abs(s["angle_deg"] - 45.0) < 0.5 and abs(s["length_mm"] - np.hypot(20, 20)) < 0.5
    assert s["straightness_mm"] < 0.3
    with pytest.raises(ValueError, match="reach"):
        ik_line(robot.sim.sheet, (20.0, 20.0), (200.0, 40.0))
    robot.close()


def test_order_strokes_is_a_greedy_tour_from_the_pen():
    lines = [make_line((0, 0), (10, 0)), make_line((50, 50), (40, 50)), make_line((12, 0), (30, 0))]
    order = order_strokes(lines, (41, 51))
    assert [i for i, _, _ in order] == [1, 2, 0]
    np.testing.assert_array_equal(order[0][1], [40, 50])  # the nearer end first
    np.testing.assert_array_equal(order[1][1], [30, 0])


def test_draw_figure_from_python_without_the_cli():
    true = figure_lines("T")
    result = draw_figure(render_pattern(true), (60, 60), reference=true, record=FilmConfig(96, 72))
    # T's top bar needs the elbow to reverse: a line may be drawn in pieces
    assert len(result.lines) == 2 and {s["line"] for s in result.strokes} == {0, 1}
    assert result.ink_mm.shape[1] == 2 and len(result.ink_mm) > 200
    assert result.metrics_vs_figure["coverage"] > 0.95 and result.metrics_vs_figure["chamfer_mm"] < 1.0
    assert all(s["commands"] == 1 for s in result.strokes)
    assert result.frames[0].shape == (72, 2 * 96 + 8, 3)  # the wide shot beside the close-up
    assert set(result.to_dict()) >= {"sheet_mm", "lines_detected", "strokes", "metrics", "timing_s"}
    result.robot.close()


def test_draw_figure_copies_a_hard_perspective_photo():
    true = figure_lines("Z")
    photo, _ = hard_photo(render_pattern(true), (60, 60), np.random.default_rng(3), (320, 240))
    result = draw_figure(Photo(photo), (60, 60), reference=true)
    # Z's top bar needs the elbow to reverse: drawn in pieces, each one CPG command
    assert len(result.lines) == 3 and len(result.strokes) > 3 and all(s["commands"] == 1 for s in result.strokes)
    assert result.metrics_vs_figure["coverage"] > 0.95 and result.metrics_vs_figure["chamfer_mm"] < 1.2
    result.robot.close()


def test_draw_figure_bad_input():
    with pytest.raises(CpgdrawError, match="controller"):
        draw_figure(render_pattern(figure_lines("T")), drawer=Drawer("spline"))
    with pytest.raises(CpgdrawError, match="--fit"):
        draw_figure(render_pattern(figure_lines("T")), (120, 120))


def test_a_new_ink_dot_is_told_from_the_old_ones():
    before = np.array([[10.0, 10.0], [30.0, 30.0]])
    np.testing.assert_array_equal(_new_dot(before, np.vstack([before, [[20.0, 5.0]]])), [20.0, 5.0])
    assert _new_dot(before, before) is None


def test_drawing_code_asks_robots_nothing_outside_the_protocols():
    """No hasattr/getattr probing of robots and no reach into a SimRobot's simulator in the drawing pipeline."""
    for name in (
        "drawing/figure.py",
        "drawing/planner.py",
        "drawing/seeing.py",
        "drawing/arcs.py",
        "robot_learning/starts.py",
    ):
        text = (ROOT / name).read_text()
        assert not re.search(r"hasattr\(|getattr\(|robot\.sim\b", text), name


def test_figure_metrics_report_the_worst_places_and_the_strokes_that_land_off():
    from cpgdraw.drawing.figure import figure_metrics, stroke_end_errors

    line = np.array([[[0.0, 0.0], [10.0, 0.0]]])
    trace = np.column_stack([np.linspace(0.0, 10.0, 41), np.full(41, 0.5)])  # 0.5 mm beside the line
    ends = stroke_end_errors(trace, np.array([0.0, 0.0]), np.array([10.0, 0.0]), ordered=True)
    assert ends == {"start_error_mm": 0.5, "end_error_mm": 0.5}
    assert stroke_end_errors(trace, line[0, 0], line[0, 1], ordered=False)["start_error_mm"] is None  # camera ink
    from cpgdraw.perception.reference import Reference

    off = {"start_error_mm": 0.2, "end_error_mm": 1.4}
    strokes = [
        {"trace_mm": [], "truth": {"trace_mm": trace, **ends}},
        {"trace_mm": trace.tolist(), **off},
        {"trace_mm": [], "start_error_mm": None, "end_error_mm": None},
    ]  # simulated, seen, seen nothing
    m = figure_metrics(strokes, Reference.from_segments(line))
    assert m["p95_mm"] == pytest.approx(0.5, abs=1e-6) and m["max_mm"] == pytest.approx(0.5, abs=1e-6)
    assert m["strokes_off"] == 1 and m["end_error_mm"]["max"] == pytest.approx(1.4)
    assert m["start_error_mm"]["mean"] == pytest.approx(0.35)
