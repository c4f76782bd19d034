"""Which MLMP-CPG patterns draw a circular arc best in one action? Per-arc optima, executed in the simulator.

    python benchmarks/arc_options.py [--arcs 16] [--seed 0]

For random arcs (radius 5-20 mm, sweep 60-360 deg either way, start >= 10 mm inside the 60 x 60 mm sheet,
wholly on it) every family of arc programs is fitted per arc: first to the arc's joint path by least
squares on the CPG's equations (the simulator's kinematics give the path: this measures what each family
can draw, not what is learned), then refined on the drawn ink (`transfer.arc_refine`, 8 + probe strokes).
Each joint's target is its start angle plus the sum of its chains (`cpg.arc`):
  oscillation+lag   2 oscillatory chains per joint, pulses 0.14 s apart: sustained oscillation, any phase lag
  almost-osc x4     4 almost-oscillatory (damped) chains per joint
  quiescent x4      a plateau chain (6x slower RG) and 4 quiescent chains, pulses 0.28 s apart
  quiescent x8      a plateau chain (6x slower RG) and 8 quiescent chains, pulses 0.14 s apart
  quiescent x8, fast plateau   the same with a line's plateau RG
  quiescent x10, wide   a plateau chain (8x slower) and 10 quiescent chains (1.5x slower), 0.11 s apart
                        (NaoDrawArc-v0)
Prints median and p90 of the chamfer distance (mm) between ink and arc, before and after refinement, and the
median mean squared jerk of the refined strokes' ink smoothed over 10 ms (the tip's contact chatter removed).
Not a test: it draws about 3,000 strokes.
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.ndimage import gaussian_filter1d

from cpgdraw.cpg.arc import ArcProgram, fit_arc_action
from cpgdraw.envs.arc_measure import arc_points
from cpgdraw.envs.measure import mean_squared_jerk
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator
from cpgdraw.transfer.arc_eval import random_arcs
from cpgdraw.transfer.arc_map import minimum_jerk
from cpgdraw.transfer.arc_refine import ArcRefineConfig, draw_arcs, refine_arcs

FAMILIES = {
    "oscillation+lag": ArcProgram(
        n_bends=2, spacing_s=0.14, bend_pattern="oscillation", bend_scale=1.0, plateau_scale=6.0
    ),
    "almost-osc x4": ArcProgram(
        n_bends=4, spacing_s=0.28, bend_pattern="almost-oscillation", bend_scale=1.0, plateau_scale=6.0
    ),
    "quiescent x4": ArcProgram(n_bends=4, spacing_s=0.28, bend_scale=1.0, plateau_scale=6.0),
    "quiescent x8": ArcProgram(n_bends=8, spacing_s=0.14, bend_scale=1.0, plateau_scale=6.0),
    "quiescent x8, fast plateau": ArcProgram(n_bends=8, spacing_s=0.14, bend_scale=1.0, plateau_scale=1.0),
    "quiescent x10, wide": ArcProgram(),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arcs", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    sheet = make_sheet()
    reachable = lambda pts: not np.any(np.isnan(sheet.joints_for(pts)))  # noqa: E731
    size = (sheet.width_mm, sheet.height_mm)
    starts, targets = random_arcs(np.random.default_rng(args.seed), args.arcs, (5.0, 20.0), size, reachable)
    print(f"{'family':28s} {'dim':>3s} | chamfer fitted: median  p90 | refined: median  p90  max (mm) | jerk")
    for name, program in FAMILIES.items():
        sim = StrokeSimulator(sheet, StrokeConfig(duration_s=program.duration_s))
        q0, actions = [], []
        for s, t in zip(starts, targets):
            q = sheet.joints_for(arc_points(s, *t, minimum_jerk(sim.times / 1.4)))
            q0.append(q[0]), actions.append(fit_arc_action(q - q[0], sim.times, program))
        first = refine_arcs(sim, np.array(q0), targets, np.array(actions), program, ArcRefineConfig(max_trials=0))
        best = refine_arcs(sim, np.array(q0), targets, np.array(actions), program, ArcRefineConfig(max_trials=8))
        a, b = first.measure.chamfer_mm, best.measure.chamfer_mm
        tip, inked = draw_arcs(sim, sim.settle(np.array(q0)), np.array(q0), best.action, program)
        jerk = [mean_squared_jerk(gaussian_filter1d(t[k], 5, axis=0), 0.002) for t, k in zip(tip, inked)]
        print(f"{name:28s} {program.action_dim:3d} | {np.median(a):21.3f} {np.percentile(a, 90):5.3f} | "
              f"{np.median(b):15.3f} {np.percentile(b, 90):5.3f} {b.max():5.3f} | {np.median(jerk):6.1f}",
              flush=True)  # fmt: skip
        sim.close()


if __name__ == "__main__":
    main()
