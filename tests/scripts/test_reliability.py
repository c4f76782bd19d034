"""Issue 16: every bad input answered, nothing half-written, nothing bad passed off as good."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from helpers import benchmark, cli, cpgdraw, in_process

from cpgdraw import envs  # noqa: F401
from cpgdraw.assets.errors import CpgdrawError


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gymnasium_sync_and_async_vector_envs_batch_strokes_of_any_length(mode):
    venv = gym.make_vec("NaoDrawLine-v0", num_envs=2, vectorization_mode=mode)
    venv.reset(seed=0)
    _, rewards, terminated, _, info = venv.step(np.array([[0.01, -0.01], [0.02, 0.015]]))
    assert terminated.all() and np.all(rewards < 0)
    traces = [np.asarray(t) for t in info["trace_mm"]]
    assert all(t.ndim == 2 and t.shape[1] == 2 for t in traces)
    venv.close()


def test_env_steps_only_between_reset_and_its_one_stroke():
    env = gym.make("NaoDrawLine-v0").unwrapped
    with pytest.raises(CpgdrawError, match="reset"):
        env.step([0.0, 0.0])
    env.reset(seed=1)
    env.step([0.01, 0.01])
    with pytest.raises(CpgdrawError, match="reset"):
        env.step([0.01, 0.01])  # it used to stroke on from the last end, off the sheet
    venv = gym.make_vec("NaoDrawLine-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(CpgdrawError, match="reset"):
        venv.step(np.zeros((2, 2)))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"lengths_mm": ()}, "lengths_mm"),
        ({"lengths_mm": (-3.0,)}, "lengths_mm"),
        ({"lengths_mm": (1e4,)}, "lengths_mm"),
        ({"duration_s": float("nan")}, "duration_s"),
        ({"duration_s": 1e6}, "duration_s"),
    ],
)
def test_env_arguments_out_of_range(kwargs, match):
    with pytest.raises(CpgdrawError, match=match):
        gym.make("NaoDrawLine-v0", **kwargs)


def test_keep_ink_must_be_a_bool_and_the_env_pickles():
    env = gym.make("NaoDrawLine-v0").unwrapped
    with pytest.raises(CpgdrawError, match="keep_ink"):
        env.reset(options={"keep_ink": "no"})
    copy = pickle.loads(pickle.dumps(env))
    copy.reset(seed=2)
    env.reset(seed=2)
    assert copy.step([0.01, 0.01])[1] == env.step([0.01, 0.01])[1]


def test_learn_refuses_equal_lengths_and_a_map_with_them():
    code, err = in_process("learn", "--lengths", "15", "15", "--samples", "2", "--out", "/tmp/never")
    assert code == 2 and "differ" in err
    from cpgdraw.transfer.coordination_map import CoordinationMap

    d = CoordinationMap.load_default().to_dict()
    d["lengths_mm"] = [15.0, 15.0, 40.0]
    with pytest.raises(CpgdrawError, match="differ"):
        CoordinationMap.from_dict(d)


def test_a_line_longer_than_a_stroke_can_draw_is_reported():
    from cpgdraw.drawing import draw_figure
    from cpgdraw.perception.patterns import render_pattern

    line = np.array([[[4.0, 4.0], [56.0, 56.0]]])  # 73.5 mm
    result = draw_figure(render_pattern(line), (60, 60), reference=line)
    assert any("longer than the longest stroke" in w for w in result.warnings)
    assert result.to_dict()["warnings"] == result.warnings
    result.robot.close()


def test_transparent_png_is_a_figure_on_white_paper(tmp_path):
    import imageio.v2 as imageio

    from cpgdraw.perception.images import read_image

    rgba = np.zeros((480, 480, 4), np.uint8)  # transparent everywhere ...
    rgba[200:210, 100:380] = (0, 0, 0, 255)  # ... but a black line
    imageio.imwrite(tmp_path / "t.png", rgba)
    img = read_image(tmp_path / "t.png")
    assert img[0, 0].tolist() == [255, 255, 255] and img[205, 200].tolist() == [0, 0, 0]


def test_pictures_of_another_aspect_are_refused_not_stretched(tmp_path):
    import imageio.v2 as imageio

    imageio.imwrite(tmp_path / "wide.png", np.full((240, 480, 3), 255, np.uint8))
    r = cli("draw", str(tmp_path / "wide.png"), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "aspect" in r.stderr and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "args, match",
    [
        (["perceive", "--pattern", "x.png", "--sheet-mm", "inf", "60"], "--sheet-mm"),
        (["perceive", "--pattern", "x.png", "--sheet-mm", "1e5", "60"], "--sheet-mm"),
        (["perceive", "--pattern", "x.png", "--sheet-mm", "2000", "60"], "--sheet-mm"),
        (["acquire", "--max-generations", "-1"], "--max-generations"),
        (["acquire", "--pop-size", "0"], "--pop-size"),
        (["acquire", "--pop-size", "-4"], "--pop-size"),
        (["draw", "--figure", "A", "--width", "0"], "--width"),
        (["draw", "--figure", "A", "--out", ""], "--out"),
    ],
)
def test_bad_arguments_name_the_option(args, match):
    code, err = in_process(*args)
    assert code == 2 and match in err and "Traceback" not in err


def test_empty_and_text_files_are_no_pictures(tmp_path):
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "text.png").write_text("hello")
    for name, match in (("empty.png", "empty file"), ("text.png", "not a picture file")):
        code, err = in_process("perceive", str(tmp_path / name), "--out", str(tmp_path / "o"))
        assert code == 2 and match in err and err.count("\n") == 1


def test_json_artifacts_never_hold_nan_or_infinity(tmp_path):
    import json

    from cpgdraw.assets import write_json

    write_json(tmp_path / "r.json", {"chamfer_mm": float("inf"), "x": [np.nan, 1.0], "y": np.float64(2.0)})
    text = (tmp_path / "r.json").read_text()
    assert "Infinity" not in text and "NaN" not in text
    assert json.loads(text) == {"chamfer_mm": None, "x": [None, 1.0], "y": 2.0}


def test_a_failed_command_leaves_the_output_folder_as_it_was(tmp_path):
    from cpgdraw.assets import partial_folder, publish, staged_output

    out = tmp_path / "run"
    out.mkdir()
    (out / "result.json").write_text("old")

    def broken(path):
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        publish(out, {"a.png": lambda p: p.write_text("new"), "result.json": broken})
    with pytest.raises(KeyboardInterrupt):
        with staged_output(out) as work:
            (work / "result.json").write_text("half")
            raise KeyboardInterrupt
    assert sorted(p.name for p in out.iterdir()) == ["result.json"] and (out / "result.json").read_text() == "old"
    assert not partial_folder(out).exists() and len(list(tmp_path.iterdir())) == 1


def test_learn_does_not_overwrite_a_finished_run(tmp_path):
    args = ("learn", "--samples", "2", "--quiet", "--no-figures", "--out", str(tmp_path / "l"))
    assert cpgdraw(*args).returncode == 0
    r = cli(*args)
    assert r.returncode == 2 and "--force" in r.stderr
    assert cpgdraw(*args, "--force").returncode == 0


def test_acquisition_files_have_a_format_and_resume_after_an_interruption(tmp_path):
    import json

    from cpgdraw.assets import partial_folder

    out = tmp_path / "a"
    args = ("acquire", "--start-mm", "30", "30", "--angles", "0", "90", "--lengths", "15", "--max-generations", "2",
            "--pop-size", "10", "--quiet", "--out", str(out))  # fmt: skip
    assert cpgdraw(*args).returncode == 0
    doc = json.loads((out / "acquisition.json").read_text())
    assert doc["format"] == "cpgdraw.acquisition" and doc["complete"] and len(doc["entries"]) == 2
    # an interrupted run: its partial folder holds the first line, marked incomplete
    partial = partial_folder(tmp_path / "b")
    partial.mkdir()
    (partial / "acquisition.json").write_text(json.dumps({**doc, "complete": False, "entries": doc["entries"][:1]}))
    r = cpgdraw(*args[:-1], str(tmp_path / "b"), "--resume")
    assert r.returncode == 0, r.stderr
    again = json.loads((tmp_path / "b" / "acquisition.json").read_text())
    assert again["complete"] and again["entries"][0] == doc["entries"][0] and len(again["entries"]) == 2


def test_fuzz_images_actions_and_options_give_results_or_clear_errors():
    fuzz = benchmark("fuzz").fuzz

    result = fuzz(40, seed=1)
    bad = {k: n for k, n in result["tally"].items() if k[1].startswith(("CRASH", "SLOW"))}
    assert not bad, bad
