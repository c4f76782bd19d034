"""`cpgdraw write "TEXT"`: a text in a Hershey font or the built-in one, laid out on the (wide) sheet and drawn.

--font builtin (the default): the built-in font of lines and arcs (perception.text), printed on the simulated
sheet as a pattern that the robot perceives with its camera and draws as `cpgdraw draw` does. --font NAME: a
Hershey font (perception.hershey: futural, scripts, cursive, gothiceng, ...), its glyph strokes cut into
lines, arcs and dots and handed over as an SVG's are; the drawing is scored against the glyph strokes
themselves. Both write the same files as `cpgdraw draw`.
"""

from __future__ import annotations

import argparse

from cpgdraw import assets
from cpgdraw.drawing import DrawConfig, Primitives, draw_figure
from cpgdraw.drawing.figure import Drawer
from cpgdraw.drawing.output import save_drawing
from cpgdraw.drawing.shipped import default_calibration, map_for
from cpgdraw.perception import primitive_segments
from cpgdraw.perception.hershey import hershey_primitives, hershey_reference, hershey_strokes
from cpgdraw.perception.patterns import render_primitives
from cpgdraw.perception.primitives import Arc, Dot
from cpgdraw.perception.text import TextLayout, text_primitives
from cpgdraw.scripts.draw import filmed, worst_line

BUILTIN = "builtin"


def run_write(args: argparse.Namespace) -> int:
    sheet_mm = tuple(args.sheet_mm)
    if args.font == BUILTIN:
        prims = text_primitives(args.text, sheet_mm, TextLayout(height_mm=args.height_mm), fit=args.fit)
        figure, reference = render_primitives(prims, sheet_mm), primitive_segments(prims)
    else:
        strokes = hershey_strokes(args.text, args.font, sheet_mm, args.height_mm, fit=args.fit)
        prims = hershey_primitives(strokes)
        figure, reference = Primitives(prims, reference=hershey_reference(strokes)), None
    cmap = map_for(args.map, args.method, sheet_mm)
    with assets.run_lock(args.out), filmed(args.out, args, not args.no_video) as (film, staging):
        return write_into(args, prims, figure, reference, cmap, film, staging)


def write_into(args: argparse.Namespace, prims, figure, reference, cmap, film, staging) -> int:
    sheet_mm = tuple(args.sheet_mm)
    drawing = draw_figure(
        figure, sheet_mm, drawer=Drawer(cmap=cmap, calibration=default_calibration(sheet_mm)), reference=reference,
        record=film or False,
        config=DrawConfig(progress=not args.quiet, rehearse=args.rehearse, correct_starts=not args.fixed_starts),
    )  # fmt: skip
    n_arcs, n_dots = (sum(isinstance(p, kind) for p in prims) for kind in (Arc, Dot))
    for w in drawing.warnings:
        print(f"warning: {w}")
    for n in drawing.notes:
        print(f"note: {n}")
    save_drawing(args.out, drawing, render_primitives(prims, sheet_mm), args.text, staging)
    m = drawing.metrics
    print(
        f"wrote {args.text!r} in {args.font}: {len(prims) - n_arcs - n_dots} lines, {n_arcs} arcs and {n_dots} dots, "
        f"{len(drawing.strokes)} strokes: coverage {100 * m['coverage']:.1f}%, precision {100 * m['precision']:.1f}% "
        f"(within 2 mm), chamfer {m['chamfer_mm']:.2f} mm, {worst_line(m)}; {drawing.timing_s['total']:.1f} s "
        f"-> {args.out}"
    )
    return 0
