"""NaoqiRobot: a drawing `Robot` that drives a NAO (or `cpgdraw serve-naoqi`) over LibQi (`qi`, extra [nao]).

ALMotion moves the arm, lifts the pen (LShoulderPitch) and runs each stroke as ONE angleInterpolation call
with the motor program's joint targets sampled at 20 ms (one command per line, as the paper says);
ALVideoDevice gives the bottom camera (index 1) at 640 x 480 (resolution 2) in RGB (colour space 11).
Joint limits and a speed limit are checked here before any call. With dry_run the calls are printed, not
sent (and the arm is assumed to do what it is told).
"""

from __future__ import annotations

import numpy as np

from assets.errors import CpgdrawError
from drawing.robot import (
    NAO_CAMERA_FOVY_DEG,
    REST_RAD,
    SPEED_LIMIT_RAD_S,
    MotorProgram,
    StrokeLog,
    check_joint_angles,
)
from envs.kinematics import ROLL_HIGH, ROLL_LOW

ROLL = ["LShoulderRoll", "LElbowRoll"]
PEN_JOINT = "LShoulderPitch"
PEN_LIFT_RAD = -0.12  # LShoulderPitch that lifts the hand (and pen) ~2 cm off the board
CONTROL_DT_S = 0.02  # NAOqi's motion cycle (DCM 10 ms; angleInterpolation keyframes every 20 ms)
MOVE_SPEED_RAD_S = 1.0  # pen-up transfers
BOTTOM_CAMERA, VGA, RGB = 1, 2, 11


class NaoqiRobot:
    """A NAO over NAOqi. url: e.g. "tcp://nao.local:9559" or what `cpgdraw serve-naoqi` prints."""

    def __init__(
        self, url: str, sheet_mm=(60.0, 60.0), *, dry_run: bool = False, log=print, wipe_confirm: str = "touch",
        wipe_timeout_s: float = 600.0,
    ):  # fmt: skip
        """wipe_confirm: how the person says the board is wiped: "touch" (the head's front tactile sensor) or
        "enter" (Enter on this terminal)."""
        if wipe_confirm not in ("touch", "enter"):
            raise CpgdrawError(f"wipe_confirm must be 'touch' or 'enter', got {wipe_confirm!r}")
        self.url, self.sheet_mm, self.dry_run, self.log = url, tuple(float(v) for v in sheet_mm), dry_run, log
        self.wipe_confirm, self.wipe_timeout_s = wipe_confirm, float(wipe_timeout_s)
        self.wipes = 0
        self.camera_fovy_deg = NAO_CAMERA_FOVY_DEG
        self.calls = 0
        self.clipped_strokes = 0  # strokes whose targets passed a joint limit (held there)
        self._q = np.array([0.35, -0.96])  # commanded roll angles (read back from the robot when connected)
        self._pen_down = False
        if dry_run:
            self.motion = self.video = None
            self._handle = "dry-run"
        else:
            try:
                import qi
            except ImportError:
                raise CpgdrawError("NaoqiRobot needs LibQi: pip install -e '.[nao]'") from None
            self.session = qi.Session()
            try:
                self.session.connect(url)
            except RuntimeError as e:
                raise CpgdrawError(f"cannot connect to NAOqi at {url}: {e}") from None
            self.motion = self.session.service("ALMotion")
            self.video = self.session.service("ALVideoDevice")
            self.tts = self.session.service("ALTextToSpeech")
            self.memory = self.session.service("ALMemory")
        self._call("motion", "wakeUp")
        self._call("motion", "setStiffnesses", "LArm", 1.0)
        if not dry_run:
            self._handle = self._call("video", "subscribeCamera", "cpgdraw", BOTTOM_CAMERA, VGA, RGB, 5)
            self._q = np.array(self._call("motion", "getAngles", ROLL, True))

    def _call(self, service: str, method: str, *args):
        self.calls += 1
        if self.dry_run:
            shown = ", ".join(_short(a) for a in args)
            names = {"motion": "ALMotion", "video": "ALVideoDevice", "tts": "ALTextToSpeech", "memory": "ALMemory"}
            self.log(f"{names[service]}.{method}({shown})")
            return None
        return getattr(getattr(self, service), method)(*args)

    # -- Robot ----------------------------------------------------------------------------------------
    def move_to(self, q_roll) -> None:
        if self._pen_down:
            raise CpgdrawError("lift the pen (pen_up) before moving the arm to another posture")
        q = check_joint_angles(q_roll)
        t = max(0.2, float(np.max(np.abs(q - self._q))) / MOVE_SPEED_RAD_S)
        self._call("motion", "angleInterpolation", ROLL, [float(q[0]), float(q[1])], [t, t], True)
        self._q = q

    def pen_down(self) -> None:
        if not self._pen_down:
            self._call("motion", "angleInterpolation", PEN_JOINT, 0.0, 0.5, True)
            self._pen_down = True

    def pen_up(self) -> None:
        if self._pen_down:
            self._call("motion", "angleInterpolation", PEN_JOINT, PEN_LIFT_RAD, 0.5, True)
            self._pen_down = False

    def stroke(self, program: MotorProgram) -> StrokeLog:
        if not self._pen_down:
            raise CpgdrawError("put the pen down (pen_down) before a stroke")
        n = int(round(program.duration_s / CONTROL_DT_S))
        times = np.arange(1, n + 1) * CONTROL_DT_S
        wanted = program.targets(self._q, times)
        if not np.all(np.isfinite(wanted)):
            raise CpgdrawError("the stroke's targets are not finite")
        # a target past a joint limit is held at the limit, as the simulated servo (and the NAO's DCM) does;
        # the robot keeps count, so that a learner or a drawing can tell
        targets = np.clip(wanted, ROLL_LOW, ROLL_HIGH)
        self.clipped_strokes += int(not np.array_equal(targets, wanted))
        speed = np.max(np.abs(np.diff(np.vstack([self._q[None], targets]), axis=0))) / CONTROL_DT_S
        if speed > SPEED_LIMIT_RAD_S:
            raise CpgdrawError(f"the stroke asks for {speed:.2f} rad/s; the limit is {SPEED_LIMIT_RAD_S:g} rad/s")
        t = times.tolist()
        self._call("motion", "angleInterpolation", ROLL, [targets[:, 0].tolist(), targets[:, 1].tolist()], [t, t], True)
        self._q = targets[-1]
        return StrokeLog(program.commands, program.duration_s)

    def joint_angles(self) -> np.ndarray:
        if self.dry_run:
            return self._q.copy()
        return np.array(self._call("motion", "getAngles", ROLL, True))

    def camera_image(self) -> np.ndarray:
        if self.dry_run:
            raise CpgdrawError("a dry run has no camera: give the figure as a picture")
        image = self._call("video", "getImageRemote", self._handle)
        w, h, layers, space = (int(v) for v in image[:4])
        pixels = np.frombuffer(bytes(image[6]), np.uint8).reshape(h, w, layers)
        return np.ascontiguousarray(pixels[..., ::-1] if space == 13 else pixels)

    def request_wipe(self) -> None:
        """Ask aloud for the board to be wiped; wait for a touch on the head (or Enter), at most wipe_timeout_s."""
        import time

        self.pen_up()
        self.move_to(REST_RAD)  # out of the person's way
        how = "touch my head" if self.wipe_confirm == "touch" else "press Enter"
        self._call("tts", "say", f"Please wipe the board, then {how}.")
        self.wipes += 1
        if self.dry_run:
            return
        if self.wipe_confirm == "enter":
            input("wipe the board, then press Enter: ")
            return
        deadline = time.monotonic() + self.wipe_timeout_s
        while float(self._call("memory", "getData", "FrontTactilTouched")) < 0.5:
            if time.monotonic() > deadline:
                raise CpgdrawError(f"nobody touched the head within {self.wipe_timeout_s:g} s after asking for a wipe")
            time.sleep(0.05)

    # -- the paper's pen routine ----------------------------------------------------------------------
    def take_pen(self) -> None:
        """Open the hand, (a person puts the pen in), close it."""
        self._call("motion", "openHand", "LHand")
        self._call("motion", "closeHand", "LHand")

    def close(self) -> None:
        if not self.dry_run:
            self._call("video", "unsubscribe", self._handle)
            self.session.close()


def _short(value) -> str:
    if isinstance(value, list) and value and isinstance(value[0], list) and len(value[0]) > 4:
        return "[" + ", ".join(f"[{len(v)} values]" for v in value) + "]"
    return repr(value)
