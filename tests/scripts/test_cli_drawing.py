"""The drawing commands, each run once with a tiny budget: draw, perceive, demo, bench, figures, --help."""

import json

import numpy as np
import pytest
from helpers import cli, cpgdraw
from PIL import Image


def test_demo_draws_eight_directions(tmp_path):
    r = cpgdraw("demo", "--directions", "--width", "160", "--height", "120", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    strokes = json.loads((tmp_path / "strokes.json").read_text())["strokes"]
    assert len(strokes) == 8
    assert max(abs(s["angle_error_deg"]) for s in strokes) <= 1.0
    gif = Image.open(tmp_path / "strokes.gif")
    assert gif.n_frames > 8
    png = np.asarray(Image.open(tmp_path / "strokes.png"))
    assert png.shape == (120, 160, 3)


def test_perceive_rendered_pattern_and_bad_inputs(tmp_path):
    import imageio.v2 as imageio

    from cpgdraw.perception.patterns import figure_lines, render_pattern

    imageio.imwrite(tmp_path / "Y.png", render_pattern(figure_lines("Y")))
    r = cpgdraw("perceive", "--pattern", str(tmp_path / "Y.png"), "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    lines = json.loads((tmp_path / "o" / "lines.json").read_text())
    assert lines["sheet_mm"] == [60.0, 60.0] and len(lines["lines"]) == 3
    assert (tmp_path / "o" / "perception.png").exists() and (tmp_path / "o" / "camera.png").exists()
    r = cpgdraw("perceive", str(tmp_path / "o" / "camera.png"), "--out", str(tmp_path / "o2"))
    assert r.returncode == 0 and len(json.loads((tmp_path / "o2" / "lines.json").read_text())["lines"]) == 3
    (tmp_path / "junk.png").write_bytes(b"not an image")
    imageio.imwrite(tmp_path / "blank.png", np.full((60, 80, 3), 255, np.uint8))
    imageio.imwrite(tmp_path / "edge.png", render_pattern(np.array([[[0.0, 30.0], [40.0, 30.0]]])))
    from test_reliability import in_process

    for args, match in (
        ([str(tmp_path / "junk.png")], "cannot read"),
        ([str(tmp_path / "blank.png")], "found 0 blue"),
        (["--pattern", str(tmp_path / "edge.png")], "runs off"),
        ([], "IMAGE or --pattern"),
    ):
        code, err = in_process("perceive", *args, "--out", str(tmp_path / "x"))
        assert code == 2 and match in err and "Traceback" not in err, err


def test_draw_one_letter_writes_the_documented_result(tmp_path):
    import imageio.v2 as imageio

    r = cpgdraw("draw", "--figure", "T", "--width", "160", "--height", "120", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "result.json").read_text())
    assert set(res) >= {"sheet_mm", "lines_detected", "strokes", "metrics", "timing_s"}
    split = sum("move out and back" in w for w in res["notes"])  # such a line is drawn as 2 strokes
    assert len(res["lines_detected"]) == 2 and len(res["strokes"]) == 2 + split
    for line in res["lines_detected"]:
        assert set(line) >= {"start_mm", "end_mm", "angle_deg", "length_mm"}
    w, h = res["sheet_mm"]
    for s in res["strokes"]:
        assert set(s) >= {"line", "alpha_star", "start_joint_rad", "trace_mm", "angle_deg", "length_mm"}
        trace = np.array(s["trace_mm"])
        assert len(trace) > 100 and np.all((trace >= 0) & (trace <= [w, h]))
    assert res["reference"]["kind"] == "figure" and not res["warnings"]
    m = res["metrics"]
    assert m["coverage"] > 0.9 and m["precision"] > 0.9 and m["chamfer_mm"] < 1.5
    assert set(res["timing_s"]) >= {"perceive", "plan", "simulate", "render", "total"}
    reader = imageio.get_reader(tmp_path / "drawing.mp4")
    assert reader.count_frames() > 40 and reader.get_data(0).shape[:2] == (120, 2 * 160 + 8)  # wide | close-up
    for name in ("drawing.gif", "final.png", "camera.png", "compare.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_draw_bad_input(tmp_path):
    from test_reliability import in_process

    for args, matches in (
        (["--sheet-mm", "120", "120"], ("--fit", "larger than")),
        (["--map", str(tmp_path / "none.json")], ("cpgdraw learn",)),
        (["--calibration", str(tmp_path / "none.json")], ("cpgdraw calibrate",)),
        (["--figure", "omega"], ("built in",)),
    ):
        figure = [] if "--figure" in args else ["--figure", "A"]
        code, err = in_process("draw", *figure, *args, "--out", str(tmp_path / "o"))
        assert code == 2 and all(m in err for m in matches) and "Traceback" not in err, err
        assert not (tmp_path / "o").exists()


def test_draw_fit_and_short_lines(tmp_path):
    import imageio.v2 as imageio

    from cpgdraw.perception.patterns import render_pattern

    lines = np.array([[[20.0, 20.0], [45.0, 20.0]], [[30.0, 40.0], [33.0, 40.0]]])  # the second is 3 mm
    imageio.imwrite(tmp_path / "p.png", render_pattern(lines, (60.0, 60.0)))
    r = cpgdraw("draw", str(tmp_path / "p.png"), "--width", "96", "--height", "72", "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "o" / "result.json").read_text())
    short = [s for s in res["strokes"] if s.get("kind") == "short"]  # the 3 mm line: a short joint move
    assert len(res["strokes"]) == 2 and len(short) == 1 and short[0]["commands"] > 1
    assert not any("not drawn" in w for w in res["warnings"])
    r = cpgdraw(
        "draw",
        str(tmp_path / "p.png"),
        "--sheet-mm",
        "90",
        "90",
        "--fit",
        "--width",
        "96",
        "--height",
        "72",
        "--out",
        str(tmp_path / "f"),
    )
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "f" / "result.json").read_text())
    assert res["sheet_mm"][0] < 90 and any("scaled" in w for w in res["warnings"])


@pytest.mark.slow  # over 7 s; still run by make test
def test_bench_quick(tmp_path):
    r = cpgdraw("bench", "--quick", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    bench = json.loads((tmp_path / "bench.json").read_text())
    assert bench["env"]["vector_to_raw_ratio"] > 0.3  # sanity only; the figure itself is reported, not tested
    assert set(bench["drawing"]) == {"cpg:A", "cpg-map:A", "cpg-v0:A", "ik:A"}
    assert bench["drawing"]["ik:A"]["commands_per_line"] > 1 and bench["drawing"]["cpg:A"]["commands_per_stroke"] == 1
    assert "ratio to raw" in r.stdout and "jerk" in r.stdout


def test_figures_from_shipped_data(tmp_path):
    r = cpgdraw("figures", "--no-drawing", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    for name in ("fig2_acquisition", "fig4_initial_errors", "fig5_errors_per_angle", "fig6_mean_error"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    r = cli("figures", "--no-drawing", "--learning", str(tmp_path / "none.json"), "--out", str(tmp_path))
    assert r.returncode == 2 and "does not exist" in r.stderr


def test_every_command_has_help(capsys):
    import pytest

    from cpgdraw.scripts.cli import build_parser

    commands = ("acquire", "learn", "learn-arcs", "calibrate", "perceive", "draw", "write", "bench", "figures",
                "demo", "mismatch", "study", "serve-naoqi")  # fmt: skip
    for command in commands:
        with pytest.raises(SystemExit) as done:
            build_parser().parse_args([command, "--help"])
        assert done.value.code == 0 and "usage: cpgdraw " + command in capsys.readouterr().out
    r = cpgdraw("draw", "--help", fresh=True)  # and once as the console command, in a fresh interpreter
    assert r.returncode == 0 and "Limits:" in r.stdout


@pytest.mark.slow  # over 7 s; still run by make test
def test_draw_a_perspective_photo(tmp_path):
    import imageio.v2 as imageio

    from cpgdraw.perception.patterns import figure_lines, hard_photo, render_pattern

    photo, _ = hard_photo(render_pattern(figure_lines("X")), (60, 60), np.random.default_rng(5))
    imageio.imwrite(tmp_path / "photo.jpg", photo, quality=60)
    photo_path = str(tmp_path / "photo.jpg")
    r = cpgdraw("draw", "--photo", photo_path, "--width", "96", "--height", "72", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "result.json").read_text())
    assert len(res["lines_detected"]) == 2 and {s["line"] for s in res["strokes"]} == {0, 1}
    assert all(s["commands"] == 1 for s in res["strokes"])  # a line drawn in pieces: one command each
    assert res["metrics"]["coverage"] > 0.95
    r = cli("draw", "--photo", str(tmp_path / "photo.jpg"), "--figure", "X", "--out", str(tmp_path / "b"))
    assert r.returncode == 2 and "one of" in r.stderr


def test_perceive_writes_primitives_with_arcs(tmp_path):
    from cpgdraw.perception.patterns import curve_figure, render_primitives

    Image.fromarray(render_primitives(curve_figure("D"))).save(tmp_path / "D.png")
    r = cpgdraw("perceive", "--pattern", str(tmp_path / "D.png"), "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    prims = json.loads((tmp_path / "o" / "primitives.json").read_text())["primitives"]
    assert sorted(p["kind"] for p in prims) == ["arc", "line"] and "arc 0:" in r.stdout
