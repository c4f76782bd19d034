"""The simulated NAO served as NAOqi services over LibQi: what `cpgdraw serve-naoqi` runs.

ALMotion and ALAutonomousLife (`robots.naoqi_motion`), ALVideoDevice (`robots.naoqi_camera`),
ALTextToSpeech and ALMemory (the `Operator`: the person beside the robot), and, unless truth=False, the
`CpgdrawSimulator` service that no NAO has (the ink the pen laid, for tests and benchmarks). `naoqi`
picks the version whose timings and sensors the robot has ("2.1": a V5, "2.8": a V6), or "fast": the
robot the unit tests drive (keyframes reached linearly at once, already in the drawing posture, the pen
gripped, every camera call a fresh frame).
"""

from __future__ import annotations

import queue
import re
import threading
import time

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.robots.naoqi_camera import ALVideoDevice
from cpgdraw.robots.naoqi_motion import ALAutonomousLife, ALMotion
from cpgdraw.robots.naoqi_timing import FAST, TIMINGS, Clock
from cpgdraw.robots.sim_robot import SimRobot

VERSIONS = ("2.1", "2.8", "fast")
BASE_VERSION = {"2.1": "V5", "2.8": "V6", "fast": "V5"}  # ALMemory RobotConfig/Body/BaseVersion


class OnOneThread:
    """A proxy that runs every call on one worker thread: LibQi calls arrive on any of its threads, but an
    EGL context (the robot's renderers) works only on the thread that made it. `factory` builds the target
    there."""

    def __init__(self, factory):
        self._jobs: queue.Queue = queue.Queue()
        self._ready = threading.Event()
        threading.Thread(target=self._loop, args=(factory,), daemon=True, name="cpgdraw-sim").start()
        self._ready.wait()
        if self._error is not None:
            raise self._error

    def _loop(self, factory) -> None:
        self._error = None
        try:
            self._target = factory()
        except BaseException as e:  # handed to the constructor's caller
            self._error = e
        self._ready.set()
        while True:
            fn, box, done = self._jobs.get()
            try:
                box.append((True, fn()))
            except BaseException as e:  # raised again on the caller's thread
                box.append((False, e))
            done.set()

    def call(self, fn):
        box, done = [], threading.Event()
        self._jobs.put((fn, box, done))
        done.wait()
        ok, value = box[0]
        if not ok:
            raise value
        return value

    def __getattr__(self, name: str):
        attr = self.call(lambda: getattr(self._target, name))
        if callable(attr):
            return lambda *args, **kwargs: self.call(lambda: attr(*args, **kwargs))
        return attr


class Operator:
    """ALTextToSpeech and ALMemory as the person beside the simulated NAO answers them. Asked to wipe the
    board (a sentence with "wipe") the person wipes it; asked for the pen ("pen") the person puts it in the
    open hand; either way the person then touches the head's front tactile sensor, which ALMemory's
    "FrontTactilTouched" reads 1.0 until it has been read once (a real touch lasts ~0.3 s)."""

    def __init__(self, robot: SimRobot, lock, base_version: str = "V5"):
        self.robot, self.lock = robot, lock
        self.said: list[str] = []
        self.memory = {"FrontTactilTouched": 0.0, "MiddleTactilTouched": 0.0, "RearTactilTouched": 0.0,
                       "RobotConfig/Body/BaseVersion": base_version}  # fmt: skip

    def say(self, text: str) -> None:
        text = str(text)
        self.said.append(text)
        if "wipe" in text.lower():
            with self.lock:
                self.robot.request_wipe()
        if "wipe" in text.lower() or "pen" in text.lower():
            self.memory["FrontTactilTouched"] = 1.0

    def getData(self, key: str):
        if key not in self.memory:
            raise RuntimeError(f"ALMemory has no key {key!r} in this simulation (known: {', '.join(self.memory)})")
        value = self.memory[key]
        if key.endswith("TactilTouched"):
            self.memory[key] = 0.0  # the touch is over
        return value


class CpgdrawSimulator:
    """Not NAOqi: what only a simulator knows, for tests and benchmarks (the ink the pen laid, sheet mm)."""

    def __init__(self, robot: SimRobot):
        self.robot = robot

    def ink(self) -> list[list[float]]:
        return [p for tip, inked in self.robot._ink for p in tip[inked].tolist()]


def serve(
    make_robot, host: str = "127.0.0.1", port: int = 0, realtime: bool = False, truth: bool = True, *,
    naoqi: str = "2.8", latency_ms: float = 0.0, flaky: float = 0.0, seed: int = 0,
    stiffness_drop_after: int | None = None,
):  # fmt: skip
    """Build the robot (`make_robot()`, e.g. a SimRobot) on its own thread and register the services on a
    standalone LibQi session listening on host:port; returns (session, url, robot proxy). truth=False serves
    only what a real NAO has (no CpgdrawSimulator service). naoqi: "2.1", "2.8" or "fast" (see the module);
    latency_ms: added to every call; flaky: the share of camera calls that return None (seeded);
    stiffness_drop_after: every arm joint goes limp after this many motion calls (a fault, for tests)."""
    import qi

    if naoqi not in VERSIONS:
        raise CpgdrawError(f"naoqi must be one of {', '.join(VERSIONS)}, got {naoqi!r}")
    if not 0 <= port <= 65535:
        raise CpgdrawError(f"port must be in [0, 65535] (0: a free one), got {port}")
    if not (0.0 <= latency_ms <= 10_000.0 and 0.0 <= flaky < 1.0):
        raise CpgdrawError("latency_ms must be in [0, 10000] and flaky in [0, 1)")
    robot = OnOneThread(make_robot)
    session = qi.Session()
    try:
        session.listenStandalone(f"tcp://{host}:{port}")
    except RuntimeError as e:
        robot.close()
        reason = re.sub(r"\s*\[[^\]]*\]", "", " ".join(str(e).split()))  # without boost's source locations
        raise CpgdrawError(f"cannot listen on tcp://{host}:{port}: {reason}") from None
    fast = naoqi == "fast"
    clock = Clock(realtime)
    motion = ALMotion(robot, FAST if fast else TIMINGS[naoqi], clock, seed, stiffness_drop_after)
    video = ALVideoDevice(robot, motion, buffered=not fast, flaky=flaky, seed=seed)
    operator = Operator(robot, motion.lock, BASE_VERSION[naoqi])
    delay = latency_ms / 1000.0
    services = {
        "ALMotion": (motion, MOTION_SIGNATURES),
        "ALAutonomousLife": (ALAutonomousLife(motion), LIFE_SIGNATURES),
        "ALVideoDevice": (video, VIDEO_SIGNATURES),
        "ALTextToSpeech": (operator, {"say": ("v", ("s",))}),
        "ALMemory": (operator, {"getData": ("m", ("s",))}),
    }
    if truth:
        services["CpgdrawSimulator"] = (CpgdrawSimulator(robot), {"ink": ("m", ())})
    for name, (target, signatures) in services.items():
        session.registerService(name, _bound(qi, name, target, signatures, delay))
    url = next(e for e in session.endpoints() if e.startswith("tcp://"))
    return session, url, robot


# LibQi signatures: v void, b bool, f float, i int32, s string, m dynamic, [x] list of x, (..) a tuple
MOTION_SIGNATURES = {
    "wakeUp": ("v", ()),
    "rest": ("v", ()),
    "setStiffnesses": ("v", ("m", "m")),
    "getStiffnesses": ("[f]", ("m",)),
    "setSmartStiffnessEnabled": ("v", ("b",)),
    "getSmartStiffnessEnabled": ("b", ()),
    "getAngles": ("[f]", ("m", "b")),
    "setAngles": ("v", ("m", "m", "m")),
    "angleInterpolation": ("v", ("m", "m", "m", "b")),
    "openHand": ("v", ("s",)),
    "closeHand": ("v", ("s",)),
    "killAll": ("v", ()),
    "killTasksUsingResources": ("v", ("m",)),
    "stopMove": ("v", ()),
}
LIFE_SIGNATURES = {"getState": ("s", ()), "setState": ("v", ("s",))}
VIDEO_SIGNATURES = {
    "subscribeCamera": ("s", ("s", "i", "i", "i", "i")),
    "unsubscribe": ("b", ("s",)),
    "getSubscribers": ("[s]", ()),
    "getImageRemote": ("+(iiiiiiriffff)", ("s",)),  # the ALImage array (its image as raw bytes), or None
}


def _bound(qi, service: str, target, signatures: dict, delay_s: float = 0.0):
    """A plain object whose methods call `target`'s, each with a LibQi signature (qi.bind), after delay_s
    (a network's and NAOqi's latency). A refusal is raised as NAOqi words it: "ALMotionProxy::setAngles: ..."
    (one line; never a Python type or a file of ours). Calls run concurrently (LibQi's default runs one at
    a time per object, so one client's blocking motion held every other's reads): the targets lock their state."""

    @qi.multiThreaded()
    class Service:
        pass

    for name, (ret, params) in signatures.items():
        method = getattr(target, name)

        def call(self, *args, _m=method, _where=f"{service}Proxy::{name}"):
            if delay_s:
                time.sleep(delay_s)
            try:
                return _m(*args)
            except Exception as e:  # noqa: BLE001  (every refusal reaches the client in NAOqi's form)
                reason = re.sub(rf"^{service}:\s*", "", " ".join(str(e).split()))
                raise RuntimeError(f"{_where}: {reason}") from None

        setattr(Service, name, qi.bind(ret, params)(call))
    return Service()
