"""Accuracy of planning arbitrary arcs with an ArcMap, executed in the simulator (not a test).

    python benchmarks/eval_arcs.py [maps ...] [--arcs 200] [--seed 0] [--radii 5 20]

Random arcs: a start >= 10 mm inside the 60 x 60 mm sheet, any heading, radius uniform in --radii, sweep
60-360 deg either way, the whole arc on the sheet. Each is planned from the shipped calibration's joint path
(as `cpgdraw draw` does) with the map's dynamics numbers at its start, drawn in physics, and measured against
the target arc from where the stroke started: chamfer, farthest ink, radius and sweep errors. Rows: the map
with its dynamics numbers switched off (nominal: the target is the calibration's path), the two GA starts
alone, and every map given (default: the shipped one).
"""

from __future__ import annotations

import argparse

import numpy as np

from cpgdraw.drawing.shipped import default_calibration
from cpgdraw.transfer.arc_eval import evaluate, random_arcs
from cpgdraw.transfer.arc_map import NOMINAL, ArcMap


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("maps", nargs="*", help="arc_map.json files (default: the shipped one)")
    ap.add_argument("--arcs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--radii", type=float, nargs=2, default=[5.0, 20.0], metavar=("MIN", "MAX"))
    args = ap.parse_args()
    maps = [(p, ArcMap.load(p)) for p in args.maps] or [("shipped", ArcMap.load_default())]
    base = maps[0][1]
    cal = default_calibration(base.sheet_mm)

    def joints_for(p):
        return cal.joints_for(p, extrapolate=True)

    starts, targets = random_arcs(np.random.default_rng(args.seed), args.arcs, args.radii, base.sheet_mm)
    print(f"{args.arcs} random arcs, radius {args.radii[0]:g}-{args.radii[1]:g} mm, sweep 60-360 deg, seed {args.seed}")
    two = ArcMap(base.nodes_mm[:2], base.params[:2], base.sheet_mm, base.program, base.move_s)
    rows = [("nominal (no learning)", base, NOMINAL, True), ("the two GA starts only", two, None, True)]
    rows += [(f"{name}, all at 1.6 s", m, None, False) for name, m in maps[:1]]
    rows += [(name, m, None, True) for name, m in maps]
    for name, m, params, slow in rows:
        r = evaluate(m, starts, targets, joints_for, None, params, slow)
        c, d = r["chamfer"], r["max_dev"]
        print(
            f"{name:30s} chamfer median {np.median(c):.3f} p95 {np.percentile(c, 95):.3f} max {c.max():.3f} mm; "
            f"farthest ink p95 {np.percentile(d, 95):.2f} mm; |radius error| mean {r['radius'].mean():.3f} mm; "
            f"|sweep error| mean {r['sweep'].mean():.2f} deg"
        )


if __name__ == "__main__":
    main()
