"""A figure's strokes in order: the tour over its lines, arcs and dots, what each is drawn as, and its joins.

Each primitive is drawn as (`StrokePlan`): a dot, by the pen put down where it is; a line under
`DrawConfig.min_stroke_mm`, or an arc of a radius under the arc map's or shorter than that, as a short joint
move with the pen down (`drawing.short`); a longer line by the line planner (one CPG action, or pieces where
one action cannot draw it: `drawing.planner`); a longer arc as one NaoDrawArc-v0 action per piece of at most
`DrawConfig.arc_piece_deg` (`drawing.arcs`). A stroke that starts where the one before it ended (a join of
one path, or the next piece of a line or arc) starts from the joints the encoders read at that stroke's end,
so that its ink sets off where the other's stopped; the rest start where the ink-corrected calibration says.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from tqdm import tqdm

from cpgdraw.drawing.arcs import draw_arc, oriented
from cpgdraw.drawing.planner import LinePlanner, draw_line
from cpgdraw.drawing.short import ShortPath, chained, draw_short
from cpgdraw.envs.arc_measure import RADIUS_RANGE_MM
from cpgdraw.envs.kinematics import HOME_ROLL_RAD
from cpgdraw.envs.scene import make_sheet, to_frame
from cpgdraw.perception import Arc, Perception
from cpgdraw.perception.primitives import DOT_MM, Dot, arc_as_chords
from cpgdraw.robot_learning.starts import InkCorrectedCalibration
from cpgdraw.transfer.arc_map import ArcMap
from cpgdraw.transfer.rehearse import Rehearsal

JOIN_MM = 0.3  # a stroke that starts this close to where the last one was to end continues its ink


class StrokePlan:
    """One drawing's planning state: the planner of lines, the ink-corrected calibration, the arc map."""

    def __init__(self, drawer, cmap, calibration, sheet_mm, config, watch=None, rehearsal: Rehearsal | None = None):
        self.drawer, self.sheet_mm, self.config = drawer, sheet_mm, config
        self.watch = watch or (lambda event, info: None)
        self.corrected = InkCorrectedCalibration(calibration) if config.correct_starts else None
        self.calibration = self.corrected or calibration
        self.as_arcs = drawer.controller == "cpg" and config.curves == "arcs"
        self.lines = LinePlanner(
            drawer.controller, cmap, self.calibration, sheet_mm, config, model=drawer.ik_model or make_sheet(sheet_mm),
            ik_model=drawer.ik_model, rehearsal=rehearsal,
        )  # fmt: skip
        self._arc_map = drawer.arc_map

    @property
    def cal_sheet(self) -> tuple[float, float]:
        """The sheet the calibration was learned on (the line planner's, one source)."""
        return self.lines.cal_sheet

    @property
    def arc_map(self) -> ArcMap:
        self._arc_map = self._arc_map or ArcMap.load_default()
        return self._arc_map

    def joints_for(self, p_mm) -> np.ndarray:
        """The (ink-corrected) calibration's joints for sheet points (..., 2) mm of this drawing's sheet."""
        return self.calibration.joints_for(to_frame(p_mm, self.sheet_mm, self.cal_sheet), extrapolate=True)

    def probes(self, primitive, a, b, joined: bool) -> list[np.ndarray]:
        """Where to put a probe dot before a stroke from a to b: each of its key points (its end, an arc's every
        quarter turn, a long line's every 2 probe_mm, its start unless it continues the last stroke's ink) that
        lies farther than `DrawConfig.probe_mm` from all ink seen so far (a new region of the sheet), the start
        last."""
        if self.corrected is None or not self.config.probe_mm > 0 or isinstance(primitive, Dot):
            return []
        a, b = np.asarray(a, float), np.asarray(b, float)
        if isinstance(primitive, Arc):
            arc = oriented(primitive, a)
            keys = list(arc.point_at(np.linspace(1.0, 0.0, max(2, int(np.ceil(abs(arc.sweep_deg) / 90.0))) + 1)[:-1]))
        else:  # a long line's pieces end inside it: a key point every 2 probe_mm along it
            n = max(1, int(np.floor(np.linalg.norm(b - a) / (2 * self.config.probe_mm))))
            keys = [a + (b - a) * t for t in np.linspace(1.0, 0.0, n + 1)[:-1]]
        keys += [] if joined else [a]
        out, seen = [], [*self.corrected.points_mm]
        for p in keys:
            near = to_frame(p, self.sheet_mm, self.cal_sheet)
            if not seen or float(np.min(np.linalg.norm(np.array(seen) - near, axis=1))) > self.config.probe_mm:
                out.append(p)
                seen.append(near)
        return out

    def learn(self, stroke: dict) -> None:
        """Feed a drawn stroke's two (ink, encoders) pairs, at pen-down and at its end, to the start correction."""
        if self.corrected is None:
            return
        for ink, joints in (("ink_start_mm", "start_encoder_rad"), ("ink_end_mm", "end_encoder_rad")):
            if stroke.get(ink) is not None and stroke.get(joints) is not None:
                self.corrected.add(to_frame(stroke[ink], self.sheet_mm, self.cal_sheet), stroke[joints])

    def close(self) -> None:
        if self.lines.rehearsal is not None:
            self.lines.rehearsal.close()


def order_strokes(lines: list, start_mm) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Greedy tour over lines, arcs and dots: the next is the one with an end nearest the pen; it is drawn from
    that end. Returns (index, from, to) per primitive (an arc drawn from its end runs reversed)."""
    todo = list(range(len(lines)))
    pen, order = np.asarray(start_mm, float), []
    while todo:
        _, i, k = min(
            (
                (np.linalg.norm(np.subtract(end, pen)), i, k)
                for i in todo
                for k, end in enumerate((lines[i].start_mm, lines[i].end_mm))
            ),
            key=lambda t: t[0],
        )
        a, b = (lines[i].start_mm, lines[i].end_mm) if k == 0 else (lines[i].end_mm, lines[i].start_mm)
        order.append((i, np.array(a), np.array(b)))
        pen = np.array(b)
        todo.remove(i)
    return order


def tour_start_mm(sheet_mm) -> np.ndarray:
    """Where the tour of a figure starts: one fixed point of the sheet for every drawer and every robot,
    where the authors' home posture puts the datasheet NAO's pen (only the stroke order depends on it)."""
    return make_sheet(sheet_mm).pen_mm(np.array(HOME_ROLL_RAD))


def draw_all(robot, seen: Perception, plan: StrokePlan, meter):
    """Every line, arc and dot in a greedy tour: (stroke records, probe records, (warnings, notes), plan and draw
    seconds). A line's strokes are keyed "line" (its index in lines_detected), an arc's "arc" (in arcs_detected;
    a chord of it also "chord"), a dot's "dot" (in dots_detected); a probe (a dot put down to see where the pen
    lands, `StrokePlan.probes`) is kept apart from the figure's strokes, its ink counted with theirs."""
    config, strokes, probes, warnings, notes = plan.config, [], [], [], []
    chords = [] if plan.as_arcs else [(k, c) for k, arc in enumerate(seen.arcs)
                                      for c in arc_as_chords(arc, config.chord_mm)]  # fmt: skip
    keys = [{"line": i} for i in range(len(seen.lines))] + [{"arc": k, "chord": n} for n, (k, _) in enumerate(chords)]
    to_draw = [*seen.lines, *(c for _, c in chords)]
    if plan.as_arcs:
        keys += [{"arc": k} for k in range(len(seen.arcs))]
        to_draw += seen.arcs
    keys += [{"dot": k} for k in range(len(seen.dots))]
    to_draw += seen.dots
    if config.short_strokes == "joints":  # a run of short pieces of one path: one joint path
        to_draw, keys = chained(to_draw, keys, config.min_stroke_mm)
    tour = order_strokes(to_draw, tour_start_mm(plan.sheet_mm))
    plan.watch("perceived", {"lines": [ln.to_dict() for ln in seen.lines], "arcs": [a.to_dict() for a in seen.arcs],
                             "dots": [d.to_dict() for d in seen.dots], "primitives": len(tour)})  # fmt: skip
    pen = _Pen(config.join_strokes)
    for done, (i, a, b) in enumerate(tqdm(tour, desc="draw", unit="stroke", disable=not config.progress), start=1):

        def drawn(stroke: dict, key=keys[i], done=done) -> int:
            plan.learn(stroke)
            if "probe" in key:  # a probe is no stroke of the figure; the stroke it comes before may still
                probes.append(stroke)  # continue the last one's ink, from that one's end encoders
                return len(probes) - 1
            strokes.append({**key, **stroke})
            pen.ended(stroke)
            plan.watch("stroke", {"done": done, "of": len(tour), "stroke": strokes[-1]})
            return len(strokes) - 1

        for p in plan.probes(to_draw[i], a, b, joined=pen.joins(a) is not None) if meter is not None else []:
            drawn(draw_short(robot, Dot(tuple(float(v) for v in p)), plan.joints_for(p), plan.joints_for, meter),
                  {"probe": True})  # fmt: skip
        warned, noted = draw_one(robot, to_draw[i], keys[i], a, b, plan, meter, drawn, pen)
        warnings, notes = warnings + warned, notes + noted
    every = strokes + probes
    # a line's strokes share the time of the plans they were chosen from; the line planner's own clock counts
    # the candidates not drawn too (a whole line rehearsed before it was cut, the cuts not taken)
    planned_apart = sum(s["plan_s"] for s in every if "kind" in s)  # arcs, dots, joint paths: planned as drawn
    timing = {"plan": planned_apart + plan.lines.seconds, "simulate": sum(s["draw_s"] for s in every)}
    return strokes, probes, (warnings, notes), timing


class _Pen:
    """Where the last stroke was to end and the encoders at its end: the start of a stroke that continues it."""

    def __init__(self, enabled: bool = True):
        self.target_mm, self.q_end, self.enabled = None, None, enabled

    def ended(self, stroke: dict) -> None:
        self.target_mm = np.asarray(stroke["target_end_mm"], float) if "target_end_mm" in stroke else None
        if stroke.get("kind") == "arc":
            self.target_mm = np.asarray(stroke["target_arc"]["end_mm"], float)
        self.q_end = None if stroke.get("end_encoder_rad") is None else np.asarray(stroke["end_encoder_rad"], float)

    def joins(self, a) -> np.ndarray | None:
        """The joints to start a stroke from a at: the last stroke's end encoders if it was to end there."""
        if self.target_mm is None or self.q_end is None or np.linalg.norm(np.subtract(a, self.target_mm)) > JOIN_MM:
            return None
        if not self.enabled:
            return None
        return self.q_end


def draw_one(robot, primitive, key: dict, a, b, plan: StrokePlan, meter, drawn: Callable[[dict], int], pen: _Pen):
    """One line (in one or more strokes), arc (in one or more pieces) or dot, drawn from a to b, each stroke
    handed to `drawn` (which gives its index in result.json's strokes); (its warnings: what went wrong, from
    the plan and the robot's own measures; its notes: how it was drawn)."""
    config = plan.config
    short = (
        isinstance(primitive, (Dot, ShortPath))
        or (primitive.length_mm < config.min_stroke_mm and config.short_strokes == "joints")
        or (isinstance(primitive, Arc) and primitive.radius_mm < RADIUS_RANGE_MM[0])
    )
    if short:
        if not isinstance(primitive, (Dot, ShortPath)) and primitive.length_mm < DOT_MM:
            primitive = Dot(tuple(float(v) for v in 0.5 * (np.asarray(a) + np.asarray(b))))
        if isinstance(primitive, ShortPath):
            item = primitive.from_end(a)
        else:
            item = oriented(primitive, a) if isinstance(primitive, Arc) else _directed(primitive, a, b)
        q = pen.joins(a)
        drawn(draw_short(robot, item, plan.joints_for(a) if q is None else q, plan.joints_for, meter))
        return [], []
    if isinstance(primitive, Arc):
        for piece in arc_pieces(oriented(primitive, a), config.arc_piece_deg):
            drawn(draw_arc(robot, plan.arc_map, plan.calibration, plan.sheet_mm, plan.cal_sheet, piece, meter,
                           q_start=pen.joins(piece.start_mm)))  # fmt: skip
        return [], []
    return _draw_line(robot, key, a, b, plan, meter, drawn, pen)


def _draw_line(robot, key, a, b, plan: StrokePlan, meter, drawn, pen: _Pen):
    config, warnings = plan.config, []
    name, length = _name(key), float(np.linalg.norm(b - a))
    if length > config.max_stroke_mm:
        warnings.append(f"{name} ({length:.1f} mm) is longer than the longest stroke drawn well "
                        f"({config.max_stroke_mm:g} mm): drawn, but expect it to bow and miss its end")  # fmt: skip
    pieces, why = plan.lines.plan(a, b, q_start=pen.joins(a))
    notes = [f"{name} {why}"] if why else []
    for k, piece in enumerate(pieces):
        if k > 0 and pen.joins(piece.start_mm) is not None:  # the next piece sets off where this one's ink ended
            piece = plan.lines.stroke(piece.start_mm, piece.end_mm, q_start=pen.joins(piece.start_mm), warm=piece)
        missed = (piece.rehearsal or {}).get("model_error_mm", 0.0)
        if missed > config.joint_path_above_mm and piece.length_mm <= config.max_joint_path_mm:
            notes.append(f"{name}: a piece the model draws {missed:.2f} mm off in one action was drawn as a joint path")
            drawn(draw_short(robot, _Directed(piece.start_mm, piece.end_mm), piece.q_start, plan.joints_for, meter))
            continue
        stroke = draw_line(robot, piece, meter)
        index = drawn(stroke)
        off = _end_error_mm(stroke)
        if off > config.max_end_error_mm:
            warnings.append(f"{name} was drawn {off:.1f} mm off its end (see strokes[{index}])")
    return warnings, notes


def arc_pieces(arc: Arc, piece_deg: float) -> list[Arc]:
    """An arc cut into equal pieces of at most piece_deg of sweep, in its own direction."""
    n = max(1, int(np.ceil(abs(arc.sweep_deg) / piece_deg - 1e-9)))
    step = arc.sweep_deg / n
    return [Arc(arc.centre_mm, arc.radius_mm, arc.start_deg + k * step, step) for k in range(n)]


class _Directed:
    """A line from a to b as drawn (perception's Line keeps a conventional direction)."""

    def __init__(self, a, b):
        self.start_mm, self.end_mm = np.asarray(a, float), np.asarray(b, float)
        self.length_mm = float(np.linalg.norm(self.end_mm - self.start_mm))


def _directed(primitive, a, b):
    return primitive if isinstance(primitive, Dot) else _Directed(a, b)


def _name(key: dict) -> str:
    return f"line {key['line']}" if "line" in key else f"arc {key['arc']}'s chord {key['chord']}"


def _end_error_mm(stroke: dict) -> float:
    """How far the drawn line's end, as the robot's camera saw it, is from the line's end (0: not seen clear of
    older ink, where it may hide)."""
    e = stroke.get("end_error_mm")
    return 0.0 if e is None else float(e)
