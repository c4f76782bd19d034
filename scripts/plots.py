"""Figures: the paper's Figure 2 (acquisition) and the demo strokes."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection


def plot_acquisition(entries: list[dict], traces: dict, sheet_mm, path: str | Path) -> None:
    """Per start: drawn lines in task space (front in grey, final in black) beside the alphas."""
    starts = sorted({tuple(e["start_mm"]) for e in entries})
    fig, axes = plt.subplots(len(starts), 2, figsize=(10, 4.6 * len(starts)), squeeze=False)
    for row, start in zip(axes, starts):
        ax_task, ax_coord = row
        mine = [e for e in entries if tuple(e["start_mm"]) == start]
        drawn = [traces.get((tuple(e["start_mm"]), e["angle_deg"], e["length_mm"]), {}) for e in mine]
        # one collection per kind, not an artist per line or point (hundreds: most of the figure's cost), the
        # chosen lines and alphas over the fronts
        ax_task.add_collection(LineCollection([tr for d in drawn for tr in d.get("front", [])], colors="0.75", lw=0.6))
        ax_task.add_collection(LineCollection([d["final"] for d in drawn if d.get("final") is not None], colors="k",
                                              lw=1.6))  # fmt: skip
        if mine:
            ax_coord.scatter(*np.concatenate([np.array(e["pareto"])[:, :2] for e in mine]).T, s=6, color="0.7")
            ax_coord.scatter(*np.array([e["alpha_star"] for e in mine]).T, s=22, color="k")
        for e in mine:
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


LEARNING_FIGURES = ("fig4_initial_errors.png", "fig5_errors_per_angle.png", "fig6_mean_error.png")  # plot_learning's
PAPER_FIGURES = "paper: 0 deg line 35 deg off at sample 2, 6 deg at sample 50; mean about 1 deg late (Figs 4, 6)"


def learning_figures(records: list[dict], n_angles: int = 8) -> dict:
    """The numbers behind Figures 4-6, for the table beside the paper's: reachable lines of the first length
    (the paper's one length) and of all lengths, at samples 2, 50 and 100 (or the last)."""
    err = np.abs(np.array([r["initial_angle_error_deg"] for r in records], dtype=float))
    reach = np.array([r.get("reachable", [True] * err.shape[1]) for r in records], dtype=bool)
    n_angles = min(n_angles, err.shape[1])
    first = err[:, :n_angles]
    out = {"samples": len(records)}
    for s in (2, 50, 100):
        if s <= len(records):
            i = s - 1
            ok = reach[i, :n_angles]
            out[f"sample_{s}"] = {
                "zero_deg_line": float(first[i, 0]),
                "max_first_length": float(first[i][ok].max()) if ok.any() else float("nan"),
                "mean_first_length": float(first[i][ok].mean()) if ok.any() else float("nan"),
                "mean_all_reachable": float(err[i][reach[i]].mean()) if reach[i].any() else float("nan"),
            }
    late = slice(max(1, len(records) - 20), len(records))
    out["late_mean_first_length_reachable"] = float(first[late][reach[late, :n_angles]].mean())
    out["late_mean_all_reachable"] = float(err[late][reach[late]].mean())
    out["late_mean_all_lines"] = float(err[late].mean())
    out["unreachable_lines"] = int((~reach).sum())
    return out


def plot_learning(records: list[dict], out_dir: Path, angles=(0, 45, 90, 135, 180, -135, -90, -45)) -> None:
    """Figures 4 (error over the refinement of samples 2, 50, 100), 5 (initial error per angle over samples),
    6 (mean initial error, nearest vs IDW). Figures 4 and 5 show the first learned length (the paper's single
    length); reachable lines are plotted, lines whose end the arm cannot reach are left out (Figure 6: dashed)."""
    out_dir = Path(out_dir)
    err = np.array([r["initial_angle_error_deg"] for r in records])  # (samples, lines)
    reach = np.array([r.get("reachable", [True] * err.shape[1]) for r in records], dtype=bool)
    angles = tuple(angles)[: err.shape[1]]
    n_angles = len(angles)
    first_len, first_reach = err[:, :n_angles], reach[:, :n_angles]
    picks = sorted({min(1, len(records) - 1), min(49, len(records) - 1), min(99, len(records) - 1)})
    colours = ("tab:blue", "tab:red", "tab:green")
    rows, cols = (n_angles + 3) // 4, min(4, n_angles)
    fig, axes = plt.subplots(rows, cols, figsize=(3.5 * cols, 3 * rows), squeeze=False)
    for k, ax in enumerate(axes.flat[:n_angles]):
        for i, colour in zip(picks, colours):
            trace = records[i].get("trace_angle_error_deg", [[v] for v in err[i]])[k]
            style = "-" if first_reach[i, k] else ":"
            ax.plot(np.abs(trace), style, marker="o", ms=3, color=colour, label=f"sample {i + 1}")
        ax.axhline(1.0, color="0.6", lw=0.6)
        ax.set(title=f"{angles[k]} deg", xlabel="iteration", ylabel="|angle error| (deg)")
    axes.flat[0].legend(fontsize=7)
    title = f"Figure 4: refinement (eq 12) of three samples (dotted: end out of reach). {PAPER_FIGURES}"
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out_dir / LEARNING_FIGURES[0], dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(rows, cols, figsize=(3.5 * cols, 3 * rows), sharex=True, squeeze=False)
    x = np.arange(1, len(records) + 1)
    for k, ax in enumerate(axes.flat[:n_angles]):
        ok = first_reach[:, k]
        ax.plot(x[ok], np.abs(first_len[ok, k]), ".", color="0.55", ms=3)
        ax.plot(x[~ok], np.abs(first_len[~ok, k]), "x", color="0.8", ms=3)
        ax.plot(x[ok], _moving_average(np.abs(first_len[ok, k])), color="k", lw=1.2)
        ax.set(title=f"{angles[k]} deg", xlabel="sample", ylabel="|initial error| (deg)")
    fig.suptitle("Figure 5: initial error per angle, reachable lines (x: out of reach, not averaged)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out_dir / LEARNING_FIGURES[1], dpi=110)
    plt.close(fig)

    mean_ok = np.array([np.abs(e[m]).mean() if m.any() else np.nan for e, m in zip(err, reach)])
    mean_all = np.abs(err).mean(axis=1)
    how = np.array([r["estimate"] for r in records])
    fig, ax = plt.subplots(figsize=(7.5, 3.8))
    for label, colour in (("nearest", "tab:blue"), ("idw", "tab:red"), ("ga", "k")):
        m = how == label
        ax.plot(x[m], mean_ok[m], "o", ms=3.5, color=colour, label=label)
    ax.plot(x, _moving_average(mean_ok), color="k", lw=1.2, label="moving average, reachable lines")
    ax.plot(x, _moving_average(mean_all), color="k", lw=0.8, ls="--", label="moving average, all lines")
    ax.set(
        xlabel="sample",
        ylabel="mean |initial angle error| (deg)",
        yscale="log",
        title=f"Figure 6: mean initial error, reachable lines of all lengths\n{PAPER_FIGURES}",
    )
    ax.title.set_fontsize(8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / LEARNING_FIGURES[2], dpi=110)
    plt.close(fig)


def plot_perception(image: np.ndarray, p, path: str | Path) -> None:
    """Markers found, rectified sheet, skeleton, and the lines and arcs (centre +, start o) over the sheet."""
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
    for k, arc in enumerate(p.arcs):
        pts = arc.points(200)
        axes[3].plot(pts[:, 0], pts[:, 1], "-", lw=2)
        axes[3].plot(*arc.start_mm, "o", ms=3, color="k")
        axes[3].plot(*arc.centre_mm, "+", ms=6, color="gray")
        mid = arc.point_at(0.5)
        axes[3].annotate(f"a{k}", tuple(mid), fontsize=9)
    title = f"{len(p.lines)} straight lines" + (f", {len(p.arcs)} arcs" if p.arcs else "") + " (mm)"
    axes[3].set_title(title)
    for ax in axes[1:]:
        ax.set(xlabel="x (mm)", ylabel="y (mm)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
