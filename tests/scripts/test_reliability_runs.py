"""Reliability, round two: outputs that cannot mix or go stale, shipped data that cannot be overwritten,
inputs that cannot exhaust memory, and no silent wrong result."""

import os
import pickle
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from helpers import cpgdraw, in_process
from PIL import Image

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception.images import read_image


# -- output folders ----------------------------------------------------------------------------------------
def test_a_second_run_into_a_locked_folder_is_refused_with_the_first_ones_pid(tmp_path):
    out = tmp_path / "run"
    with assets.run_lock(out):
        code, err = in_process("draw", "--figure", "A", "--no-video", "--quiet", "--out", str(out))
        assert code == 2 and f"PID {os.getpid()}" in err and "Traceback" not in err
    assert not (tmp_path / ".run.lock").exists() and not out.exists()  # nothing left by the refused run


@pytest.mark.parametrize("where", ["/", "~", "assets", "assets/sub"])
def test_out_refuses_root_home_and_the_shipped_data(where):
    shipped = str(assets.ASSETS_DIR / where[len("assets/") :]) if where.startswith("assets") else where
    out = os.path.expanduser(where) if where == "~" else shipped
    before = sorted(p.name for p in assets.ASSETS_DIR.iterdir())
    code, err = in_process("calibrate", "--samples", "10", "--out", out)
    assert code == 2 and ("root" in err or "home" in err or "shipped data" in err), err
    assert sorted(p.name for p in assets.ASSETS_DIR.iterdir()) == before


def test_a_file_or_a_read_only_folder_as_out_is_refused_before_anything_is_made(tmp_path):
    (tmp_path / "file").write_text("x")
    code, err = in_process("perceive", "--pattern", "nope.png", "--out", str(tmp_path / "file"))
    assert code == 2 and "is a file" in err
    locked = tmp_path / "ro"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):
            pytest.skip("running as a user who may write anywhere")
        code, err = in_process("perceive", "--pattern", "nope.png", "--out", str(locked / "o"))
        assert code == 2 and "cannot be written" in err
    finally:
        locked.chmod(0o700)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "ro"]


def test_sigterm_stops_a_run_cleanly_and_the_next_run_cleans_what_a_killed_one_left(tmp_path):
    out = tmp_path / "demo"
    (tmp_path / ".demo.staging.dead").mkdir()  # what a SIGKILLed run leaves
    env = {**os.environ, "MUJOCO_GL": "egl"}
    argv = [sys.executable, "-m", "cpgdraw.scripts.cli", "demo", "--letters", "A", "X", "--out", str(out)]
    run = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for _ in range(600):  # stopped while both figures are being drawn and filmed (A's video begun in its staging)
        if any(tmp_path.glob(".demo.staging*/.A.staging*/drawing.mp4")) or run.poll() is not None:
            break
        time.sleep(0.05)
    time.sleep(0.3)
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=60)
    assert run.returncode == 130 and "interrupted" in err, err
    assert not out.exists() and not (tmp_path / ".demo.staging.dead").exists()
    assert [p.name for p in tmp_path.iterdir()] == []  # no staging, no lock, no half-written output


# -- inputs --------------------------------------------------------------------------------------------------
def figure_picture() -> np.ndarray:
    img = np.full((60, 60, 3), 255, np.uint8)
    img[20:40, 28:32] = 0
    return img


def test_cmyk_and_16_bit_pictures_read_as_they_look(tmp_path):
    import cv2

    Image.fromarray(figure_picture()).convert("CMYK").save(tmp_path / "cmyk.jpg", quality=100)
    assert read_image(tmp_path / "cmyk.jpg")[30, 30].max() < 40  # the black bar stays black (not alpha)
    deep = figure_picture().astype(np.uint16) * 257
    cv2.imwrite(str(tmp_path / "rgb16.png"), deep)
    cv2.imwrite(str(tmp_path / "grey16.png"), deep[..., 0])
    for name in ("rgb16.png", "grey16.png"):
        img = read_image(tmp_path / name)
        assert img[30, 30].max() == 0 and img[5, 5].min() == 255, name  # scaled by 1/257, not by the maximum


def test_a_huge_picture_is_refused_from_its_header(tmp_path):
    import resource

    import cv2

    cv2.imwrite(str(tmp_path / "big.png"), np.zeros((12000, 12000), np.uint8))  # ~170 kB on disk
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(CpgdrawError, match="megapixels"):
        read_image(tmp_path / "big.png")
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 100_000  # < 100 MB: never decoded


def test_json_files_are_read_with_a_size_cap_and_no_nan(tmp_path):
    (tmp_path / "nan.json").write_text('{"x": NaN}')
    with pytest.raises(CpgdrawError, match="finite"):
        assets.read_json(tmp_path / "nan.json")
    (tmp_path / "big.json").write_text("[" + "0," * 600 + "0]")
    with pytest.raises(CpgdrawError, match="larger than"):
        assets.read_json(tmp_path / "big.json", max_bytes=1000)
    code, err = in_process("draw", "--figure", "A", "--calibration", "/dev/zero", "--out", str(tmp_path / "o"))
    assert code == 2 and "larger than" in err


@pytest.mark.parametrize(
    "body, match",
    [
        ('viewBox="0 0 100 100" width="100" height="100"><path d="M 10 10 L 1e308 90"', "far outside|cannot use"),
        ('viewBox="0 0 100 100" width="100" height="100"><path d="M 10 10 L 1e9 90"', "far outside"),
        ('viewBox="0 0 200 100" width="200" height="100"><path d="M 10 10 L 90 90"', "aspect"),
    ],
)
def test_svg_of_another_aspect_or_far_out_coordinates_is_refused(tmp_path, body, match):
    svg = tmp_path / "f.svg"
    svg.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" {body} stroke="black"/></svg>')
    code, err = in_process("draw", str(svg), "--no-video", "--out", str(tmp_path / "o"))
    assert code == 2 and "Traceback" not in err
    import re

    assert re.search(match, err), err


@pytest.mark.parametrize("height", ["5", "1000"])
def test_write_refuses_a_height_it_cannot_draw_with_the_range(height, tmp_path):
    code, err = in_process("write", "HI", "--height-mm", height, "--out", str(tmp_path / "w"))
    assert code == 2 and "[10, 28] mm" in err


@pytest.mark.parametrize(
    "args", [["learn", "--angles", "nan"], ["learn", "--lengths", "inf"], ["demo", "--length", "nan"],
             ["acquire", "--start-mm", "nan", "30"]],
)  # fmt: skip
def test_non_finite_numbers_are_refused_with_the_options_name(args, tmp_path):
    code, err = in_process(*args, "--out", str(tmp_path / "o"))
    assert code == 2 and args[1] in err and "finite" in err
    assert list(tmp_path.iterdir()) == []


def test_study_fails_fast_on_a_bad_scheduler(tmp_path):
    code, err = in_process("study", "--scheduler", "garbage://x", "--seeds", "1", "--samples", "2",
                           "--out", str(tmp_path / "s"))  # fmt: skip
    assert code == 2 and "cannot reach the Dask scheduler" in err


# -- the envs ----------------------------------------------------------------------------------------------
def test_the_vector_env_pickles_and_bad_reset_options_and_actions_are_refused():
    import gymnasium as gym

    from cpgdraw.envs.vector import NaoDrawLineVectorEnv

    vec = NaoDrawLineVectorEnv(num_envs=3, nthread=1)
    again = pickle.loads(pickle.dumps(vec))
    assert again.num_envs == 3
    vec.close(), again.close()
    env = gym.make("NaoDrawLine-v1").unwrapped
    with pytest.raises(ValueError, match="must be a dict"):
        env.reset(options=[1, 2])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="real numbers"):
        env.step(np.array([0.01 + 1j, 0.0, 0.0, 0.0]))
    env.close()


def test_draw_without_video_writes_no_video(tmp_path):
    r = cpgdraw("draw", "--figure", "T", "--no-video", "--quiet", "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert names == ["camera.png", "compare.png", "result.json"]
