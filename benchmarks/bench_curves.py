"""Curved figures drawn with one NaoDrawArc-v0 action per arc, beside polylines of straight CPG strokes.

    python benchmarks/bench_curves.py [--figures O C S U D 8 smiley] [--out runs/bench_curves]

Each built-in curved figure is rendered on the 60 x 60 mm sheet, seen by the simulated camera, perceived
and drawn three times with the shipped maps: arcs as arcs ("arcs"); every perceived arc as a polyline of
straight strokes of about 6 mm ("lines", the straight v1 map); no arcs perceived, the paper's line pipeline
("none"). The ink is measured against the true figure:
coverage and precision within 1.5 mm, chamfer, p95 and max (both directions), strokes, and the pen tip's
mean squared jerk.
Writes DIR/curves.json and DIR/<figure>_<mode>.png (figure | ink | both).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d

from cpgdraw import assets
from cpgdraw.drawing.figure import DrawConfig, draw_builtin
from cpgdraw.envs.measure import mean_squared_jerk
from cpgdraw.perception.patterns import CURVED_FIGURES, builtin_figure
from cpgdraw.perception.reference import Reference

TOL_MM = 1.5  # the tolerance for coverage and precision
DT_S = 0.002  # the physics step the strokes' traces are sampled at
SMOOTH_STEPS = 5  # Gaussian sigma, in samples, of the smoothed jerk (10 ms)


def _smoothed_jerk(stroke: dict) -> float:
    trace = gaussian_filter1d(np.asarray(stroke["trace_mm"], float), SMOOTH_STEPS, axis=0)
    return mean_squared_jerk(trace, DT_S)


def measure(name: str, curves: str) -> dict:
    drawing = draw_builtin(name, config=DrawConfig(curves=curves))
    _, true = builtin_figure(name)
    laid = [s["truth"]["trace_mm"] for s in drawing.strokes + drawing.probes]  # the probes' dots are ink too
    m = Reference.from_segments(true).measure(laid, tol_mm=TOL_MM)
    measured = [s["truth"] for s in drawing.strokes if np.isfinite(s["truth"].get("jerk_m2_s6", np.nan))]
    jerk = [s["jerk_m2_s6"] for s in measured]
    # the whole drawing's squared jerk, integrated over the time the pen draws: sum of msj x inked time
    jerk_total = sum(s["jerk_m2_s6"] * len(s["trace_mm"]) * DT_S for s in measured)
    pen_down_s = sum(len(s["trace_mm"]) * DT_S for s in measured)
    # the same, of the trace smoothed over 10 ms: the pen's contact chatter (2 ms hops of the sliding tip)
    # dominates the raw figure; smoothed, what is left is the motion's own jerk
    smooth = [_smoothed_jerk(s) for s in measured if len(s["trace_mm"]) > 4 * SMOOTH_STEPS]
    # the strokes that draw the curves: the arc strokes, or the chords in their place
    curve = [_smoothed_jerk(s["truth"]) for s in drawing.strokes if s.get("kind") == "arc" or "chord" in s]
    robot = drawing.robot
    out = {
        "figure": name, "curves": curves, "strokes": len(drawing.strokes),
        "lines": len(drawing.lines), "arcs": len(drawing.perception.arcs),
        "coverage": m["coverage"], "precision": m["precision"], "chamfer_mm": m["chamfer_mm"],
        "p95_mm": m["p95_mm"], "max_mm": m["max_mm"],
        "jerk_mean": float(np.mean(jerk)) if jerk else float("nan"),
        "jerk_integral": float(jerk_total),
        "pen_down_s": float(pen_down_s),
        "jerk_mean_smoothed": float(np.mean(smooth)) if smooth else float("nan"),
        "curve_jerk_smoothed": float(np.mean(curve)) if curve else float("nan"),
        "warnings": drawing.warnings,
    }  # fmt: skip
    out["_scan"] = robot.sheet_scan(with_figure=True) if robot is not None else None
    if robot is not None:
        robot.close()
    return out


def _sheet(out: Path, figures: list[str]) -> None:
    """DIR/curves.png: every figure's board (the figure under the ink): arcs, the line pipeline, 6 mm chords."""
    import imageio.v2 as imageio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = {"arcs": "one action per arc", "none": "line pipeline", "lines": "6 mm chords"}
    fig, axes = plt.subplots(len(modes), len(figures), figsize=(2.2 * len(figures), 6.8), squeeze=False)
    for j, name in enumerate(figures):
        for i, mode in enumerate(modes):
            path = out / f"{name}_{mode}.png"
            ax = axes[i, j]
            if path.exists():
                ax.imshow(imageio.imread(path))
            ax.set_xticks([]), ax.set_yticks([])
            if i == 0:
                ax.set_title(name)
    for i, label in enumerate(modes.values()):
        axes[i, 0].set_ylabel(label)
    fig.tight_layout()
    fig.savefig(out / "curves.png", dpi=90)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figures", nargs="+", default=list(CURVED_FIGURES), choices=list(CURVED_FIGURES))
    ap.add_argument("--out", type=Path, default=Path("runs/bench_curves"))
    args = ap.parse_args()
    t0, rows = time.perf_counter(), []
    head = ("figure", "mode", "strokes", "cover", "prec", "chamfer", "p95", "max", "msj", "int j2", "inking",
            "msj 10ms", "curves")  # fmt: skip
    print("{:7s} {:6s} {:>7s} {:>6s} {:>6s} {:>8s} {:>6s} {:>6s} {:>7s} {:>7s} {:>7s} {:>8s} {:>7s}".format(*head))
    for name in args.figures:
        for curves in ("arcs", "lines", "none"):
            r = measure(name, curves)
            scan = r.pop("_scan")
            if scan is not None:
                import imageio.v2 as imageio

                args.out.mkdir(parents=True, exist_ok=True)
                imageio.imwrite(args.out / f"{name}_{curves}.png", scan)
            rows.append(r)
            print(
                f"{name:7s} {curves:6s} {r['strokes']:7d} {100 * r['coverage']:5.1f}% {100 * r['precision']:5.1f}% "
                f"{r['chamfer_mm']:6.3f}mm {r['p95_mm']:6.2f} {r['max_mm']:6.2f} {r['jerk_mean']:7.0f} "
                f"{r['jerk_integral']:7.0f} {r['pen_down_s']:6.1f}s "
                f"{r['jerk_mean_smoothed']:8.1f} {r['curve_jerk_smoothed']:7.1f}",
                flush=True,
            )
    assets.write_json(args.out / "curves.json", {"tolerance_mm": TOL_MM, "rows": rows})
    _sheet(args.out, args.figures)
    print(f"{time.perf_counter() - t0:.0f} s; wrote {args.out / 'curves.json'}")


if __name__ == "__main__":
    main()
