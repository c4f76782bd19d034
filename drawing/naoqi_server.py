"""The simulated NAO arm served as NAOqi services (ALMotion, ALVideoDevice, ALTextToSpeech, ALMemory) over LibQi.

Names, signatures and semantics follow the NAOqi 2.x documentation for the calls cpgdraw (and a NAO
drawing program) needs; the physics runs as the calls dictate (`drawing.SimRobot`). The arm is the
drawing posture's: LShoulderRoll and LElbowRoll move; LShoulderPitch lifts the pen off the board
(below -0.02 rad) or lowers it; LElbowYaw and LWristYaw stay at the posture; LHand opens and closes.
A joint of the rest of the body gets an error that says which joints this NAO has.
"""

from __future__ import annotations

import queue
import threading
import time

import cv2
import numpy as np

from drawing.robot import JointTrajectory, check_joint_angles
from drawing.sim_robot import SimRobot
from envs.episode import MAX_DURATION_S

ROLL = ("LShoulderRoll", "LElbowRoll")
POSTURE = {"LShoulderPitch": 0.0, "LElbowYaw": 0.0, "LWristYaw": -np.pi / 2, "LHand": 1.0}
JOINTS = ("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand")
GROUPS = {"LArm": JOINTS, "Body": JOINTS, "Joints": JOINTS, "JointActuators": JOINTS}
PEN_UP_BELOW_RAD = -0.02
MAX_SPEED_RAD_S = 7.19  # NAO V5 roll joints (URDF velocity limit)
RESOLUTIONS = {0: (160, 120), 1: (320, 240), 2: (640, 480)}  # kQQVGA, kQVGA, kVGA
COLOR_SPACES = {11: "RGB", 13: "BGR"}  # kRGBColorSpace, kBGRColorSpace


def _names(names) -> list[str]:
    names = [names] if isinstance(names, str) else list(names)
    out = []
    for n in names:
        if n in GROUPS:
            out += list(GROUPS[n])
        elif n in JOINTS:
            out.append(n)
        else:
            raise RuntimeError(
                f"joint {n!r} is not simulated: this NAO is a left arm ({', '.join(JOINTS)}; groups LArm, Body)"
            )
    return out


def _per_joint(values, n: int) -> list:
    """NAOqi accepts one value for one joint, or a list with one entry (a value or a list) per joint."""
    if n == 1 and not isinstance(values, list | tuple):
        return [values]
    values = list(values)
    if n == 1 and values and not isinstance(values[0], list | tuple):
        return [values]
    if len(values) != n:
        raise RuntimeError(f"{len(values)} value lists for {n} joints")
    return values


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


class ALMotion:
    """ALMotion on a SimRobot. Motions block until the physics has run them (angleInterpolation always;
    setAngles returns when done too: this simulator has no background motion)."""

    def __init__(self, robot: SimRobot, realtime: bool = False):
        self.robot, self.realtime = robot, realtime
        self.lock = threading.Lock()
        self.stiffness = dict.fromkeys(JOINTS, 0.0)
        self.pitch = 0.0
        self.hand_open = False

    # -- stiffness ----------------------------------------------------------------------------------
    def wakeUp(self) -> None:
        self.setStiffnesses("Body", 1.0)

    def rest(self) -> None:
        with self.lock:
            self.robot.pen_up()
            self.robot.move_to((1.3, -0.05))
        self.setStiffnesses("Body", 0.0)

    def setStiffnesses(self, names, stiffnesses) -> None:
        joints = _names(names)
        values = stiffnesses if isinstance(stiffnesses, list | tuple) else [stiffnesses] * len(joints)
        if len(values) != len(joints):
            raise RuntimeError(f"{len(values)} stiffnesses for {len(joints)} joints")
        for j, v in zip(joints, values):
            self.stiffness[j] = float(np.clip(v, 0.0, 1.0))

    def getStiffnesses(self, names) -> list[float]:
        return [self.stiffness[j] for j in _names(names)]

    # -- angles -------------------------------------------------------------------------------------
    def getAngles(self, names, useSensors) -> list[float]:
        q = dict(zip(ROLL, self.robot.joint_angles()))
        state = {**POSTURE, "LShoulderPitch": self.pitch, "LHand": 1.0 if self.hand_open else 0.0, **q}
        return [float(state[j]) for j in _names(names)]

    def setAngles(self, names, angles, fractionMaxSpeed) -> None:
        joints = _names(names)
        angles = _per_joint(angles, len(joints))
        speed = float(np.clip(fractionMaxSpeed, 0.01, 1.0)) * MAX_SPEED_RAD_S
        current = dict(zip(joints, self.getAngles(joints, True)))
        goal = {j: float(a[-1] if isinstance(a, list | tuple) else a) for j, a in zip(joints, angles)}
        duration = max(0.02, max(abs(goal[j] - current[j]) for j in joints) / speed)
        self.angleInterpolation(joints, [goal[j] for j in joints], [duration] * len(joints), True)

    def angleInterpolation(self, names, angleLists, timeLists, isAbsolute) -> None:
        joints = _names(names)
        angles = [np.atleast_1d(np.asarray(a, float)) for a in _per_joint(angleLists, len(joints))]
        times = [np.atleast_1d(np.asarray(t, float)) for t in _per_joint(timeLists, len(joints))]
        for j, a, t in zip(joints, angles, times):
            if a.shape != t.shape or np.any(np.diff(t) <= 0) or t[0] <= 0:
                raise RuntimeError(f"{j}: angles and times must pair up, times rising from > 0 s")
            if self.stiffness[j] < 0.5:
                raise RuntimeError(f"{j} has stiffness {self.stiffness[j]:g}: call wakeUp or setStiffnesses first")
        current = dict(zip(joints, self.getAngles(joints, True)))
        if not isAbsolute:
            angles = [a + current[j] for j, a in zip(joints, angles)]
        t_end = max(float(t[-1]) for t in times)
        t0 = time.perf_counter()
        with self.lock:
            self._run(dict(zip(joints, zip(times, angles))))
        if self.realtime:
            time.sleep(max(0.0, t_end - (time.perf_counter() - t0)))

    def _run(self, plan: dict) -> None:
        for j in ("LElbowYaw", "LWristYaw"):
            if j in plan and np.any(np.abs(plan[j][1] - POSTURE[j]) > 1e-3):
                raise RuntimeError(f"{j} is held at the drawing posture ({POSTURE[j]:.4f} rad) in this simulation")
        if "LHand" in plan:
            self.hand_open = bool(plan["LHand"][1][-1] > 0.5)
        if "LShoulderPitch" in plan:
            self.pitch = float(plan["LShoulderPitch"][1][-1])
            if self.pitch < PEN_UP_BELOW_RAD:
                self.robot.pen_up()
            else:
                if self.hand_open:
                    raise RuntimeError("the hand is open: the pen is not held (closeHand first)")
                self.robot.pen_down()
        if not any(j in plan for j in ROLL):
            return
        q0 = self.robot.joint_angles()
        keys = sorted({float(t) for j in ROLL if j in plan for t in plan[j][0]})
        q = np.column_stack(
            [np.interp(keys, *plan[j]) if j in plan else np.full(len(keys), q0[k]) for k, j in enumerate(ROLL)]
        )
        for row in q:
            check_joint_angles(row)
        if not self.robot.pen_is_down:
            self.robot.move_to(q[-1])  # the lifted pen inks nothing: kinematic, as in SimRobot
            return
        # a line's stroke is simulated for 1 s, a longer motion (an arc's) for its own length in 20 ms steps
        duration = max(self.robot.sim.config.duration_s, np.ceil(keys[-1] / 0.02 - 1e-9) * 0.02)
        if duration > MAX_DURATION_S + 1e-9:
            raise RuntimeError(f"a motion with the pen down may last up to {MAX_DURATION_S:g} s, got {keys[-1]:g} s")
        self.robot.stroke(JointTrajectory(np.array(keys), q, float(duration), 1, hold=False))

    # -- the hand (the paper's pen routine) ---------------------------------------------------------
    def openHand(self, handName: str) -> None:
        self._hand(handName)
        self.hand_open = True

    def closeHand(self, handName: str) -> None:
        self._hand(handName)
        self.hand_open = False

    def _hand(self, name: str) -> None:
        if name != "LHand":
            raise RuntimeError(f"hand {name!r} is not simulated: this NAO has LHand")


class ALVideoDevice:
    """ALVideoDevice: the bottom camera (index 1) of the simulated NAO."""

    def __init__(self, robot: SimRobot, lock: threading.Lock):
        self.robot, self.lock = robot, lock
        self.subscribers: dict[str, tuple[int, int, int]] = {}

    def subscribeCamera(self, name: str, cameraIndex: int, resolution: int, colorSpace: int, fps: int) -> str:
        if cameraIndex != 1:
            raise RuntimeError(f"camera {cameraIndex} is not simulated: the bottom camera is 1")
        if resolution not in RESOLUTIONS or colorSpace not in COLOR_SPACES:
            raise RuntimeError(
                f"resolution must be one of {sorted(RESOLUTIONS)} and colorSpace one of {sorted(COLOR_SPACES)}"
            )
        handle = f"{name}_{len(self.subscribers)}"
        self.subscribers[handle] = (cameraIndex, resolution, colorSpace)
        return handle

    def unsubscribe(self, handle: str) -> bool:
        return self.subscribers.pop(handle, None) is not None

    def getImageRemote(self, handle: str):
        """[width, height, layers, colorSpace, time_s, time_us, image bytes, cameraId, left, top, right,
        bottom angles (rad)] as NAOqi's ALImage."""
        if handle not in self.subscribers:
            raise RuntimeError(f"{handle!r} is not subscribed (subscribeCamera first)")
        camera, resolution, space = self.subscribers[handle]
        with self.lock:
            image = self.robot.camera_image()
        w, h = RESOLUTIONS[resolution]
        if image.shape[1] != w:
            image = cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)
        if COLOR_SPACES[space] == "BGR":
            image = image[..., ::-1]
        now = time.time()
        fov_h = float(np.radians(self.robot.camera_fovy_deg) * w / h / 2)  # plain floats: LibQi's types
        fov_v = float(np.radians(self.robot.camera_fovy_deg) / 2)
        data = np.ascontiguousarray(image).tobytes()
        return [w, h, 3, space, int(now), int((now % 1) * 1e6), data, camera, -fov_h, -fov_v, fov_h, fov_v]


class Operator:
    """ALTextToSpeech and ALMemory as the person beside the simulated NAO answers them: asked to wipe the
    board (a sentence with "wipe"), the operator wipes it and touches the head's front tactile sensor, which
    ALMemory's "FrontTactilTouched" then reads 1.0 until it has been read once (a real touch lasts ~0.3 s)."""

    def __init__(self, robot: SimRobot, lock: threading.Lock):
        self.robot, self.lock = robot, lock
        self.said: list[str] = []
        self.memory = {"FrontTactilTouched": 0.0, "MiddleTactilTouched": 0.0, "RearTactilTouched": 0.0}

    def say(self, text: str) -> None:
        self.said.append(str(text))
        if "wipe" in str(text).lower():
            with self.lock:
                self.robot.request_wipe()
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


def serve(make_robot, host: str = "127.0.0.1", port: int = 0, realtime: bool = False, truth: bool = True):
    """Build the robot (`make_robot()`, e.g. a SimRobot) on its own thread and register the services on a
    standalone LibQi session listening on host:port; returns (session, url, robot proxy). truth=False serves
    only what a real NAO has (no CpgdrawSimulator service)."""
    import qi

    robot = OnOneThread(make_robot)
    session = qi.Session()
    session.listenStandalone(f"tcp://{host}:{port}")
    motion = ALMotion(robot, realtime)
    video = ALVideoDevice(robot, motion.lock)
    session.registerService("ALMotion", _bound_motion(qi, motion))
    session.registerService("ALVideoDevice", _bound_video(qi, video))
    operator = Operator(robot, motion.lock)
    session.registerService("ALTextToSpeech", _bound(qi, operator, {"say": (qi.Void, (qi.String,))}))
    session.registerService("ALMemory", _bound(qi, operator, {"getData": (qi.Dynamic, (qi.String,))}))
    if truth:
        session.registerService("CpgdrawSimulator", _bound(qi, CpgdrawSimulator(robot), {"ink": (qi.Dynamic, ())}))
    url = next(e for e in session.endpoints() if e.startswith("tcp://"))
    return session, url, robot


def _bound(qi, target, signatures: dict):
    """A plain object whose methods call `target`'s, each with a LibQi signature (qi.bind)."""

    class Service:
        pass

    service = Service()
    for name, (ret, params) in signatures.items():
        method = getattr(target, name)
        setattr(Service, name, qi.bind(ret, params)(lambda self, *a, _m=method: _m(*a)))
    return service


def _bound_motion(qi, motion: ALMotion):
    d, b, v, s, f = qi.Dynamic, qi.Bool, qi.Void, qi.String, qi.Float
    return _bound(
        qi,
        motion,
        {
            "wakeUp": (v, ()),
            "rest": (v, ()),
            "setStiffnesses": (v, (d, d)),
            "getStiffnesses": (qi.List(f), (d,)),
            "getAngles": (qi.List(f), (d, b)),
            "setAngles": (v, (d, d, f)),
            "angleInterpolation": (v, (d, d, d, b)),
            "openHand": (v, (s,)),
            "closeHand": (v, (s,)),
        },
    )


def _bound_video(qi, video: ALVideoDevice):
    i, s = qi.Int32, qi.String
    return _bound(
        qi,
        video,
        {
            "subscribeCamera": (s, (s, i, i, i, i)),
            "unsubscribe": (qi.Bool, (s,)),
            "getImageRemote": ("(iiiiiiriffff)", (s,)),  # the ALImage array, its image as raw bytes
        },
    )
