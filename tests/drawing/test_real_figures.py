"""Figures other people made, copied whole: dots and short strokes drawn where they are, circles cut into
pieces that meet, probes that put the first stroke of a new region where the camera says."""

import numpy as np
import pytest
from helpers import benchmark

from cpgdraw.drawing import DrawConfig, Primitives, draw_figure
from cpgdraw.perception import Arc
from cpgdraw.perception.lines import make_line
from cpgdraw.perception.primitives import Dot
from cpgdraw.perception.reference import Reference


def _figure_of(prims):
    return Primitives(prims, reference=Reference.from_segments(_fine(prims), "primitives"))


def _fine(prims):
    from cpgdraw.perception.primitives import primitive_segments

    return primitive_segments(prims, step_mm=0.25)


def test_dots_and_short_strokes_are_drawn_where_they_are_and_nothing_is_dropped():
    prims = [Dot((22.0, 40.0)), Dot((38.0, 40.0)), make_line((28.0, 22.0), (30.0, 22.5)), make_line((20, 30), (40, 30))]
    d = draw_figure(_figure_of(prims), (60, 60))
    kinds = sorted(s.get("kind", "line") for s in d.strokes)
    assert kinds == ["dot", "dot", "line", "short"]
    for s in d.strokes:
        if s.get("kind") == "dot":  # the pen put down and lifted where the dot is
            where = np.mean(s["truth"]["trace_mm"], axis=0)
            assert np.linalg.norm(where - d.perception.dots[s["dot"]].at_mm) < 0.5
        if s.get("kind") == "short":  # a short joint move with the pen down: keyframes, along the line
            ink = np.array(s["truth"]["trace_mm"])
            assert s["commands"] > 1 and np.ptp(ink[:, 0]) > 1.5
    assert not any("not drawn" in w for w in d.warnings) and d.metrics["coverage"] == 1.0
    assert d.metrics["max_mm"] < 1.0


def test_a_large_circle_is_drawn_in_joined_pieces_with_no_gap_at_a_join():
    circle = [Arc((30.0, 30.0), 20.0, -90.0, 360.0)]
    d = draw_figure(_figure_of(circle), (60, 60))
    assert len(d.strokes) == 4 and all(s["kind"] == "arc" and s["arc"] == 0 for s in d.strokes)
    for before, after in zip(d.strokes[:-1], d.strokes[1:]):  # each piece sets off where the last one's ink ended
        gap = np.linalg.norm(np.subtract(before["truth"]["trace_mm"][-1], after["truth"]["trace_mm"][0]))
        assert gap <= 0.3, gap
    assert d.metrics["p95_mm"] < 0.45 and d.probes  # probes looked at the circle's quarters before it was drawn


def test_probes_put_a_new_region_where_the_camera_says_and_can_be_turned_off():
    line = [make_line((12.0, 12.0), (30.0, 12.0))]  # the bottom left, where the calibration is ~0.4 mm off
    probed = draw_figure(_figure_of(line), (60, 60))
    bare = draw_figure(_figure_of(line), (60, 60), config=DrawConfig(probe_mm=0))
    assert len(probed.probes) == 2 and not bare.probes  # its end, then its start
    assert probed.strokes[0]["truth"]["start_error_mm"] < bare.strokes[0]["truth"]["start_error_mm"]
    assert probed.to_dict()["probes"] == probed.probes


def test_short_strokes_can_be_small_cpg_actions_and_bad_options_are_refused():
    prims = [make_line((28.0, 30.0), (30.5, 30.0))]
    d = draw_figure(_figure_of(prims), (60, 60), config=DrawConfig(short_strokes="cpg"))
    assert "alpha_star" in d.strokes[0] and d.strokes[0]["commands"] == 1
    with pytest.raises(ValueError, match="short_strokes must be one of joints, cpg"):
        draw_figure(_figure_of(prims), (60, 60), config=DrawConfig(short_strokes="pen"))
    with pytest.raises(ValueError, match="arc_piece_deg must be in"):
        draw_figure(_figure_of(prims), (60, 60), config=DrawConfig(arc_piece_deg=0))


def test_a_run_of_short_pieces_of_one_path_is_one_joint_path():
    from cpgdraw.drawing.short import ShortPath, chained

    corner = [make_line((10, 10), (11, 10.2)), make_line((11, 10.2), (11.8, 10.8)), make_line((11.8, 10.8), (12, 12))]
    items = [make_line((0, 10), (10, 10)), *corner, make_line((12, 12), (12, 30)), Dot((40.0, 40.0))]
    keys = [{"line": k} for k in range(5)] + [{"dot": 0}]
    out, out_keys = chained(items, keys, 3.0)
    (path,) = [p for p in out if isinstance(p, ShortPath)]
    assert len(out) == 4 and out_keys[1] == {"parts": [{"line": 1}, {"line": 2}, {"line": 3}]}
    np.testing.assert_allclose([path.start_mm, path.end_mm], [[10, 10], [12, 12]])
    assert path.length_mm == pytest.approx(sum(p.length_mm for p in corner))
    np.testing.assert_allclose(path.from_end(np.array([12.0, 12.0])).start_mm, [12, 12])
    fork = [make_line((0, 0), (1, 0)), make_line((1, 0), (2, 0)), make_line((1, 0), (1, 1))]  # three meet: no chain
    assert chained(fork, [{}] * 3, 3.0)[0] == fork


def test_the_real_figures_benchmark_runs_on_the_shipped_sample(tmp_path):
    main = benchmark("bench_real").main

    assert main(["--icons-from", "tests/data/icons", "--icons", "1", "--fonts", "--no-circles", "--no-pictures",
                 "--workers", "1", "--out", str(tmp_path)]) == 0  # fmt: skip
    import json

    rows = json.loads((tmp_path / "real.json").read_text())["rows"]
    assert len(rows) == 1 and rows[0]["kind"] == "icon" and rows[0]["coverage"] > 0.95
    assert "icons:" in (tmp_path / "real.md").read_text()
