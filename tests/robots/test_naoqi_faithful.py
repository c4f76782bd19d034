"""The simulated NAO as a NAO behaves (`serve-naoqi`'s default), and a NaoqiRobot a NAO owner can trust."""

import json
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

qi = pytest.importorskip("qi")

from helpers import cpgdraw as _cpgdraw  # noqa: E402
from helpers import served_cli  # noqa: E402

from cpgdraw.assets.errors import CpgdrawError  # noqa: E402
from cpgdraw.envs.kinematics import DRAWING_POSTURE  # noqa: E402
from cpgdraw.robots import CPGAction, RobotFault, SimRobot  # noqa: E402
from cpgdraw.robots.naoqi_robot import ARM, NaoqiRobot  # noqa: E402
from cpgdraw.robots.naoqi_server import serve  # noqa: E402
from cpgdraw.robots.naoqi_timing import FAST, REST_POSTURE, STAND_INIT, TIMINGS, joint_trajectory, keyframe_curve  # noqa: E402


def cpgdraw(*args, **kwargs):
    """The CLI in a subprocess: a NAOqi client's LibQi threads outlive its session."""
    return _cpgdraw(*args, fresh=True, **kwargs)


@pytest.fixture
def nao():
    """A faithful NAOqi 2.8 server, a raw LibQi client on it, and the simulated robot behind it."""
    session, url, robot = serve(SimRobot, naoqi="2.8")
    client = qi.Session()
    client.connect(url)
    yield url, client, robot
    client.close()
    session.close()
    robot.close()


# -- timing ------------------------------------------------------------------------------------------------
def test_keyframes_are_followed_smoothly_at_almotions_cycle_behind_the_dcms_delay():
    curve = keyframe_curve([1.0], [0.5], 0.0, smooth=True)
    x = np.linspace(0.0, 1.0, 101)
    y = curve(x)
    assert y[0] == 0.0 and y[-1] == pytest.approx(0.5) and np.all(np.diff(y) >= 0)
    assert (y[1] - y[0]) < 1e-4 and (y[-1] - y[-2]) < 1e-4  # sets off from rest, stops at rest
    v6 = TIMINGS["2.8"]
    times, q = joint_trajectory([curve, curve], 1.0, v6)
    assert times[0] == pytest.approx(v6.delay_s) and np.allclose(q[0], 0.0)  # nothing moves before the delay
    np.testing.assert_allclose(np.diff(times[1:-1]), v6.motion_cycle_s, atol=1e-12)  # every 24 ms
    assert times[-1] == pytest.approx(1.0 + v6.delay_s) and np.allclose(q[-1], 0.5)
    keys = keyframe_curve([0.02, 0.04], [0.1, 0.3], 0.0, smooth=False)
    t, q = joint_trajectory([keys, keys], 0.04, FAST)  # the unit tests' robot: the keyframes themselves
    np.testing.assert_allclose(t, [0.02, 0.04]) and np.testing.assert_allclose(q[:, 0], [0.1, 0.3])


# -- the robot as a NAO answers ----------------------------------------------------------------------------
def test_a_nao_starts_resting_and_wakeup_leaves_it_standing_not_drawing(nao):
    url, client, robot = nao
    motion, life = client.service("ALMotion"), client.service("ALAutonomousLife")
    assert motion.getStiffnesses("LArm") == [0.0] * 6 and life.getState() == "solitary"
    np.testing.assert_allclose(motion.getAngles(ARM, True), [REST_POSTURE[j] for j in ARM], atol=2e-3)
    life.setState("disabled")
    motion.wakeUp()
    np.testing.assert_allclose(motion.getAngles(ARM, True), [STAND_INIT[j] for j in ARM], atol=2e-3)
    assert motion.getSmartStiffnessEnabled()
    motion.angleInterpolation("LShoulderPitch", 0.0, 0.5, True)  # "pen down" from StandInit: nowhere near
    assert not robot.pen_is_down
    motion.angleInterpolation(["LElbowYaw", "LWristYaw"], [0.0, -np.pi / 2], [1.0, 1.0], True)
    assert not robot.pen_is_down  # the drawing posture, but Smart Stiffness relaxes the grip: the pen slides
    motion.setSmartStiffnessEnabled(False)
    assert robot.pen_is_down
    with pytest.raises(RuntimeError, match="state must be"):
        life.setState("asleep")


def test_autonomous_life_moves_an_idle_arm(nao):
    _, client, _ = nao
    motion = client.service("ALMotion")
    motion.wakeUp()  # Autonomous Life still on
    motion.angleInterpolation(["LShoulderRoll", "LElbowRoll"], [0.5, -1.0], [1.0, 1.0], True)
    moved = np.abs(np.array(motion.getAngles(["LShoulderRoll", "LElbowRoll"], True)) - [0.5, -1.0])
    assert moved.max() > 0.005  # it did not stay where it was sent


def test_setangles_runs_in_the_background_and_a_new_call_replaces_it(nao):
    _, client, _ = nao
    motion = client.service("ALMotion")
    client.service("ALAutonomousLife").setState("disabled")
    motion.wakeUp()
    start = motion.getAngles("LShoulderRoll", False)[0]
    motion.setAngles("LShoulderRoll", 1.2, 0.05)  # 0.9 rad at 0.36 rad/s: 2.5 s
    assert abs(motion.getAngles("LShoulderRoll", False)[0] - start) < 0.05  # returned at once
    time.sleep(0.3)
    partway = motion.getAngles("LShoulderRoll", True)[0]
    assert start < partway < 1.0
    motion.setAngles("LShoulderRoll", 0.0, 1.0)  # replaces it where it had got to
    time.sleep(0.3)
    assert abs(motion.getAngles("LShoulderRoll", True)[0]) < 0.01


def test_the_seventh_subscription_of_a_name_fails_and_frames_come_from_a_buffer(nao):
    url, client, robot = nao
    video = client.service("ALVideoDevice")
    handles = [video.subscribeCamera("mine", 1, 1, 11, 1) for _ in range(6)]  # 1 fps
    assert handles == [f"mine_{i}" for i in range(6)]
    with pytest.raises(RuntimeError, match="6 times"):
        video.subscribeCamera("mine", 1, 1, 11, 1)
    assert video.unsubscribe("mine_0") and video.subscribeCamera("mine", 1, 1, 11, 1) == "mine_0"  # the free one
    nao_robot = NaoqiRobot(url)
    # the robot's clock is the wall clock plus the motions' time, and wall time passes between the motions' end
    # and the request: should a frame's moment fall in between (a few requests in a thousand at 1 fps, more on
    # a busy machine), that frame is rightly new. Then the same check again, the stroke drawn elsewhere
    for shoulder_roll in (0.35, 0.45, 0.55):
        first = video.getImageRemote("mine_1")
        nao_robot.move_to((shoulder_roll, -0.96))
        nao_robot.pen_down()
        nao_robot.stroke(CPGAction((-0.0284, 0.0343)))
        nao_robot.pen_up()  # the motions' time has passed on the robot's clock; no frame was taken since
        stale = video.getImageRemote("mine_1")
        if bytes(stale[6]) == bytes(first[6]):
            break
    assert bytes(stale[6]) == bytes(first[6])  # taken while the arm still moved: no sign of the stroke
    time.sleep(1.05)  # one frame period at 1 fps
    fresh = video.getImageRemote("mine_1")
    assert fresh[4] + fresh[5] * 1e-6 > stale[4] + stale[5] * 1e-6 and bytes(fresh[6]) != bytes(stale[6])
    nao_robot.close()


def test_the_client_sets_the_drawing_posture_draws_and_leaves_the_robot_as_found(nao):
    url, client, robot = nao
    motion, life, video = (client.service(n) for n in ("ALMotion", "ALAutonomousLife", "ALVideoDevice"))
    video.subscribeCamera("cpgdraw", 1, 2, 11, 15)  # a crashed client's subscription, left behind
    nao_robot = NaoqiRobot(url)
    assert life.getState() == "disabled" and not motion.getSmartStiffnessEnabled()
    posture = motion.getAngles(ARM, True)
    for j, a in zip(ARM, posture):
        if j in DRAWING_POSTURE and j != "LShoulderPitch":
            assert abs(a - DRAWING_POSTURE[j]) < 1e-3, j
    assert video.getSubscribers() == ["cpgdraw_0"]  # the stale one removed, its own subscribed
    assert nao_robot.camera_fovy_deg == pytest.approx(robot.camera_fovy_deg, abs=1e-3)  # read from the images
    robot.place_figure(None)
    before = nao_robot.camera_image()
    nao_robot.move_to((0.35, -0.96))
    nao_robot.pen_down()
    nao_robot.stroke(CPGAction((-0.0284, 0.0343)))
    nao_robot.pen_up()
    nao_robot.move_to((1.3, -0.05))
    assert len(robot._ink) >= 2  # the landing dot and the stroke
    after = nao_robot.camera_image()  # the buffered frame was taken mid-motion: rejected, a fresh one waited for
    assert after.shape == (480, 640, 3) and np.abs(after.astype(int) - before).sum() > 0
    nao_robot.close()
    assert motion.getStiffnesses("LArm") == [0.0] * 6  # rest: limp on its knees
    assert life.getState() == "solitary" and video.getSubscribers() == []


def test_a_limp_arm_stops_the_client_with_a_clear_error():
    session, url, robot = serve(SimRobot, naoqi="2.1", stiffness_drop_after=12)
    try:
        nao_robot = NaoqiRobot(url)
        with pytest.raises(RobotFault, match="stiffness dropped"):
            for k in range(20):
                nao_robot.move_to((0.3 + 0.01 * (k % 3), -0.96))
        nao_robot.close()
    finally:
        session.close()
        robot.close()


def test_none_frames_are_retried():
    session, url, robot = serve(SimRobot, naoqi="2.8", flaky=0.5, seed=3)
    try:
        nao_robot = NaoqiRobot(url)
        for _ in range(4):
            assert nao_robot.camera_image().shape == (480, 640, 3)
        nao_robot.close()
    finally:
        session.close()
        robot.close()


def test_bad_urls_and_missing_credentials_are_refused_in_one_line():
    with pytest.raises(CpgdrawError, match="tcp://HOST:9559"):
        NaoqiRobot("http://nao.local")
    with pytest.raises(CpgdrawError, match="NAOQI_USER"):
        NaoqiRobot("tcps://127.0.0.1:9503", user=None, password=None)


# -- over the command line ---------------------------------------------------------------------------------
def test_a_killed_client_leaves_the_server_serving(tmp_path):
    with served_cli(tmp_path, "--naoqi", "2.1") as url:
        client = textwrap.dedent(f"""
            import qi, time
            s = qi.Session(); s.connect("{url}")
            m = s.service("ALMotion"); m.wakeUp()
            s.service("ALVideoDevice").subscribeCamera("cpgdraw", 1, 2, 11, 15)
            print("ready", flush=True)
            m.angleInterpolation("LShoulderRoll", 0.9, 5.0, True)
        """)  # fmt: skip
        victim = subprocess.Popen([sys.executable, "-c", client], stdout=subprocess.PIPE, text=True)
        assert any(line.strip() == "ready" for line in victim.stdout)  # LibQi logs to stdout first
        victim.kill()
        victim.wait(timeout=10)
        nao_robot = NaoqiRobot(url, log=lambda *_: None)  # cleans the dead client's subscription
        nao_robot.move_to((0.35, -0.96))
        assert nao_robot.camera_image().shape == (480, 640, 3)
        nao_robot.close()


def test_a_stiffness_drop_while_learning_keeps_what_was_learned(tmp_path):
    calibration = "assets/calibration.json"  # the nominal NAO's: this test is about the fault, not accuracy
    with served_cli(tmp_path, "--no-truth", "--fast", "--fault-after", "110") as url:
        r = cpgdraw("learn", "--robot", url, "--calibration", calibration, "--max-strokes", "20",
                 "--quiet", "--out", str(tmp_path / "l"))  # fmt: skip
    assert r.returncode == 2 and "stiffness dropped" in r.stderr and "l-stopped" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1  # one line, no traceback
    kept = tmp_path / "l-stopped"
    strokes = json.loads((kept / "strokes.json").read_text())["strokes"]
    doc = json.loads((kept / "learning.json").read_text())
    # every stroke measured is kept; the one the fault cut short was paid for but has no ink to keep
    assert len(strokes) >= 7 and doc["cost"]["strokes"] - len(strokes) in (0, 1) and "stiffness" in doc["stopped"]
    assert doc["fine_tune"]["rounds"] and (kept / "map.json").exists()  # the first round's map
    assert not (tmp_path / "l").exists()  # no finished run is claimed


def test_latency_is_added_to_every_call_and_bad_servers_are_refused_in_one_line():
    session, url, robot = serve(SimRobot, naoqi="fast", latency_ms=40)
    try:
        client = qi.Session()
        client.connect(url)
        motion = client.service("ALMotion")
        t0 = time.perf_counter()
        motion.getStiffnesses("LArm")
        assert time.perf_counter() - t0 >= 0.04
        client.close()
        busy = int(url.rsplit(":", 1)[1])
        with pytest.raises(CpgdrawError, match="cannot listen") as e:
            serve(SimRobot, port=busy)
        assert "\n" not in str(e.value)
    finally:
        session.close()
        robot.close()
    for bad in (("--port", "70000"), ("--port", "-1"), ("--flaky", "1.5"), ("--naoqi", "3.0")):
        r = cpgdraw("serve-naoqi", *bad, timeout=60)
        assert r.returncode == 2 and "error:" in r.stderr and "Traceback" not in r.stderr, bad
