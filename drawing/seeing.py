"""What the robot is shown and what it sees: the kinds of figure, their perception, and a stroke's ink.

A figure is one of four kinds, each with its own way to primitives (lines and arcs in sheet mm):
  Picture(image)   a flat picture that covers the sheet (a PNG): printed on the simulated sheet and seen by the
                   robot's camera; a robot nobody can hand a picture perceives the picture itself
  Photo(image)     a camera photo of a sheet with its 4 blue corner markers
  Primitives(list) lines and arcs given directly (an SVG's): no perception
  OnSheet()        whatever is on the robot's sheet now, seen by its camera
The ink of a stroke is the simulator's trace where the robot is simulated (`SimulatorTruth`), else what its
camera sees of the board after the stroke (`StrokeMeter`), else (a dry run) nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from assets.errors import CpgdrawError
from drawing.arcs import given_primitives
from drawing.robot import Robot, SimulatorTruth, look
from envs.measure import mean_squared_jerk
from perception import ArcConfig, Perception, perceive, perceive_pattern
from perception.images import check_aspect
from perception.stroke_meter import StrokeMeter


@dataclass(frozen=True)
class Picture:
    """A flat picture (h, w, 3 uint8) that covers the sheet exactly."""

    image: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class Photo:
    """A camera photo (h, w, 3 uint8) of a sheet with its 4 blue corner markers."""

    image: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class Primitives:
    """Lines and arcs (perception.Line / Arc) in sheet mm, given directly."""

    items: list


@dataclass(frozen=True)
class OnSheet:
    """What is on the robot's sheet now."""


Figure = Picture | Photo | Primitives | OnSheet


def as_figure(figure) -> Figure:
    """A figure kind; an array is a Picture and None is OnSheet (the short forms of `draw_figure`)."""
    if isinstance(figure, (Picture, Photo, Primitives, OnSheet)):
        return figure
    if figure is None:
        return OnSheet()
    if isinstance(figure, np.ndarray):
        return Picture(figure)
    raise CpgdrawError(f"a figure is a Picture, Photo, Primitives, OnSheet, an image array or None; got {figure!r}")


def see(robot: Robot, figure: Figure, sheet_mm, arcs: ArcConfig | None) -> tuple[np.ndarray, Perception]:
    """(the image the figure was perceived from, its Perception) for one figure kind (arcs=None: lines only)."""
    if isinstance(figure, Primitives):
        return given_primitives(robot, figure.items, sheet_mm)
    if isinstance(figure, Photo):
        camera = np.asarray(figure.image)
        return camera, perceive(camera, sheet_mm, arcs=arcs)
    if isinstance(figure, Picture):
        check_aspect(figure.image, sheet_mm)  # a picture covers the sheet: it is never stretched onto it
        if not isinstance(robot, SimulatorTruth):  # nobody can hand a real robot a picture: perceive it flat
            p = perceive_pattern(np.asarray(figure.image), sheet_mm, arcs)
            return p.sheet_rgb, p
        robot.place_figure(np.asarray(figure.image))
    camera = look(robot)
    return camera, perceive(camera, sheet_mm, arcs=arcs)


def camera_meter(robot: Robot, camera: np.ndarray, figure: Figure) -> StrokeMeter | None:
    """For a robot that reports no ink (a real one): a meter of strokes seen by its camera, from the image of
    the sheet before the first stroke; None for a simulated robot or a dry run."""
    if isinstance(robot, SimulatorTruth) or robot.dry_run:
        return None
    before = camera if isinstance(figure, OnSheet) else look(robot)
    return StrokeMeter(before, robot.sheet_mm, px_per_mm=8.0)


NO_INK = {"trace_mm": np.zeros((0, 2)), "angle_deg": float("nan"), "length_mm": float("nan"),
          "straightness_mm": float("nan"), "joint_limit_hit": False, "jerk_m2_s6": float("nan"),
          "ink_start_mm": None, "ink_end_mm": None}  # fmt: skip


def stroke_ink(robot: Robot, meter: StrokeMeter | None, aimed_start) -> dict:
    """The stroke's ink: trace_mm, angle, length, straightness, jerk and its two ends (sheet mm)."""
    if isinstance(robot, SimulatorTruth) and robot.last_stroke is not None:
        truth = robot.last_stroke
        t = np.reshape(truth["trace_mm"], (-1, 2))
        ends = (t[0].tolist(), t[-1].tolist()) if len(t) >= 2 else (None, None)
        jerk = mean_squared_jerk(t, robot.control_dt_s)
        return {**truth, "jerk_m2_s6": jerk, "ink_start_mm": ends[0], "ink_end_mm": ends[1]}
    if meter is None:
        return dict(NO_INK)
    seen = meter.measure(look(robot), aimed_start)
    d = seen.end_mm - seen.start_mm
    rel = seen.points_mm - seen.start_mm
    off = np.abs(d[0] * rel[:, 1] - d[1] * rel[:, 0]) / max(seen.length_mm, 1e-9)
    found = bool(np.isfinite(seen.length_mm))
    return {
        "trace_mm": seen.points_mm,  # the new ink's pixels, in no order
        "angle_deg": seen.angle_deg,
        "length_mm": seen.length_mm,
        "straightness_mm": float(off.max()) if len(off) else float("nan"),  # includes half the ink's width
        "joint_limit_hit": False,
        "jerk_m2_s6": float("nan"),  # a camera sees no motion
        # the seen line's ends, the one nearer the aimed start first (the board's ink, through the markers)
        "ink_start_mm": seen.start_mm.tolist() if found else None,
        "ink_end_mm": seen.end_mm.tolist() if found else None,
    }
