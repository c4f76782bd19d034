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


def _moving_average(x: np.ndarray, k: int = 10) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    for i in range(len(x)):
        lo = max(0, i - k + 1)
        out[i] = (c[i + 1] - c[lo]) / (i + 1 - lo)
    return out


def plot_learning(records: list[dict], out_dir: Path, angles=(0, 45, 90, 135, 180, -135, -90, -45)) -> None:
    """Figures 4 (initial errors of three samples), 5 (per angle over samples), 6 (mean, idw vs nearest)."""
    out_dir = Path(out_dir)
    err = np.array([r["initial_angle_error_deg"] for r in records])  # (samples, lines)
    n_angles = len(angles)
    first_len = err[:, :n_angles]  # the first learned length's lines, as the paper's 1.5 cm
    picks = sorted({min(1, len(records) - 1), min(49, len(records) - 1), len(records) - 1})
    fig, axes = plt.subplots(1, len(picks), figsize=(4 * len(picks), 3.2), squeeze=False)
    for ax, i in zip(axes[0], picks):
        ax.bar([str(a) for a in angles], first_len[i], color="tab:blue")
        ax.axhline(0, color="k", lw=0.6)
        ax.set(title=f"sample {i + 1}: initial errors", xlabel="desired angle (deg)", ylabel="angle error (deg)")
    fig.tight_layout()
    fig.savefig(out_dir / "fig4_initial_errors.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(2, 4, figsize=(14, 6), sharex=True, squeeze=False)
    x = np.arange(1, len(records) + 1)
    for k, ax in enumerate(axes.flat[:n_angles]):
        ax.plot(x, np.abs(first_len[:, k]), ".", color="0.55", ms=3)
        ax.plot(x, _moving_average(np.abs(first_len[:, k])), color="k", lw=1.2)
        ax.set(title=f"{angles[k]} deg", xlabel="sample", ylabel="|initial error| (deg)")
    fig.tight_layout()
    fig.savefig(out_dir / "fig5_errors_per_angle.png", dpi=110)
    plt.close(fig)

    mean = np.abs(err).mean(axis=1)
    how = np.array([r["estimate"] for r in records])
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for label, colour in (("nearest", "tab:blue"), ("idw", "tab:red"), ("ga", "k")):
        m = how == label
        ax.plot(x[m], mean[m], "o", ms=3.5, color=colour, label=label)
    ax.plot(x, _moving_average(mean), color="k", lw=1.2, label="moving average")
    ax.set(
        xlabel="sample",
        ylabel="mean |initial angle error| (deg)",
        yscale="log",
        title="initial error of the estimate, all lines",
    )
    ax.legend()
    fig.tight_layout()
    fig.savefig(out_dir / "fig6_mean_error.png", dpi=110)
    plt.close(fig)


def plot_perception(image: np.ndarray, p, path: str | Path) -> None:
    """Markers found, rectified sheet, skeleton, and the lines over the sheet."""
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2))
    axes[0].imshow(image)
    for (x, y), name in zip(p.markers_px, ("BL", "BR", "TR", "TL")):
        axes[0].plot(x, y, "+", color="yellow", ms=12, mew=2)
        axes[0].annotate(name, (x, y), color="yellow", xytext=(5, 5), textcoords="offset points")
    axes[0].set_title("camera image, markers")
    w, h = p.rectifier.sheet_mm
    extent = (0, w, 0, h)
    axes[1].imshow(p.sheet_rgb, extent=extent)
    axes[1].set_title("rectified sheet (eq 13)")
    axes[2].imshow(p.skeleton, cmap="gray_r", extent=extent)
    axes[2].set_title("thinned ink")
    axes[3].imshow(p.sheet_rgb, extent=extent, alpha=0.5)
    for i, line in enumerate(p.lines):
        (x0, y0), (x1, y1) = line.start_mm, line.end_mm
        axes[3].plot([x0, x1], [y0, y1], "-o", lw=2, ms=3)
        axes[3].annotate(str(i), ((x0 + x1) / 2, (y0 + y1) / 2), fontsize=9)
    axes[3].set_title(f"{len(p.lines)} straight lines (mm)")
    for ax in axes[1:]:
        ax.set(xlabel="x (mm)", ylabel="y (mm)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
