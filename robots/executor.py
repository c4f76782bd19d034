"""The one stroke executor of drawing and of learning: what a stroke is on any `Robot`, and what is measured of it.

A stroke is: the pen lifted, the arm to its start with the gear play taken up (`move_to_start`), the pen
down, the encoders read, the motor program, the encoders read, then (with a meter) a look at the board. What
it returns is what the robot sensed: the encoders at pen-down and at the end, and the camera's view of the new
ink (`perception.StrokeMeter`). Everything that decides (start corrections, fine-tuning, rehearsal aims,
placement, wipes, warnings) reads only that.

Where the robot is simulated (`SimulatorTruth`), the physics' ink of the stroke is recorded beside it as
`truth`, for evaluation only: the protocol-only test (tests/drawing/test_honest.py) holds a robot that offers
nothing but the `Robot` protocol to the same decisions, to 1e-9.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.envs.arc_measure import fit_circle
from cpgdraw.envs.measure import mean_squared_jerk
from cpgdraw.perception.stroke_meter import SeenStroke, StrokeMeter
from cpgdraw.robots.protocol import MotorProgram, Robot, SimulatorTruth, look, move_to_start


@dataclass(frozen=True)
class Executed:
    """One stroke as executed: commands sent, the encoders (2,) rad at pen-down and at the stroke's end, the
    camera's measure of its ink (None: no meter, a dry run), and the physics' ink (None: not simulated)."""

    commands: int
    q_down: np.ndarray
    q_end: np.ndarray
    seen: SeenStroke | None
    truth: dict | None


def execute_stroke(robot: Robot, q_start, program: MotorProgram, meter: StrokeMeter | None, aimed_start_mm) -> Executed:
    """Draw one stroke from q_start and measure it with the robot's senses (`meter`: its camera's view of the
    board, looked at after the stroke with the arm out of view; the pen is left up)."""
    robot.pen_up()
    move_to_start(robot, q_start, program)
    robot.pen_down()
    q_down = np.asarray(robot.joint_angles(), float)
    log = robot.stroke(program)
    q_end = np.asarray(robot.joint_angles(), float)
    truth = _truth(robot)
    seen = None
    if meter is not None and not robot.dry_run:
        seen = meter.measure(look(robot), aimed_start_mm)
    else:
        robot.pen_up()
    return Executed(log.commands, q_down, q_end, seen, truth)


def _truth(robot: Robot) -> dict | None:
    """The physics' ink of the last stroke (time-ordered trace, measures, jerk), for evaluation only."""
    if not isinstance(robot, SimulatorTruth) or robot.last_stroke is None:
        return None
    t = np.reshape(robot.last_stroke["trace_mm"], (-1, 2))
    keys = ("angle_deg", "length_mm", "straightness_mm", "joint_limit_hit")
    return {"trace_mm": t, **{k: robot.last_stroke[k] for k in keys},
            "jerk_m2_s6": mean_squared_jerk(t, robot.control_dt_s)}  # fmt: skip


NO_INK = {"trace_mm": np.zeros((0, 2)), "angle_deg": float("nan"), "length_mm": float("nan"),
          "straightness_mm": float("nan"), "ink_start_mm": None, "ink_end_mm": None}  # fmt: skip


def seen_line(seen: SeenStroke | None) -> dict:
    """A stroke's ink as the camera saw it, as a line: its pixels (in no order), angle, length, straightness
    (the farthest pixel from the seen line: it includes half the ink's width) and its two ends, the one nearer
    the aimed start first (None where no ink was seen, or where it lies on older ink that may hide it)."""
    if seen is None or not (np.isfinite(seen.length_mm) and seen.length_mm > 0):
        return {**NO_INK, "trace_mm": np.zeros((0, 2)) if seen is None else seen.points_mm}
    d = seen.end_mm - seen.start_mm
    rel = seen.points_mm - seen.start_mm
    off = np.abs(d[0] * rel[:, 1] - d[1] * rel[:, 0]) / max(seen.length_mm, 1e-9)
    return {"trace_mm": seen.points_mm, "angle_deg": seen.angle_deg, "length_mm": seen.length_mm,
            "straightness_mm": float(off.max()) if len(off) else float("nan"),
            "ink_start_mm": seen.start_mm.tolist() if seen.start_clear else None,
            "ink_end_mm": seen.end_mm.tolist() if seen.end_clear else None}  # fmt: skip


def seen_arc_ends(points_mm: np.ndarray, aimed_start_mm) -> tuple[np.ndarray, np.ndarray] | None:
    """The two ends of an arc's ink seen as unordered pixels: the pixels on either side of the widest gap in
    their angles about the fitted circle's centre, the one nearer the aimed start first; None for too little
    ink or a closed circle (no gap wider than 20 deg)."""
    pts = np.reshape(points_mm, (-1, 2))
    if len(pts) < 8:
        return None
    centre, _ = fit_circle(pts)
    if not np.all(np.isfinite(centre)):
        return None
    angle = np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0])
    order = np.argsort(angle)
    gaps = np.diff(np.concatenate([angle[order], [angle[order[0]] + 2 * np.pi]]))
    k = int(np.argmax(gaps))
    if gaps[k] < np.radians(20.0):
        return None
    a, b = pts[order[(k + 1) % len(pts)]], pts[order[k]]
    aimed = np.asarray(aimed_start_mm, float)
    return (a, b) if np.linalg.norm(a - aimed) <= np.linalg.norm(b - aimed) else (b, a)
