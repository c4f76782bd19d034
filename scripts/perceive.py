"""`cpgdraw perceive`: lines and arcs of a camera image of the sheet; lines.json, primitives.json, perception.png."""

from __future__ import annotations

import argparse

import imageio.v2 as imageio
import numpy as np

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception import check_lines, perceive
from cpgdraw.perception.images import check_aspect, read_image
from cpgdraw.perception.primitives import primitive_dict
from cpgdraw.robots import camera_view
from cpgdraw.scripts.plots import plot_perception
from cpgdraw.scripts.runs import output_folder


def run_perceive(args: argparse.Namespace) -> int:
    sheet_mm = tuple(float(v) for v in args.sheet_mm)
    if (args.image is None) == (args.pattern is None):
        raise CpgdrawError("give a camera IMAGE or --pattern P.png (rendered on the sheet), not both or neither")
    if args.pattern is not None:
        pattern = read_image(args.pattern)
        check_aspect(pattern, sheet_mm)
        image = camera_view(pattern, sheet_mm)
    else:
        image = read_image(args.image)
    p = perceive(image, sheet_mm)
    check_lines(p, sheet_mm)
    with output_folder(args, "perceive") as (out, work):
        if args.pattern is not None:
            imageio.imwrite(work / "camera.png", image)
        assets.write_json(work / "lines.json", {"sheet_mm": list(sheet_mm), "lines": [ln.to_dict() for ln in p.lines]})
        prims = [primitive_dict(q) for q in p.primitives]
        assets.write_json(work / "primitives.json", {"sheet_mm": list(sheet_mm), "primitives": prims})
        plot_perception(image, p, work / "perception.png")
    for i, arc in enumerate(p.arcs):
        print(
            f"arc {i}: centre {np.round(arc.centre_mm, 2).tolist()} mm, radius {arc.radius_mm:.2f} mm, "
            f"from {arc.start_deg:.1f} deg sweeping {arc.sweep_deg:.1f} deg"
        )
    for i, ln in enumerate(p.lines):
        print(
            f"line {i}: {np.round(ln.start_mm, 2).tolist()} -> {np.round(ln.end_mm, 2).tolist()} mm, "
            f"{ln.angle_deg:.1f} deg, {ln.length_mm:.2f} mm"
        )
    print(f"wrote {out / 'lines.json'}, {out / 'primitives.json'} and {out / 'perception.png'}")
    return 0
