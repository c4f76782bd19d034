"""`cpgdraw perceive`: lines of a camera image of the sheet; lines.json and perception.png."""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

import assets
from assets.errors import CpgdrawError
from drawing import camera_view
from perception import check_lines, perceive
from perception.images import read_image
from scripts.plots import plot_perception
from scripts.runs import run_dir


def run_perceive(args: argparse.Namespace) -> int:
    sheet_mm = tuple(float(v) for v in args.sheet_mm)
    out: Path = args.out or run_dir("perceive", 0)
    if (args.image is None) == (args.pattern is None):
        raise CpgdrawError("give a camera IMAGE or --pattern P.png (rendered on the sheet), not both or neither")
    if args.pattern is not None:
        image = camera_view(read_image(args.pattern), sheet_mm)
        out.mkdir(parents=True, exist_ok=True)
        imageio.imwrite(out / "camera.png", image)
    else:
        image = read_image(args.image)
    p = perceive(image, sheet_mm)
    check_lines(p, sheet_mm)
    assets.write_json(out / "lines.json", {"sheet_mm": list(sheet_mm), "lines": [ln.to_dict() for ln in p.lines]})
    plot_perception(image, p, out / "perception.png")
    for i, ln in enumerate(p.lines):
        print(
            f"line {i}: {np.round(ln.start_mm, 2).tolist()} -> {np.round(ln.end_mm, 2).tolist()} mm, "
            f"{ln.angle_deg:.1f} deg, {ln.length_mm:.2f} mm"
        )
    print(f"wrote {out / 'lines.json'} and {out / 'perception.png'}")
    return 0
