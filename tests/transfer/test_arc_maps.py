"""Curves (issue 14): arc motor programs, NaoDrawArc-v0, arc primitives from images and SVG, arc maps."""

import numpy as np
import pytest

from cpgdraw import envs  # noqa: F401  (registers the envs)
from cpgdraw.cpg.arc import ArcProgram
from cpgdraw.envs.arc_measure import arc_points, measure_arcs
from cpgdraw.transfer.arc_map import NOMINAL, ArcMap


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
    from cpgdraw.drawing.shipped import default_calibration
    from cpgdraw.envs.scene import make_sheet
    from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator
    from cpgdraw.transfer.arc_learning import ArcLearnConfig, learn_arcs

    cal = default_calibration((60, 60))
    sim = StrokeSimulator(make_sheet(), StrokeConfig(duration_s=1.6))
    config = ArcLearnConfig(samples=1, arcs_per_start=2, population=4, generations=2, refine_evals=5)
    runs = [learn_arcs(sim, cal.joints_for, (60, 60), ((30, 30), (20, 40)), config, progress=False) for _ in (0, 1)]
    sim.close()
    (m, log), (m2, _) = runs
    assert len(m.nodes_mm) == 3 and [r["how"] for r in log] == ["ga", "ga", "idw+refine"]
    assert np.array_equal(m.params, m2.params)  # same seed, same map
    assert all(r["after"][0] + r["after"][1] <= r["before"][0] + r["before"][1] + 1e-12 for r in log[2:])


def test_refining_an_arc_on_its_ink_lowers_its_error():
    from cpgdraw.envs.scene import make_sheet
    from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator
    from cpgdraw.transfer.arc_refine import ArcRefineConfig, refine_arcs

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
