"""How well a robot measures its own strokes on a board that keeps its ink, against physics.

On NAO variants (RobotSpec.sample: 12-bit encoders, gear play, lens distortion, image noise), after the
calibration (paper 5.3, 120 postures), random lines of the shipped v1 map and random arcs of the shipped arc
map are placed by robot_learning.board.BoardExecutor among the ink already there and measured:
- a line's displacement (end - start) from the camera's ink (end caps) and from the encoders through the
  arm model fitted to the calibration's observations, against the ink the simulated pen laid;
- its chord deviations at 1/4, 1/2, 3/4 from the camera, against physics;
- an arc's circle (centre, radius) fitted to the camera's ink (geometric fit), against physics' (Kasa fit of
  the thin trace).
Prints mean / p95 / max of each error.

    python benchmarks/bench_board.py [--robots 3] [--lines 60] [--arcs 20]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cpgdraw.assets.geometry import fit_circle
from cpgdraw.drawing.shipped import default_map
from cpgdraw.envs.arc_measure import arc_points
from cpgdraw.envs.measure import measure_lines
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import make_sheet
from cpgdraw.robot_learning import calibrate
from cpgdraw.robot_learning.board import BoardExecutor, CountingRobot
from cpgdraw.robot_learning.identify import identify_arm
from cpgdraw.robot_learning.stroke_measures import seen_circle
from cpgdraw.robots import CPGAction, CPGArcAction, SimRobot
from cpgdraw.transfer.arc_map import ArcMap


def bench_robot(seed: int, lines: int, arcs: int) -> dict:
    sim = SimRobot(robot=RobotSpec.sample(seed))
    robot = CountingRobot(sim)
    run = calibrate(robot, 120, seed, focus=True)
    arm, _ = identify_arm(run.positions_mm, run.joints_rad, make_sheet())
    robot.request_wipe()
    board = BoardExecutor(robot, run.calibration, arm=arm)
    cmap, arc_map, rng = default_map(), ArcMap.load_default(), np.random.default_rng(seed)
    rows: dict[str, list] = {"encoder": [], "camera": [], "deviation": [], "centre": [], "radius": []}
    for _ in range(lines):
        aim = (float(rng.choice(cmap.angles_deg)), float(rng.choice(cmap.lengths_mm)))
        start = board.free_start(aim, rng)
        refused = board.refused
        seen = board.draw(start, CPGAction.from_action(cmap.plan(start, *aim)), aim)
        if board.refused > refused:  # too fast for a NAO: not drawn
            continue
        trace = np.asarray(sim.last_stroke["trace_mm"])
        truth = trace[-1] - trace[0]
        a, b = seen.seen_ends_mm
        rows["encoder"].append(np.linalg.norm((seen.end_mm - seen.start_mm) - truth))
        rows["camera"].append(np.linalg.norm((b - a) - truth))
        true_dev = measure_lines(trace[None], np.ones((1, len(trace)), bool)).deviation_mm[0]
        if np.all(np.isfinite(seen.deviation_mm)):
            rows["deviation"] += list(np.abs(seen.deviation_mm - true_dev))
    for _ in range(arcs):  # arcs from central starts, radius 6-14 mm, sweeps of 60-270 deg either way
        start = rng.uniform(20.0, 40.0, 2)
        target = (rng.uniform(-180, 180), rng.uniform(6.0, 14.0), rng.choice([-1, 1]) * rng.uniform(60, 270))
        program = arc_map.program_for(tuple(target))
        alphas = arc_map.plan(start, tuple(target), lambda p: run.calibration.joints_for(p, extrapolate=True),
                              program=program)  # fmt: skip
        path = arc_points(np.zeros(2), *target, np.linspace(0.0, 1.0, 80))  # placed by its own path
        refused = board.refused
        seen = board.draw(start, CPGArcAction(tuple(float(v) for v in alphas), program), path)
        if board.refused > refused:
            continue
        trace = np.asarray(sim.last_stroke["trace_mm"])
        if len(seen.points_mm) < 10 or len(trace) < 10:
            continue
        (c_seen, r_seen), (c_true, r_true) = seen_circle(seen.points_mm), fit_circle(trace)
        rows["centre"].append(np.linalg.norm(c_seen - c_true))
        rows["radius"].append(abs(r_seen - r_true))
    sim.close()
    return {k: np.asarray(v, float) for k, v in rows.items()} | {"wipes": board.wipes, "unseen": board.unseen}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, default=3)
    p.add_argument("--lines", type=int, default=60)
    p.add_argument("--arcs", type=int, default=20)
    args = p.parse_args()
    t0 = time.perf_counter()
    results = [bench_robot(seed, args.lines, args.arcs) for seed in range(args.robots)]
    names = {
        "encoder": "line displacement, encoders + fitted arm (mm)",
        "camera": "line displacement, camera ink end caps (mm)",
        "deviation": "chord deviation at 1/4, 1/2, 3/4, camera (mm)",
        "centre": "arc centre, camera circle fit (mm)",
        "radius": "arc radius, camera circle fit (mm)",
    }
    print(f"{args.robots} variants, {args.lines} lines and {args.arcs} arcs each, placed among old ink:")
    for key, name in names.items():
        x = np.concatenate([r[key] for r in results])
        x = x[np.isfinite(x)]
        print(f"  {name:48s} mean {x.mean():.3f}  p95 {np.percentile(x, 95):.3f}  max {x.max():.3f}  (n = {len(x)})")
    unseen = [r["unseen"] for r in results]
    print(f"  wipes {[r['wipes'] for r in results]}, strokes measured by the encoders alone {unseen}")
    print(f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
