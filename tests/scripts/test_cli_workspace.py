"""The wide sheet, words in the straight-line font, the paper's GA preset, Figures 4-6 numbers (issue 15)."""

import json

import pytest
from helpers import cli, cpgdraw

from cpgdraw.drawing.shipped import WIDE_SHEET_MM
from cpgdraw.scripts.plots import learning_figures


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
    assert res["reference"]["kind"] == "figure"
    assert res["metrics"]["coverage"] > 0.9 and res["metrics"]["chamfer_mm"] < 1.0
    assert (tmp_path / "w" / "drawing.mp4").exists()
    r = cli("write", "HELL?", "--out", str(tmp_path / "bad"))
    assert r.returncode == 2 and "no glyph for '?'" in r.stderr and not (tmp_path / "bad").exists()


def test_write_in_a_hershey_font_on_both_sheets(tmp_path):
    r = cpgdraw("write", "Ni, 4", "--font", "scripts", "--no-video", "--quiet", "--out", str(tmp_path / "w"))
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "w" / "result.json").read_text())
    assert res["reference"]["kind"] == "font" and res["figure"] == "Ni, 4"  # scored against the glyph strokes
    assert res["metrics"]["coverage"] > 0.98 and res["metrics"]["max_mm"] < 1.5, res["metrics"]
    assert any(s.get("kind") == "short" for s in res["strokes"]) and not any("not drawn" in w for w in res["warnings"])
    r = cpgdraw("write", "ok", "--font", "futural", "--sheet-mm", "60", "60", "--no-video", "--quiet", "--out",
                str(tmp_path / "square"))  # fmt: skip
    assert r.returncode == 0, r.stderr
    r = cli("write", "a", "--font", "comic", "--out", str(tmp_path / "bad"))
    assert r.returncode == 2 and "invalid choice: 'comic'" in r.stderr and not (tmp_path / "bad").exists()


def test_learn_and_acquire_on_the_wide_sheet_tiny(tmp_path):
    r = cpgdraw(
        "learn", "--sheet-mm", "140", "40", "--som-grid", "3", "13", "--angles", "0", "180", "--lengths", "15",
        "--samples", "2", "--acquisition", "none", "--quiet", "--no-figures", "--out", str(tmp_path / "l"),
        "--seed", "3",  # sample 1's GA meets its goal within a few generations on both lines: 1.3 s (seed 0: 5.7 s)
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
