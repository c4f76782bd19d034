"""The line planner: a line of the figure -> the strokes that draw it (start joints and one motor program each).

plan: start joints from the calibration (corrected by the ink: `drawing.starts`), the map's action (SOM + IDW)
or the IK baseline's waypoints; with rehearsal (`transfer.rehearse`) the map's action refined in the nominal
simulator, and a line the model cannot draw within `DrawConfig.split_above_mm` in one action drawn in two.
draw: `draw_planned(robot, planned)` executes one planned stroke on any `Robot`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from drawing.arcs import to_frame
from drawing.ik_baseline import ik_line
from drawing.robot import CPGAction, MotorProgram, Robot, move_to_start
from envs.kinematics import ROLL_HIGH, ROLL_LOW
from transfer.coordination_map import CoordinationMap
from transfer.rehearse import Rehearsal


@dataclass(frozen=True)
class PlannedLine:
    """One stroke to draw: from start_mm to end_mm (sheet mm), starting at q_start (rad) with `program`."""

    start_mm: np.ndarray
    end_mm: np.ndarray
    q_start: np.ndarray
    program: MotorProgram
    action: np.ndarray | None  # the CPG action (None: the IK baseline's waypoints)
    plan_s: float
    rehearsal: dict | None = None  # how the model drew it: strokes, end error and bow before and after (mm)

    @property
    def angle_deg(self) -> float:
        d = self.end_mm - self.start_mm
        return float(np.degrees(np.arctan2(d[1], d[0])))

    @property
    def length_mm(self) -> float:
        return float(np.linalg.norm(self.end_mm - self.start_mm))


class LinePlanner:
    """Plans lines for one drawing: controller "cpg" (the map, rehearsed if `rehearsal`) or "ik".

    calibration: anything with `joints_for(p_mm)` in its own sheet's frame (`meta["sheet_mm"]`); ik_model:
    the IK drawer's kinematic model, which then places its starts too (None: the nominal model, starts from
    the calibration)."""

    def __init__(self, controller: str, cmap: CoordinationMap, calibration, sheet_mm, config, *,
                 model=None, ik_model=None, rehearsal: Rehearsal | None = None):  # fmt: skip
        self.controller, self.cmap, self.calibration = controller, cmap, calibration
        self.sheet_mm = tuple(float(v) for v in sheet_mm)
        self.cal_sheet = tuple(calibration.meta.get("sheet_mm", (60.0, 60.0)))
        self.config, self.model, self.ik_model, self.rehearsal = config, model, ik_model, rehearsal

    def plan(self, a, b) -> tuple[list[PlannedLine], str | None]:
        """The strokes of line a -> b (sheet mm), and a warning when it is drawn in more than one."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        whole = self.stroke(a, b)
        pieces = self._halves(a, b, whole)
        if pieces is None:
            return [whole], None
        if whole.rehearsal:
            why = f"the model draws it {whole.rehearsal['model_error_mm']:.2f} mm off in one action"
        else:
            why = "a joint would have to move out and back, which one CPG action cannot do"
        return pieces, f"({np.linalg.norm(b - a):.1f} mm): {why}: drawn as {len(pieces)} strokes"

    def stroke(self, a: np.ndarray, b: np.ndarray) -> PlannedLine:
        """One stroke a -> b: start joints, then the map's action (rehearsed) or the IK waypoints."""
        t0 = time.perf_counter()
        if self.controller == "ik" and self.ik_model is not None:
            q_start = np.clip(self.ik_model.joints_for(a), ROLL_LOW, ROLL_HIGH)
        else:
            q_start = self.calibration.joints_for(to_frame(a, self.sheet_mm, self.cal_sheet))
        if self.controller != "cpg":
            program = ik_line(self.model, a, b).program
            return PlannedLine(a, b, q_start, program, None, time.perf_counter() - t0)
        d = b - a
        map_a = to_frame(a, self.sheet_mm, self.cmap.sheet_mm)
        action = self.cmap.plan(map_a, float(np.degrees(np.arctan2(d[1], d[0]))), float(np.linalg.norm(d)))
        rehearsal = None
        if self.rehearsal is not None:
            r = self.rehearsal.line(q_start, action, to_frame(b, self.sheet_mm, self.rehearsal.sheet_mm))
            action = r.action
            rehearsal = {
                "strokes": r.strokes, "model_error_mm": r.error_mm, "model_end_error_mm": r.end_error_mm,
                "model_straightness_mm": r.straightness_mm, "map_end_error_mm": r.map_end_error_mm,
            }  # fmt: skip
        program = CPGAction.from_action(action)  # 2 alphas (v0 map) or alphas, rho, delta (v1 map)
        return PlannedLine(a, b, q_start, program, action, time.perf_counter() - t0, rehearsal)

    def _halves(self, a, b, whole: PlannedLine) -> list[PlannedLine] | None:
        """Strokes for a line one action cannot draw well, or None. With rehearsal: the model says so (its
        stroke stays over split_above_mm off), and of 2 to pieces_if_not_straight equal pieces the fewest
        whose worst draws it best in the model; without: the map's timing would leave the action space
        (`CoordinationMap.straight_in_one`), and pieces_if_not_straight pieces."""
        c = self.config
        most = c.pieces_if_not_straight
        if self.controller != "cpg" or most <= 1 or whole.length_mm / 2 < c.min_piece_mm:
            return None
        if whole.rehearsal is None:
            map_a = to_frame(a, self.sheet_mm, self.cmap.sheet_mm)
            if self.cmap.straight_in_one(map_a, whole.angle_deg, whole.length_mm):
                return None
            return [self.stroke(p, q) for p, q in _cuts(a, b, 2)]
        best, best_error = None, whole.rehearsal["model_error_mm"]
        for n in range(2, most + 1):
            if best_error <= c.split_above_mm or whole.length_mm / n < c.min_piece_mm:
                break
            pieces = [self.stroke(p, q) for p, q in _cuts(a, b, n)]
            worst = max(p.rehearsal["model_error_mm"] for p in pieces)
            if worst < 0.8 * best_error:  # a piece more only for a clear gain: each start lands off by itself
                best, best_error = pieces, worst
        return best


def _cuts(a, b, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    cuts = np.linspace(0.0, 1.0, n + 1)
    return [(a + (b - a) * s, a + (b - a) * t) for s, t in zip(cuts[:-1], cuts[1:])]


def draw_planned(robot: Robot, planned: PlannedLine) -> tuple[int, np.ndarray, np.ndarray]:
    """Execute one planned stroke: pen up, to its start (gear play taken up), pen down, the program.
    Returns (commands sent, encoders at pen-down, encoders at the stroke's end) for `drawing.starts`."""
    robot.pen_up()
    move_to_start(robot, planned.q_start, planned.program)
    robot.pen_down()
    q_down = np.asarray(robot.joint_angles(), float)
    log = robot.stroke(planned.program)
    return log.commands, q_down, np.asarray(robot.joint_angles(), float)
