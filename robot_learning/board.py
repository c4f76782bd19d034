"""Learning on a robot through the `Robot` protocol only: a real board, strokes seen by the camera, costs counted.

`CountingRobot` wraps any `Robot` (a `SimRobot`, a `NaoqiRobot`) and counts what it is asked to do: strokes and
their duration, lifted-pen moves, camera looks, wipes. `BoardExecutor` is the learners' executor
(transfer.learning.StrokeExecutor) on such a robot: the start of each stroke comes from the robot's own
calibration, each stroke is looked at with the bottom camera and measured from the ink it added to a board
that is never wiped by magic. Strokes are placed so that they do not hide each other: a stroke's start is
moved (at most `PlacementConfig.max_shift_mm`) until its path crosses no ink seen before; when no such
place is left, the executor asks a person to wipe the board (`Robot.request_wipe`) and counts it.

Robot time is `RobotCost.robot_minutes`, as `NaoqiRobot` on NAOqi 2.8 spends it: strokes x their duration, plus
MOVE_S per lifted-pen move, PEN_MOVE_S per pen lowered or lifted (0.5 s angleInterpolation each), LOOK_S per
camera image and WIPE_S per wipe.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import cv2
import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.cpg.arc import ArcProgram
from cpgdraw.envs.kinematics import ROLL_HIGH, ROLL_LOW
from cpgdraw.envs.measure import LineMeasure
from cpgdraw.perception.calibration import Calibration
from cpgdraw.perception.stroke_meter import StrokeMeter
from cpgdraw.robot_learning.stroke_measures import (
    DEVIATION_AT,
    SeenArc,
    Stroke,
    planned_path,
    seen_circle,
    seen_measure,
    stroke_of,
)
from cpgdraw.robots.executor import execute_stroke
from cpgdraw.robots.protocol import (
    PEN_MOVE_S,
    SPEED_LIMIT_RAD_S,
    CPGAction,
    CPGArcAction,
    MotorProgram,
    Robot,
    StrokeLog,
    look,
    peak_speed,
)

MOVE_S = 1.0  # one lifted-pen move between postures with ALMotion at a safe speed
LOOK_S = 0.3  # one camera frame once the arm is still (a 30 fps buffer, a few frames to settle)
WIPE_S = 30.0  # a person wipes the board


class BudgetSpent(Exception):
    """The executor's stroke budget is spent: the learner stops where it is."""


@dataclass
class RobotCost:
    """What a run asked of the robot (and of the person beside it)."""

    strokes: int = 0
    stroke_s: float = 0.0
    moves: int = 0
    looks: int = 0
    wipes: int = 0
    postures: int = 0  # calibration postures visited (each also counted in moves)
    pens: int = 0  # the pen lowered or lifted (a call that changes nothing is not counted: NAOqi's neither)

    @property
    def robot_minutes(self) -> float:
        seconds = self.stroke_s + MOVE_S * self.moves + PEN_MOVE_S * self.pens + LOOK_S * self.looks
        return (seconds + WIPE_S * self.wipes) / 60.0

    def __add__(self, other: RobotCost) -> RobotCost:
        return RobotCost(**{k: getattr(self, k) + getattr(other, k) for k in asdict(self)})

    def to_dict(self) -> dict:
        return {**asdict(self), "robot_minutes": self.robot_minutes}


class CountingRobot(Robot):
    """A `Robot` that counts every request (`cost`) and exposes the protocol only, no simulator truth."""

    def __init__(self, robot: Robot):
        self._robot = robot
        self.sheet_mm = tuple(robot.sheet_mm)
        self.camera_fovy_deg = robot.camera_fovy_deg
        self.control_dt_s, self.dry_run = robot.control_dt_s, robot.dry_run
        self.cost = RobotCost()
        self._pen_is_down: bool | None = None  # not known until first asked

    def move_to(self, q_roll) -> None:
        self._robot.move_to(q_roll)
        self.cost.moves += 1

    def pen_down(self) -> None:
        self._robot.pen_down()
        self.cost.pens += self._pen_is_down is not True
        self._pen_is_down = True

    def pen_up(self) -> None:
        self._robot.pen_up()
        self.cost.pens += self._pen_is_down is not False
        self._pen_is_down = False

    def stroke(self, program: MotorProgram) -> StrokeLog:
        log = self._robot.stroke(program)
        self.cost.strokes += 1
        self.cost.stroke_s += log.duration_s
        return log

    def joint_angles(self) -> np.ndarray:
        return self._robot.joint_angles()

    def camera_image(self) -> np.ndarray:
        self.cost.looks += 1
        return self._robot.camera_image()

    def request_wipe(self) -> None:
        self._robot.request_wipe()
        self.cost.wipes += 1

    def close(self) -> None:
        self._robot.close()


@dataclass(frozen=True)
class PlacementConfig:
    """Where a stroke may go so that the camera sees all of it: its start moved by at most max_shift_mm
    (first outward along its aim, then across it, in steps of step_mm), its path at least clearance_mm from
    any ink seen before over all but max_hidden of it, and wholly so at its ends and chord stations."""

    step_mm: float = 1.8
    max_shift_mm: float = 6.0
    clearance_mm: float = 0.6
    max_hidden: float = 0.15
    board_margin_mm: float = 12.0  # the camera measures the sheet and this much board around it


@dataclass
class BoardExecutor:
    """Strokes drawn on `robot` from starts its `calibration` gives, measured by its camera among old ink.

    Implements transfer.learning.StrokeExecutor (`execute`, `measure`, `reachable`, `strokes`). `aims`
    (n, 2) = (angle_deg, length_mm), where a learner knows them, let strokes be placed apart; without them a
    stroke is aimed at 0 deg, 15 mm. `placed_mm` logs every stroke's start as drawn (shifted from the asked
    start by at most max_shift_mm).
    """

    robot: Robot
    calibration: Calibration
    arm: object | None = None  # a kinematic model fitted to the calibration's observations (robot_learning.identify)
    wipe_budget: int | None = None  # wipes this executor may ask for (None: as many as it needs)
    max_strokes: int | None = None  # a stroke beyond this raises BudgetSpent (None: no limit)
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    px_per_mm: float = 4.0

    def __post_init__(self):
        self.sheet_mm = tuple(float(v) for v in self.robot.sheet_mm)
        self.strokes = 0
        self.wipes = 0
        self.unseen = 0  # strokes drawn where old ink could hide them: measured by the encoders alone
        self.refused = 0  # strokes asking for more than SPEED_LIMIT_RAD_S: never sent
        self._full = False  # the board has no room left and no wipe may be asked: stop searching for one
        self.setup_wipes = 0  # a wipe before the first stroke (old ink hid the markers): not the learning's
        self.placed_mm: list[list[float]] = []
        self.history: list[dict] = []  # every stroke drawn and what was measured of it (kept if the robot faults)
        self._fresh_board(wipe=False)

    # -- the board ------------------------------------------------------------------------------------
    @property
    def may_wipe(self) -> bool:
        return self.wipe_budget is None or self.wipes - self.setup_wipes < self.wipe_budget

    def _fresh_board(self, wipe: bool) -> None:
        if wipe:
            self.robot.request_wipe()
            self.wipes += 1
            self._full = False
        image = look(self.robot)
        try:
            meter = StrokeMeter(image, self.sheet_mm, self.px_per_mm, margin_mm=self.placement.board_margin_mm)
        except CpgdrawError:
            if wipe:
                raise
            self.setup_wipes += 1
            return self._fresh_board(wipe=True)  # old ink (a calibration's dots) hides the markers: wipe first
        self.meter = meter
        self._blank = meter.before.copy()

    def _seen_ink(self) -> np.ndarray:
        """Every pixel darkened since the board was last wiped, grown by the clearance (rectified board)."""
        mask = ((self._blank - self.meter.before) > self.meter.darken).astype(np.uint8)
        r = max(1, int(round(self.placement.clearance_mm * self.px_per_mm)))
        return cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))) > 0

    def _hidden(self, ink: np.ndarray, start: np.ndarray, aim) -> float:
        """Share of a planned path (start, aim) that would run over ink seen before; 1 if the path leaves the
        measured board or old ink would hide what the measure reads (its ends, the chord stations at 1/4,
        1/2, 3/4). Crossing an old stroke elsewhere only leaves a short gap in the new one's ink."""
        offsets, t = planned_path(aim)
        length = t[-1]
        path = start + offsets
        m = self.placement.board_margin_mm
        px = np.round((path + m) * self.px_per_mm).astype(int)
        h, w = ink.shape
        inside = (px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h)
        if not inside.all():
            return 1.0  # off the measured board
        rows = np.clip(h - px[:, 1], 0, h - 1)  # rectified image rows grow downwards, sheet y upwards
        hidden = ink[rows, px[:, 0]]
        critical = (t <= 1.0) | (t >= length - 1.0)
        for f in DEVIATION_AT:
            critical |= np.abs(t - f * length) <= 0.5
        return 1.0 if hidden[critical].any() else float(np.mean(hidden))

    def _candidates(self, start: np.ndarray, aim) -> list[np.ndarray]:
        c = self.placement
        chord = planned_path(aim)[0][-1]
        angle = np.arctan2(chord[1], chord[0])
        along, across = np.array([np.cos(angle), np.sin(angle)]), np.array([-np.sin(angle), np.cos(angle)])
        out = [start, start + c.step_mm * along, start + 2 * c.step_mm * along]
        for k in range(1, int(c.max_shift_mm / c.step_mm) + 1):
            for sign in (1, -1):
                out += [
                    start + sign * k * c.step_mm * across,
                    start + c.step_mm * along + sign * k * c.step_mm * across,
                ]
        return [p for p in out if np.linalg.norm(p - start) <= c.max_shift_mm + 1e-9]

    def place(self, start_mm, aim) -> tuple[np.ndarray, bool]:
        """Where to draw a stroke asked from start_mm so that the camera will see all of it (may wipe), and
        whether it will: with no room left and no wipe allowed, it is drawn as asked, unseen."""
        start = np.asarray(start_mm, float)
        for attempt in range(0 if self._full and not self.may_wipe else 2):
            ink = self._seen_ink()
            for p in self._candidates(start, aim):
                if self._hidden(ink, p, aim) <= self.placement.max_hidden:
                    return p, True
            if attempt == 0 and self.may_wipe:
                self._fresh_board(wipe=True)
            else:
                break
        return start, False

    def free_start(self, aim, rng: np.random.Generator, margin_mm: float = 10.0, tries: int = 1500) -> np.ndarray:
        """A start >= margin_mm inside the sheet from which the line `aim` is reachable and crosses no ink
        seen before (a learner that may draw its lines anywhere); asks for a wipe when there is none."""
        low, high = np.full(2, margin_mm), np.asarray(self.sheet_mm) - margin_mm
        path = planned_path(aim)[0]
        far = path[[-1]] if np.shape(aim) == (2,) else path[[len(path) // 2, -1]]  # its end (and a curve's middle)
        reachable = None
        stuck = self._full and not self.may_wipe  # no room was left and still no wipe may be asked
        for attempt in range(1 if stuck else 2):
            ink = self._seen_ink()
            for _ in range(tries):
                p = rng.uniform(low, high)
                if not np.all(self.reachable(p, p + far)):
                    continue
                reachable = p if reachable is None else reachable
                if stuck:
                    return p
                if self._hidden(ink, p, aim) <= self.placement.max_hidden:
                    return p
            if attempt == 0 and self.may_wipe and reachable is not None:
                self._fresh_board(wipe=True)
            elif reachable is not None:
                self._full = True  # no room and no wipe left: from now on drawn among old ink, by the encoders
                return reachable
        raise CpgdrawError(
            f"no start on the sheet reaches the line {aim} (angle deg, length mm) within the joint limits"
        )

    # -- strokes --------------------------------------------------------------------------------------
    def start_joints(self, start_mm) -> np.ndarray:
        return np.clip(self.calibration.joints_for(np.asarray(start_mm, float)), ROLL_LOW, ROLL_HIGH)

    def draw(self, start_mm, program: MotorProgram, aim=(0.0, 15.0)) -> Stroke:
        """One stroke placed, drawn and measured: its ends through the encoders (with `arm`) or the camera,
        its chord deviations from the camera (NaN where old ink may hide it)."""
        if self.max_strokes is not None and self.strokes >= self.max_strokes:
            raise BudgetSpent(f"{self.strokes} strokes drawn, the budget")
        if peak_speed(program, self.start_joints(start_mm)) > SPEED_LIMIT_RAD_S:
            self.refused += 1  # too fast for a NAO: not drawn on any robot, and it draws nothing
            a = np.asarray(start_mm, float)
            return Stroke(a, a, np.full(len(DEVIATION_AT), np.nan), np.zeros((0, 2)), np.array([a, a]))
        p, visible = self.place(start_mm, aim)
        self.placed_mm.append(p.tolist())
        done = execute_stroke(self.robot, self.start_joints(p), program, self.meter, p)
        q0, q1, seen = done.q_down, done.q_end, done.seen
        self.strokes += 1
        self.unseen += not visible
        stroke = stroke_of(seen, visible, None if self.arm is None else (self.arm.pen_mm(q0), self.arm.pen_mm(q1)))
        self.history.append({
            "start_mm": stroke.start_mm.tolist(), "end_mm": stroke.end_mm.tolist(), "visible": visible,
            "deviation_mm": [None if np.isnan(d) else float(d) for d in stroke.deviation_mm],
            "joints_rad": [np.asarray(q0, float).tolist(), np.asarray(q1, float).tolist()],
            "alphas": list(getattr(program, "alphas", ())), "aim": np.asarray(aim, float).round(3).tolist(),
            **({} if done.truth is None else {"truth": _truth_ends(done.truth)}),
        })  # fmt: skip
        return stroke

    def measure(self, start_mm, actions: np.ndarray, aims: np.ndarray | None = None, unseen=0.0) -> LineMeasure:
        """Draw the CPG actions (n, 2 or 4) from one start, one after the other; the lines as measured.
        A chord deviation the camera could not see reads `unseen` (0: as straight; NaN to tell)."""
        actions = np.atleast_2d(np.asarray(actions, float))
        aims = np.broadcast_to((0.0, 15.0), (len(actions), 2)) if aims is None else np.atleast_2d(aims)
        m = seen_measure([self.draw(start_mm, CPGAction.from_action(a), aim) for a, aim in zip(actions, aims)])
        if np.isnan(unseen):
            return m
        dev = np.where(np.isnan(m.deviation_mm), unseen, m.deviation_mm)
        straight = np.where(np.isnan(m.straightness_mm), np.abs(unseen), m.straightness_mm)
        return LineMeasure(**{**m.__dict__, "deviation_mm": dev, "straightness_mm": straight})

    def measure_arc(self, start_mm, alphas, program: ArcProgram, path_mm: np.ndarray) -> SeenArc:
        """Draw one arc action (NaoDrawArc-v0) whose planned path from its start is path_mm (k, 2) offsets;
        its ends by the encoders through `arm` (without one: the calibration's start, no end), its circle
        fitted to the camera's ink (NaN when old ink may hide it)."""
        refused = self.refused
        s = self.draw(start_mm, CPGArcAction(tuple(float(v) for v in alphas), program), aim=path_mm)
        centre, radius = np.full(2, np.nan), float("nan")
        if self.refused > refused:  # too fast for a NAO: never drawn
            return SeenArc(np.asarray(start_mm, float), np.full(2, np.nan), centre, radius)
        if s.visible and len(s.points_mm) >= 8:
            centre, radius = seen_circle(s.points_mm)
        if self.arm is None:
            start, end = np.asarray(self.placed_mm[-1] if self.placed_mm else start_mm, float), np.full(2, np.nan)
        else:
            start, end = s.start_mm, s.end_mm
        return SeenArc(start, end, centre, radius)

    def execute(self, start_mm, alphas: np.ndarray, aims: np.ndarray | None = None):
        m = self.measure(start_mm, alphas, aims)
        return m.angle_deg, m.length_mm

    def reachable(self, start_mm, ends_mm: np.ndarray, margin_rad: float = 0.08) -> np.ndarray:
        """A line can be learned if its end is on the board the camera measures and, by the calibration's
        (extrapolated) joints, within the joint limits with margin_rad to spare: no kinematic model."""
        ends = np.atleast_2d(ends_mm)
        m = self.placement.board_margin_mm - 2.0
        seen = np.all((ends >= -m) & (ends <= np.array(self.sheet_mm) + m), axis=1)
        q = self.calibration.joints_for(ends, extrapolate=True)
        return seen & np.all((q >= ROLL_LOW + margin_rad) & (q <= ROLL_HIGH - margin_rad), axis=1)


def _truth_ends(truth: dict) -> dict:
    """Where the physics' pen laid a learning stroke's ink (its first and last points), for evaluation only."""
    t = np.reshape(truth["trace_mm"], (-1, 2))
    return {"ink_start_mm": t[0].tolist() if len(t) else None, "ink_end_mm": t[-1].tolist() if len(t) else None}
