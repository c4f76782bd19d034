"""`cpgdraw perceive`: lines of a camera image of the sheet; lines.json and perception.png."""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from perception import Perception, perceive
from scripts.io import write_json
from scripts.plots import plot_perception
from scripts.views import camera_view, read_image

EDGE_MM = 1.0  # a perceived end this close to the edge: the ink runs on past the sheet


def check_lines(p: Perception, sheet_mm) -> None:
    """No lines, or a line that runs to the sheet's edge (it leaves the sheet) -> ValueError."""
    if not p.lines:
        raise ValueError("no straight lines found on the sheet (is the figure dark on light paper?)")
    w, h = sheet_mm
    for i, line in enumerate(p.lines):
        for x, y in (line.start_mm, line.end_mm):
            if x < EDGE_MM or y < EDGE_MM or x > w - EDGE_MM or y > h - EDGE_MM:
                raise ValueError(
                    f"line {i} from {np.round(line.start_mm, 1).tolist()} to "
                    f"{np.round(line.end_mm, 1).tolist()} mm runs off the {w:g} x {h:g} mm sheet"
                )


def run_perceive(args: argparse.Namespace) -> int:
    from scripts.cli import run_dir

    sheet_mm = tuple(float(v) for v in args.sheet_mm)
    out: Path = args.out or run_dir("perceive", 0)
    if (args.image is None) == (args.pattern is None):
        raise ValueError("give a camera IMAGE or --pattern P.png (rendered on the sheet), not both or neither")
    if args.pattern is not None:
        image = camera_view(read_image(args.pattern), sheet_mm)
        out.mkdir(parents=True, exist_ok=True)
        imageio.imwrite(out / "camera.png", image)
    else:
        image = read_image(args.image)
    p = perceive(image, sheet_mm)
    check_lines(p, sheet_mm)
    write_json(out / "lines.json", {"sheet_mm": list(sheet_mm), "lines": [ln.to_dict() for ln in p.lines]})
    plot_perception(image, p, out / "perception.png")
    for i, ln in enumerate(p.lines):
        print(
            f"line {i}: {np.round(ln.start_mm, 2).tolist()} -> {np.round(ln.end_mm, 2).tolist()} mm, "
            f"{ln.angle_deg:.1f} deg, {ln.length_mm:.2f} mm"
        )
    print(f"wrote {out / 'lines.json'} and {out / 'perception.png'}")
    return 0
