"""`cpgdraw figures`: the paper's figures from our data: Figure 2 (acquisition), 4-6 (transfer), 8 (letters)."""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from cpgdraw import assets
from cpgdraw.assets import read_json
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.scripts.acquire import front_traces
from cpgdraw.scripts.plots import LEARNING_FIGURES, learning_figures, plot_acquisition, plot_learning
from cpgdraw.scripts.runs import output_folder
from cpgdraw.transfer.acquisition import load_acquisition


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
    print_figure_numbers(records, learning.get("command", "?"))
    written = ["fig2_acquisition.png", *LEARNING_FIGURES]
    if not args.no_drawing:
        from cpgdraw.drawing.figure import draw_builtin
        from cpgdraw.drawing.output import save_drawing
        from cpgdraw.perception.patterns import figure_lines, render_pattern
        from cpgdraw.robots import FilmConfig

        panels = []
        for letter in "AXYZ":
            folder = work / "fig8" / letter
            drawing = draw_builtin(letter, film=FilmConfig(160, 120))
            save_drawing(folder, drawing, render_pattern(figure_lines(letter)), letter)
            panels.append(imageio.imread(folder / "compare.png"))
        imageio.imwrite(work / "fig8_letters.png", np.concatenate(panels, axis=0))
        written.append("fig8_letters.png")
    print(f"wrote {', '.join(written)} in {out}")
    return 0


PAPER = {2: "35 (0 deg line)", 50: "6 (0 deg line)", 100: "-"}


def print_figure_numbers(records: list[dict], command: str) -> None:
    """The numbers of Figures 4-6 from this learning log beside the paper's (README table)."""
    f = learning_figures(records)
    print(f"Figures 4-6 from {len(records)} samples of `{command}` (initial angle errors, deg, reachable lines):")
    print(
        f"{'sample':>8} {'paper':>16} {'0 deg line':>11} {'max, 1st length':>16} {'mean, 1st length':>17} "
        f"{'mean, all':>10}"
    )
    for s in (2, 50, 100):
        if f"sample_{s}" in f:
            r = f[f"sample_{s}"]
            print(
                f"{s:>8} {PAPER[s]:>16} {r['zero_deg_line']:>11.2f} {r['max_first_length']:>16.2f} "
                f"{r['mean_first_length']:>17.2f} {r['mean_all_reachable']:>10.2f}"
            )
    print(
        f"last 20 samples: mean {f['late_mean_first_length_reachable']:.2f} (1st length, reachable), "
        f"{f['late_mean_all_reachable']:.2f} (all lengths, reachable), {f['late_mean_all_lines']:.2f} (all lines); "
        f"paper about 1; {f['unreachable_lines']} lines out of reach over the run"
    )
