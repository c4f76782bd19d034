"""The NAOqi path over a real LibQi session on loopback: `serve-naoqi`'s services and `NaoqiRobot`."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

qi = pytest.importorskip("qi")

from helpers import cpgdraw as _cpgdraw  # noqa: E402
from helpers import served_cli  # noqa: E402

from cpgdraw.assets.errors import CpgdrawError  # noqa: E402
from cpgdraw.drawing import Primitives, draw_figure  # noqa: E402
from cpgdraw.perception.patterns import figure_lines, render_pattern  # noqa: E402
from cpgdraw.robots import SimRobot
from cpgdraw.robots.naoqi_robot import NaoqiRobot  # noqa: E402
from cpgdraw.robots.naoqi_server import serve  # noqa: E402


def cpgdraw(*args, **kwargs):
    """The CLI in a subprocess: a NAOqi client's LibQi threads outlive its session."""
    return _cpgdraw(*args, fresh=True, **kwargs)


@pytest.fixture(scope="module")
def served():
    session, url, robot = serve(SimRobot, naoqi="fast")
    client = qi.Session()
    client.connect(url)
    yield url, client, robot, session
    client.close()
    session.close()


def test_almotion_answers_as_naoqi_documents(served):
    url, client, robot, _ = served
    motion = client.service("ALMotion")
    motion.setStiffnesses("LArm", 0.0)
    assert motion.getStiffnesses("LArm") == [0.0] * 6
    before = motion.getAngles("LShoulderRoll", True)
    motion.angleInterpolation("LShoulderRoll", 0.5, 1.0, True)  # a limp joint accepts and does not move
    assert motion.getAngles("LShoulderRoll", True) == before
    motion.wakeUp()
    motion.setStiffnesses("LArm", 1.0)
    motion.angleInterpolation("LShoulderPitch", -0.12, 0.5, True)  # pen up
    motion.angleInterpolation(["LShoulderRoll", "LElbowRoll"], [0.5, -1.0], [1.0, 1.0], True)
    np.testing.assert_allclose(motion.getAngles(["LShoulderRoll", "LElbowRoll"], True), [0.5, -1.0], atol=2e-3)
    motion.angleInterpolation("LShoulderRoll", -0.1, 0.5, False)  # relative
    assert abs(motion.getAngles("LShoulderRoll", True)[0] - 0.4) < 2e-3
    motion.setAngles("LElbowRoll", -0.9, 0.2)
    assert abs(motion.getAngles("LElbowRoll", False)[0] + 0.9) < 1e-3
    motion.angleInterpolation("LShoulderRoll", 3.0, 1.0, True)  # past the limit: held there, silently
    assert abs(motion.getAngles("LShoulderRoll", False)[0] - 1.3265) < 1e-3
    for call, match in (
        (lambda: motion.getAngles(["RHipPitch"], True), "not simulated"),
        (lambda: motion.openHand("RHand"), "not simulated"),
        (lambda: motion.angleInterpolation("LShoulderPitch", float("nan"), 0.5, True), "finite"),
        (lambda: motion.setStiffnesses("LArm", float("nan")), "finite"),
        (lambda: motion.setAngles("LElbowRoll", -0.9, float("nan")), "finite"),
        (lambda: motion.setAngles("LElbowRoll", -0.9, 0.0), "fractionMaxSpeed"),
    ):
        with pytest.raises(RuntimeError, match=match):
            call()
    assert np.all(np.isfinite(motion.getAngles("LArm", True)))  # nothing a bad call asked was kept
    motion.angleInterpolation(["LShoulderRoll", "LElbowRoll"], [0.5, -1.0], [1.0, 1.0], True)
    motion.openHand("LHand")
    motion.angleInterpolation("LShoulderPitch", 0.0, 0.5, True)
    assert not robot.pen_is_down  # the hand is open: no pen to put on the board
    motion.closeHand("LHand")
    assert robot.pen_is_down
    motion.angleInterpolation("LShoulderPitch", -0.12, 0.5, True)


def test_alvideodevice_gives_alimages_of_the_asked_size_and_colour_space(served):
    _, client, _, _ = served
    video = client.service("ALVideoDevice")
    rgb = video.subscribeCamera("t", 1, 1, 11, 5)
    bgr = video.subscribeCamera("t", 1, 1, 13, 5)
    a, b = video.getImageRemote(rgb), video.getImageRemote(bgr)
    assert list(a[:4]) == [320, 240, 3, 11] and list(b[:4]) == [320, 240, 3, 13] and a[7] == 1
    img_a = np.frombuffer(bytes(a[6]), np.uint8).reshape(240, 320, 3)
    img_b = np.frombuffer(bytes(b[6]), np.uint8).reshape(240, 320, 3)
    np.testing.assert_array_equal(img_a, img_b[..., ::-1])
    assert img_a[..., 2].mean() > 40  # a real picture (the board, the markers)
    with pytest.raises(RuntimeError, match="camera 0"):
        video.subscribeCamera("t", 0, 2, 11, 5)
    assert video.unsubscribe(rgb) and not video.unsubscribe(rgb)


def test_a_figure_drawn_over_naoqi_matches_the_direct_simulation(served):
    url, client, robot, _ = served
    robot.place_figure(None)
    true = figure_lines("T")
    nao = NaoqiRobot(url)
    over_naoqi = draw_figure(render_pattern(true), (60, 60), nao, reference=true)
    ink = np.array(client.service("CpgdrawSimulator").ink())
    direct = draw_figure(render_pattern(true), (60, 60), reference=true)
    direct.robot.close()
    from scipy.spatial import cKDTree

    chamfer = 0.5 * (cKDTree(direct.ink_mm).query(ink)[0].mean() + cKDTree(ink).query(direct.ink_mm)[0].mean())
    assert chamfer < 0.5
    assert all(s["commands"] == 1 for s in over_naoqi.strokes)  # one angleInterpolation per line
    seen = over_naoqi.metrics_vs_figure  # from the camera's view of the ink
    assert seen["coverage"] > 0.95 and seen["chamfer_mm"] < 0.6
    with pytest.raises(CpgdrawError, match="within"):
        nao.pen_up()
        nao.move_to((2.0, -0.5))
    nao.close()


def test_an_arc_drawn_over_naoqi_is_one_command_per_piece(served):
    from cpgdraw.perception import Arc
    from cpgdraw.perception.primitives import primitive_segments

    url, client, robot, _ = served
    robot.place_figure(None)
    circle = [Arc((30.0, 30.0), 10.0, 90.0, 360.0)]
    nao = NaoqiRobot(url)
    over_naoqi = draw_figure(Primitives(circle), (60, 60), nao, reference=primitive_segments(circle))
    nao.close()
    assert len(over_naoqi.strokes) == 4  # the circle in 4 quarters, one angleInterpolation each
    assert all(s["kind"] == "arc" and s["commands"] == 1 for s in over_naoqi.strokes)
    ink = np.array(client.service("CpgdrawSimulator").ink())
    d = np.abs(np.linalg.norm(ink - [30.0, 30.0], axis=1) - 10.0)
    assert np.median(d) < 0.5, np.median(d)


def test_dry_run_prints_the_calls_and_sends_none():
    lines = []
    nao = NaoqiRobot("tcp://127.0.0.1:1", dry_run=True, log=lines.append)
    true = figure_lines("T")
    result = draw_figure(render_pattern(true), (60, 60), nao)
    assert len(result.strokes) >= 2  # a line whose joint would reverse is drawn as 2 strokes
    strokes = sum("angleInterpolation(['LShoulderRoll', 'LElbowRoll'], [[50 values]" in x for x in lines)
    assert strokes == len(result.strokes)
    assert all(x.startswith("AL") for x in lines)


def test_serve_naoqi_and_draw_robot_url_on_the_command_line(tmp_path):
    env = {**os.environ, "MUJOCO_GL": "egl"}
    with served_cli(tmp_path) as url:
        assert url.startswith("tcp://127.0.0.1:")
        r = subprocess.run(
            [sys.executable, "-m", "cpgdraw.scripts.cli", "draw", "--robot", url, "--figure", "T",
             "--out", str(tmp_path / "o")],
            env=env, capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert r.returncode == 0, r.stderr
        assert (tmp_path / "o" / "result.json").exists() and (tmp_path / "o" / "camera.png").exists()
        r = subprocess.run(
            [sys.executable, "-m", "cpgdraw.scripts.cli", "draw", "--robot", "tcp://127.0.0.1:1", "--figure", "T",
             "--out", str(tmp_path / "x")],
            env=env, capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert r.returncode == 2 and "cannot connect" in r.stderr


@pytest.mark.slow
def test_calibrate_learn_draw_chain_against_a_nao_with_no_truth(tmp_path):
    """The whole chain a NAO owner runs, against a served variant that serves only what a real NAO has."""
    with served_cli(tmp_path, "--no-truth", "--robot-seed", "2") as url:
        client = qi.Session()
        client.connect(url)
        with pytest.raises(RuntimeError):
            client.service("CpgdrawSimulator")  # a real NAO has no simulator truth
        client.close()
        cal = tmp_path / "cal"
        r = cpgdraw("calibrate", "--robot", url, "--samples", "10", "--near-sheet-mm", "15", "--out", str(cal))
        assert r.returncode == 0, r.stderr
        r = _cpgdraw("learn", "--robot", url, "--out", str(tmp_path / "l"))  # in this process: refused unconnected
        assert r.returncode == 2 and "cpgdraw calibrate --robot" in r.stderr  # no calibration: refused, how to
        r = cpgdraw("learn", "--robot", url, "--calibration", str(cal / "calibration.json"), "--max-strokes", "4",
                 "--max-wipes", "1", "--arc-strokes", "2", "--out", str(tmp_path / "l"))  # fmt: skip
        assert r.returncode == 0, r.stderr
        doc = json.loads((tmp_path / "l" / "learning.json").read_text())
        assert doc["cost"]["strokes"] == 6 and doc["cost"]["looks"] >= 7 and doc["cost"]["robot_minutes"] > 0
        assert sum(r["arcs"] for r in doc["fine_tune"]["arcs"]["rounds"]) == 2
        r = cpgdraw("draw", "--robot", url, "--figure", "D", "--map", str(tmp_path / "l" / "map.json"),
                 "--arc-map", str(tmp_path / "l" / "arc_map.json"), "--calibration", str(cal / "calibration.json"),
                 "--out", str(tmp_path / "d"))  # fmt: skip
        assert r.returncode == 0, r.stderr
        result = json.loads((tmp_path / "d" / "result.json").read_text())
        assert len(result["strokes"]) >= 2 and all(len(s["trace_mm"]) > 0 for s in result["strokes"])


def test_a_wipe_is_asked_aloud_and_confirmed_by_a_touch(served):
    url, client, robot, session = served
    nao = NaoqiRobot(url)
    try:
        robot.place_figure(None)
        nao.move_to((0.35, -0.96))
        nao.pen_down()
        nao.pen_up()
        assert len(robot._ink) == 1
        nao.request_wipe()
        assert robot._ink == [] and nao.wipes == 1
    finally:
        nao.close()
