"""Figures: the paper's Figure 2 (acquisition) and the demo strokes."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def plot_acquisition(entries: list[dict], traces: dict, sheet_mm, path: str | Path) -> None:
    """Per start: drawn lines in task space (front in grey, final in black) beside the alphas."""
    starts = sorted({tuple(e["start_mm"]) for e in entries})
    fig, axes = plt.subplots(len(starts), 2, figsize=(10, 4.6 * len(starts)), squeeze=False)
    for row, start in zip(axes, starts):
        ax_task, ax_coord = row
        mine = [e for e in entries if tuple(e["start_mm"]) == start]
        for e in mine:
            key = (tuple(e["start_mm"]), e["angle_deg"], e["length_mm"])
            for tr in traces.get(key, {}).get("front", []):
                ax_task.plot(tr[:, 0], tr[:, 1], color="0.75", lw=0.6)
            final = traces.get(key, {}).get("final")
            if final is not None:
                ax_task.plot(final[:, 0], final[:, 1], color="k", lw=1.6)
            front = np.array(e["pareto"])
            ax_coord.scatter(front[:, 0], front[:, 1], s=6, color="0.7")
            ax_coord.scatter(*e["alpha_star"], s=22, color="k")
            ax_coord.annotate(
                f"{e['angle_deg']:g}°/{e['length_mm']:g}",
                e["alpha_star"],
                fontsize=7,
                xytext=(3, 3),
                textcoords="offset points",
            )
        ax_task.plot(*start, "o", color="tab:red")
        ax_task.set(
            xlim=(0, sheet_mm[0]),
            ylim=(0, sheet_mm[1]),
            aspect="equal",
            xlabel="x (mm)",
            ylabel="y (mm)",
            title=f"task space, start {start} mm",
        )
        ax_coord.axhline(0, color="0.85", lw=0.8)
        ax_coord.axvline(0, color="0.85", lw=0.8)
        ax_coord.set(xlabel="alpha*_SR", ylabel="alpha*_ER", title="coordination space")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
