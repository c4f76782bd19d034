"""Curves (issue 14): arc motor programs, NaoDrawArc-v0, arc primitives from images and SVG, arc maps."""

import numpy as np
import pytest

from cpgdraw import envs  # noqa: F401  (registers the envs)
from cpgdraw.perception.primitives import Arc


def test_draw_curved_figures_arcs_against_polylines():
    from cpgdraw.drawing.figure import DrawConfig
    from cpgdraw.drawing.figure import draw_builtin as figure_drawing

    arcs = figure_drawing("C", config=DrawConfig(curves="arcs"))
    lines = figure_drawing("C", config=DrawConfig(curves="lines"))
    for d in (arcs, lines):
        d.robot.close()
    # the C's 270 deg arc is drawn in 3 pieces of 90 deg (DrawConfig.arc_piece_deg), each one action
    assert len(arcs.strokes) == 3 and {s["arc"] for s in arcs.strokes} == {0}
    assert all(s["kind"] == "arc" and s["commands"] == 1 for s in arcs.strokes)
    assert len(lines.strokes) >= 5
    for d in (arcs, lines):
        m = d.metrics_vs_figure
        assert m["coverage"] > 0.9 and m["precision"] > 0.9 and m["chamfer_mm"] < 0.8, m
    with pytest.raises(ValueError, match="curves must be one of"):
        figure_drawing("C", config=DrawConfig(curves="bezier"))


def test_tour_draws_an_arc_from_its_nearer_end():
    from cpgdraw.drawing.arcs import oriented
    from cpgdraw.drawing.figure import order_strokes
    from cpgdraw.perception.lines import make_line

    arc = Arc((30.0, 30.0), 10.0, 0.0, 180.0)  # from (40, 30) over the top to (20, 30)
    line = make_line((45.0, 30.0), (55.0, 30.0))
    order = order_strokes([arc, line], start_mm=(19.0, 30.0))  # the pen starts beside the arc's end
    assert [i for i, _, _ in order] == [0, 1]
    first = oriented(arc, order[0][1])
    assert np.allclose(first.start_mm, (20.0, 30.0)) and first.sweep_deg == -180.0  # drawn reversed
    assert np.allclose(first.point_at(0.5), arc.point_at(0.5))  # the same arc
    assert np.allclose(order[1][1], (45.0, 30.0))  # then the line, from its end nearer the pen
