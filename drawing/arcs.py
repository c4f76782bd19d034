"""Arcs in a drawing (NaoDrawArc-v0): primitives handed over, the direction an arc runs, one arc stroke."""

from __future__ import annotations

import time

import numpy as np

from cpgdraw.envs.arc_measure import chamfer_mm, fit_circle, swept_deg
from cpgdraw.envs.kinematics import ROLL_HIGH, ROLL_LOW
from cpgdraw.envs.scene import to_frame
from cpgdraw.perception import Arc, Line, Perception
from cpgdraw.perception.primitives import Dot
from cpgdraw.robots.executor import execute_stroke, seen_arc_ends
from cpgdraw.robots.protocol import CPGArcAction, Robot, SimulatorTruth
from cpgdraw.transfer.arc_map import ArcMap


def oriented(p, a: np.ndarray):
    """An arc that runs from point a (itself or reversed); a line as it is."""
    if isinstance(p, Arc) and np.linalg.norm(p.start_mm - a) > np.linalg.norm(p.end_mm - a):
        return p.reversed()
    return p


def given_primitives(robot: Robot, primitives: list, sheet_mm) -> tuple[np.ndarray, Perception]:
    """Primitives handed over (an SVG's): rendered on the sheet for the film, a Perception without camera."""
    from cpgdraw.perception.patterns import render_primitives

    picture = render_primitives(primitives, sheet_mm)
    if isinstance(robot, SimulatorTruth):
        robot.place_figure(picture)
    lines = [p for p in primitives if isinstance(p, Line)]
    arcs = [p for p in primitives if isinstance(p, Arc)]
    dots = [p for p in primitives if isinstance(p, Dot)]
    empty = np.zeros(picture.shape[:2], bool)
    return picture, Perception(np.zeros((4, 2)), None, picture, empty, empty, lines, arcs, dots)


def draw_arc(robot, arc_map: ArcMap, cal, sheet_mm, cal_sheet, arc: Arc, meter, q_start=None) -> dict:
    """One arc: start joints and the arc's joint path from the calibration, one NaoDrawArc-v0 action, drawn
    and measured by the one executor (`robots.executor`: the camera's `meter`, or None for a dry run).
    q_start: the joints to start from (a join: where the last stroke's encoders ended); the path then sets off
    from there and bends back to the calibration's by the arc's end, so that offsets do not add up. The
    top-level measures are the camera's (its ink is unordered pixels: a circle fitted, the ends across the
    widest gap); a simulated robot's physics ink is kept apart under "truth". The stroke's record has its
    planning time in plan_s and its drawing and looking time in draw_s."""
    t0 = time.perf_counter()

    def joints_for(p_mm):
        return cal.joints_for(to_frame(p_mm, sheet_mm, cal_sheet), extrapolate=True)

    start = np.asarray(arc.start_mm, float)
    q_cal = joints_for(start)
    if q_start is not None:
        offset = np.asarray(q_start, float) - q_cal
        calibrated = joints_for

        def joints_for(p_mm):  # the offset at the start, fading along the arc to none at its end
            return calibrated(p_mm) + np.outer(1.0 - _progress(arc, p_mm), offset).reshape(np.shape(p_mm))

    q_start = q_cal if q_start is None else np.asarray(q_start, float)
    # the dynamics numbers where the map learned them (its own sheet's frame); the path on this sheet
    params = arc_map.params_at(to_frame(start, sheet_mm, arc_map.sheet_mm))
    arc_program = arc_map.program_for(arc.target())  # a long arc slower
    alphas = arc_map.plan(start, arc.target(), joints_for, params=params, program=arc_program)
    program = CPGArcAction(tuple(float(v) for v in alphas), arc_program)
    plan_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    done = execute_stroke(robot, np.clip(q_start, ROLL_LOW, ROLL_HIGH), program, meter, start)
    draw_s = time.perf_counter() - t0
    pixels = np.zeros((0, 2)) if done.seen is None else np.asarray(done.seen.points_mm, float).reshape(-1, 2)
    out = {"kind": "arc", "target_arc": arc.to_dict(), "alphas": list(program.alphas),
           "start_joint_rad": q_start.tolist(), "trace_mm": pixels.tolist(), "commands": done.commands,
           "plan_s": plan_s, "draw_s": draw_s, "start_encoder_rad": done.q_down.tolist(),
           "end_encoder_rad": done.q_end.tolist(), **_arc_measures(pixels, arc, ordered=False)}  # fmt: skip
    if done.truth is not None:
        trace = np.reshape(done.truth["trace_mm"], (-1, 2))
        out["truth"] = {"trace_mm": trace.tolist(), "joint_limit_hit": bool(done.truth["joint_limit_hit"]),
                        "jerk_m2_s6": done.truth["jerk_m2_s6"], **_arc_measures(trace, arc, ordered=True)}  # fmt: skip
    return out


def _progress(arc: Arc, p_mm) -> np.ndarray:
    """How far along the arc (0 at its start, 1 at its end) points (..., 2) mm near it are, by their angle (a
    point just outside it counts as the end it is nearer)."""
    p = np.reshape(p_mm, (-1, 2)) - np.asarray(arc.centre_mm)
    sign, sweep = np.sign(arc.sweep_deg) or 1.0, abs(arc.sweep_deg)
    turned = (sign * (np.degrees(np.arctan2(p[:, 1], p[:, 0])) - arc.start_deg)) % 360.0
    past = np.where(turned - sweep < 360.0 - turned, 1.0, 0.0)
    return np.where(turned <= sweep, turned / max(sweep, 1e-9), past)


def _arc_measures(ink: np.ndarray, arc: Arc, ordered: bool) -> dict:
    """Circle, chamfer against the target arc and the ends of an arc's ink: a time-ordered trace (the physics')
    has its own first and last points and sweep; camera pixels have the ends across their widest gap."""
    if len(ink) < 3:
        return {"ink_start_mm": None, "ink_end_mm": None}
    centre, radius = fit_circle(ink)
    out = {"centre_mm": centre.tolist(), "radius_mm": radius, "chamfer_mm": chamfer_mm(ink, arc.points(400))}
    if ordered:
        out["sweep_deg"] = swept_deg(ink, centre)
        ends = (ink[0], ink[-1])
    else:
        ends = seen_arc_ends(ink, arc.start_mm)
    if ends is None:
        return {**out, "ink_start_mm": None, "ink_end_mm": None}
    return {**out, "ink_start_mm": ends[0].tolist(), "ink_end_mm": ends[1].tolist(),
            "start_error_mm": float(np.linalg.norm(ends[0] - arc.start_mm)),
            "end_error_mm": float(np.linalg.norm(ends[1] - arc.end_mm))}  # fmt: skip
