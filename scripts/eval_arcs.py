"""Accuracy of planning arbitrary arcs with an ArcMap, executed in the simulator (not a test).

    python scripts/eval_arcs.py [maps ...] [--arcs 200] [--seed 0] [--radii 5 20]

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

from drawing.shipped import default_calibration
from envs.arc_measure import arc_points, measure_arcs
from envs.scene import MARGIN_MM, make_sheet
from envs.simulator import StrokeConfig, StrokeSimulator
from transfer.arc_map import NOMINAL, ArcMap
from transfer.arc_refine import draw_arcs


def random_arcs(rng: np.random.Generator, n: int, radii, sheet_mm, keep=None) -> tuple[np.ndarray, np.ndarray]:
    """n (start, target) pairs wholly 3 mm inside the sheet; keep(points) -> bool: a further condition."""
    size = np.asarray(sheet_mm, float)
    starts, targets = [], []
    while len(starts) < n:
        s = rng.uniform(MARGIN_MM, size - MARGIN_MM)
        t = np.array([rng.uniform(-180, 180), rng.uniform(*radii), rng.choice([-1, 1]) * rng.uniform(60, 360)])
        pts = arc_points(s, *t, np.linspace(0, 1, 80))
        if np.all((pts > 3) & (pts < size - 3)) and (keep is None or keep(pts)):
            starts.append(s), targets.append(t)
    return np.array(starts), np.array(targets)


def evaluate(arc_map: ArcMap, starts, targets, joints_for, robot=None, params=None, slow: bool = True) -> dict:
    """Plan, draw (one rollout per stroke duration) and measure; slow=False: every arc at the map's own speed."""
    q0 = np.array([joints_for(s[None])[0] for s in starts])
    programs = [arc_map.program_for(t) if slow else arc_map.program for t in targets]
    out = {k: np.zeros(len(targets)) for k in ("chamfer", "max_dev", "radius", "sweep")}
    for duration in sorted({p.duration_s for p in programs}):
        idx = [i for i, p in enumerate(programs) if p.duration_s == duration]
        program = programs[idx[0]]
        sim = StrokeSimulator(make_sheet(arc_map.sheet_mm), StrokeConfig(duration_s=duration), robot=robot)
        actions = np.array([arc_map.plan(starts[i], targets[i], joints_for, params, program=program) for i in idx])
        tip, inked = draw_arcs(sim, sim.settle(q0[idx]), q0[idx], actions, program)
        sim.close()
        m = measure_arcs(tip, inked, tip[:, 0], targets[idx])
        out["chamfer"][idx], out["max_dev"][idx] = m.chamfer_mm, m.max_deviation_mm
        out["radius"][idx] = np.abs(m.radius_mm - targets[idx, 1])
        out["sweep"][idx] = np.abs(np.abs(m.sweep_deg) - np.abs(targets[idx, 2]))
    return out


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
