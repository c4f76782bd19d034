"""The learning commands, each run once with a tiny budget: acquire, learn, calibrate, learn-arcs, mismatch."""

import json

import pytest
from helpers import cli, cpgdraw, in_process


def test_acquire_one_target_budget(tmp_path):
    r = cpgdraw(
        "acquire",
        "--start-mm",
        "30",
        "30",
        "--angles",
        "0",
        "--lengths",
        "15",
        "--max-generations",
        "2",
        "--pop-size",
        "10",
        "--quiet",
        "--out",
        str(tmp_path),
    )
    assert r.returncode == 0, r.stderr
    data = json.loads((tmp_path / "acquisition.json").read_text())
    (entry,) = data["entries"]
    for key in ("start_mm", "angle_deg", "length_mm", "alpha_star", "drawn", "pareto", "evaluations", "seconds"):
        assert key in entry
    assert entry["evaluations"] <= 30
    assert (tmp_path / "acquisition.png").stat().st_size > 10_000


def test_acquire_bad_input_is_one_line_and_non_zero(tmp_path):
    r = cli("acquire", "--lengths", "80", "--out", str(tmp_path))
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "lengths" in r.stderr
    r = cli("acquire", "--start-mm", "-5", "30", "--out", str(tmp_path))
    assert r.returncode == 2 and "outside the sheet" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.slow  # over 7 s; still run by make test
def test_learn_short_run_and_resume(tmp_path):
    full, part = tmp_path / "full", tmp_path / "part"
    r = cpgdraw("learn", "--samples", "3", "--seed", "3", "--quiet", "--out", str(full))
    assert r.returncode == 0, r.stderr
    records = json.loads((full / "learning.json").read_text())["records"]
    assert len(records) == 3 and records[0]["estimate"] == "ga"
    for key in (
        "start_mm",
        "estimate",
        "initial_angle_error_deg",
        "initial_length_error_mm",
        "trials",
        "final_angle_error_deg",
        "final_length_error_mm",
    ):
        assert len(records[1][key]) == 16 or key in ("start_mm", "estimate")
    for fig in ("fig4_initial_errors", "fig5_errors_per_angle", "fig6_mean_error"):
        assert (full / f"{fig}.png").exists()
    quick = ("--seed", "3", "--quiet", "--no-figures")  # 0.2 s a run, 2-3 s with Figures 4-6
    assert cpgdraw("learn", "--samples", "2", *quick, "--out", str(part)).returncode == 0
    r = cpgdraw("learn", "--samples", "3", *quick, "--resume", "--out", str(part))
    assert r.returncode == 0, r.stderr
    assert json.loads((part / "learning.json").read_text())["records"] == records and not list(part.glob("*.png"))
    assert cpgdraw("learn", "--samples", "3", *quick, "--resume", "--out", str(full)).returncode == 0
    assert not list(full.glob("*.png"))  # figures that would not show the run's records are not left behind
    r = cli("learn", "--samples", "3", "--seed", "4", "--quiet", "--resume", "--out", str(part))
    assert r.returncode == 2 and "other settings" in r.stderr


def test_learn_bad_acquisition_file(tmp_path):
    bad = tmp_path / "a.json"
    bad.write_text("[]")
    r = cli("learn", "--samples", "2", "--acquisition", str(bad), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "not a cpgdraw acquisition" in r.stderr, r.stderr
    bad.write_text(json.dumps({"format": "cpgdraw.acquisition", "version": 1, "entries": []}))
    r = cpgdraw("learn", "--samples", "2", "--acquisition", str(bad), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "lacks lines" in r.stderr, r.stderr


@pytest.mark.slow  # over 7 s; still run by make test
def test_calibrate_small_run(tmp_path):
    r = cpgdraw("calibrate", "--samples", "15", "--near-sheet-mm", "15", "--quiet", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    cal = json.loads((tmp_path / "calibration.json").read_text())
    assert cal["meta"]["samples"] == 15 and cal["meta"]["accuracy"]["rms_mm"] < 3.0


@pytest.mark.slow  # over 7 s; still run by make test
def test_model_free_acquire_and_learn_on_a_variant(tmp_path):
    r = cpgdraw(
        "acquire", "--model-free", "--angles", "0", "90", "--lengths", "15",
        "--start-mm", "30", "30", "--quiet", "--out", str(tmp_path / "a"),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    acq = json.loads((tmp_path / "a" / "acquisition.json").read_text())
    assert acq["model_free"] and acq["strokes"] < 20 and all(e["converged"] for e in acq["entries"])
    r = cpgdraw("learn", "--model-free", "--samples", "2", "--lengths", "15", "--quiet", "--out", str(tmp_path / "l"))
    assert r.returncode == 0, r.stderr
    learning = json.loads((tmp_path / "l" / "learning.json").read_text())
    assert learning["strokes"] > 8 and len(learning["records"]) == 2 and "ms per stroke" in r.stdout
    assert learning["cost"]["strokes"] == learning["strokes"] and learning["cost"]["robot_minutes"] > 0
    for cmd in (("learn",), ("learn", "--model-free"), ("acquire", "--model-free")):  # a variant needs its own
        r = cli(*cmd, "--robot-seed", "2", "--out", str(tmp_path / "x"))
        assert r.returncode == 2 and "cpgdraw calibrate --robot-seed 2" in r.stderr, r.stderr


@pytest.mark.slow  # over 7 s; still run by make test
def test_mismatch_tiny_run_and_resume(tmp_path):
    args = ("mismatch", "--robots", "1", "--postures", "10", "--fine-tune-strokes", "3", "--scratch-strokes", "5",
            "--scratch-lengths", "15", "--figures", "T", "--workers", "1")  # fmt: skip
    # draw_learned's gated rounds: tests/robot_learning/test_dynamics.py (its fits alone would take a minute)
    args += ("--drawers", "ik_nominal", "paper_recipe", "fine_tuned", "scratch", "ik_identified",
             "cpg_identified_starts", "draw_default", "fine_tuned_ink_starts", "draw_default_no_joins",
             "--quiet")  # fmt: skip
    args += ("--out", str(tmp_path))
    r = cpgdraw(*args)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "mismatch.json").read_text())
    (robot,) = doc["robots"]
    assert set(robot["results"]) == {"ik_nominal", "paper_recipe", "fine_tuned", "scratch", "ik_identified",
                                     "cpg_identified_starts", "draw_default", "fine_tuned_ink_starts",
                                     "draw_default_no_joins"}  # fmt: skip
    for result in robot["results"].values():
        assert set(result) >= {"coverage", "precision", "chamfer_mm", "p95_mm", "jerk", "cost"}
        assert set(result["cost"]) >= {"strokes", "postures", "wipes", "robot_minutes"}
    costs = {name: result["cost"] for name, result in robot["results"].items()}
    assert costs["ik_nominal"]["strokes"] == 0 and costs["fine_tuned"]["strokes"] == 3
    assert costs["scratch"]["strokes"] > 5 and costs["paper_recipe"]["postures"] >= 10
    assert robot["fk_shift_mm"] > 0.5
    assert (tmp_path / "mismatch_drawings.png").exists() and "fine_tuned" in r.stdout
    summary, paired = doc["summary"], doc["paired"]
    assert summary["fine_tuned"]["chamfer_mm"]["n"] == 1 and "fine_tuned - draw_default" in paired
    # one variant has no interval: a difference is never claimed from it
    assert all(v["chamfer_mm"]["ci95"] == [None, None] for v in paired.values())  # NaN is written as null
    r = cpgdraw(*args)  # resumed: nothing left to do
    assert r.returncode == 0 and json.loads((tmp_path / "mismatch.json").read_text()) == doc
    code, err = in_process("mismatch", "--scratch-lengths", "15", "15", "--out", str(tmp_path / "bad"))
    assert code == 2 and "differ" in err and not (tmp_path / "bad").exists()


@pytest.mark.slow  # over 7 s; still run by make test
def test_learn_arcs_and_draw_an_svg_with_arcs(tmp_path):
    r = cpgdraw("learn-arcs", "--samples", "1", "--arcs", "2", "--population", "4", "--generations", "1",
                "--refine-evals", "4", "--quiet", "--out", str(tmp_path / "arcs"))  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "arcs" / "arc_map.json").read_text())
    assert doc["format"] == "cpgdraw.arc_map" and len(doc["nodes_mm"]) == 3
    svg = tmp_path / "f.svg"
    svg.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60">'
        '<path d="M 20 40 A 10 10 0 1 1 40 40" fill="none" stroke="black"/>'
        '<path d="M 20 48 L 40 48" stroke="black"/></svg>'
    )
    r = cpgdraw("draw", str(svg), "--width", "96", "--height", "72", "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "o" / "result.json").read_text())
    kinds = sorted(s.get("kind", "line") for s in res["strokes"])
    assert kinds == ["arc", "arc", "line"] and len(res["arcs_detected"]) == 1  # the half circle in 2 pieces
    arc = next(s for s in res["strokes"] if s.get("kind") == "arc")
    assert arc["commands"] == 1 and arc["chamfer_mm"] < 0.8 and abs(arc["truth"]["radius_mm"] - 10) < 1
    r = cli("draw", str(tmp_path / "none.svg"), "--out", str(tmp_path / "o2"))
    assert r.returncode != 0 and "does not exist" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    from helpers import in_process

    code, err = in_process("learn-arcs", "--robot-seed", "2", "--out", str(tmp_path / "v"))
    assert code == 2 and "its own calibration" in err and not (tmp_path / "v").exists()
