"""NaoqiRobot: a drawing `Robot` that drives a NAO (or `cpgdraw serve-naoqi`) over LibQi (`qi`, extra [nao]).

What it does on a NAO (each step a NAOqi call; `dry_run` prints them instead), and why:

- connect: `tcp://IP:9559` (NAOqi 2.1-2.8), or `tcps://IP:9503` with a user and password (2.9);
- Autonomous Life off (it moves the arms while drawing; turned off, the robot rests), restored on close;
- `wakeUp`, Smart Stiffness off (it relaxes the hand's grip on the pen), LArm and LHand stiffness 1, hand
  closed; then the whole drawing posture (pitch, elbow yaw, wrist, rolls: `wakeUp` leaves StandInit),
  checked by the encoders;
- the camera: stale `cpgdraw*` subscriptions removed (a crashed client leaves its own), the bottom camera
  subscribed, its field of view read from its images (else the V5 / V6 table);
- every move or stroke is one `angleInterpolation` (a stroke's targets every 20 ms), then the encoders and
  stiffness are read: a joint off by more than its tolerance or a stiffness under 0.5 raises `RobotFault`
  and nothing more is sent (a limp joint accepts commands and does not move, the DCM clips silently);
- every look takes a frame stamped later than the first one fetched after the motion (the buffer may
  hold an older frame; no clock is shared with the robot), and retries a `None`;
- close: pen up, `rest`, the camera unsubscribed, Autonomous Life as it was.

Joint limits and the speed limit are checked here before any call.
"""

from __future__ import annotations

import os
import time

import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.kinematics import DRAWING_POSTURE, ROLL_HIGH, ROLL_LOW
from cpgdraw.robots.protocol import (
    NAOQI_DT_S,
    PEN_MOVE_S,
    REST_RAD,
    SPEED_LIMIT_RAD_S,
    MotorProgram,
    Robot,
    RobotFault,
    StrokeLog,
    check_joint_angles,
)

ROLL = ["LShoulderRoll", "LElbowRoll"]
PEN_JOINT = "LShoulderPitch"
ARM = ["LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"]
PEN_LIFT_RAD = -0.12  # LShoulderPitch that lifts the hand (and pen) ~2 cm off the board
CONTROL_DT_S = 0.02  # a stroke's keyframes every 20 ms (ALMotion's cycle on a V5)
MOVE_SPEED_RAD_S = 1.0  # pen-up transfers
POSTURE_S = 2.0  # the drawing posture from wherever wakeUp left the arm
BOTTOM_CAMERA, VGA, RGB, FPS = 1, 2, 11, 30
SUBSCRIBER = "cpgdraw"
MOVE_TOLERANCE_RAD = 0.035  # 2 deg: far beyond encoder counts and gear play, well under a limp arm's miss
STROKE_TOLERANCE_RAD = 0.06  # a stroke's end: the servo still trails its last target a little
MIN_STIFFNESS = 0.5
CAMERA_FOV_DEG = {"V5": (60.9, 47.6), "V6": (56.3, 43.7)}  # (horizontal, vertical); NAO V5 / V6 bottom camera
NONE_RETRIES, FRAME_TIMEOUT_S = 10, 3.0


class NaoqiRobot(Robot):
    """A NAO over NAOqi. url: e.g. "tcp://nao.local:9559", "tcps://nao.local:9503" (user and password, or
    NAOQI_USER / NAOQI_PASSWORD), or what `cpgdraw serve-naoqi` prints."""

    def __init__(
        self, url: str, sheet_mm=DEFAULT_SHEET_MM, *, dry_run: bool = False, log=print, wipe_confirm: str = "touch",
        wipe_timeout_s: float = 600.0, user: str | None = None, password: str | None = None,
    ):  # fmt: skip
        """wipe_confirm: how the person says the board is wiped (or the pen is in the hand): "touch" (the
        head's front tactile sensor) or "enter" (Enter on this terminal)."""
        if wipe_confirm not in ("touch", "enter"):
            raise CpgdrawError(f"wipe_confirm must be 'touch' or 'enter', got {wipe_confirm!r}")
        self.url, self.sheet_mm, self.dry_run, self.log = url, tuple(float(v) for v in sheet_mm), dry_run, log
        self.wipe_confirm, self.wipe_timeout_s = wipe_confirm, float(wipe_timeout_s)
        self.wipes = self.calls = 0
        self.clipped_strokes = 0  # strokes whose targets passed a joint limit (held there)
        self.camera_fovy_deg = CAMERA_FOV_DEG["V6"][1]
        self.control_dt_s = NAOQI_DT_S  # ALMotion's cycle
        self._q = np.asarray(REST_RAD, float)  # commanded roll angles
        self._pen_down = False
        self._handle = None
        self._life = None  # Autonomous Life's state before we turned it off
        self._closed = False
        self.session = None if dry_run else _connect(url, user, password)
        try:
            self._prepare()
        except BaseException:
            self._release()
            raise

    # -- connection ------------------------------------------------------------------------------------
    def _service(self, name: str):
        try:
            return self.session.service(name)
        except RuntimeError:
            return None  # not on this robot (e.g. ALAutonomousLife on a simulator without it)

    def _call(self, service: str, method: str, *args):
        self.calls += 1
        if self.dry_run:
            self.log(f"{service}.{method}({', '.join(_short(a) for a in args)})")
            return None
        proxy = self._proxies.get(service)
        if proxy is None:
            raise CpgdrawError(f"this robot has no {service} service")
        try:
            return getattr(proxy, method)(*args)
        except RuntimeError as e:  # NAOqi's answer, first line (LibQi appends the server's stack)
            raise CpgdrawError(f"{service}.{method}: {str(e).splitlines()[0]}") from None

    def _prepare(self) -> None:
        names = ("ALMotion", "ALVideoDevice", "ALTextToSpeech", "ALMemory", "ALAutonomousLife")
        self._proxies = {} if self.dry_run else {n: self._service(n) for n in names}
        if not self.dry_run and self._proxies["ALMotion"] is None:
            raise CpgdrawError(f"{self.url} serves no ALMotion: is it a NAO?")
        if self.dry_run or self._proxies["ALAutonomousLife"] is not None:
            self._life = self._call("ALAutonomousLife", "getState")
            if self._life != "disabled":
                self._call("ALAutonomousLife", "setState", "disabled")
        self._call("ALMotion", "wakeUp")
        self._call("ALMotion", "setSmartStiffnessEnabled", False)
        self._call("ALMotion", "setStiffnesses", "LArm", 1.0)
        self._call("ALMotion", "setStiffnesses", "LHand", 1.0)
        self._call("ALMotion", "closeHand", "LHand")
        posture = [PEN_LIFT_RAD, REST_RAD[0], DRAWING_POSTURE["LElbowYaw"], REST_RAD[1], DRAWING_POSTURE["LWristYaw"]]
        self._call("ALMotion", "angleInterpolation", ARM, posture, [POSTURE_S] * len(ARM), True)
        self._check(dict(zip(ARM, posture)), MOVE_TOLERANCE_RAD, "the drawing posture")
        if self.dry_run:
            return
        self._subscribe()
        self.camera_fovy_deg = self._field_of_view()

    def _subscribe(self) -> None:
        for stale in self._call("ALVideoDevice", "getSubscribers") or []:
            if str(stale).startswith(SUBSCRIBER):
                self._call("ALVideoDevice", "unsubscribe", stale)
        self._handle = self._call("ALVideoDevice", "subscribeCamera", SUBSCRIBER, BOTTOM_CAMERA, VGA, RGB, FPS)

    def _field_of_view(self) -> float:
        """The vertical field of view (deg) the camera's own images give; else the table of the robot's version."""
        image = self._image()
        top, bottom = float(image[9]), float(image[11])
        if bottom > top:
            return float(np.degrees(bottom - top))
        version = "V6"
        if self._proxies.get("ALMemory") is not None:
            try:
                version = str(self._call("ALMemory", "getData", "RobotConfig/Body/BaseVersion"))
            except CpgdrawError:
                pass
        return CAMERA_FOV_DEG.get(version, CAMERA_FOV_DEG["V6"])[1]

    # -- Robot ----------------------------------------------------------------------------------------
    def move_to(self, q_roll) -> None:
        if self._pen_down:
            raise CpgdrawError("lift the pen (pen_up) before moving the arm to another posture")
        q = check_joint_angles(q_roll)
        t = max(0.2, float(np.max(np.abs(q - self._q))) / MOVE_SPEED_RAD_S)
        self._call("ALMotion", "angleInterpolation", ROLL, [float(q[0]), float(q[1])], [t, t], True)
        self._q = q
        self._check(dict(zip(ROLL, q)), MOVE_TOLERANCE_RAD, "a move")

    def pen_down(self) -> None:
        if not self._pen_down:
            self._call("ALMotion", "angleInterpolation", PEN_JOINT, 0.0, PEN_MOVE_S, True)
            self._pen_down = True
            self._check({PEN_JOINT: 0.0}, MOVE_TOLERANCE_RAD, "lowering the pen")

    def pen_up(self) -> None:
        if self._pen_down:
            self._call("ALMotion", "angleInterpolation", PEN_JOINT, PEN_LIFT_RAD, PEN_MOVE_S, True)
            self._pen_down = False
            self._check({PEN_JOINT: PEN_LIFT_RAD}, MOVE_TOLERANCE_RAD, "lifting the pen")

    def stroke(self, program: MotorProgram) -> StrokeLog:
        if not self._pen_down:
            raise CpgdrawError("put the pen down (pen_down) before a stroke")
        n = int(round(program.duration_s / CONTROL_DT_S))
        times = np.arange(1, n + 1) * CONTROL_DT_S
        wanted = program.targets(self._q, times)
        if not np.all(np.isfinite(wanted)):
            raise CpgdrawError("the stroke's targets are not finite")
        # a target past a joint limit is held at the limit, as the NAO's DCM does; counted, so that a
        # learner or a drawing can tell
        targets = np.clip(wanted, ROLL_LOW, ROLL_HIGH)
        self.clipped_strokes += int(not np.array_equal(targets, wanted))
        speed = np.max(np.abs(np.diff(np.vstack([self._q[None], targets]), axis=0))) / CONTROL_DT_S
        if speed > SPEED_LIMIT_RAD_S:
            raise CpgdrawError(f"the stroke asks for {speed:.2f} rad/s; the limit is {SPEED_LIMIT_RAD_S:g} rad/s")
        t = times.tolist()
        angles = [targets[:, 0].tolist(), targets[:, 1].tolist()]
        self._call("ALMotion", "angleInterpolation", ROLL, angles, [t, t], True)
        self._q = targets[-1]
        self._check(dict(zip(ROLL, self._q)), STROKE_TOLERANCE_RAD, "a stroke")
        return StrokeLog(program.commands, program.duration_s)

    def joint_angles(self) -> np.ndarray:
        if self.dry_run:
            return self._q.copy()
        return np.array(self._call("ALMotion", "getAngles", ROLL, True))

    def camera_image(self) -> np.ndarray:
        if self.dry_run:
            raise CpgdrawError("a dry run has no camera: give the figure as a picture")
        image = self._fresh_image()
        w, h, layers, space = (int(v) for v in image[:4])
        pixels = np.frombuffer(bytes(image[6]), np.uint8).reshape(h, w, layers)
        return np.ascontiguousarray(pixels[..., ::-1] if space == 13 else pixels)

    def request_wipe(self) -> None:
        """Ask aloud for the board to be wiped; wait for a touch on the head (or Enter), at most wipe_timeout_s."""
        self.pen_up()
        self.move_to(REST_RAD)  # out of the person's way
        self._ask("Please wipe the board")
        self.wipes += 1

    def take_pen(self) -> None:
        """The paper's pen routine, with time for the person: open the hand, ask for the pen, wait for a touch
        on the head (or Enter), close the hand, LHand stiffness 1."""
        self.pen_up()
        self._call("ALMotion", "openHand", "LHand")
        self._ask("Please put the pen in my left hand")
        self._call("ALMotion", "closeHand", "LHand")
        self._call("ALMotion", "setStiffnesses", "LHand", 1.0)

    def close(self) -> None:
        """Pen up, then rest (the arm goes limp on the robot's knees); the camera and Autonomous Life as found."""
        if self._closed:
            return
        self._closed = True
        try:
            self.pen_up()
            self._call("ALMotion", "rest")
        except CpgdrawError as e:
            self.log(f"closing: {e}")
        finally:
            self._release()

    # -- checks and the camera ------------------------------------------------------------------------
    def _check(self, command: dict, tolerance: float, what: str) -> None:
        """The encoders where the joints were sent, and stiffness kept; else RobotFault."""
        if self.dry_run:
            return
        joints = list(command)
        stiffness = self._call("ALMotion", "getStiffnesses", joints)
        limp = [f"{j} {s:.2f}" for j, s in zip(joints, stiffness) if s < MIN_STIFFNESS]
        if limp:
            raise RobotFault(f"after {what}, the stiffness dropped ({', '.join(limp)}): a fall, the chest button or "
                             "overheating? Nothing more is sent; check the robot, then run again")  # fmt: skip
        sensed = self._call("ALMotion", "getAngles", joints, True)
        off = [(j, float(s) - float(c)) for (j, c), s in zip(command.items(), sensed) if abs(float(s) - c) > tolerance]
        if off:
            worst = ", ".join(f"{j} {d:+.3f} rad" for j, d in off)
            raise RobotFault(f"after {what}, the arm is not where it was sent ({worst}; tolerance {tolerance:g} rad): "
                             "blocked, or not following. Nothing more is sent")  # fmt: skip

    def _image(self):
        for _ in range(NONE_RETRIES):
            image = self._call("ALVideoDevice", "getImageRemote", self._handle)
            if image is not None:
                return image
            time.sleep(1.0 / FPS)
        raise RobotFault(f"the camera gave no image {NONE_RETRIES} times in a row")

    def _fresh_image(self):
        """A frame taken after the last motion ended: the buffer's frame may be older (up to 1/fps), so wait
        for one stamped later than the first fetched. No clock is shared with the robot."""
        first = self._image()
        stamp = _stamp(first)
        deadline = time.monotonic() + FRAME_TIMEOUT_S
        while time.monotonic() < deadline:
            time.sleep(0.25 / FPS)
            image = self._image()
            if _stamp(image) > stamp:
                return image
        raise RobotFault(f"the camera gave no new frame in {FRAME_TIMEOUT_S:g} s")

    def _ask(self, request: str) -> None:
        how = "touch my head" if self.wipe_confirm == "touch" else "press Enter"
        self._call("ALTextToSpeech", "say", f"{request}, then {how}.")
        if self.dry_run:
            return
        if self.wipe_confirm == "enter":
            input(f"{request.lower()}, then press Enter: ")
            return
        deadline = time.monotonic() + self.wipe_timeout_s
        while float(self._call("ALMemory", "getData", "FrontTactilTouched")) < 0.5:
            if time.monotonic() > deadline:
                raise CpgdrawError(f"nobody touched the head within {self.wipe_timeout_s:g} s after: {request}")
            time.sleep(0.05)

    def _release(self) -> None:
        if self.dry_run or self.session is None:
            return
        try:
            if self._handle is not None:
                self._call("ALVideoDevice", "unsubscribe", self._handle)
            if self._life not in (None, "disabled"):
                self._call("ALAutonomousLife", "setState", self._life)
        except CpgdrawError as e:
            self.log(f"closing: {e}")
        finally:
            self.session.close()
            self.session = None


def _connect(url: str, user: str | None, password: str | None):
    try:
        import qi
    except ImportError:
        raise CpgdrawError("NaoqiRobot needs LibQi: pip install -e '.[nao]'") from None
    if not url.startswith(("tcp://", "tcps://")):
        raise CpgdrawError(f"a NAOqi URL is tcp://HOST:9559 or tcps://HOST:9503, got {url!r}")
    session = qi.Session()
    if url.startswith("tcps://"):  # NAOqi 2.9: a user and a password
        user, password = user or os.environ.get("NAOQI_USER"), password or os.environ.get("NAOQI_PASSWORD")
        if not (user and password):
            raise CpgdrawError("a tcps:// robot (NAOqi 2.9) needs a user and a password: set NAOQI_USER and "
                               "NAOQI_PASSWORD")  # fmt: skip
        session.setClientAuthenticatorFactory(_AuthenticatorFactory(user, password))
    try:
        session.connect(url)
    except RuntimeError as e:
        raise CpgdrawError(f"cannot connect to NAOqi at {url}: {str(e).splitlines()[0]}") from None
    return session


class _Authenticator:
    def __init__(self, user: str, password: str):
        self.user, self.password = user, password

    def initialAuthData(self) -> dict:
        return {"user": self.user, "token": self.password}


class _AuthenticatorFactory:
    """What LibQi asks for on a tcps:// connection: an object whose authenticators give user and token."""

    def __init__(self, user: str, password: str):
        self.user, self.password = user, password

    def newAuthenticator(self) -> _Authenticator:
        return _Authenticator(self.user, self.password)


def _stamp(image) -> float:
    return float(image[4]) + float(image[5]) * 1e-6


def _short(value) -> str:
    if isinstance(value, list) and value and isinstance(value[0], list) and len(value[0]) > 4:
        return "[" + ", ".join(f"[{len(v)} values]" for v in value) + "]"
    return repr(value)
