"""Why the arc coordination is learned: arcs on robots whose model nobody knows (not a test).

    python benchmarks/arc_mismatch.py [--robots 3] [--arcs 100] [--samples 4]

For each robot variant (`envs.RobotSpec.sample(seed)`: link lengths, servo gains +-30% per joint, armature,
friction, command latency up to 20 ms; seen only by the simulator) the robot is calibrated from its camera
and encoders (paper 5.3, 120 postures), and the same random arcs (radius 5-20 mm, sweep 60-360 deg) are
planned from that calibration's joint paths with three sets of arc dynamics numbers, drawn in physics
and measured against the target arc:
  nominal   none (the target is the calibration's path)
  shipped   the shipped arc map, learned on the nominal NAO
  learned   `learn_arcs` run on the variant itself (GA at two starts, then --samples transferred starts)
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator
from cpgdraw.robot_learning.calibrate import calibrate
from cpgdraw.robots.sim_robot import SimRobot
from cpgdraw.transfer.acquisition import default_starts
from cpgdraw.transfer.arc_eval import evaluate, random_arcs
from cpgdraw.transfer.arc_learning import ArcLearnConfig, learn_arcs
from cpgdraw.transfer.arc_map import NOMINAL, ArcMap


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=3, help="variants RobotSpec.sample(1..N)")
    ap.add_argument("--arcs", type=int, default=100)
    ap.add_argument("--samples", type=int, default=4, help="transferred starts of the learning on each variant")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    shipped = ArcMap.load_default()
    sheet_mm = shipped.sheet_mm
    starts, targets = random_arcs(np.random.default_rng(args.seed), args.arcs, (5.0, 20.0), sheet_mm)
    print(f"{args.arcs} random arcs, radius 5-20 mm; chamfer median / p95 / max (mm), |radius error| mean (mm)")
    for robot_seed in range(1, args.robots + 1):
        t0 = time.perf_counter()
        spec = RobotSpec.sample(robot_seed)
        robot = SimRobot(sheet_mm, robot=spec)
        try:
            cal = calibrate(robot, 120, args.seed, focus=True).calibration
        finally:
            robot.close()

        def joints_for(p, cal=cal):
            return cal.joints_for(p, extrapolate=True)

        sim = StrokeSimulator(make_sheet(sheet_mm), StrokeConfig(duration_s=shipped.program.duration_s), robot=spec)
        config = ArcLearnConfig(samples=args.samples, seed=args.seed)
        learned, _ = learn_arcs(sim, joints_for, sheet_mm, default_starts(sheet_mm), config, progress=False)
        gains = ", ".join(f"{g:.2f}" for g in spec.servo_gain_scale)
        print(f"robot {robot_seed} (servo gains x {gains}, latency {1000 * spec.latency_s:.0f} ms):")
        for name, m, params in (("nominal", shipped, NOMINAL), ("shipped", shipped, None), ("learned", learned, None)):
            r = evaluate(m, starts, targets, joints_for, spec, params)
            c = r["chamfer"]
            print(f"  {name:8s} {np.median(c):.3f} / {np.percentile(c, 95):.3f} / {c.max():.3f}   "
                  f"{r['radius'].mean():.3f}")  # fmt: skip
        print(f"  ({time.perf_counter() - t0:.0f} s)", flush=True)
        sim.close()


if __name__ == "__main__":
    main()
