"""What a drawing robot can do and sense (the `Robot` protocol), and the motor programs it executes.

A `Robot` is the NAO's left arm with a pen and its bottom camera, seen from the learner's side: it can move
the lifted pen to joint angles, put the pen down and lift it, execute one stroke given as a motor program,
read its roll joints' encoders and grab a camera image. Nothing in it returns simulator truth that a real
robot would not have; a simulated robot offers that truth separately (`SimRobot.last_stroke`).

Motor programs are robot-independent: each robot samples them at its own control rate
(`targets(q_start, times)`), the simulator at its 2 ms physics step, NAOqi at 20 ms.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from cpgdraw import cpg
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.kinematics import ROLL_HIGH, ROLL_JOINTS, ROLL_LOW

# LShoulderRoll, LElbowRoll: the arm swung out of the bottom camera's view of the sheet, for looking
REST_RAD = (1.3, -0.05)
# the NAO bottom camera's vertical field of view (datasheet), degrees; intrinsics follow from it
NAO_CAMERA_FOVY_DEG = 43.7


class RobotFault(CpgdrawError):
    """The robot stopped doing what it is told (a joint went limp, the arm did not arrive, the camera went
    quiet): nothing more is sent to it. Learning keeps what it measured before."""


@dataclass(frozen=True)
class CPGAction:
    """One MLMP-CPG action (eq 8): the signed alphas (alpha*_SR, alpha*_ER) of one stroke, and with
    NaoDrawLine-v1's action the joints' relative timing (rho, delta_s): see `cpg.joint_targets`. One command."""

    alpha_star: tuple[float, float]
    duration_s: float = 1.0
    pattern: str = "plateau"
    config: cpg.CPGConfig = field(default_factory=cpg.CPGConfig)
    timing: tuple[float, float] | None = None

    def __post_init__(self):
        a = np.asarray(self.alpha_star, dtype=float)
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise CpgdrawError(f"alpha_star must be 2 finite signed alphas, got {self.alpha_star!r}")
        b = np.asarray(self.timing if self.timing is not None else (0.0, 0.0), dtype=float)
        if b.shape != (2,) or not np.all(np.isfinite(b)):
            raise CpgdrawError(f"timing must be None or (rho, delta_s), two finite numbers, got {self.timing!r}")
        if not (np.isfinite(self.duration_s) and self.duration_s > 0):
            raise CpgdrawError(f"duration_s must be > 0 seconds, got {self.duration_s}")

    @classmethod
    def from_action(cls, action, **kwargs) -> CPGAction:
        """From an env action: 2 alphas (NaoDrawLine-v0) or 2 alphas, rho and delta (NaoDrawLine-v1)."""
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.shape not in ((2,), (4,)):
            raise CpgdrawError(f"an action has 2 (v0) or 4 (v1) components, got {a.shape[0]}")
        timing = None if len(a) == 2 else (float(a[2]), float(a[3]))
        return cls((float(a[0]), float(a[1])), timing=timing, **kwargs)

    @property
    def action(self) -> np.ndarray:
        """The env action: (2,) alphas, or (4,) alphas, rho and delta."""
        a = np.asarray(self.alpha_star, dtype=float)
        return a if self.timing is None else np.concatenate([a, np.asarray(self.timing, dtype=float)])

    @property
    def commands(self) -> int:
        return 1

    def targets(self, q_start: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Joint targets (len(times), 2) rad: q_start + g (MN_F - MN_E) (eq 8, retimed by v1's rho and delta),
        times from the pulse onset."""
        q = np.asarray(q_start, float)[None]
        return cpg.joint_targets(self.action[None], q, times, self.pattern, self.config)[0]


@dataclass(frozen=True)
class JointTrajectory:
    """Joint targets (k, 2) rad at `times_s` (k,): each held until the next (hold=True, zero-order: the IK
    point-to-point baseline), or reached linearly from the previous one, starting from the posture at t = 0
    (hold=False: NAOqi's angleInterpolation keyframes). `commands` counts the commands sent."""

    times_s: np.ndarray
    targets_rad: np.ndarray
    duration_s: float
    commands: int
    hold: bool = True

    def __post_init__(self):
        t, q = np.asarray(self.times_s, float), np.asarray(self.targets_rad, float)
        if t.ndim != 1 or q.shape != (len(t), 2) or len(t) == 0:
            raise CpgdrawError(f"a joint trajectory needs times (k,) and targets (k, 2), got {t.shape}, {q.shape}")
        if not (np.all(np.isfinite(q)) and np.all(np.diff(t) > 0) and t[0] >= 0 and self.duration_s >= t[-1]):
            raise CpgdrawError("joint trajectory times must rise from >= 0 to at most the duration, targets be finite")

    def targets(self, q_start: np.ndarray, times: np.ndarray) -> np.ndarray:
        """The target at each of `times` (before the first command: q_start, or on the way to it)."""
        if not self.hold:
            t = np.concatenate([[0.0], np.asarray(self.times_s, float)])
            q = np.vstack([np.asarray(q_start, float)[None], np.asarray(self.targets_rad, float)])
            return np.column_stack([np.interp(times, t, q[:, j]) for j in range(2)])
        k = np.searchsorted(np.asarray(self.times_s, float), times, side="right") - 1
        held = np.asarray(self.targets_rad, float)[np.maximum(k, 0)]
        return np.where((k >= 0)[:, None], held, np.asarray(q_start, float)[None])


@dataclass(frozen=True)
class CPGArcAction:
    """One curved-stroke action (NaoDrawArc-v0, `cpg.arc`): the signed alphas of each joint's plateau chain
    and quiescent bend chains, interleaved by joint. One command."""

    alphas: tuple[float, ...]
    program: cpg.ArcProgram = field(default_factory=cpg.ArcProgram)

    def __post_init__(self):
        a = np.asarray(self.alphas, dtype=float)
        if a.shape != (self.program.action_dim,) or not np.all(np.isfinite(a)):
            raise CpgdrawError(f"an arc action has {self.program.action_dim} finite alphas, got {np.shape(a)}")

    @property
    def duration_s(self) -> float:
        return self.program.duration_s

    @property
    def commands(self) -> int:
        return 1

    def targets(self, q_start: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Joint targets (len(times), 2) rad: q_start plus the sum of each joint's chains."""
        q = np.asarray(q_start, float)[None]
        return cpg.arc_targets(np.asarray(self.alphas, float)[None], q, times, self.program)[0]


MotorProgram = CPGAction | CPGArcAction | JointTrajectory


@dataclass(frozen=True)
class StrokeLog:
    """What the robot itself knows of a stroke it executed: commands sent and time taken."""

    commands: int
    duration_s: float


@runtime_checkable
class Robot(Protocol):
    """A drawing robot: the NAO left arm with a pen over a sheet, and its bottom camera.

    Joint angles are (LShoulderRoll, LElbowRoll) in rad; images are RGB uint8 (h, w, 3).
    """

    sheet_mm: tuple[float, float]  # the sheet set up in front of the robot, (W, H) mm
    camera_fovy_deg: float  # the bottom camera's vertical field of view
    control_dt_s: float  # how often the robot samples a motor program's targets (its control rate's period)
    dry_run: bool  # True: it only says what it would do, and senses nothing

    def move_to(self, q_roll) -> None:
        """Move the lifted pen to joint angles (the pen must be up)."""

    def pen_down(self) -> None:
        """Lower the pen onto the board where it is (it marks the board where it lands)."""

    def pen_up(self) -> None:
        """Lift the pen off the board."""

    def stroke(self, program: MotorProgram) -> StrokeLog:
        """Execute one stroke from the current posture with the pen down; the pen stays down."""

    def joint_angles(self) -> np.ndarray:
        """The roll joints' encoder readings (2,) rad."""

    def camera_image(self) -> np.ndarray:
        """The bottom camera's current image."""

    def request_wipe(self) -> None:
        """Ask the person beside the robot to wipe the board clean, and wait until it is (ink stays otherwise)."""

    def close(self) -> None:
        """Let the robot go: the arm to a safe rest, the connection closed."""

    def __enter__(self):
        """`with SimRobot() as robot:` closes the robot however the block ends (robots that subclass Robot)."""
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@runtime_checkable
class SimulatorTruth(Protocol):
    """What only a simulated robot can tell or do: the physics' ink of the last stroke (time-ordered, sampled
    every `control_dt_s`), the tip's true position, the board as a flat scan, a figure put on the sheet, the
    film. Drawing code asks `isinstance(robot, SimulatorTruth)`; a real robot is measured by its camera."""

    last_stroke: dict | None
    film: object | None

    def place_figure(self, picture) -> None:
        """A fresh sheet with the picture printed on it (what a person does)."""

    def pen_tip_mm(self) -> np.ndarray:
        """Where the pen tip is, sheet mm."""

    def sheet_scan(self, with_figure: bool = True) -> np.ndarray:
        """The sheet as a flat scan, with or without the figure under the ink."""


def check_joint_angles(q_roll) -> np.ndarray:
    """(LShoulderRoll, LElbowRoll) within the NAO limits, else CpgdrawError with the valid ranges."""
    q = np.asarray(q_roll, dtype=float).reshape(-1)
    if q.shape != (2,) or not np.all(np.isfinite(q)) or np.any(q < ROLL_LOW) or np.any(q > ROLL_HIGH):
        ranges = ", ".join(f"{n} [{lo:g}, {hi:g}]" for n, lo, hi in zip(ROLL_JOINTS, ROLL_LOW, ROLL_HIGH))
        raise CpgdrawError(f"joint angles must be finite and within {ranges} rad, got {q_roll!r}")
    return q


SPEED_LIMIT_RAD_S = 5.0  # our limit for a stroke on a NAO: 70% of the roll joints' 7.19 rad/s (CPG strokes peak ~3.4)
NAOQI_DT_S = 0.02  # NAOqi's motion cycle: a stroke's targets are sent every 20 ms
PEN_MOVE_S = 0.5  # the pen lowered or lifted: NaoqiRobot's LShoulderPitch angleInterpolation takes this long


def peak_speed(program: MotorProgram, q_start) -> float:
    """The fastest joint speed (rad/s) a stroke asks for, between its targets every 20 ms from q_start."""
    n = int(round(program.duration_s / NAOQI_DT_S))
    targets = program.targets(np.asarray(q_start, float), np.arange(1, n + 1) * NAOQI_DT_S)
    return float(np.max(np.abs(np.diff(np.vstack([np.asarray(q_start, float)[None], targets]), axis=0))) / NAOQI_DT_S)


ENCODER_TOLERANCE_RAD = 0.5 * 2 * np.pi / 4096  # half a count of the NAO's 12-bit encoders: any count off


PRELOAD_RAD = np.radians(0.5)  # more than any gear play: approaching from this far engages the teeth


def move_to_start(robot: Robot, q_roll, program: MotorProgram | None = None) -> None:
    """Move the lifted pen to a stroke's start posture with its gear play taken up. Geared servos with play
    leave each link short of its command, against the way it came, and a stroke that sets off the other
    way first turns the motor through the play. So each joint approaches its start from behind, relative
    to the way `program` will first move it, and one more move by what the encoders say is missing puts
    the link where it was asked (the calibration maps sheet points to encoder readings, not commands)."""
    q = check_joint_angles(q_roll)
    if program is not None:
        t = np.array([0.25 * program.duration_s])
        lead = np.sign(np.round(program.targets(q, t)[0] - q, 4))  # the way each joint sets off
        if np.any(lead != 0):
            robot.move_to(np.clip(q - lead * PRELOAD_RAD, ROLL_LOW, ROLL_HIGH))
    robot.move_to(q)
    off = q - np.asarray(robot.joint_angles(), float)
    if np.max(np.abs(off)) > ENCODER_TOLERANCE_RAD:
        robot.move_to(np.clip(q + off, ROLL_LOW, ROLL_HIGH))


def look(robot: Robot) -> np.ndarray:
    """The camera image with the pen up and the arm swung out of the camera's view of the sheet."""
    robot.pen_up()
    robot.move_to(REST_RAD)
    return robot.camera_image()
