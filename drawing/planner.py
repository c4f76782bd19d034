"""The line planner: a line of the figure -> the strokes that draw it (start joints and one motor program each).

plan: start joints from the calibration (corrected by the ink: `robot_learning.starts`), the map's action (SOM + IDW)
or the IK baseline's waypoints; with rehearsal (`transfer.rehearse`) the map's action refined in the nominal
simulator, and a line the model cannot draw within `DrawConfig.split_above_mm` in one action drawn in two.
draw: `draw_line(robot, planned, meter)` executes one planned stroke on any `Robot` (`robots.executor`) and
gives the stroke's record (result.json's "strokes"), measured with the robot's senses.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.drawing.ik_baseline import ik_line
from cpgdraw.envs.kinematics import ROLL_HIGH, ROLL_LOW
from cpgdraw.envs.measure import wrap_deg
from cpgdraw.envs.scene import to_frame
from cpgdraw.perception.stroke_meter import StrokeMeter
from cpgdraw.robots.executor import execute_stroke, seen_line
from cpgdraw.robots.protocol import CPGAction, MotorProgram, Robot
from cpgdraw.transfer.coordination_map import CoordinationMap
from cpgdraw.transfer.rehearse import Rehearsal, finished

# a warm-started rehearsal stops once its stroke is within this of the error the stroke it starts from had
WARM_SLACK_MM = 0.005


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
    jacobian: np.ndarray | None = None  # the rehearsal's last d residual / d action (a warm start's: `stroke`)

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
        self.cal_sheet = tuple(calibration.meta.get("sheet_mm", DEFAULT_SHEET_MM))
        self.config, self.model, self.ik_model, self.rehearsal = config, model, ik_model, rehearsal
        self.seconds = 0.0  # the wall time of every plan, the candidates not drawn (a whole line, other cuts) too

    def plan(self, a, b, q_start=None) -> tuple[list[PlannedLine], str | None]:
        """The strokes of line a -> b (sheet mm), and a warning when it is drawn in more than one; q_start: the
        joints to start from (a join: where the last stroke's encoders ended), else the calibration's."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        cuts = None
        if self._may_cut(a, b) and self.rehearsal is not None:
            whole, cuts = self._whole_and_cuts(a, b, q_start)
        else:
            whole = self.stroke(a, b, q_start)
        try:
            pieces = self._pieces(a, b, whole, q_start, cuts)
        finally:
            for pending in cuts.values() if cuts else ():
                pending.cancel()
        if pieces is None:
            return [whole], None
        if whole.rehearsal:
            why = f"the model draws it {whole.rehearsal['model_error_mm']:.2f} mm off in one action"
        else:
            why = "a joint would have to move out and back, which one CPG action cannot do"
        return pieces, f"({np.linalg.norm(b - a):.1f} mm): {why}: drawn as {len(pieces)} strokes"

    def stroke(self, a: np.ndarray, b: np.ndarray, q_start=None, warm: PlannedLine | None = None) -> PlannedLine:
        """One stroke a -> b: start joints (q_start if given), then the map's action (rehearsed) or the IK
        waypoints. warm: this stroke planned before from other start joints (a piece of a line, now to set off
        where the last piece's ink ended): its rehearsed action is where the rehearsal begins, and an action
        drawing it about as well as that one did is good enough."""
        if warm is None or warm.rehearsal is None or self.rehearsal is None:
            return self.strokes([(a, b)], q_start)[0]
        t0, ends = time.perf_counter(), [(a, b)]
        starts = self._starts(ends, [q_start])
        request = {**self._requests(ends, starts, [warm.action])[0], "jacobian": warm.jacobian,
                   "within_mm": warm.rehearsal["model_error_mm"] + WARM_SLACK_MM}  # fmt: skip
        rehearsed = self.rehearsal.line(**request)
        planned = self._timed(ends, starts, [warm.action], [rehearsed], t0)[0]
        return replace(planned, rehearsal={**planned.rehearsal, "map_end_error_mm": warm.rehearsal["map_end_error_mm"]})

    def strokes(self, ends: list, q_start=None) -> list[PlannedLine]:
        """`stroke` of each (a, b) in `ends`, the first from q_start if given; their rehearsals (independent of
        each other: each piece starts where the calibration says) at once, on both cores."""
        return self._batch(ends, [q_start] + [None] * (len(ends) - 1))

    def _may_cut(self, a: np.ndarray, b: np.ndarray) -> bool:
        c = self.config
        return self.controller == "cpg" and c.pieces_if_not_straight > 1 and np.linalg.norm(b - a) / 2 >= c.min_piece_mm

    def _batch(self, ends: list, q_starts: list) -> list[PlannedLine]:
        """`stroke` of each (a, b) in `ends` from its q_starts entry (None: the calibration's joints), the
        rehearsals at once."""
        t0 = time.perf_counter()
        starts = self._starts(ends, q_starts)
        if self.controller != "cpg":
            planned = [PlannedLine(np.asarray(a, float), np.asarray(b, float), q, ik_line(self.model, a, b).program,
                                   None, time.perf_counter() - t0) for (a, b), q in zip(ends, starts)]  # fmt: skip
            self.seconds += time.perf_counter() - t0
            return planned
        actions = self._actions(ends)
        rehearsed = [None] * len(ends)
        if self.rehearsal is not None:
            rehearsed = self.rehearsal.lines(self._requests(ends, starts, actions))
        return self._timed(ends, starts, actions, rehearsed, t0)

    def _whole_and_cuts(self, a, b, q_start) -> tuple[PlannedLine, dict[int, _Cut] | None]:
        """The line planned whole, and its cuts in 2 to pieces_if_not_straight pieces (tried in turn should the
        whole draw badly in the model): their rehearsals begun with the whole's, on the other core, and stopped
        once the whole rehearses well (None: not needed; the same plan as waiting for them)."""
        t0, c = time.perf_counter(), self.config
        line = [(a, b)]
        start, action = self._starts(line, [q_start]), self._actions(line)
        whole = self.rehearsal.start(self._requests(line, start, action))[0]
        cuts = {}  # their requests made while the whole rehearses on a worker thread, each cut begun once made
        for n in (n for n in range(2, c.pieces_if_not_straight + 1) if np.linalg.norm(b - a) / n >= c.min_piece_mm):
            ends = _cuts(a, b, n)
            starts, actions = self._starts(ends, [q_start] + [None] * (n - 1)), self._actions(ends)
            cuts[n] = _Cut(self, ends, starts, actions, self.rehearsal.start(self._requests(ends, starts, actions)))
        planned = self._timed(line, start, action, [whole.result()], t0)[0]
        if planned.rehearsal["model_error_mm"] <= c.split_above_mm:  # `_pieces` keeps the whole: no cut wanted
            for cut in cuts.values():
                cut.cancel()
            return planned, None
        return planned, cuts

    def _starts(self, ends: list, q_starts: list) -> list[np.ndarray]:
        return [self._start_joints(np.asarray(a, float), q) for (a, _), q in zip(ends, q_starts)]

    def _actions(self, ends: list) -> list[np.ndarray]:
        return [self._map_action(np.asarray(a, float), np.asarray(b, float)) for a, b in ends]

    def _requests(self, ends: list, starts: list, actions: list) -> list[dict]:
        return [self._rehearse_request(q, act, np.asarray(a, float), np.asarray(b, float))
                for (a, b), q, act in zip(ends, starts, actions)]  # fmt: skip

    def _timed(self, ends, starts, actions, rehearsed, t0: float) -> list[PlannedLine]:
        """The planned lines, their planning time (since t0) counted on this planner's clock and shared out."""
        self.seconds += time.perf_counter() - t0
        plan_s = (time.perf_counter() - t0) / len(ends)
        return [self._planned(np.asarray(a, float), np.asarray(b, float), q, act, r, plan_s)
                for (a, b), q, act, r in zip(ends, starts, actions, rehearsed)]  # fmt: skip

    def _start_joints(self, a: np.ndarray, q_start=None) -> np.ndarray:
        if q_start is not None:
            return np.asarray(q_start, float)
        if self.controller == "ik" and self.ik_model is not None:
            return np.clip(self.ik_model.joints_for(a), ROLL_LOW, ROLL_HIGH)
        return self.calibration.joints_for(to_frame(a, self.sheet_mm, self.cal_sheet))

    def _map_action(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = b - a
        map_a = to_frame(a, self.sheet_mm, self.cmap.sheet_mm)
        return self.cmap.plan(map_a, float(np.degrees(np.arctan2(d[1], d[0]))), float(np.linalg.norm(d)))

    @staticmethod
    def _planned(a, b, q_start, action, r, plan_s: float) -> PlannedLine:
        rehearsal = None
        if r is not None:
            action = r.action
            rehearsal = {
                "strokes": r.strokes, "model_error_mm": r.error_mm, "model_end_error_mm": r.end_error_mm,
                "model_straightness_mm": r.straightness_mm, "map_end_error_mm": r.map_end_error_mm,
            }  # fmt: skip
        program = CPGAction.from_action(action)  # 2 alphas (v0 map) or alphas, rho, delta (v1 map)
        return PlannedLine(a, b, q_start, program, action, plan_s, rehearsal, None if r is None else r.jacobian)

    def _rehearse_request(self, q_start, action, a, b) -> dict:
        """The rehearsal of one line (`Rehearsal.line`'s arguments), aimed as `DrawConfig.rehearse_aim` says:
        "joints", from the start joints to the joints the calibration gives for the end (where the model's pen
        is then: the calibration says where, the model only how); "displacement", the line's own vector from
        wherever the model's pen lands; "end", the end point itself (trusting the model's kinematics)."""
        model, aim = self.rehearsal.sheet_mm, self.config.rehearse_aim
        if aim == "joints":
            q_end = self.calibration.joints_for(to_frame(b, self.sheet_mm, self.cal_sheet), extrapolate=True)
            return {"q_start": q_start, "action": action, "end_mm": self.rehearsal.model_start_mm(q_end)}
        start = None if aim == "end" else to_frame(a, self.sheet_mm, model)
        return {"q_start": q_start, "action": action, "end_mm": to_frame(b, self.sheet_mm, model), "start_mm": start}

    def _pieces(self, a, b, whole: PlannedLine, q_start=None, cuts=None) -> list[PlannedLine] | None:
        """Strokes for a line one action cannot draw well, or None. With rehearsal: the model says so (its
        stroke stays over split_above_mm off), and of 2 to pieces_if_not_straight equal pieces the fewest
        whose worst draws it best in the model; without: the map's timing would leave the action space
        (`CoordinationMap.straight_in_one`), and pieces_if_not_straight pieces. cuts: the cuts' rehearsals
        under way (`_whole_and_cuts`), by number of pieces."""
        c = self.config
        most = c.pieces_if_not_straight
        if not self._may_cut(a, b):
            return None
        if whole.rehearsal is None:
            map_a = to_frame(a, self.sheet_mm, self.cmap.sheet_mm)
            if self.cmap.straight_in_one(map_a, whole.angle_deg, whole.length_mm):
                return None
            return self.strokes(_cuts(a, b, 2), q_start)
        best, best_error = None, whole.rehearsal["model_error_mm"]
        for n in range(2, most + 1):
            if best_error <= c.split_above_mm or whole.length_mm / n < c.min_piece_mm:
                break
            # a piece more only for a clear gain (each start lands off by itself): a cut whose one piece draws no
            # better than 0.8 of the best so far is not taken, whatever its other pieces do (they are stopped)
            gain = 0.8 * best_error
            pieces = cuts.pop(n).result(gain) if cuts and n in cuts else self.strokes(_cuts(a, b, n), q_start)
            worst = max(p.rehearsal["model_error_mm"] for p in pieces) if pieces else np.inf
            if worst < gain:
                best, best_error = pieces, worst
        return best


class _Cut:
    """A line's cut in n pieces, its rehearsals under way (`Rehearsal.start`); `result()` the planned pieces,
    their wait counted on the planner's clock; `cancel()` when not wanted."""

    def __init__(self, planner: LinePlanner, ends, starts, actions, pending):
        self.planner, self.ends, self.starts, self.actions, self.pending = planner, ends, starts, actions, pending

    def result(self, reject_at: float = np.inf) -> list[PlannedLine] | None:
        """The pieces planned, or None (the rest cancelled) as soon as one of them rehearses reject_at mm off or
        worse: they are taken as they finish."""
        t0 = time.perf_counter()
        rehearsed = [None] * len(self.pending)
        for i in finished(self.pending):
            rehearsed[i] = self.pending[i].result()
            if rehearsed[i].error_mm >= reject_at:
                self.cancel()
                self.planner.seconds += time.perf_counter() - t0
                return None
        return self.planner._timed(self.ends, self.starts, self.actions, rehearsed, t0)

    def cancel(self) -> None:
        for pending in self.pending:
            pending.cancel()


def _cuts(a, b, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    cuts = np.linspace(0.0, 1.0, n + 1)
    return [(a + (b - a) * s, a + (b - a) * t) for s, t in zip(cuts[:-1], cuts[1:])]


def draw_line(robot: Robot, planned: PlannedLine, meter: StrokeMeter | None) -> dict:
    """One planned line drawn by the robot (`robots.executor`) and measured with its senses: its stroke record
    (result.json's "strokes"), with its planning time in plan_s and its drawing and looking time in draw_s.
    The top-level measures are the camera's; a simulated robot's physics ink is kept apart under "truth"."""
    t0 = time.perf_counter()
    done = execute_stroke(robot, planned.q_start, planned.program, meter, planned.start_mm)
    draw_s = time.perf_counter() - t0
    a, b = planned.start_mm, planned.end_mm
    seen = seen_line(done.seen)
    ends = [np.asarray(e, float) if e is not None else None for e in (seen["ink_start_mm"], seen["ink_end_mm"])]
    stroke = {
        "alpha_star": None if planned.action is None else planned.action.tolist(),
        "start_joint_rad": planned.q_start.tolist(),
        "trace_mm": np.asarray(seen["trace_mm"]).tolist(),
        "angle_deg": seen["angle_deg"],
        "length_mm": seen["length_mm"],
        "target_start_mm": a.tolist(),
        "target_end_mm": b.tolist(),
        "angle_error_deg": float(wrap_deg(seen["angle_deg"] - planned.angle_deg)),
        "length_error_mm": seen["length_mm"] - planned.length_mm,
        "straightness_mm": seen["straightness_mm"],
        "commands": done.commands,
        "plan_s": planned.plan_s,
        "draw_s": draw_s,
        "start_encoder_rad": done.q_down.tolist(),
        "end_encoder_rad": done.q_end.tolist(),
        "ink_start_mm": seen["ink_start_mm"],
        "ink_end_mm": seen["ink_end_mm"],
        "start_error_mm": None if ends[0] is None else float(np.linalg.norm(ends[0] - a)),
        "end_error_mm": None if ends[1] is None else float(np.linalg.norm(ends[1] - b)),
    }
    if done.truth is not None:
        stroke["truth"] = line_truth(done.truth, a, b)
    if planned.rehearsal is not None:
        stroke["rehearsal"] = planned.rehearsal
    return stroke


def line_truth(truth: dict, a, b) -> dict:
    """A line stroke's physics ink (for evaluation only): the trace, its measures, jerk and end errors."""
    t = np.reshape(truth["trace_mm"], (-1, 2))
    return {**truth, "trace_mm": t.tolist(), **stroke_end_errors(t, a, b, ordered=True),
            "ink_start_mm": t[0].tolist() if len(t) >= 2 else None,
            "ink_end_mm": t[-1].tolist() if len(t) >= 2 else None}  # fmt: skip


def stroke_end_errors(trace_mm, start_mm, end_mm, ordered: bool) -> dict:
    """How far the ink's two ends are from where the stroke was meant to start and end (mm): the ink's points
    reaching least and farthest along the line (a pen that overshoots the end and comes back leaves ink past
    the end: that is its end, as a person sees it). Only for a time-ordered trace (the simulator's): a camera's
    ink is pixels, without an order."""
    t = np.reshape(trace_mm, (-1, 2))
    a, b = np.asarray(start_mm, float), np.asarray(end_mm, float)
    if not ordered or len(t) < 2:
        return {"start_error_mm": None, "end_error_mm": None}
    along = (t - a) @ (b - a)
    first, last = t[int(np.argmin(along))], t[int(np.argmax(along))]
    return {"start_error_mm": float(np.linalg.norm(first - a)), "end_error_mm": float(np.linalg.norm(last - b))}
