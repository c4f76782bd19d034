"""Honest by construction: nothing that decides reads simulator truth. A robot that offers only the `Robot`
protocol around a SimRobot decides exactly as the SimRobot itself (which is also a `SimulatorTruth`): the same
postures and the same motor programs, to 1e-9, in drawing, calibrating and learning."""

import numpy as np
import pytest

from cpgdraw import drawing, robot_learning, robots
from cpgdraw.drawing import OnSheet
from cpgdraw.drawing.seeing import camera_meter
from cpgdraw.drawing.shipped import default_calibration, default_map
from cpgdraw.envs import RobotSpec
from cpgdraw.perception.patterns import figure_lines, render_pattern
from cpgdraw.robot_learning.board import BoardExecutor, CountingRobot
from cpgdraw.robots import SimRobot, SimulatorTruth
from cpgdraw.robots.executor import execute_stroke, seen_line
from cpgdraw.robots.protocol import look
from cpgdraw.transfer.fine_tune import FineTuneConfig, fine_tune
from tests.robot_learning.test_robot_learning import ProtocolOnly


class RecordingSim(SimRobot):
    """A SimRobot that logs every posture it is sent to and every motor program it executes."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.log: list[tuple[str, np.ndarray]] = []

    def move_to(self, q_roll) -> None:
        self.log.append(("move", np.asarray(q_roll, float).copy()))
        super().move_to(q_roll)

    def stroke(self, program):
        what = program.action if hasattr(program, "action") else np.asarray(getattr(program, "alphas", []), float)
        self.log.append(("stroke", np.asarray(what, float).copy()))
        return super().stroke(program)


def _same_decisions(a: RecordingSim, b: RecordingSim) -> None:
    assert [k for k, _ in a.log] == [k for k, _ in b.log] and len(a.log) > 4
    for (_, x), (_, y) in zip(a.log, b.log):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-9)


def _twins(seed: int = 2) -> tuple[RecordingSim, RecordingSim]:
    return RecordingSim(robot=RobotSpec.sample(seed)), RecordingSim(robot=RobotSpec.sample(seed))


def test_the_wrapper_offers_the_protocol_and_no_truth():
    sim = SimRobot()
    wrapped = ProtocolOnly(sim)
    assert isinstance(sim, SimulatorTruth) and not isinstance(wrapped, SimulatorTruth)
    assert not hasattr(wrapped, "last_stroke") and not hasattr(wrapped, "sim")
    sim.close()


@pytest.mark.parametrize("figure", ["A"])
def test_drawing_a_figure_on_the_board_decides_from_the_senses_only(figure):
    true = figure_lines(figure)
    direct, inner = _twins()
    for sim in (direct, inner):
        sim.place_figure(render_pattern(true))
    seen_direct = drawing.draw_figure(OnSheet(), (60, 60), direct)
    seen_wrapped = drawing.draw_figure(OnSheet(), (60, 60), ProtocolOnly(inner))
    _same_decisions(direct, inner)
    assert seen_direct.warnings == seen_wrapped.warnings and len(seen_direct.strokes) >= 3
    # the truth is recorded beside what was sensed (evaluation only), where the robot is simulated
    assert all("truth" in s for s in seen_direct.strokes) and not any("truth" in s for s in seen_wrapped.strokes)
    for s, w in zip(seen_direct.strokes, seen_wrapped.strokes):
        assert s["ink_start_mm"] == w["ink_start_mm"] and s["ink_end_mm"] == w["ink_end_mm"]
    direct.close(), inner.close()


def test_calibrating_decides_from_the_senses_only():
    direct, inner = RecordingSim(), RecordingSim()
    a = robot_learning.calibrate(direct, samples=10, seed=2, near_sheet_mm=15.0)
    b = robot_learning.calibrate(ProtocolOnly(inner), samples=10, seed=2, near_sheet_mm=15.0)
    _same_decisions(direct, inner)
    np.testing.assert_allclose(a.positions_mm, b.positions_mm, rtol=0, atol=1e-9)
    assert len(a.positions_mm) == 10 and 5.0 < a.marker_height_mm < 11.0 and a.postures_tried >= 10
    direct.close(), inner.close()


def test_learning_strokes_decide_from_the_senses_only():
    direct, inner = _twins(2)
    logs = []
    for robot in (CountingRobot(direct), ProtocolOnly(CountingRobot(inner))):
        board = BoardExecutor(robot, default_calibration(), wipe_budget=1)
        tuned, _ = fine_tune(default_map(), board, FineTuneConfig(max_strokes=5, rounds=1), seed=0)
        logs.append((tuned.corrections, board.history))
    _same_decisions(direct, inner)
    np.testing.assert_allclose(logs[0][0], logs[1][0], rtol=0, atol=1e-9)
    direct.close(), inner.close()


# -- every number against the figure as given ------------------------------------------------------------------
CIRCLE_AND_DOT = """<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60" width="60mm" height="60mm">
  <circle cx="30" cy="30" r="25" fill="none" stroke="black" stroke-width="1"/>
  <line x1="30" y1="30" x2="30" y2="30" stroke="black" stroke-width="2" stroke-linecap="round"/>
</svg>"""


def _outside_measure(traces: list, tol_mm: float = 2.0) -> tuple[float, float]:
    """Coverage and worst place of ink against the circle (centre (30, 30), r 25) and the dot at its centre,
    from the geometry itself: the circle every 0.05 deg, the ink interpolated every 0.1 mm along each trace."""
    from scipy.spatial import cKDTree

    ink = []
    for t in traces:
        t = np.asarray(t, float)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(t, axis=0), axis=1))])
        at = np.arange(0.0, s[-1] + 1e-9, 0.1)
        ink.append(np.column_stack([np.interp(at, s, t[:, 0]), np.interp(at, s, t[:, 1])]))
    ink = np.concatenate(ink)
    theta = np.radians(np.arange(0.0, 360.0, 0.05))
    figure = np.vstack([30 + 25 * np.column_stack([np.cos(theta), np.sin(theta)]), [[30.0, 30.0]]])
    to_ink, _ = cKDTree(ink).query(figure)
    r = np.linalg.norm(ink - 30.0, axis=1)
    to_figure = np.minimum(np.abs(r - 25.0), r)
    return float(np.mean(to_ink <= tol_mm)), float(max(to_ink.max(), to_figure.max()))


def test_an_svg_is_scored_against_its_own_geometry_and_what_is_not_drawn_is_named(tmp_path):
    from cpgdraw.perception.svg import read_svg, svg_reference

    path = tmp_path / "circle_dot.svg"
    path.write_text(CIRCLE_AND_DOT)
    figure = drawing.Primitives(read_svg(path, (60, 60)), reference=svg_reference(path, (60, 60)))
    d = drawing.draw_figure(figure, (60, 60))
    doc = d.to_dict()
    assert doc["reference"]["kind"] == "svg" and doc["reference"]["parts"] == 2
    coverage, worst = _outside_measure([s["truth"]["trace_mm"] for s in d.strokes + d.probes])
    assert doc["metrics"]["coverage"] == pytest.approx(coverage, abs=0.02)
    assert doc["metrics"]["max_mm"] == pytest.approx(worst, abs=0.1)
    (dot,) = [s for s in d.strokes if s.get("kind") == "dot"]  # the round-capped point is drawn where it is
    assert np.linalg.norm(np.mean(dot["truth"]["trace_mm"], axis=0) - [30.0, 30.0]) < 0.5
    assert not any("not drawn" in w for w in d.warnings)
    d.robot.close()


# -- studies a reviewer believes ----------------------------------------------------------------------------------
def _robot(seed: int, values: dict) -> dict:
    """A mismatch.json robot whose drawers' chamfer on two figures is values[drawer] (+ a figure offset)."""
    from cpgdraw.studies.mismatch import METRICS

    return {"seed": seed, "results": {c: {"figures": {f: {m: v + 0.1 * k for m in METRICS} for k, f in enumerate("AX")}}
                                      for c, v in values.items()}}  # fmt: skip


def test_mismatch_claims_a_difference_only_where_its_interval_excludes_zero():
    from cpgdraw.studies.intervals import interval, summarise
    from cpgdraw.studies.mismatch import CONTROLLERS

    rng = np.random.default_rng(0)
    robots = []
    for seed in range(10):
        base = 0.3 + 0.05 * rng.standard_normal()  # what the variant's calibration costs every drawer
        values = {c: base for c in CONTROLLERS}
        values["fine_tuned"] = base - 0.04 + 0.005 * rng.standard_normal()  # clearly better, variant by variant
        values["ik_identified"] = base + 0.02 * rng.standard_normal()  # no better, no worse
        robots.append(_robot(seed, values))
    summary, paired = summarise(robots)
    lo, hi = paired["fine_tuned - draw_default"]["chamfer_mm"]["ci95"]
    assert hi < 0 and paired["fine_tuned - draw_default"]["chamfer_mm"]["mean"] == pytest.approx(-0.04, abs=0.01)
    lo, hi = paired["fine_tuned - ik_identified"]["chamfer_mm"]["ci95"]
    assert hi < 0 or lo > 0 or (lo < 0 < hi)  # an interval, whatever it says
    lo, hi = paired["ik_identified - ik_nominal"]["chamfer_mm"]["ci95"]
    assert lo < 0 < hi  # noise: no claim
    # the drawers' own spreads share the variants' spread: unpaired, the same gap would not stand
    a, b = summary["fine_tuned"]["chamfer_mm"]["ci95"], summary["draw_default"]["chamfer_mm"]["ci95"]
    assert a[1] > b[0]
    assert interval([0.2, 0.3], seed=1) == interval([0.2, 0.3], seed=1)  # same seed, same interval
    assert np.isnan(interval([0.2])["ci95"][0])


def test_a_gap_that_grows_with_friction_has_a_slope_whose_interval_excludes_zero():
    from cpgdraw.studies.intervals import slope_interval

    rng = np.random.default_rng(1)
    robots = []
    for seed in range(10):
        friction, latency = rng.uniform(0, 0.03, 2), float(rng.uniform(0, 0.02))
        gap = 4.0 * friction.sum() + 0.005 * rng.standard_normal()  # A suffers from friction, not from latency
        robot = _robot(seed, {"draw_learned": 0.3 + gap, "ik_identified": 0.3})
        robot["spec"] = {"friction_nm": friction.tolist(), "latency_s": latency}
        robots.append(robot)
    friction = slope_interval(robots, "draw_learned", "ik_identified", "friction_nm")
    assert friction["slope"] == pytest.approx(4.0, abs=0.5) and friction["ci95"][0] > 0 and friction["n"] == 10
    lo, hi = slope_interval(robots, "draw_learned", "ik_identified", "latency_s")["ci95"]
    assert lo < 0 < hi  # no claim


def test_an_arcs_ends_are_found_across_the_widest_gap_of_its_pixels():
    from cpgdraw.robots.executor import seen_arc_ends

    theta = np.radians(np.linspace(10.0, 250.0, 400))
    arc = np.column_stack([30 + 10 * np.cos(theta), 30 + 10 * np.sin(theta)])
    pixels = arc[np.random.default_rng(1).permutation(400)]  # a camera's pixels come in no order
    a, b = seen_arc_ends(pixels, aimed_start_mm=(40.0, 32.0))
    np.testing.assert_allclose(a, [30 + 10 * np.cos(np.radians(10)), 30 + 10 * np.sin(np.radians(10))], atol=0.05)
    np.testing.assert_allclose(b, [30 + 10 * np.cos(np.radians(250)), 30 + 10 * np.sin(np.radians(250))], atol=0.05)
    full = np.radians(np.linspace(0.0, 359.0, 400))
    assert seen_arc_ends(np.column_stack([np.cos(full), np.sin(full)]) * 10, (10.0, 0.0)) is None  # closed


def test_a_stroke_that_starts_on_older_ink_has_no_trusted_start():
    sim = SimRobot()
    meter = camera_meter(sim, look(sim), OnSheet())
    q = default_calibration().joints_for(np.array([20.0, 30.0]))
    first = execute_stroke(sim, q, robots.CPGAction((-0.03, 0.0)), meter, (20.0, 30.0))
    again = execute_stroke(sim, q, robots.CPGAction((0.03, 0.0)), meter, (20.0, 30.0))
    assert first.seen.start_clear and first.seen.end_clear and first.seen.length_mm > 5
    assert not again.seen.start_clear  # it set off from the first stroke's ink: its start is hidden there
    assert seen_line(again.seen)["ink_start_mm"] is None
    assert first.truth is not None and len(first.truth["trace_mm"]) > 100
    sim.close()
