"""`cpgdraw figures`: the paper's figures from our data: Figure 2 (acquisition), 4-6 (transfer), 8 (letters)."""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

import assets
from assets import read_json
from assets.errors import CpgdrawError
from envs.simulator import StrokeSimulator
from scripts.acquire import front_traces
from scripts.plots import plot_acquisition, plot_learning
from scripts.runs import output_folder
from transfer.acquisition import load_acquisition


def run_figures(args: argparse.Namespace) -> int:
    with output_folder(args, "figures") as (out, work):
        return figures_into(args, out, work)


def figures_into(args: argparse.Namespace, out: Path, work: Path) -> int:
    acquisition = load_acquisition(args.acquisition or assets.path("acquisition.json"))
    entries = acquisition.get("entries") if isinstance(acquisition, dict) else None
    if not entries:
        raise CpgdrawError("the acquisition file has no entries; `cpgdraw acquire --out DIR` makes one")
    sim = StrokeSimulator()
    plot_acquisition(entries, front_traces(sim, entries), acquisition["sheet_mm"], work / "fig2_acquisition.png")
    learning = read_json(args.learning or assets.path("learning.json"))
    records = learning.get("records") if isinstance(learning, dict) else None
    if not records:
        raise CpgdrawError("the learning file has no records; `cpgdraw learn --out DIR` makes one")
    plot_learning(records, work)
    written = ["fig2_acquisition.png", "fig4_initial_errors.png", "fig5_errors_per_angle.png", "fig6_mean_error.png"]
    if not args.no_drawing:
        from drawing import FilmConfig
        from perception.patterns import figure_lines, render_pattern
        from scripts.draw import figure_drawing, save_drawing

        panels = []
        for letter in "AXYZ":
            folder = work / "fig8" / letter
            drawing = figure_drawing(letter, film=FilmConfig(160, 120))
            save_drawing(folder, drawing, render_pattern(figure_lines(letter)), letter)
            panels.append(imageio.imread(folder / "compare.png"))
        imageio.imwrite(work / "fig8_letters.png", np.concatenate(panels, axis=0))
        written.append("fig8_letters.png")
    print(f"wrote {', '.join(written)} in {out}")
    return 0
