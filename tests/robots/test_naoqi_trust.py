"""The simulated NAOqi trusts no caller: costly motions refused before they are sampled, limits clipped as
NAOqi clips them, reads answered while another client's motion runs, stops honoured, arguments checked."""

import threading
import time

import numpy as np
import pytest

qi = pytest.importorskip("qi")

from cpgdraw.robots import SimRobot  # noqa: E402
from cpgdraw.robots.naoqi_arguments import MAX_KEYFRAMES, MAX_MOTION_S  # noqa: E402
from cpgdraw.robots.naoqi_camera import MAX_NAMES  # noqa: E402
from cpgdraw.robots.naoqi_server import serve  # noqa: E402
from cpgdraw.robots.naoqi_timing import clip_to_limits  # noqa: E402


@pytest.fixture
def nao(request):
    """A faithful NAOqi 2.8 server (on the jumping clock; in real time when parametrized so) and two raw LibQi
    clients."""
    realtime = getattr(request, "param", False)
    session, url, robot = serve(SimRobot, naoqi="2.8", realtime=realtime)
    clients = [qi.Session() for _ in range(2)]
    for c in clients:
        c.connect(url)
    yield realtime, *clients
    for c in clients:
        c.close()
    session.close()
    robot.close()


def awake(client):
    motion = client.service("ALMotion")
    client.service("ALAutonomousLife").setState("disabled")
    motion.wakeUp()
    return motion


def test_a_motion_too_long_is_refused_before_it_is_sampled(nao):
    _, client, _ = nao
    motion = awake(client)
    start = time.perf_counter()
    with pytest.raises(RuntimeError, match=r"ALMotionProxy::angleInterpolation: .*at most 600 s"):
        motion.angleInterpolation("LShoulderRoll", 0.3, 1e6, True)
    many = [float(t) for t in np.linspace(0.01, 200.0, MAX_KEYFRAMES + 1)]
    with pytest.raises(RuntimeError, match=f"at most {MAX_KEYFRAMES} keyframes"):
        motion.angleInterpolation("LShoulderRoll", [0.3] * len(many), many, True)
    assert time.perf_counter() - start < 1.0 and MAX_MOTION_S == 600.0
    with pytest.raises(RuntimeError, match="ALMotionProxy::setAngles"):
        motion.setAngles("LShoulderRoll", 1.2, 1e-9)  # 1e8 s at that speed


def test_a_target_past_a_limit_is_always_clipped_silently(nao):
    _, client, _ = nao
    motion = awake(client)
    lowest = clip_to_limits("LElbowRoll", np.array([-9.0]))[0]
    for i in range(12):  # from starts across the range: the smooth curve's rounding once put a sample past it
        motion.angleInterpolation("LElbowRoll", -0.1 - 1.4 * i / 12, 0.2, True)
        if i % 2:
            motion.angleInterpolation("LElbowRoll", -1.6, 0.3, True)
        else:
            motion.setAngles("LElbowRoll", 0.0, 0.5)
            time.sleep(0.3)
    motion.angleInterpolation("LElbowRoll", -1.6, 0.3, True)
    assert motion.getAngles("LElbowRoll", False)[0] == pytest.approx(lowest)


@pytest.mark.parametrize(("call", "says"), [
    (lambda m: m.angleInterpolation("LShoulderRoll", "abc", 1.0, True), "must be numbers"),
    (lambda m: m.angleInterpolation([], [], [], True), "non-empty list"),
    (lambda m: m.getAngles([["LArm"]], True), "non-empty list"),
    (lambda m: m.setStiffnesses("LArm", {"a": 1}), "must be numbers"),
    (lambda m: m.angleInterpolation("LShoulderRoll", [0.1], ["x"], True), "must be numbers"),
    (lambda m: m.getAngles("RArm", True), "not simulated"),
])  # fmt: skip
def test_bad_arguments_are_refused_in_naoqis_words(call, says):
    session, url, robot = serve(SimRobot, naoqi="2.8")
    client = qi.Session()
    client.connect(url)
    try:
        with pytest.raises(RuntimeError, match=f"ALMotionProxy::\\w+: .*{says}"):
            call(client.service("ALMotion"))
    finally:
        client.close()
        session.close()
        robot.close()


@pytest.mark.parametrize("nao", [True], ids=["realtime"], indirect=True)  # on the jumping clock a motion takes no time
def test_reads_are_answered_and_kill_all_is_honoured_while_another_clients_motion_runs(nao):
    _, first, second = nao
    mover, reader = awake(first), second.service("ALMotion")
    done = {}
    thread = threading.Thread(target=lambda: done.update(
        t=(mover.angleInterpolation("LShoulderRoll", 0.9, 2.0, True), time.perf_counter())[1]))  # fmt: skip
    thread.start()
    time.sleep(0.4)
    start = time.perf_counter()
    partway = reader.getAngles("LShoulderRoll", True)[0]
    assert time.perf_counter() - start < 0.2  # not held for the motion's 2 s
    assert reader.getStiffnesses("LArm")[0] == pytest.approx(1.0)
    reader.killAll()
    killed_at = time.perf_counter()
    thread.join(timeout=5)
    assert done["t"] - killed_at < 0.5  # the blocked call returned: the motion stopped where it was
    assert abs(reader.getAngles("LShoulderRoll", True)[0] - partway) < 0.3


def test_subscriber_names_are_bounded(nao):
    _, client, _ = nao
    video = client.service("ALVideoDevice")
    for i in range(MAX_NAMES):
        video.subscribeCamera(f"client{i}", 1, 0, 11, 5)
    with pytest.raises(RuntimeError, match=f"{MAX_NAMES}"):
        video.subscribeCamera("one-too-many", 1, 0, 11, 5)
    with pytest.raises(RuntimeError, match="128 characters"):
        video.subscribeCamera("x" * 129, 1, 0, 11, 5)
    video.unsubscribe("client0_0")
    assert video.subscribeCamera("now-there-is-room", 1, 0, 11, 5) == "now-there-is-room_0"
