"""Drawing quality judged by the worst places: every figure on both sheets, words, random figures (not a test).

    python benchmarks/quality.py [--random 10] [--seed 0] [--out runs/quality] [--quick]

Each case is perceived by the simulated robot's camera and drawn on the nominal NAO by four drawers:
  cpg      the default: CPG v1 (the straight map), each line rehearsed in the nominal simulator (aimed at the
           calibration's joints for its end) and the starts corrected from the ink (drawing.planner,
           robot_learning.starts);
  cpg-end  the same with the rehearsal aimed at the end point itself (trusting the nominal kinematics: exact on
           this robot, millimetres off on others, benchmarks/quality_variants.py);
  cpg-map  the map alone (the paper's way: SOM + IDW plan, calibration starts), as cpgdraw drew before;
  ik       the IK baseline (nominal kinematics, waypoints), with the same start corrections as cpg.
Cases: the built-in line figures and O, S on 60 x 60 and 140 x 40 mm (the figure box is 28/60 of the sheet's
shorter side), words written on 140 x 40 at the default (largest) height, and --random figures per sheet
(chains of 4 lines of 5-30 mm, perception.patterns.random_figure), and short lines (3 grids of 5-10 mm
dashes per sheet, `random_dashes`: their strokes' angle errors). Against the true figure: chamfer, p95 and
max (both directions, ink resampled every 0.25 mm), each stroke's start error (mean and max), strokes.
Prints the table and the aims (p95 <= 0.35 mm, max <= 0.7 mm on every figure); writes quality.json.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cpgdraw.assets import DEFAULT_SHEET_MM, write_json
from cpgdraw.drawing import DrawConfig, draw_figure
from cpgdraw.drawing.figure import Drawer
from cpgdraw.drawing.shipped import WIDE_SHEET_MM, default_calibration, default_map
from cpgdraw.perception import primitive_segments
from cpgdraw.perception.patterns import (
    FIGURES,
    curve_figure,
    figure_lines,
    random_dashes,
    random_figure,
    render_pattern,
    render_primitives,
)
from cpgdraw.perception.text import text_primitives

SHEETS = (DEFAULT_SHEET_MM, WIDE_SHEET_MM)
WORDS = ("MAZE", "HELLO", "DRAW", "TAXI", "NAO")
DRAWERS = {
    "cpg": ("cpg", DrawConfig()),
    "cpg-end": ("cpg", DrawConfig(rehearse_aim="end")),  # the rehearsal aimed at the end point: trusts the model
    "cpg-map": ("cpg", DrawConfig(rehearse="off", correct_starts=False, join_strokes=False)),
    "ik": ("ik", DrawConfig(rehearse="off")),
}
AIM_P95_MM, AIM_MAX_MM = 0.35, 0.7


def cases(n_random: int, seed: int, quick: bool) -> list[tuple[str, tuple, np.ndarray, np.ndarray]]:
    """(name, sheet, picture covering the sheet, true segments) of every case."""
    out = []
    rng = np.random.default_rng(seed)
    for sheet in SHEETS:
        for name in ("A", "Z") if quick else FIGURES:
            true = figure_lines(name, sheet)
            out.append((name, sheet, render_pattern(true, sheet), true))
        for name in () if quick else ("O", "S"):
            prims = curve_figure(name, sheet)
            out.append((name, sheet, render_primitives(prims, sheet), primitive_segments(prims)))
        for k in range(n_random):
            true = random_figure(rng, sheet)
            out.append((f"random {k}", sheet, render_pattern(true, sheet), true))
        for k in range(1 if quick else 3):
            true = random_dashes(rng, sheet)
            out.append((f"dashes {k}", sheet, render_pattern(true, sheet), true))
    for word in WORDS[:1] if quick else WORDS:
        prims = text_primitives(word, WIDE_SHEET_MM)
        out.append((word, WIDE_SHEET_MM, render_primitives(prims, WIDE_SHEET_MM), primitive_segments(prims)))
    return out


def measure(case, drawer: str) -> dict:
    name, sheet, picture, true = case
    controller, config = DRAWERS[drawer]
    t0 = time.perf_counter()
    planner = Drawer(controller, default_map(sheet), default_calibration(sheet))
    drawing = draw_figure(picture, sheet, drawer=planner, reference=true, config=config)
    drawing.robot.close()
    m = drawing.metrics_vs_figure
    return {
        "case": name, "sheet_mm": list(sheet), "drawer": drawer, "chamfer_mm": m["chamfer_mm"],
        "p95_mm": m["p95_mm"], "max_mm": m["max_mm"], "start_error_mm": m["start_error_mm"],
        "end_error_mm": m["end_error_mm"], "coverage": m["coverage"], "precision": m["precision"],
        "lines": len(drawing.lines) + len(drawing.perception.arcs), "strokes": len(drawing.strokes),
        "seconds": time.perf_counter() - t0, "angle_error_deg": stroke_angle_errors(drawing.strokes, true),
    }  # fmt: skip


def stroke_angle_errors(strokes: list[dict], true: np.ndarray) -> list[float]:
    """Each line stroke's drawn angle (the physics' ink: evaluation) against the true line it was meant for (the
    nearest by its ends), undirected, degrees."""
    out = []
    for s in strokes:
        if s.get("kind") == "arc" or not np.isfinite(s["truth"]["angle_deg"]):
            continue
        a, b = np.array(s["target_start_mm"]), np.array(s["target_end_mm"])
        gaps = [min(np.linalg.norm(t[0] - a) + np.linalg.norm(t[1] - b), np.linalg.norm(t[1] - a)
                    + np.linalg.norm(t[0] - b)) for t in true]  # fmt: skip
        d = true[int(np.argmin(gaps))][1] - true[int(np.argmin(gaps))][0]
        out.append(float(abs((s["truth"]["angle_deg"] - np.degrees(np.arctan2(d[1], d[0])) + 90.0) % 180.0 - 90.0)))
    return out


def print_table(rows: list[dict]) -> None:
    by = {(r["case"], tuple(r["sheet_mm"]), r["drawer"]): r for r in rows}
    keys = list(dict.fromkeys((r["case"], tuple(r["sheet_mm"])) for r in rows))
    head = "".join(f"{d + ': chamfer p95 max start':>34}" for d in DRAWERS)
    print(f"\n{'case':10}{'sheet':>9}{head}   strokes (cpg / ik)")
    for case, sheet in keys:
        cells = []
        for d in DRAWERS:
            r = by[(case, sheet, d)]
            cells.append(f"{r['chamfer_mm']:8.2f}{r['p95_mm']:6.2f}{r['max_mm']:6.2f}{r['start_error_mm']['mean']:6.2f}"
                         f"{'':>8}")  # fmt: skip
        strokes = f"{by[(case, sheet, 'cpg')]['strokes']} / {by[(case, sheet, 'ik')]['strokes']}"
        print(f"{case:10}{f'{sheet[0]:g}x{sheet[1]:g}':>9}{''.join(cells)}   {strokes}")


GROUPS = (("demo letters A X Y Z", ("A", "X", "Y", "Z")), ("T H K N E triangle square plus",
          ("T", "H", "K", "N", "E", "triangle", "square", "plus")), ("curves O S", ("O", "S")),
          ("random figures", "random"), ("5-10 mm dashes", "dashes"), ("words, 28 mm high", tuple(WORDS)))  # fmt: skip
NAMES = {"cpg": "CPG v1 (default)", "ik": "IK baseline", "cpg-map": "CPG map alone",
         "cpg-end": "CPG, aim at the end point"}  # fmt: skip


def print_markdown(rows: list[dict], s: dict) -> None:
    """docs/quality.md's tables: per group of figures and sheet, chamfer / p95 mean (worst) / max mean (worst) /
    start error mean (mm) for each drawer; then every drawer over all figures."""
    order = ("cpg", "ik", "cpg-map", "cpg-end")
    print("\n| figures | sheet | n | " + " | ".join(NAMES[d] for d in order) + " |")
    print("|---|---|---|" + "---|" * len(order))
    for sheet in SHEETS:
        for label, names in GROUPS:

            def member(r, names=names):
                return r["case"].startswith(names) if isinstance(names, str) else r["case"] in names

            mine = [r for r in rows if tuple(r["sheet_mm"]) == tuple(sheet) and member(r)]
            if not mine or (label.startswith("words") and sheet != WIDE_SHEET_MM):
                continue
            cells = []
            for d in order:
                g = [r for r in mine if r["drawer"] == d]
                p95, mx = [r["p95_mm"] for r in g], [r["max_mm"] for r in g]
                cells.append(f"{np.mean([r['chamfer_mm'] for r in g]):.2f} / {np.mean(p95):.2f} ({max(p95):.2f}) / "
                             f"{np.mean(mx):.2f} ({max(mx):.2f}) / "
                             f"{np.nanmean([r['start_error_mm']['mean'] for r in g]):.2f}")  # fmt: skip
            n = len(mine) // len(order)
            print(f"| {label} | {sheet[0]:g} x {sheet[1]:g} | {n} | " + " | ".join(cells) + " |")
    print(
        "\n| drawer | figures with p95 <= 0.35 and max <= 0.7 mm | chamfer mean | p95 mean / worst | max mean / "
        "worst | start error mean | strokes | 5-10 mm lines: angle error mean / p95 / max |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for d in order:
        v, k = s[d], s[d].get("short_lines", {})
        print(f"| {NAMES[d]} | {v['within_aims']} / {v['figures']} | {v['chamfer_mean_mm']:.3f} mm | "
              f"{v['p95_mean_mm']:.3f} / {v['p95_worst_mm']:.3f} mm | {v['max_mean_mm']:.3f} / "
              f"{v['max_worst_mm']:.3f} mm | {v['start_error_mean_mm']:.3f} mm | {v['strokes']} | "
              f"{k.get('angle_error_mean_deg', np.nan):.2f} / {k.get('p95_deg', np.nan):.2f} / "
              f"{k.get('max_deg', np.nan):.2f} deg |")  # fmt: skip


def summary(rows: list[dict]) -> dict:
    out = {}
    for d in DRAWERS:
        mine = [r for r in rows if r["drawer"] == d]
        p95, mx = np.array([r["p95_mm"] for r in mine]), np.array([r["max_mm"] for r in mine])
        starts = np.array([r["start_error_mm"]["mean"] for r in mine])
        out[d] = {
            "figures": len(mine), "chamfer_mean_mm": float(np.mean([r["chamfer_mm"] for r in mine])),
            "p95_mean_mm": float(p95.mean()), "p95_worst_mm": float(p95.max()), "max_mean_mm": float(mx.mean()),
            "max_worst_mm": float(mx.max()), "start_error_mean_mm": float(np.nanmean(starts)),
            "within_aims": int(np.sum((p95 <= AIM_P95_MM) & (mx <= AIM_MAX_MM))),
            "strokes": int(sum(r["strokes"] for r in mine)),
        }  # fmt: skip
        short = np.array([e for r in mine if r["case"].startswith("dashes") for e in r["angle_error_deg"]])
        if len(short):
            out[d]["short_lines"] = {
                "lines": len(short), "angle_error_mean_deg": float(short.mean()),
                "p95_deg": float(np.percentile(short, 95)), "max_deg": float(short.max()),
            }  # fmt: skip
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=10, help="random figures per sheet")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("runs/quality"))
    parser.add_argument("--quick", action="store_true", help="A and Z, no curves, one word")
    parser.add_argument("--report", type=Path, default=None, metavar="JSON",
                        help="only print docs/quality.md's tables from a quality.json")  # fmt: skip
    args = parser.parse_args()
    if args.report is not None:
        doc = json.loads(args.report.read_text())
        print_markdown(doc["rows"], doc["summary"])
        return
    t0 = time.perf_counter()
    todo = [(c, d) for c in cases(args.random, args.seed, args.quick) for d in DRAWERS]
    rows = [measure(c, d) for c, d in tqdm(todo, desc="drawings", unit="drawing")]
    print_table(rows)
    s = summary(rows)
    print(f"\naims: p95 <= {AIM_P95_MM} mm and max <= {AIM_MAX_MM} mm on every figure")
    for d, v in s.items():
        print(f"{d:8} {v['within_aims']}/{v['figures']} figures within both aims; chamfer mean "
              f"{v['chamfer_mean_mm']:.3f} mm; p95 mean {v['p95_mean_mm']:.3f} worst {v['p95_worst_mm']:.3f} mm; "
              f"max mean {v['max_mean_mm']:.3f} worst {v['max_worst_mm']:.3f} mm; start error mean "
              f"{v['start_error_mean_mm']:.3f} mm; {v['strokes']} strokes")  # fmt: skip
    for d, v in s.items():
        if "short_lines" in v:
            k = v["short_lines"]
            print(
                f"{d:8} lines of 5-10 mm (dashes): angle error mean {k['angle_error_mean_deg']:.2f} p95 "
                f"{k['p95_deg']:.2f} max {k['max_deg']:.2f} deg over {k['lines']} strokes (aim: mean <= 1.5 deg)"
            )
    args.out.mkdir(parents=True, exist_ok=True)
    doc = {"seed": args.seed, "random": args.random, "quick": args.quick, "rows": rows, "summary": s,
           "seconds": time.perf_counter() - t0}  # fmt: skip
    write_json(args.out / "quality.json", doc)
    print(f"{time.perf_counter() - t0:.0f} s; wrote {args.out / 'quality.json'}")


if __name__ == "__main__":
    main()
