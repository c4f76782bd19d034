"""Arc dynamics numbers fine-tuned on the robot: does it pay? `python benchmarks/robot_arcs.py --robots 0 2 3`.

Per variant (envs.RobotSpec.sample(seed), seen only by the simulator): the calibration learned through the
`Robot` protocol (120 postures, as `cpgdraw mismatch`), the planar arm identified from its observations,
then `transfer.arc_fine_tune` on a board that keeps its ink (`--arcs` arcs, `--wipes` wipes). The curved
figures (O C S) are drawn with the shipped arc map and with the fine-tuned one; chamfer, p95 and max from
the ink the simulated pen laid (physics truth). Also the errors the robot measured, per round.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM, write_json
from cpgdraw.drawing.figure import Drawer, draw_figure
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import make_sheet
from cpgdraw.perception.reference import Reference
from cpgdraw.robot_learning.board import BoardExecutor, CountingRobot
from cpgdraw.robot_learning.calibrate import calibrate
from cpgdraw.robot_learning.identify import identify_arm
from cpgdraw.studies.mismatch import figure_of, variant_robot
from cpgdraw.transfer.arc_fine_tune import ArcFineTuneConfig, fine_tune_arcs
from cpgdraw.transfer.arc_map import ArcMap


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, nargs="+", default=[0, 2, 3], help="variant seeds")
    p.add_argument("--arcs", type=int, default=40, help="robot arcs per variant")
    p.add_argument("--wipes", type=int, default=2, help="wipes the fine-tuning may ask for")
    p.add_argument("--figures", default="OCS", help="curved built-in figures to draw")
    p.add_argument("--out", type=Path, default=Path("runs/robot_arcs"))
    return p.parse_args(argv)


def truth_metrics(spec: RobotSpec, name: str, calibration, arc_map: ArcMap) -> dict:
    picture, true = figure_of(name)
    with variant_robot(spec) as (robot, truth):
        draw_figure(picture, DEFAULT_SHEET_MM, robot=robot, drawer=Drawer(calibration=calibration, arc_map=arc_map))
        traces = truth.ink_traces()
    m = Reference.from_segments(true).measure(traces)
    return {k: m[k] for k in ("chamfer_mm", "p95_mm", "max_mm")}


def variant_run(seed: int, args: argparse.Namespace) -> dict:
    spec = RobotSpec.sample(seed)
    with variant_robot(spec) as (base, _):
        robot = CountingRobot(base)
        run = calibrate(robot, 120, seed, focus=True)
        robot.request_wipe()
        arm, _ = identify_arm(run.positions_mm, run.joints_rad, make_sheet())
        robot.cost = type(robot.cost)()
        executor = BoardExecutor(robot, run.calibration, arm=arm, wipe_budget=args.wipes)
        config = ArcFineTuneConfig(max_strokes=args.arcs, rounds=min(2, args.arcs))
        tuned, log = fine_tune_arcs(ArcMap.load_default(), executor, run.calibration.joints_for, config, seed)
        cost = robot.cost.to_dict()
    shipped = ArcMap.load_default()
    maps = (("shipped", shipped), ("tuned", tuned))
    figures = {f: {label: truth_metrics(spec, f, run.calibration, m) for label, m in maps} for f in args.figures}
    return {"seed": seed, "cost": cost, "rounds": log["rounds"], "figures": figures,
            "param_change": (tuned.params - shipped.params).tolist()}  # fmt: skip


def main(argv=None) -> int:
    args = parse_args(argv)
    t0 = time.perf_counter()
    rows = [variant_run(seed, args) for seed in args.robots]
    print("| variant | figure | shipped arc map: chamfer / p95 / max | fine-tuned on the robot |")
    print("|---|---|---|---|")
    for r in rows:
        for name, f in r["figures"].items():
            cells = [f"{m['chamfer_mm']:.2f} / {m['p95_mm']:.2f} / {m['max_mm']:.2f} mm" for m in f.values()]
            print(f"| {r['seed']} | {name} | {cells[0]} | {cells[1]} |")
    for label in ("shipped", "tuned"):
        m = [f[label] for r in rows for f in r["figures"].values()]
        print(f"{label}: mean chamfer {np.mean([x['chamfer_mm'] for x in m]):.3f} mm, mean p95 "
              f"{np.mean([x['p95_mm'] for x in m]):.3f} mm, max {max(x['max_mm'] for x in m):.2f} mm")  # fmt: skip
    print("\nwhat the robot measured, per round (mean radius error, mean end error, mm):")
    for r in rows:
        seen = ", ".join(f"{x['radius_error_mm']['mean']:.2f} / {x['end_error_mm']['mean']:.2f}" for x in r["rounds"])
        print(f"  variant {r['seed']}: {seen}; {r['cost']['strokes']} arcs, {r['cost']['wipes']} wipes, "
              f"{r['cost']['robot_minutes']:.1f} robot-minutes")  # fmt: skip
    write_json(args.out / "robot_arcs.json", {"args": {**vars(args), "out": str(args.out)}, "robots": rows})
    print(f"wrote {args.out / 'robot_arcs.json'} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
