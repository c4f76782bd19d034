"""`cpgdraw learn --robot URL | --robot-seed S --calibration C`: learning on the robot itself, through `Robot`.

--from MAP (default: the shipped map of the sheet) fine-tunes that map on the robot (transfer.fine_tune);
--from none learns the v1 map from nothing (secant acquisition, SOM + IDW, straightness refinement). Strokes
are measured by the encoders through the arm model fitted to the calibration's observations (the
calibration_data.json beside --calibration, when there) and by the camera, on a board that keeps its ink;
wipes are asked through the robot. map.json and learning.json (the cost: strokes, wipes, robot-minutes).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.robot_learning.board import BoardExecutor, CountingRobot
from cpgdraw.robots.protocol import RobotFault
from cpgdraw.scripts.runs import command_line, output_folder, refuse_overwrite


def robot_for(args: argparse.Namespace):
    """The robot to learn on: a NAO over NAOqi, or the simulated variant; the calibration it needs."""
    from cpgdraw.perception.calibration import Calibration

    if args.calibration is None:
        seed = args.robot_seed if args.robot_seed is not None else 0
        where = f"--robot {args.robot}" if args.robot else f"--robot-seed {seed}"
        raise CpgdrawError(
            f"learning on a robot needs that robot's calibration: run `cpgdraw calibrate {where} --out runs/cal` "
            "and pass --calibration runs/cal/calibration.json"
        )
    calibration = Calibration.load(args.calibration)
    if args.robot is not None:
        from cpgdraw.robots.naoqi_robot import NaoqiRobot

        return NaoqiRobot(args.robot, tuple(args.sheet_mm)), calibration
    from cpgdraw.envs.robot_spec import RobotSpec
    from cpgdraw.robots.sim_robot import SimRobot

    return SimRobot(tuple(args.sheet_mm), robot=RobotSpec.sample(args.robot_seed)), calibration


def arm_model(calibration_path: Path, sheet_mm):
    """The planar arm fitted to the calibration's own observations, if they were saved beside it."""
    data_path = Path(calibration_path).with_name("calibration_data.json")
    if not data_path.exists():
        return None, None
    from cpgdraw.envs.scene import make_sheet
    from cpgdraw.robot_learning.identify import identify_arm

    data = assets.read_json(data_path)
    return identify_arm(np.array(data["positions_mm"]), np.array(data["joints_rad"]), make_sheet(sheet_mm))


def run_robot_learn(args: argparse.Namespace) -> int:
    if args.max_strokes is not None and args.max_strokes < 1:
        raise CpgdrawError(f"--max-strokes must be >= 1, got {args.max_strokes}")
    if not 0 <= args.arc_strokes <= 10_000:
        raise CpgdrawError(f"--arc-strokes must be in [0, 10000], got {args.arc_strokes}")
    if args.out is not None:
        refuse_overwrite(args.out, "map.json", args)
    base, calibration = robot_for(args)
    robot = CountingRobot(base)
    try:
        with output_folder(args, "learn", args.seed) as (out, work):
            learn_into(args, robot, calibration, out, work)
    finally:
        robot.close()
    return 0


def learn_into(args, robot: CountingRobot, calibration, out: Path, work: Path) -> None:
    from cpgdraw.drawing.shipped import default_map
    from cpgdraw.studies.mismatch import learn_scratch
    from cpgdraw.transfer.coordination_map import CoordinationMap
    from cpgdraw.transfer.fine_tune import FineTuneConfig, fine_tune

    arm, fit = arm_model(args.calibration, args.sheet_mm)
    t0 = time.perf_counter()
    scratch = args.from_map is not None and args.from_map.lower() == "none"
    strokes = args.max_strokes or (2000 if scratch else 300)
    executor = BoardExecutor(robot, calibration, arm=arm, wipe_budget=args.max_wipes)
    meta = {"command": command_line(args), "seed": args.seed, "robot": args.robot, "robot_seed": args.robot_seed}
    latest: dict = {}
    try:
        if scratch:
            cmap, log = learn_scratch(executor, strokes, args.seed), {}
        else:
            prior = default_map(tuple(args.sheet_mm)) if args.from_map is None else CoordinationMap.load(args.from_map)
            latest["map"], latest["log"] = prior, {}

            def checkpoint(cmap, log):
                latest["map"], latest["log"] = cmap, log

            cmap, log = fine_tune(prior, executor, FineTuneConfig(max_strokes=strokes), args.seed, quiet=args.quiet,
                                  on_round=checkpoint)  # fmt: skip
    except RobotFault as fault:
        kept = keep_records(out, executor, robot, latest, meta, str(fault))
        raise RobotFault(f"{fault}; what was learned before is in {kept}") from None
    cmap.meta = {**cmap.meta, **meta, "from": "none" if scratch else str(args.from_map or "shipped")}
    cmap.save(work / "map.json")
    written = [out / "map.json"]
    if args.arc_strokes:
        arc_log = learn_arcs_into(args, executor, calibration, work)
        log = {**log, "arcs": arc_log}
        written.append(out / "arc_map.json")
    cost = robot.cost.to_dict()
    robot.request_wipe()  # hand the board back clean (not counted in the learning's cost): ink hides the markers
    doc = {**meta, "seconds": time.perf_counter() - t0, "cost": cost, "arm_fit": fit, "fine_tune": log,
           "unseen_strokes": executor.unseen}  # fmt: skip
    assets.write_json(work / "learning.json", doc)
    print(
        f"{cost['strokes']} strokes, {cost['wipes']} wipes, {cost['robot_minutes']:.1f} robot-minutes "
        f"({executor.unseen} strokes measured by the encoders alone); wrote "
        f"{', '.join(str(p) for p in written)} and {out / 'learning.json'}; "
        "asked for a last wipe to hand over a clean board"
    )


def keep_records(out: Path, executor: BoardExecutor, robot: CountingRobot, latest: dict, meta: dict, why: str):
    """What a run stopped by the robot had measured: every stroke, the map as of its last finished round."""
    kept = out.parent / f"{out.name}-stopped"
    doc = {**meta, "stopped": why, "cost": robot.cost.to_dict(), "fine_tune": latest.get("log", {})}
    assets.write_json(kept / "strokes.json", {"strokes": executor.history})
    assets.write_json(kept / "learning.json", doc)
    if "map" in latest:
        latest["map"].meta = {**latest["map"].meta, **meta, "stopped": why}
        latest["map"].save(kept / "map.json")
    return kept


def learn_arcs_into(args, executor: BoardExecutor, calibration, work: Path) -> dict:
    """The shipped arc map's dynamics numbers fine-tuned on the robot (transfer.arc_fine_tune)."""
    from cpgdraw.transfer.arc_fine_tune import ArcFineTuneConfig, fine_tune_arcs
    from cpgdraw.transfer.arc_map import ArcMap

    config = ArcFineTuneConfig(max_strokes=args.arc_strokes, rounds=min(2, args.arc_strokes))
    arc_map, log = fine_tune_arcs(ArcMap.load_default(), executor, calibration.joints_for, config, args.seed,
                                  quiet=args.quiet)  # fmt: skip
    arc_map.save(work / "arc_map.json")
    return log
