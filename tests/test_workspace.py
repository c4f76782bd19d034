"""The wide sheet, words in the straight-line font, the paper's GA preset, Figures 4-6 numbers (issue 15)."""

import json

import numpy as np
import pytest

from drawing.shipped import WIDE_SHEET_MM, default_calibration, default_map, shipped_sheet
from envs.scene import make_sheet
from perception.markers import order_corners
from perception.text import GLYPHS, TextLayout, text_lines, text_primitives
from scripts.plots import learning_figures
from tests.test_cli import cpgdraw
from transfer.acquisition import GAConfig, default_starts, termination


def test_wide_sheet_is_reachable_and_its_markers_are_ordered_by_its_aspect():
    make_sheet(WIDE_SHEET_MM)
    with pytest.raises(ValueError, match="not wholly inside"):
        make_sheet((160.0, 50.0))
    # seen obliquely, the wide sheet's short right edge sits lower in the image than its near long edge
    seen = np.array([[102.0, 197.0], [535.0, 349.0], [564.0, 254.0], [177.0, 142.0]])  # BL BR TR TL, 140 x 40
    shuffled = seen[[2, 0, 3, 1]]
    assert np.array_equal(order_corners(shuffled, 140 / 40), seen)
    assert not np.array_equal(order_corners(shuffled), seen)  # the square-sheet rule would take the short edge


def test_shipped_data_per_sheet():
    assert shipped_sheet((60, 60)) == (60.0, 60.0) and shipped_sheet((100, 30)) == WIDE_SHEET_MM
    assert shipped_sheet((50, 30)) == (60.0, 60.0)  # the smallest shipped sheet that contains it
    wide = default_map(WIDE_SHEET_MM)
    assert tuple(wide.sheet_mm) == WIDE_SHEET_MM and wide.env_id == "NaoDrawLine-v1"
    assert tuple(default_calibration(WIDE_SHEET_MM).meta["sheet_mm"]) == WIDE_SHEET_MM
    with pytest.raises(ValueError, match="no shipped angle"):
        default_map(WIDE_SHEET_MM, "angle+length")
    assert default_starts(WIDE_SHEET_MM)[0] == (70.0, 20.0) and default_starts((60, 60))[0] == (30.0, 30.0)


def test_text_layout_known_answer_and_bad_input():
    lines = text_lines("HI", (140, 40), TextLayout(height_mm=20.0))
    assert len(lines) == len(GLYPHS["H"]) + len(GLYPHS["I"])
    # 20 mm high, glyphs 15 mm wide, 7 mm apart, centred: H from x = 70 - 18.5 = 51.5; I at its box middle, 81
    assert lines[:, :, 1].min() == pytest.approx(10.0) and lines[:, :, 1].max() == pytest.approx(30.0)
    assert lines[:, :, 0].min() == pytest.approx(51.5) and lines[:, :, 0].max() == pytest.approx(81.0)
    with pytest.raises(ValueError, match="'O' have arcs"):
        text_lines("HOT", (140, 40))
    with pytest.raises(ValueError, match="no glyph for '&'"):
        text_primitives("H&T", (140, 40))
    o = text_primitives("O", (140, 40), TextLayout(height_mm=20.0))[0]  # a circle of the glyph's width, centred
    assert o.radius_mm == pytest.approx(7.5) and np.allclose(o.centre_mm, (70.0, 20.0))
    with pytest.raises(ValueError, match="--fit"):
        text_lines("MAZE MAZE", (140, 40), TextLayout(height_mm=20.0))
    small = text_lines("MAZE MAZE", (140, 40), TextLayout(height_mm=20.0), fit=True)
    assert small[:, :, 0].max() <= 134.0 + 1e-9 and small[:, :, 0].min() >= 6.0 - 1e-9
    with pytest.raises(ValueError, match="smallest"):
        text_lines("MAZE " * 6, (140, 40), TextLayout(height_mm=20.0), fit=True)
    # by default as large as the sheet allows: 28 mm high inside the 6 mm margins, or as wide as fits
    tall = text_lines("HI", (140, 40))
    assert tall[:, :, 1].min() == pytest.approx(6.0) and tall[:, :, 1].max() == pytest.approx(34.0)
    wide = text_lines("MAZE MAZE", (140, 40))
    assert wide[:, :, 0].min() == pytest.approx(6.0) and wide[:, :, 0].max() <= 134.0 + 1e-9
    with pytest.raises(ValueError, match="smallest"):
        text_lines("MAZE " * 6, (140, 40))


def test_paper_ga_preset_is_matlabs_gamultiobj():
    p = GAConfig.paper()
    assert (p.pop_size, p.crossover_fraction, p.pareto_fraction, p.max_generations) == (50, 0.8, 0.35, 400)
    assert not p.ik_seeded and not p.ik_bounds and not p.stop_at_goal and p.stall_generations == 100
    assert type(termination(p)).__name__ == "DefaultMultiObjectiveTermination"


def test_learning_figures_known_answer():
    rec = {"initial_angle_error_deg": [35.0] + [5.0] * 7, "reachable": [True] * 7 + [False], "estimate": "idw"}
    f = learning_figures([rec, rec])
    assert f["sample_2"]["zero_deg_line"] == 35.0
    assert f["sample_2"]["mean_first_length"] == pytest.approx((35 + 6 * 5) / 7)
    assert f["unreachable_lines"] == 2


def test_write_cli_tiny(tmp_path):
    r = cpgdraw("write", "HI", "--width", "96", "--height", "72", "--out", str(tmp_path / "w"))
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "w" / "result.json").read_text())
    assert res["sheet_mm"] == list(WIDE_SHEET_MM) and res["figure"] == "HI"
    assert res["metrics_vs_figure"]["coverage"] > 0.9 and res["metrics_vs_figure"]["chamfer_mm"] < 1.0
    assert (tmp_path / "w" / "drawing.mp4").exists()
    r = cpgdraw("write", "HELL?", "--out", str(tmp_path / "bad"))
    assert r.returncode == 2 and "no glyph for '?'" in r.stderr and not (tmp_path / "bad").exists()


def test_learn_and_acquire_on_the_wide_sheet_tiny(tmp_path):
    r = cpgdraw(
        "learn", "--sheet-mm", "140", "40", "--som-grid", "3", "13", "--angles", "0", "180", "--lengths", "15",
        "--samples", "2", "--acquisition", "none", "--quiet", "--out", str(tmp_path / "l"),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "l" / "map.json").read_text())
    assert doc["sheet_mm"] == [140.0, 40.0] and doc["grid_shape"] == [3, 13]
    records = json.loads((tmp_path / "l" / "learning.json").read_text())["records"]
    assert records[0]["start_mm"] == [70.0, 20.0]  # sample 1 at the sheet's centre
    assert all(len(t) == 1 + n for t, n in zip(records[1]["trace_angle_error_deg"], records[1]["trials"]))
    r = cpgdraw(
        "acquire", "--paper", "--sheet-mm", "140", "40", "--angles", "0", "--lengths", "15", "--max-generations", "3",
        "--quiet", "--out", str(tmp_path / "a"),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    acq = json.loads((tmp_path / "a" / "acquisition.json").read_text())
    assert acq["ga"]["ik_seeded"] is False and acq["entries"][0]["start_mm"] == [70.0, 20.0]
