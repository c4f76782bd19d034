"""`cpgdraw figures`: the paper's figures from our data: Figure 2 (acquisition), 4-6 (transfer), 8 (letters)."""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

import assets
from envs.simulator import StrokeSimulator
from scripts.acquire import front_traces
from scripts.io import read_json
from scripts.plots import plot_acquisition, plot_learning


def run_figures(args: argparse.Namespace) -> int:
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    acquisition = read_json(args.acquisition or assets.path("acquisition.json"))
    entries = acquisition.get("entries") if isinstance(acquisition, dict) else None
    if not entries:
        raise ValueError("the acquisition file has no entries; `cpgdraw acquire --out DIR` makes one")
    sim = StrokeSimulator()
    plot_acquisition(entries, front_traces(sim, entries), acquisition["sheet_mm"], out / "fig2_acquisition.png")
    learning = read_json(args.learning or assets.path("learning.json"))
    records = learning.get("records") if isinstance(learning, dict) else None
    if not records:
        raise ValueError("the learning file has no records; `cpgdraw learn --out DIR` makes one")
    plot_learning(records, out)
    written = ["fig2_acquisition.png", "fig4_initial_errors.png", "fig5_errors_per_angle.png", "fig6_mean_error.png"]
    if not args.no_drawing:
        from scripts.cli import build_parser
        from scripts.draw import run_draw

        panels = []
        for letter in "AXYZ":
            folder = out / "fig8" / letter
            run_draw(
                build_parser().parse_args(
                    ["draw", "--figure", letter, "--width", "160", "--height", "120", "--out", str(folder)]
                )
            )
            panels.append(imageio.imread(folder / "compare.png"))
        imageio.imwrite(out / "fig8_letters.png", np.concatenate(panels, axis=0))
        written.append("fig8_letters.png")
    print(f"wrote {', '.join(written)} in {out}")
    return 0
