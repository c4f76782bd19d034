"""What the robot is shown and what it sees: the kinds of figure, their perception, and a stroke's ink.

A figure is one of four kinds, each with its own way to primitives (lines and arcs in sheet mm):
  Picture(image)   a flat picture that covers the sheet (a PNG): printed on the simulated sheet and seen by the
                   robot's camera; a robot nobody can hand a picture perceives the picture itself
  Photo(image)     a camera photo of a sheet with its 4 blue corner markers
  Primitives(list) lines and arcs given directly (an SVG's): no perception
  OnSheet()        whatever is on the robot's sheet now, seen by its camera
The ink of a stroke is what the robot's camera sees of the board after it (`camera_meter`, a `StrokeMeter`),
on every robot; a simulated robot's physics trace is kept beside it for evaluation only (`robots.executor`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing.arcs import given_primitives
from cpgdraw.perception import ArcConfig, Perception, perceive, perceive_pattern
from cpgdraw.perception.images import check_aspect
from cpgdraw.perception.stroke_meter import StrokeMeter
from cpgdraw.robots.protocol import Robot, SimulatorTruth, look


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
    """Lines and arcs (perception.Line / Arc) in sheet mm, given directly; `reference`: the figure they were read
    from, which the drawing is scored against (an SVG file's own geometry: `perception.svg.svg_reference`;
    None: the items themselves)."""

    items: list
    reference: object | None = field(default=None, repr=False)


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
    """A meter of the strokes the robot's camera will see, from its image of the sheet before the first stroke
    (every robot, simulated or not: what decides is what the robot senses); None for a dry run."""
    if robot.dry_run:
        return None
    before = camera if isinstance(figure, OnSheet) else look(robot)
    return StrokeMeter(before, robot.sheet_mm, px_per_mm=8.0)
