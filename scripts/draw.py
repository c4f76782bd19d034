"""`cpgdraw draw`: show the robot a figure; it perceives the lines and draws each with one CPG stroke.

The work is `drawing.draw_figure`; this module reads the inputs and writes result.json, the videos and
the pictures. Every file is written to a temporary name and moved into place at the end, so an
interrupted run leaves the folder as it was.
"""

from __future__ import annotations

import argparse
import shutil
from contextlib import contextmanager
from pathlib import Path

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing import draw_figure
from cpgdraw.drawing.figure import DrawConfig, Drawer, draw_builtin
from cpgdraw.drawing.output import VIDEO_FPS, save_drawing
from cpgdraw.drawing.seeing import Photo, Picture, Primitives
from cpgdraw.drawing.shipped import default_calibration, map_for
from cpgdraw.perception.calibration import Calibration
from cpgdraw.perception.images import read_image
from cpgdraw.perception.patterns import builtin_figure
from cpgdraw.perception.svg import read_svg, svg_reference
from cpgdraw.robots import FilmConfig, SimRobot
from cpgdraw.scripts.runs import robot_spec
from cpgdraw.transfer.arc_map import ArcMap

__all__ = ["filmed", "run_draw", "save_drawing", "worst_line"]  # save_drawing: drawing.output's


@contextmanager
def filmed(out: Path, args: argparse.Namespace, video: bool = True):
    """(the film's config, streaming into a staging folder beside `out`, or None; that folder) for one
    drawing that `save_drawing` publishes into `out`; the folder goes if the drawing fails."""
    staging = assets.new_staging(Path(out))
    try:
        film = FilmConfig(width=args.width, height=args.height, fps=VIDEO_FPS, folder=str(staging)) if video else None
        yield film, staging
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def run_draw(args: argparse.Namespace) -> int:
    given = [x for x in (args.pattern, args.figure, args.photo) if x is not None]
    if len(given) != 1:
        raise CpgdrawError("give one of PATTERN.png, --figure NAME or --photo PHOTO")
    with assets.run_lock(args.out), filmed(args.out, args, not args.no_video) as (film, staging):
        return draw_into(args, film, staging)


def draw_into(args: argparse.Namespace, film: FilmConfig | None, staging: Path) -> int:
    calibration = Calibration.load(args.calibration) if args.calibration else default_calibration(args.sheet_mm)
    drawer = Drawer(args.controller, map_for(args.map, args.method, args.sheet_mm), calibration,
                    arc_map=None if args.arc_map is None else ArcMap.load(args.arc_map))  # fmt: skip
    robot, spec = None, robot_spec(args)
    if args.robot is not None:  # a NAO over NAOqi: no film (nobody films a real robot from inside), camera ink
        from cpgdraw.robots.naoqi_robot import NaoqiRobot

        if spec is not None or args.fit:
            raise CpgdrawError("--robot URL takes neither --robot-seed nor --fit")
        robot = NaoqiRobot(args.robot, tuple(args.sheet_mm), dry_run=args.dry_run)
    elif args.dry_run:
        raise CpgdrawError("--dry-run needs --robot URL")
    elif spec is not None:  # a variant: the robot is made here, with the film
        if args.fit:
            raise CpgdrawError("--fit is for the nominal robot; a variant draws on its 60 x 60 mm sheet")
        robot = SimRobot(tuple(args.sheet_mm), robot=spec, film=film)
    sheet_mm = tuple(args.sheet_mm)
    config = DrawConfig(curves=args.curves, progress=not args.quiet, rehearse=args.rehearse,
                        correct_starts=not args.fixed_starts, fit=args.fit)  # fmt: skip
    options = dict(robot=robot, drawer=drawer, config=config)
    if args.figure is not None:
        pattern = builtin_figure(args.figure, sheet_mm)[0]  # an unknown name fails before any work
        drawing = draw_builtin(args.figure, sheet_mm, film=film, **options)
    elif args.pattern is not None and args.pattern.suffix.lower() == ".svg":
        prims = read_svg(args.pattern, sheet_mm)  # paths straight into lines and arcs: no perception
        figure = Primitives(prims, reference=svg_reference(args.pattern, sheet_mm))  # scored against the file
        drawing = draw_figure(figure, sheet_mm, record=film, **options)
        pattern = drawing.camera
    elif args.photo is not None:
        drawing = draw_figure(Photo(read_image(args.photo)), sheet_mm, record=film, **options)
        pattern = drawing.perception.sheet_rgb
    else:
        pattern = read_image(args.pattern)
        drawing = draw_figure(Picture(pattern), sheet_mm, record=film, **options)
    for w in drawing.warnings:
        print(f"warning: {w}")
    for n in drawing.notes:
        print(f"note: {n}")
    save_drawing(args.out, drawing, pattern, args.figure, staging)
    m = drawing.metrics
    print(
        f"drew {len(drawing.lines)} lines and {len(drawing.perception.arcs)} arcs in {len(drawing.strokes)} strokes: "
        f"coverage {100 * m['coverage']:.1f}%, precision "
        f"{100 * m['precision']:.1f}% (within 2 mm), chamfer {m['chamfer_mm']:.2f} mm, {worst_line(m)}; "
        f"{drawing.timing_s['total']:.1f} s"
    )
    written = sorted(p.name for p in args.out.iterdir() if p.is_file())
    print(f"wrote {', '.join(written)} in {args.out}")
    return 0


def worst_line(m: dict) -> str:
    """The summary's worst places: p95 and max distance, and the strokes that landed over 1 mm off."""
    text = f"p95 {m['p95_mm']:.2f} mm, max {m['max_mm']:.2f} mm"
    if m.get("strokes_off"):
        text += f"; {m['strokes_off']} stroke(s) start or end over 1 mm off (see result.json)"
    return text
