"""Dots and short strokes: what one CPG action is too coarse for, drawn as a short joint move with the pen down.

A dot (`perception.primitives.Dot`) is the pen put down and lifted where it is: the start posture held for
DOT_S. A stroke shorter than `DrawConfig.min_stroke_mm` (a script font's hook, a rounded corner's chord, an
arc of a radius under the arc map's 3 mm) is a joint path: the calibration's joints for points every
PATH_STEP_MM along it, shifted to start where the stroke starts, reached under a minimum-jerk law in
MOVE_S and held for SETTLE_S, sent as NAOqi-style keyframes (`JointTrajectory`, hold=False). Against a
small CPG action (the map extrapolated under its shortest learned lines, rehearsed) the joint move drew the
icons' and fonts' 0.5-3 mm strokes better: docs/quality.md, "Short strokes".

Every stroke here is drawn and measured by the one executor (`robots.executor`): what decides is what the
robot sensed; a simulated robot's physics ink is kept under "truth", for evaluation only.
"""

from __future__ import annotations

import time

import numpy as np

from cpgdraw.envs.kinematics import ROLL_HIGH, ROLL_LOW
from cpgdraw.perception.primitives import Arc, Dot, primitive_points
from cpgdraw.robots.executor import execute_stroke, seen_line
from cpgdraw.robots.protocol import JointTrajectory, Robot

DOT_S = 0.2  # the pen rests this long where it lands (its ink is a dot of the pen's width)
MOVE_S, SETTLE_S = 0.45, 0.15  # a short stroke's motion, then a rest for the servos to arrive
MAX_SPEED_MM_S = 8.0  # a longer joint path (a chain of short pieces) is timed slower, in steps of TIME_STEP_S
TIME_STEP_S = 0.25
JOIN_TOL_MM = 0.05  # pieces of one path whose ends lie this close are one chain
MAX_CHAIN_MM = 12.0
PATH_STEP_MM = 0.25
KEYFRAME_S = 0.02  # NAOqi's motion cycle: a keyframe every 20 ms


def minimum_jerk(x: np.ndarray) -> np.ndarray:
    """Progress 0 -> 1 at normalised times x in [0, 1]: 10x^3 - 15x^4 + 6x^5."""
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10 - 15 * x + 6 * x**2)


def move_s_for(length_mm: float) -> float:
    """How long a joint path of this length takes: MOVE_S, or slower for a long chain (steps of TIME_STEP_S)."""
    return max(MOVE_S, float(np.ceil(length_mm / MAX_SPEED_MM_S / TIME_STEP_S - 1e-9)) * TIME_STEP_S)


def joint_path_program(q_path: np.ndarray, move_s: float = MOVE_S) -> JointTrajectory:
    """Keyframes every KEYFRAME_S that run along joint path q_path (k, 2) rad (its first row: where the arm
    is) under a minimum-jerk law in move_s, then hold its last row for SETTLE_S (k = 1: a dot, held DOT_S)."""
    q = np.asarray(q_path, float).reshape(-1, 2)
    if len(q) == 1:
        return JointTrajectory(np.array([DOT_S]), q.copy(), DOT_S, 1, hold=False)
    times = np.arange(1, int(round(move_s / KEYFRAME_S)) + 1) * KEYFRAME_S
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    along = minimum_jerk(times / move_s) * s[-1] if s[-1] > 0 else np.zeros_like(times)
    targets = np.column_stack([np.interp(along, s, q[:, j]) for j in range(2)])
    return JointTrajectory(times, np.clip(targets, ROLL_LOW, ROLL_HIGH), move_s + SETTLE_S, len(times), hold=False)


class ShortPath:
    """A run of short pieces of one path (lines and small arcs that meet end to start), drawn as one joint path:
    its points (k, 2) mm in drawing order, and the keys of the pieces it is made of."""

    def __init__(self, points_mm: np.ndarray, parts: list):
        self.points_mm, self.parts = np.asarray(points_mm, float).reshape(-1, 2), list(parts)

    @property
    def start_mm(self) -> np.ndarray:
        return self.points_mm[0]

    @property
    def end_mm(self) -> np.ndarray:
        return self.points_mm[-1]

    @property
    def length_mm(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.points_mm, axis=0), axis=1)))

    def points(self, n: int) -> np.ndarray:
        """n points evenly along it."""
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.points_mm, axis=0), axis=1))])
        at = np.linspace(0.0, s[-1], n)
        return np.column_stack([np.interp(at, s, self.points_mm[:, j]) for j in range(2)])

    def from_end(self, a) -> ShortPath:
        """Itself, or reversed to run from point a."""
        if np.linalg.norm(self.end_mm - a) < np.linalg.norm(self.start_mm - a):
            return ShortPath(self.points_mm[::-1], self.parts[::-1])
        return self


def chained(items: list, keys: list[dict], min_mm: float) -> tuple[list, list[dict]]:
    """The items to draw with each run of two or more short pieces (Line or Arc under min_mm) that meet end to
    start, where no third piece meets them, replaced by one ShortPath of at most MAX_CHAIN_MM (its key lists its
    pieces' keys under "parts"); the other items and keys as they are."""
    short = [k for k, p in enumerate(items) if not isinstance(p, Dot) and p.length_mm < min_mm]
    ends = {k: (np.asarray(items[k].start_mm, float), np.asarray(items[k].end_mm, float)) for k in short}
    every_end = np.array([e for p in items for e in (p.start_mm, p.end_mm)], float).reshape(-1, 2)

    def meeting(point) -> int:  # how many piece ends (of any length) lie at a point
        return int(np.sum(np.linalg.norm(every_end - point, axis=1) < JOIN_TOL_MM))

    used, out_items, out_keys, chain_of = set(), [], [], {}
    for k in short:
        if k in used:
            continue
        run = _run_from(k, short, ends, used, meeting)
        if len(run) >= 2:
            for m, _ in run:
                chain_of[m] = run
    done = set()
    for k, (p, key) in enumerate(zip(items, keys)):
        if k in done:
            continue
        if k not in chain_of:
            out_items.append(p)
            out_keys.append(key)
            continue
        run = chain_of[k]
        done |= {m for m, _ in run}
        pts = [_piece_points(items[m], rev) for m, rev in run]
        out_items.append(ShortPath(np.vstack([pts[0]] + [q[1:] for q in pts[1:]]), [keys[m] for m, _ in run]))
        out_keys.append({"parts": [keys[m] for m, _ in run]})
    return out_items, out_keys


def _run_from(k, short, ends, used, meeting) -> list[tuple[int, bool]]:
    """A chain of short pieces through piece k: [(index, reversed)] in path order, within MAX_CHAIN_MM."""
    used.add(k)
    run, length = [(k, False)], _length(ends[k])
    for forward in (True, False):
        tip = ends[k][1] if forward else ends[k][0]
        while meeting(tip) == 2 and length < MAX_CHAIN_MM:
            nxt = next(((m, e) for m in short if m not in used for e in (0, 1)
                        if np.linalg.norm(ends[m][e] - tip) < JOIN_TOL_MM), None)  # fmt: skip
            if nxt is None or length + _length(ends[nxt[0]]) > MAX_CHAIN_MM:
                break
            m, e = nxt
            used.add(m)
            length += _length(ends[m])
            rev = (e == 1) if forward else (e == 0)  # forward: it must start at the tip; backward: end there
            run = run + [(m, rev)] if forward else [(m, rev)] + run
            tip = ends[m][1 - e]
    return run


def _length(ends) -> float:
    return float(np.linalg.norm(ends[1] - ends[0]))


def _piece_points(p, rev: bool) -> np.ndarray:
    n = max(2, int(np.ceil(p.length_mm / PATH_STEP_MM)) + 1)
    pts = p.points(n) if isinstance(p, Arc) else primitive_points(p, n)
    return pts[::-1] if rev else pts


def short_path(primitive, q_start: np.ndarray, joints_for) -> np.ndarray:
    """The joint path (k, 2) rad of a dot or short stroke: the calibration's joints along it (`joints_for`:
    sheet mm (n, 2) -> rad), starting at q_start (a join: where the last stroke ended) and bending back to the
    calibration's by its end, so that a chain of joined strokes does not carry one's error into the next."""
    if isinstance(primitive, Dot):
        return np.asarray(q_start, float).reshape(1, 2)
    n = max(2, int(np.ceil(primitive.length_mm / PATH_STEP_MM)) + 1)
    pts = primitive.points(n) if isinstance(primitive, (Arc, ShortPath)) else primitive_points(primitive, n)
    q = np.asarray(joints_for(pts), float).reshape(-1, 2)
    fade = np.linspace(1.0, 0.0, len(q))[:, None]
    return q + fade * (np.asarray(q_start, float) - q[0])


def draw_short(robot: Robot, primitive, q_start: np.ndarray, joints_for, meter) -> dict:
    """One dot or short stroke (a Line from start_mm to end_mm, or an Arc), drawn from q_start and measured
    by the executor: its stroke record (result.json's "strokes"; the camera's measures on top, a simulated
    robot's physics ink under "truth")."""
    t0 = time.perf_counter()
    a, b = np.asarray(primitive.start_mm, float), np.asarray(primitive.end_mm, float)
    program = joint_path_program(short_path(primitive, q_start, joints_for), move_s_for(primitive.length_mm))
    plan_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    done = execute_stroke(robot, np.clip(q_start, ROLL_LOW, ROLL_HIGH), program, meter, a)
    seen = seen_line(done.seen)
    kind = "dot" if isinstance(primitive, Dot) else "short"
    if kind == "dot" and seen["ink_start_mm"] is not None and seen["ink_end_mm"] is not None:
        centre = np.mean(np.reshape(seen["trace_mm"], (-1, 2)), axis=0).tolist()  # where the pen was: the blob's
        seen = {**seen, "ink_start_mm": centre, "ink_end_mm": centre}  # middle, not its rim's two far pixels
    ends = [None if e is None else np.asarray(e, float) for e in (seen["ink_start_mm"], seen["ink_end_mm"])]
    stroke = {"kind": kind, "target_start_mm": a.tolist(), "target_end_mm": b.tolist(),
              "start_joint_rad": np.asarray(q_start, float).tolist(), "trace_mm": np.asarray(seen["trace_mm"]).tolist(),
              "length_mm": seen["length_mm"], "commands": done.commands, "plan_s": plan_s,
              "draw_s": time.perf_counter() - t0, "start_encoder_rad": done.q_down.tolist(),
              "end_encoder_rad": done.q_end.tolist(), "ink_start_mm": seen["ink_start_mm"],
              "ink_end_mm": seen["ink_end_mm"], **_end_errors(ends[0], ends[1], a, b, kind)}  # fmt: skip
    if done.truth is not None:
        t = np.reshape(done.truth["trace_mm"], (-1, 2))
        ink = (t[0], t[-1]) if len(t) else (None, None)
        if kind == "dot" and len(t):
            ink = (t.mean(axis=0), t.mean(axis=0))
        stroke["truth"] = {**done.truth, "trace_mm": t.tolist(), **_end_errors(*ink, a, b, kind),
                           "ink_start_mm": None if ink[0] is None else ink[0].tolist(),
                           "ink_end_mm": None if ink[1] is None else ink[1].tolist()}  # fmt: skip
    return stroke


def _end_errors(start, end, a, b, kind: str) -> dict:
    """How far the ink's ends are from the stroke's (a dot's: both from its point)."""
    return {"start_error_mm": None if start is None else float(np.linalg.norm(start - a)),
            "end_error_mm": None if end is None else float(np.linalg.norm(end - b))}  # fmt: skip
