"""`cpgdraw learn-arcs`: learn the arc coordination (GA at two starts, IDW + refinement at sample starts).

Writes DIR/arc_map.json (the map `cpgdraw draw` plans arcs with) and DIR/arc_learning.json (the log),
atomically at the end (a run is about two minutes: no checkpoints; an interrupted run leaves DIR as it was).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing.shipped import default_calibration
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator
from cpgdraw.perception.calibration import Calibration
from cpgdraw.scripts.runs import command_line, output_folder, refuse_overwrite, robot_spec, run_dir
from cpgdraw.transfer.acquisition import default_starts
from cpgdraw.transfer.arc_learning import ArcLearnConfig, learn_arcs
from cpgdraw.transfer.arc_map import NOMINAL, ArcMap


def run_learn_arcs(args: argparse.Namespace) -> int:
    sheet_mm = tuple(float(v) for v in args.sheet_mm)
    args.out = args.out if args.out is not None else run_dir("learn-arcs", args.seed)
    refuse_overwrite(args.out, "arc_map.json", args)
    config = ArcLearnConfig(samples=args.samples, arcs_per_start=args.arcs, generations=args.generations,
                            population=args.population, refine_evals=args.refine_evals, seed=args.seed)  # fmt: skip
    spec = robot_spec(args)
    if spec is not None and args.calibration is None:
        raise CpgdrawError(
            f"a variant needs its own calibration: cpgdraw calibrate --robot-seed {args.robot_seed} first, "
            "then --calibration DIR/calibration.json"
        )
    cal = Calibration.load(args.calibration) if args.calibration else default_calibration(sheet_mm)
    program = ArcMap(np.zeros((1, 2)), NOMINAL[None], sheet_mm).program
    sim = StrokeSimulator(make_sheet(sheet_mm), StrokeConfig(duration_s=program.duration_s), robot=spec)
    t0 = time.perf_counter()
    try:
        arc_map, log = learn_arcs(
            sim,
            lambda p: cal.joints_for(p, extrapolate=True),
            sheet_mm,
            default_starts(sheet_mm),
            config,
            progress=not args.quiet,
        )
    finally:
        sim.close()
    arc_map.meta.update(command=command_line(args), seconds=time.perf_counter() - t0)
    with output_folder(args, "learn-arcs", args.seed) as (out, work):
        arc_map.save(work / "arc_map.json")
        assets.write_json(work / "arc_learning.json", {"log": log, "config": config.__dict__})
    for row in log:
        b, a = row["before"], row["after"]
        print(f"{row['how']:>10} at {np.round(row['start_mm'], 1).tolist()} mm: RMS {b[0]:.3f} -> {a[0]:.3f} mm, "
              f"end gap {b[1]:.3f} -> {a[1]:.3f} mm ({row['evaluations']} evaluations)")  # fmt: skip
    print(f"wrote {out / 'arc_map.json'} in {time.perf_counter() - t0:.0f} s")
    return 0
