"""Drawing quality: rehearsal, starts corrected from the ink, end errors by the farthest ink, lines refitted to
the ink, corners that are not arcs, random figures and short lines."""

import numpy as np
import pytest

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing import DrawConfig, draw_figure
from cpgdraw.drawing.figure import stroke_end_errors
from cpgdraw.drawing.shipped import default_calibration, default_map
from cpgdraw.envs.measure import measure_lines
from cpgdraw.perception import perceive_pattern
from cpgdraw.perception.patterns import figure_lines, random_dashes, random_figure, render_pattern
from cpgdraw.perception.primitives import Arc, split_path, turn_concentration
from cpgdraw.robot_learning.starts import InkCorrectedCalibration, StartCorrectionConfig
from cpgdraw.transfer.rehearse import Rehearsal, RehearsalConfig, farthest_reach


class _Fixed:
    """A calibration that maps every point to the same joints: its residuals are what the ink adds."""

    meta = {"sheet_mm": [60.0, 60.0]}

    def joints_for(self, p_mm, extrapolate: bool = False):
        return np.zeros(np.shape(p_mm))


def test_ink_corrected_starts_known_answer():
    cal = InkCorrectedCalibration(_Fixed(), StartCorrectionConfig(sigma_mm=10.0, prior_weight=0.25))
    assert np.allclose(cal.joints_for(np.array([30.0, 30.0])), 0.0)  # nothing seen yet: the calibration
    cal.add([30.0, 30.0], [0.01, -0.02])  # the encoders read 0.01, -0.02 rad where the ink was
    assert np.allclose(cal.joints_for(np.array([30.0, 30.0])), np.array([0.01, -0.02]) / 1.25)
    assert np.allclose(cal.joints_for(np.array([90.0, 30.0])), 0.0, atol=1e-6)  # 60 mm away: no reach
    cal.add([np.nan, 1.0], [0.0, 0.0])  # a stroke without ink teaches nothing
    assert cal.pairs == 1
    with pytest.raises(ValueError):
        StartCorrectionConfig(sigma_mm=0.0)


def test_rehearsal_draws_the_line_in_the_model_better_than_the_map():
    cmap, cal = default_map(), default_calibration()
    rehearsal = Rehearsal((60.0, 60.0))
    a, b = np.array([20.0, 40.0]), np.array([38.0, 28.0])
    d = b - a
    action = cmap.plan(a, float(np.degrees(np.arctan2(d[1], d[0]))), float(np.linalg.norm(d)))
    r = rehearsal.line(cal.joints_for(a), action, b)
    rehearsal.close()
    assert r.end_error_mm < 0.1 and r.straightness_mm < 0.15 and r.end_error_mm < r.map_end_error_mm
    assert 1 < r.strokes <= RehearsalConfig().max_strokes and r.action.shape == (4,)
    with pytest.raises(ValueError, match="max_strokes"):
        RehearsalConfig(max_strokes=0)
    with pytest.raises(ValueError, match="patience must be at least 1"):
        RehearsalConfig(patience=0)


def test_farthest_reach_and_end_errors_see_an_overshoot():
    t = np.linspace(0.0, 1.0, 50)
    path = np.concatenate([np.column_stack([11.0 * t, 0 * t]), np.column_stack([11.0 - t, 0 * t])])  # out, back 1
    m = farthest_reach(measure_lines(path[None], np.ones((1, len(path)), bool)))
    assert m.length_mm[0] == pytest.approx(11.0) and m.end_mm[0] == pytest.approx([11.0, 0.0])
    e = stroke_end_errors(path, (0.0, 0.0), (10.0, 0.0), ordered=True)
    assert e["end_error_mm"] == pytest.approx(1.0) and e["start_error_mm"] == pytest.approx(0.0)
    assert stroke_end_errors(path, (0, 0), (10, 0), ordered=False)["end_error_mm"] is None


def test_drawing_with_rehearsal_and_ink_starts_beats_the_map_alone():
    true = figure_lines("H")
    picture = render_pattern(true)
    rows = {}
    for name, config in (("default", DrawConfig()), ("map", DrawConfig(rehearse="off", correct_starts=False))):
        d = draw_figure(picture, (60.0, 60.0), reference=true, config=config)
        rows[name] = d.metrics_vs_figure
        if name == "default":
            assert all("rehearsal" in s and "start_encoder_rad" in s for s in d.strokes)
        d.robot.close()
    assert rows["default"]["p95_mm"] < 0.35 and rows["default"]["max_mm"] < 0.7
    assert rows["default"]["chamfer_mm"] < 0.6 * rows["map"]["chamfer_mm"]
    assert rows["default"]["start_error_mm"]["mean"] < rows["map"]["start_error_mm"]["mean"]
    with pytest.raises(CpgdrawError, match="rehearse"):
        draw_figure(picture, (60.0, 60.0), config=DrawConfig(rehearse="always"))


def test_lines_refitted_to_the_ink_meet_at_t_junctions_and_end_where_the_ink_ends():
    p = perceive_pattern(render_pattern(figure_lines("T")))
    stem = min(p.lines, key=lambda ln: abs(ln.vector[0]))
    assert max(stem.start_mm[1], stem.end_mm[1]) == pytest.approx(44.0, abs=0.1)  # meets the bar's centre line
    assert min(stem.start_mm[1], stem.end_mm[1]) == pytest.approx(16.0, abs=0.15)  # the free end
    assert stem.start_mm[0] == pytest.approx(30.0, abs=0.05)


def test_a_rounded_corner_is_two_lines_and_an_arc_stays_an_arc():
    corner = np.vstack([np.linspace([0.0, 0.0], [8.0, 0.0], 65), np.linspace([8.0, 0.0], [18.0, 7.0], 100)[1:]])
    arc = Arc((0.0, 0.0), 7.0, 0.0, 62.0).points(120)
    assert turn_concentration(corner) > 0.6 > 0.35 > turn_concentration(arc)
    # the corner's turn (35 deg) rounded off as thinning does fits a circle; it is read as two lines
    k = 64
    rounded = corner.copy()
    rounded[k - 8 : k + 9] = np.linspace(corner[k - 8], corner[k + 8], 17)
    assert all(not isinstance(p, Arc) for p in split_path(rounded))


def test_random_figures_and_dashes_stay_inside_and_apart():
    rng = np.random.default_rng(0)
    for sheet in ((60.0, 60.0), (140.0, 40.0)):
        f = random_figure(rng, sheet, n_lines=4)
        assert f.shape == (4, 2, 2) and np.all(f >= 6.0) and np.all(f <= np.array(sheet) - 6.0)
        assert np.allclose(f[1:, 0], f[:-1, 1])  # a chain
        lengths = np.linalg.norm(f[:, 1] - f[:, 0], axis=1)
        assert np.all((lengths >= 5.0) & (lengths <= 30.0))
        dashes = random_dashes(rng, sheet)
        d = np.linalg.norm(dashes[:, 1] - dashes[:, 0], axis=1)
        assert len(dashes) >= 9 and np.all((d >= 5.0) & (d <= 10.0))
    with pytest.raises(CpgdrawError):
        random_figure(rng, (20.0, 20.0), n_lines=6, lengths_mm=(25.0, 30.0))
