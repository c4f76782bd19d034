"""Arcs in a drawing (NaoDrawArc-v0): primitives handed over, the direction an arc runs, one arc stroke."""

from __future__ import annotations

import time

import numpy as np

from drawing.robot import CPGArcAction, Robot, SimulatorTruth, move_to_start
from envs.arc_measure import chamfer_mm, fit_circle, swept_deg
from envs.kinematics import ROLL_HIGH, ROLL_LOW
from envs.scene import to_frame
from perception import Arc, Line, Perception
from transfer.arc_map import ArcMap


def oriented(p, a: np.ndarray):
    """An arc that runs from point a (itself or reversed); a line as it is."""
    if isinstance(p, Arc) and np.linalg.norm(p.start_mm - a) > np.linalg.norm(p.end_mm - a):
        return p.reversed()
    return p


def given_primitives(robot: Robot, primitives: list, sheet_mm) -> tuple[np.ndarray, Perception]:
    """Primitives handed over (an SVG's): rendered on the sheet for the film, a Perception without camera."""
    from perception.patterns import render_primitives

    picture = render_primitives(primitives, sheet_mm)
    if isinstance(robot, SimulatorTruth):
        robot.place_figure(picture)
    lines = [p for p in primitives if isinstance(p, Line)]
    arcs = [p for p in primitives if isinstance(p, Arc)]
    empty = np.zeros(picture.shape[:2], bool)
    return picture, Perception(np.zeros((4, 2)), None, picture, empty, empty, lines, arcs)


def draw_arc(robot, arc_map: ArcMap, cal, sheet_mm, cal_sheet, arc: Arc, stroke_ink) -> dict:
    """One arc: start joints and the arc's joint path from the calibration, one NaoDrawArc-v0 action.
    stroke_ink(aimed_start) -> the stroke's ink (drawing.seeing: simulator truth, or the camera). The stroke's
    record has its planning time in plan_s and its drawing time in draw_s."""
    t0 = time.perf_counter()

    def joints_for(p_mm):
        return cal.joints_for(to_frame(p_mm, sheet_mm, cal_sheet), extrapolate=True)

    start = np.asarray(arc.start_mm, float)
    q_start = joints_for(start)
    # the dynamics numbers where the map learned them (its own sheet's frame); the path on this sheet
    params = arc_map.params_at(to_frame(start, sheet_mm, arc_map.sheet_mm))
    arc_program = arc_map.program_for(arc.target())  # a long arc slower
    alphas = arc_map.plan(start, arc.target(), joints_for, params=params, program=arc_program)
    program = CPGArcAction(tuple(float(v) for v in alphas), arc_program)
    plan_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    robot.pen_up()
    move_to_start(robot, np.clip(q_start, ROLL_LOW, ROLL_HIGH), program)
    robot.pen_down()
    q_down = np.asarray(robot.joint_angles(), float)
    log = robot.stroke(program)
    q_end = np.asarray(robot.joint_angles(), float)
    draw_s = time.perf_counter() - t0
    ink = stroke_ink(start)
    trace = np.asarray(ink["trace_mm"], float).reshape(-1, 2)
    target = arc.points(400)
    out = {"kind": "arc", "target_arc": arc.to_dict(), "alphas": list(program.alphas),
           "start_joint_rad": q_start.tolist(), "trace_mm": trace.tolist(), "commands": log.commands,
           "plan_s": plan_s, "draw_s": draw_s, "joint_limit_hit": bool(ink["joint_limit_hit"]),
           "start_encoder_rad": q_down.tolist(), "end_encoder_rad": q_end.tolist()}  # fmt: skip
    if len(trace) >= 3:
        centre, radius = fit_circle(trace)  # a camera's ink is unordered pixels: no sweep from it
        out.update(centre_mm=centre.tolist(), radius_mm=radius, chamfer_mm=chamfer_mm(trace, target),
                   jerk_m2_s6=ink["jerk_m2_s6"])  # fmt: skip
        if np.isfinite(ink["jerk_m2_s6"]):  # the simulator's time-ordered trace
            out["sweep_deg"] = swept_deg(trace, centre)
            out["start_error_mm"] = float(np.linalg.norm(trace[0] - arc.start_mm))
            out["ink_start_mm"], out["ink_end_mm"] = trace[0].tolist(), trace[-1].tolist()
            out["end_error_mm"] = float(np.linalg.norm(trace[-1] - arc.end_mm))
    return out
