"""Curves (issue 14): arc motor programs, NaoDrawArc-v0, arc primitives from images and SVG, arc maps."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the envs)
from cpg.arc import ArcProgram, arc_targets, fit_arc_action
from envs.arc_measure import arc_points, fit_circle, measure_arcs, swept_deg, validate_arc
from perception.patterns import curve_figure, figure_lines, render_pattern, render_primitives
from perception.pipeline import perceive_pattern
from perception.primitives import Arc, arc_as_chords, primitive_segments, split_path
from transfer.arc_map import NOMINAL, ArcMap

TIMES = np.arange(800) * 0.002


def test_arc_program_zero_action_holds_and_fit_recovers_a_program():
    program = ArcProgram()
    q0 = np.array([[0.4, -1.0]])
    still = arc_targets(np.zeros((1, program.action_dim)), q0, TIMES, program)
    assert np.allclose(still, q0[:, None, :])
    action = np.random.default_rng(0).normal(scale=0.01, size=program.action_dim)
    want = arc_targets(action[None], q0, TIMES, program)[0] - q0[0]
    fitted = fit_arc_action(want, TIMES, program)
    got = arc_targets(fitted[None], q0, TIMES, program)[0] - q0[0]
    assert np.abs(got - want).max() < 1e-4
    with pytest.raises(ValueError, match="arc action must have shape"):
        arc_targets(np.zeros((1, 3)), q0, TIMES, program)


def test_arc_geometry_known_answers():
    full = arc_points((30, 30), 0.0, 10.0, 360.0, np.linspace(0, 1, 361))
    assert np.allclose(full[0], full[-1]) and np.allclose(full[90], [40, 40])  # CCW: the centre at (30, 40)
    centre, r = fit_circle(full)
    assert np.allclose(centre, [30, 40]) and np.isclose(r, 10)
    assert np.isclose(swept_deg(full[:181], centre), 180) and np.isclose(swept_deg(full[::-1][:91], centre), -90)
    cw = arc_points((30, 30), 0.0, 10.0, -90.0, np.array([1.0]))
    assert np.allclose(cw, [[40, 20]])
    for bad in ((0, 1, 90), (0, 10, 0), (0, 10, 400), (0, np.nan, 90)):
        with pytest.raises(ValueError, match="arc"):
            validate_arc(bad)


def test_split_path_known_figures():
    circle = Arc((30, 30), 12, 0, 360).points(300)[:-1]
    (only,) = split_path(circle, closed=True)
    assert isinstance(only, Arc) and abs(only.sweep_deg) == 360 and np.isclose(only.radius_mm, 12, atol=0.05)
    u = np.vstack([np.linspace([18, 46], [18, 28], 60), Arc((30, 28), 12, 180, 180).points(120)[1:],
                   np.linspace([42, 28], [42, 46], 60)[1:]])  # fmt: skip
    kinds = [type(p).__name__ for p in split_path(u)]
    assert kinds == ["Line", "Arc", "Line"]
    s = np.vstack([Arc((30, 37), 7, 20, 250).points(150), Arc((30, 23), 7, 90, -250).points(150)[1:]])
    arcs = split_path(s)
    assert len(arcs) == 2 and np.sign(arcs[0].sweep_deg) == -np.sign(arcs[1].sweep_deg)
    zigzag = np.array([[10, 10], [20, 20], [30, 10], [40, 20]], float)
    dense = np.vstack([np.linspace(a, b, 40) for a, b in zip(zigzag[:-1], zigzag[1:])])
    assert all(not isinstance(p, Arc) for p in split_path(dense))
    assert len(arc_as_chords(Arc((30, 30), 12, 0, 360), 6.0)) == 13
    assert primitive_segments([Arc((30, 30), 12, 0, 90)]).shape[1:] == (2, 2)


def test_perception_finds_arcs_and_keeps_straight_figures_straight():
    o = perceive_pattern(render_primitives(curve_figure("O")))
    assert not o.lines and len(o.arcs) == 1 and np.allclose(o.arcs[0].centre_mm, (30, 30), atol=0.3)
    assert np.isclose(o.arcs[0].radius_mm, 14, atol=0.3) and abs(o.arcs[0].sweep_deg) == 360
    d = perceive_pattern(render_primitives(curve_figure("D")))
    assert len(d.lines) == 1 and len(d.arcs) == 1 and abs(abs(d.arcs[0].sweep_deg) - 180) < 10
    eight = perceive_pattern(render_primitives(curve_figure("8")))
    assert not eight.lines and sorted(abs(a.sweep_deg) for a in eight.arcs) == [360, 360]
    for name in ("A", "square"):
        p = perceive_pattern(render_pattern(figure_lines(name)))
        assert not p.arcs and len(p.lines) == {"A": 3, "square": 4}[name]


def test_svg_paths_become_lines_and_arcs(tmp_path):
    from perception.svg import read_svg

    f = tmp_path / "f.svg"
    f.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60">'
        '<circle cx="30" cy="20" r="10" fill="none" stroke="black"/>'
        '<path d="M 10 50 L 40 50" stroke="black"/></svg>'
    )
    prims = read_svg(f, (60, 60))
    arcs = [p for p in prims if isinstance(p, Arc)]
    lines = [p for p in prims if not isinstance(p, Arc)]
    assert len(arcs) == 1 and np.allclose(arcs[0].centre_mm, (30, 40), atol=1e-3)  # y flipped: SVG top = far edge
    assert len(lines) == 1 and np.allclose(sorted([lines[0].start_mm[0], lines[0].end_mm[0]]), [10, 40], atol=1e-3)
    assert np.isclose(lines[0].start_mm[1], 10)
    big = tmp_path / "big.svg"  # the viewBox covers the sheet: 120 units over 60 mm
    big.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 120 120">'
                   '<circle cx="60" cy="60" r="20" fill="none" stroke="black"/></svg>')  # fmt: skip
    (a,) = read_svg(big, (60, 60))
    assert np.isclose(a.radius_mm, 10, atol=1e-3)
    bad = tmp_path / "bad.svg"
    bad.write_text("<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 60 60'></svg>")
    with pytest.raises(ValueError, match="no paths"):
        read_svg(bad, (60, 60))
    with pytest.raises(ValueError, match="does not exist"):
        read_svg(tmp_path / "none.svg", (60, 60))
    unsized = tmp_path / "unsized.svg"  # without a viewBox or width and height its extent is a guess: refused
    unsized.write_text('<svg xmlns="http://www.w3.org/2000/svg"><circle cx="30" cy="30" r="10"/></svg>')
    with pytest.raises(ValueError, match="no viewBox"):
        read_svg(unsized, (60, 60))


def test_arc_env_draws_a_planned_circle_and_refuses_bad_options():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("NaoDrawArc-v0")
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0, options={"start_mm": (30, 25), "target": (0, 8, 360)})
    assert obs.shape == (8,) and np.allclose(info["target"], (0, 8, 360))
    plan = ArcMap(np.zeros((1, 2)), NOMINAL[None], (60, 60)).plan((30, 25), (0, 8, 360), env.unwrapped.sheet.joints_for)
    _, reward, terminated, _, info = env.step(plan)
    assert terminated and info["chamfer_mm"] < 0.8 and abs(info["radius_mm"] - 8) < 0.8, info
    assert abs(abs(info["sweep_deg"]) - 360) < 20 and reward > -2.0
    for options, match in (({"target": (0, 1, 90)}, "radius"), ({"bogus": 1}, "unknown reset option")):
        with pytest.raises(ValueError, match=match):
            env.reset(options=options)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="22 finite alphas"):
        env.step(np.zeros(4))
    env.close()
    with pytest.raises(ValueError, match="slow_down"):
        gym.make("NaoDrawArc-v0", slow_down=0.5)
    m = ArcMap(np.zeros((1, 2)), NOMINAL[None], (60, 60))
    assert m.slow_down((0, 14, 360)) == 2.0 and m.slow_down((0, 5, 90)) == 1.0  # 88 mm: at the 2x cap
    assert m.program_for((0, 10, 270)).duration_s == pytest.approx(1.6 * 1.5)  # 47 mm at <= 25 mm/s


def test_arc_map_roundtrip_idw_and_measure(tmp_path):
    nodes = np.array([[20.0, 20.0], [40.0, 40.0], [20.0, 40.0]])
    params = np.array([[1.0, 1.0, 0.0, 0.0], [1.1, 1.1, 0.002, 0.002], [1.05, 1.0, 0.001, 0.0]])
    m = ArcMap(nodes, params, (60.0, 60.0))
    assert np.allclose(m.params_at((40.0, 40.0)), params[1])  # exact at a learned start
    m.save(tmp_path / "a.json")
    back = ArcMap.load(tmp_path / "a.json")
    assert np.allclose(back.params, params) and back.program == m.program
    (tmp_path / "x.json").write_text('{"format": "cpgdraw.coordination_map", "version": 2}')
    with pytest.raises(ValueError, match="arc map"):
        ArcMap.load(tmp_path / "x.json")
    tip = arc_points((30, 30), 90, 10, 180, np.linspace(0, 1, 100))[None]
    meas = measure_arcs(tip, np.ones((1, 100), bool), np.array([[30, 30]]), np.array([[90, 10, 180]]))
    assert meas.chamfer_mm[0] < 0.05 and np.isclose(meas.radius_mm[0], 10) and np.isclose(meas.sweep_deg[0], 180)


def test_learn_arcs_tiny_run_is_seeded():
    from drawing.shipped import default_calibration
    from envs.scene import make_sheet
    from envs.simulator import StrokeConfig, StrokeSimulator
    from transfer.arc_learning import ArcLearnConfig, learn_arcs

    cal = default_calibration((60, 60))
    sim = StrokeSimulator(make_sheet(), StrokeConfig(duration_s=1.6))
    config = ArcLearnConfig(samples=1, arcs_per_start=2, population=4, generations=2, refine_evals=5)
    runs = [learn_arcs(sim, cal.joints_for, (60, 60), ((30, 30), (20, 40)), config, progress=False) for _ in (0, 1)]
    sim.close()
    (m, log), (m2, _) = runs
    assert len(m.nodes_mm) == 3 and [r["how"] for r in log] == ["ga", "ga", "idw+refine"]
    assert np.array_equal(m.params, m2.params)  # same seed, same map
    assert all(r["after"][0] + r["after"][1] <= r["before"][0] + r["before"][1] + 1e-12 for r in log[2:])


def test_draw_curved_figures_arcs_against_polylines():
    from drawing.figure import DrawConfig
    from scripts.draw import figure_drawing

    arcs = figure_drawing("C", config=DrawConfig(curves="arcs"))
    lines = figure_drawing("C", config=DrawConfig(curves="lines"))
    for d in (arcs, lines):
        d.robot.close()
    assert len(arcs.strokes) == 1 and arcs.strokes[0]["kind"] == "arc" and arcs.strokes[0]["commands"] == 1
    assert len(lines.strokes) >= 5
    for d in (arcs, lines):
        m = d.metrics_vs_figure
        assert m["coverage"] > 0.9 and m["precision"] > 0.9 and m["chamfer_mm"] < 0.8, m
    with pytest.raises(ValueError, match="curves must be one of"):
        figure_drawing("C", config=DrawConfig(curves="bezier"))


def test_svg_bezier_is_split_into_arcs_within_the_stated_tolerance(tmp_path):
    from perception.primitives import ArcConfig, primitive_points
    from perception.svg import read_svg

    f = tmp_path / "s.svg"
    f.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60">'
                 '<path d="M 15 45 C 25 5, 35 55, 45 15" fill="none" stroke="black"/></svg>')  # fmt: skip
    prims = read_svg(f, (60, 60))
    assert len(prims) >= 2 and any(isinstance(p, Arc) for p in prims)
    t = np.linspace(0, 1, 400)[:, None]  # the cubic Bezier itself, in sheet mm (y flipped)
    p0, p1, p2, p3 = (np.array([x, 60 - y]) for x, y in ((15, 45), (25, 5), (35, 55), (45, 15)))
    curve = (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2 + t**3 * p3
    ours = np.vstack([primitive_points(p, 400) for p in prims])
    from scipy.spatial import cKDTree

    tol = max(ArcConfig().arc_tol_mm, ArcConfig().line_tol_mm)
    assert cKDTree(curve).query(ours)[0].max() <= tol + 0.05  # every primitive within the tolerance of the curve
    assert cKDTree(ours).query(curve)[0].max() <= tol + 0.05  # and the whole curve covered


def test_tour_draws_an_arc_from_its_nearer_end():
    from drawing.arcs import oriented
    from drawing.figure import order_strokes
    from perception.lines import make_line

    arc = Arc((30.0, 30.0), 10.0, 0.0, 180.0)  # from (40, 30) over the top to (20, 30)
    line = make_line((45.0, 30.0), (55.0, 30.0))
    order = order_strokes([arc, line], start_mm=(19.0, 30.0))  # the pen starts beside the arc's end
    assert [i for i, _, _ in order] == [0, 1]
    first = oriented(arc, order[0][1])
    assert np.allclose(first.start_mm, (20.0, 30.0)) and first.sweep_deg == -180.0  # drawn reversed
    assert np.allclose(first.point_at(0.5), arc.point_at(0.5))  # the same arc
    assert np.allclose(order[1][1], (45.0, 30.0))  # then the line, from its end nearer the pen


def test_refining_an_arc_on_its_ink_lowers_its_error():
    from envs.scene import make_sheet
    from envs.simulator import StrokeConfig, StrokeSimulator
    from transfer.arc_refine import ArcRefineConfig, refine_arcs

    sheet = make_sheet()
    program = ArcProgram()
    sim = StrokeSimulator(sheet, StrokeConfig(duration_s=program.duration_s))
    targets = np.array([[0.0, 10.0, 360.0], [90.0, 12.0, -180.0]])
    starts = np.array([[30.0, 20.0], [25.0, 30.0]])
    m = ArcMap(np.zeros((1, 2)), NOMINAL[None], (60, 60))
    actions = np.array([m.plan(s, t, sheet.joints_for, program=program) for s, t in zip(starts, targets)])
    q0 = sheet.joints_for(starts)
    out = refine_arcs(sim, q0, targets, actions, program, ArcRefineConfig(max_trials=4, tol_mm=0.0))
    sim.close()
    assert np.all(out.rms_mm < out.initial_rms_mm) and np.all(out.trials == 1 + program.action_dim + 4)
    assert np.all(out.measure.chamfer_mm < 0.3)
