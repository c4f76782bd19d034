"""On the nominal NAO, where the simulation is right, does learning the dynamics make the drawing worse?

For each seed: calibrate the nominal NAO (120 focused postures, as `cpgdraw mismatch` does), learn its dynamics
in gated rounds (robot_learning.dynamics), then draw A X Y Z O S with draw_default and draw_learned; the chamfer,
p95 and max of each (ink truth), what the gate kept, and the paired difference over the seeds with its 95%
interval. The prior is the nominal model itself: the gate should keep it or something no worse. draw_learned
starts every stroke where its calibration says; draw_default_no_joins, draw_default doing the same, is drawn
too: learned - no_joins is what the learning strokes alone did.

    python benchmarks/nominal_learned.py --seeds 5
"""

from __future__ import annotations

import argparse

from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.studies.intervals import interval
from cpgdraw.studies.mismatch import MismatchConfig, draw_figures, learn_on_robot

DRAWERS = ("draw_default", "draw_default_no_joins", "draw_learned")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=5, help="calibration and learning seeds 0..N-1")
    p.add_argument("--figures", default="AXYZOS")
    args = p.parse_args()
    spec, config = RobotSpec.nominal(), MismatchConfig(drawers=DRAWERS, figures=args.figures)
    gaps = {b: [] for b in DRAWERS[:-1]}
    for seed in range(args.seeds):
        learned = learn_on_robot(spec, config, seed)
        rows = {c: draw_figures(spec, c, learned, args.figures) for c in DRAWERS}
        dyn = learned.dynamics
        kept = [r.get("kept_candidate") for r in dyn.rounds[1:]]
        for b in gaps:
            gaps[b].append(rows["draw_learned"]["chamfer_mm"] - rows[b]["chamfer_mm"])
        print(f"seed {seed}: " + "  ".join(f"{c} {rows[c]['chamfer_mm']:.3f} / {rows[c]['p95_mm']:.3f} / "
                                           f"{rows[c]['max_mm']:.3f} mm" for c in DRAWERS)
              + f"  strokes {dyn.strokes}, rounds kept {kept}, identified {dyn.identified}", flush=True)  # fmt: skip
    for b, values in gaps.items():
        v = interval(values)
        print(f"draw_learned - {b} chamfer over {len(values)} seeds: {v['mean']:+.4f} mm "
              f"[{v['ci95'][0]:+.4f}, {v['ci95'][1]:+.4f}]")  # fmt: skip


if __name__ == "__main__":
    main()
