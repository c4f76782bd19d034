"""`cpgdraw calibrate`: image -> joint calibration (paper 5.3) on the simulated NAO.

The procedure is `robot_learning.calibrate` (through the Robot interface: encoders and camera images only);
the accuracy check executes the calibration's joints in the simulator and measures the pen tip there.
"""

from __future__ import annotations

import argparse

from cpgdraw import assets
from cpgdraw.robot_learning import calibrate, calibration_accuracy
from cpgdraw.robots import SimRobot
from cpgdraw.scripts.runs import command_line, output_folder, robot_spec


def run_calibrate(args: argparse.Namespace) -> int:
    spec = robot_spec(args)
    if args.robot is not None:
        from cpgdraw.robots.naoqi_robot import NaoqiRobot

        robot = NaoqiRobot(args.robot, tuple(args.sheet_mm))
    else:
        robot = SimRobot(tuple(args.sheet_mm), robot=spec)
    meta = {"command": command_line(args), "robot_seed": args.robot_seed}
    try:
        run = calibrate(robot, args.samples, args.seed, quiet=args.quiet, meta=meta, focus=args.focus,
                        near_sheet_mm=args.near_sheet_mm)
        acc = None
        if isinstance(robot, SimRobot):  # the check needs the simulator's truth
            robot.place_figure(None)  # a fresh sheet: the check's dots are not the calibration's
            acc = calibration_accuracy(robot, run.calibration, 100, seed=args.seed + 1)
    finally:
        robot.close()
    cal = run.calibration
    if acc is not None:
        cal.meta["accuracy"] = acc
    with output_folder(args, "calibrate", args.seed) as (out, work):
        cal.save(work / "calibration.json")
        data = {"positions_mm": run.positions_mm, "joints_rad": run.joints_rad}
        assets.write_json(work / "calibration_data.json", data)
    print(
        f"marker height {run.marker_height_mm:.2f} mm; {len(run.positions_mm)} postures seen over the sheet, "
        f"{run.postures_tried} visited; trainbr: {run.train.epochs} epochs, effective parameters "
        f"{run.train.gamma:.1f} of {cal.meta['n_params']}"
    )
    if acc is not None:
        print(
            f"pen tip vs requested point over {acc['points']} random points (simulator): RMS {acc['rms_mm']:.3f} mm, "
            f"max {acc['max_mm']:.3f} mm"
        )
    print(f"wrote {out / 'calibration.json'}")
    return 0
