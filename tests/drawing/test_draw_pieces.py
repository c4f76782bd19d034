"""NaoDrawLine-v1: the retimed CPG, chord deviations, the straightening refinement, v1 maps (issue 13)."""

import numpy as np

T = np.arange(500) * 0.002


def test_a_line_that_needs_a_joint_reversal_is_drawn_in_two_straight_strokes():
    from cpgdraw.drawing import DrawConfig
    from cpgdraw.drawing.figure import draw_builtin

    d = draw_builtin("T", config=DrawConfig(rehearse="off"))  # the map alone: NaoDrawLine-v1
    split = [w for w in d.notes if "move out and back" in w]  # the top bar: the elbow would reverse
    assert len(split) == 1 and len(d.strokes) == 3
    assert [s["line"] for s in d.strokes].count(int(split[0].split()[1])) == 2
    assert d.metrics_vs_figure["coverage"] == 1.0 and d.metrics_vs_figure["chamfer_mm"] < 0.4
    assert max(s["truth"]["straightness_mm"] for s in d.strokes) < 0.5
    d.robot.close()


def test_rehearsal_finds_the_reversing_line_and_draws_it_in_pieces_that_the_model_draws_well():
    from cpgdraw.drawing.figure import draw_builtin

    d = draw_builtin("X")  # rehearsed by default: the nominal simulator says which lines need pieces
    split = [w for w in d.notes if "the model draws it" in w]
    assert split and len(d.strokes) > 2 and all(s["commands"] == 1 for s in d.strokes)
    for w in split:  # every piece of a split line drew better in the model than the whole did
        line = int(w.split()[1])
        pieces = [s for s in d.strokes if s["line"] == line]
        assert len(pieces) >= 2 and max(s["rehearsal"]["model_error_mm"] for s in pieces) < float(w.split()[8])
    assert d.metrics_vs_figure["chamfer_mm"] < 0.25 and d.metrics_vs_figure["max_mm"] < 0.7
    d.robot.close()
