"""`cpgdraw write "TEXT"`: a word in the built-in font of lines and arcs, laid out on the (wide) sheet and drawn.

The text's lines and arcs (perception.text) are printed on the simulated sheet as a pattern; the robot
perceives them with its camera and draws them as `cpgdraw draw` does (one CPG action per line or arc), with
the same files.
"""

from __future__ import annotations

import argparse

import assets
from drawing import DrawConfig, draw_figure
from drawing.figure import Drawer
from drawing.output import save_drawing
from drawing.shipped import default_calibration, map_for
from perception import primitive_segments
from perception.patterns import render_primitives
from perception.primitives import Arc
from perception.text import TextLayout, text_primitives
from scripts.draw import filmed, worst_line


def run_write(args: argparse.Namespace) -> int:
    sheet_mm = tuple(args.sheet_mm)
    prims = text_primitives(args.text, sheet_mm, TextLayout(height_mm=args.height_mm), fit=args.fit)
    cmap = map_for(args.map, args.method, sheet_mm)
    with assets.run_lock(args.out), filmed(args.out, args, not args.no_video) as (film, staging):
        return write_into(args, prims, cmap, film, staging)


def write_into(args: argparse.Namespace, prims, cmap, film, staging) -> int:
    sheet_mm = tuple(args.sheet_mm)
    pattern = render_primitives(prims, sheet_mm)
    truth = primitive_segments(prims)
    drawing = draw_figure(
        pattern, sheet_mm, drawer=Drawer(cmap=cmap, calibration=default_calibration(sheet_mm)), reference=truth,
        record=film or False,
        config=DrawConfig(progress=not args.quiet, rehearse=args.rehearse, correct_starts=not args.fixed_starts),
    )  # fmt: skip
    n_arcs = sum(isinstance(p, Arc) for p in prims)
    for w in drawing.warnings:
        print(f"warning: {w}")
    for n in drawing.notes:
        print(f"note: {n}")
    save_drawing(args.out, drawing, pattern, args.text, staging)
    m = drawing.metrics_vs_figure
    print(
        f"wrote {args.text!r} in {len(prims) - n_arcs} lines and {n_arcs} arcs, {len(drawing.strokes)} strokes: "
        f"coverage "
        f"{100 * m['coverage']:.1f}%, precision {100 * m['precision']:.1f}% (within 2 mm), chamfer "
        f"{m['chamfer_mm']:.2f} mm, {worst_line(m)}; {drawing.timing_s['total']:.1f} s -> {args.out}"
    )
    return 0
