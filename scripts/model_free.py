"""The model-free variants of `cpgdraw acquire` and `cpgdraw learn` (--model-free): encoders and camera only.

The learner drives a simulated NAO through the `Robot` protocol only (robot_learning.board.BoardExecutor on
a CountingRobot): starts from --calibration, strokes measured on a board that keeps its ink.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cpgdraw import assets
from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception.calibration import Calibration
from cpgdraw.robot_learning.board import BoardExecutor, CountingRobot
from cpgdraw.robots.sim_robot import SimRobot
from cpgdraw.scripts.robot_learn import arm_model
from cpgdraw.scripts.runs import command_line, output_folder, refuse_overwrite, robot_spec
from cpgdraw.transfer.acquisition import ACQUISITION_FORMAT, DEFAULT_STARTS_MM, acquired_at
from cpgdraw.transfer.learning import LearnConfig, Learner
from cpgdraw.transfer.secant import acquire_secant


def executor_for(args: argparse.Namespace) -> BoardExecutor:
    """The simulated robot (a variant with --robot-seed) behind the Robot protocol, with its calibration."""
    if args.robot_seed is not None and args.calibration is None:
        raise CpgdrawError(
            f"a variant needs its own calibration: run `cpgdraw calibrate --robot-seed {args.robot_seed} --out "
            f"runs/cal{args.robot_seed}` and pass --calibration runs/cal{args.robot_seed}/calibration.json"
        )
    calibration = Calibration.load(args.calibration) if args.calibration else Calibration.load_default()
    arm = arm_model(args.calibration, DEFAULT_SHEET_MM)[0] if args.calibration else None
    return BoardExecutor(CountingRobot(SimRobot(robot=robot_spec(args))), calibration, arm=arm)


def run_acquire_model_free(args: argparse.Namespace) -> int:
    """Secant acquisition per start, every line measured by the camera; acquisition.json with strokes."""
    if args.out is not None:
        refuse_overwrite(args.out, "acquisition.json", args)
    with output_folder(args, "acquire", args.seed) as (out, work):
        acquire_into(args, out, work)
    return 0


def acquire_into(args: argparse.Namespace, out: Path, work: Path) -> None:
    executor = executor_for(args)
    starts = [tuple(s) for s in (args.start_mm or DEFAULT_STARTS_MM)]
    targets = np.array([(a, length) for length in args.lengths for a in args.angles])
    entries = []
    meta = {"format": ACQUISITION_FORMAT, "version": 1, "command": command_line(args), "model_free": True}
    meta["robot_seed"] = args.robot_seed
    meta["sheet_mm"] = list(executor.sheet_mm)
    t0 = time.perf_counter()
    for start in tqdm(starts, desc="acquire (secant)", unit="start", disable=args.quiet):
        executor.calibration.joints_for(np.array(start))  # a start off the calibrated sheet fails here
        r = acquire_secant(executor, np.array(start), targets)
        for k, (angle, length) in enumerate(targets):
            entries.append(
                {
                    "start_mm": list(start),
                    "angle_deg": float(angle),
                    "length_mm": float(length),
                    "alpha_star": r.alpha_star[k].tolist(),
                    "evaluations": float(r.strokes_per_line[k]),
                    "converged": bool(r.converged[k]),
                    "seen": {
                        "angle_error_deg": float(r.angle_error_deg[k]),
                        "length_error_mm": float(r.length_error_mm[k]),
                    },
                }
            )
        doc = {**meta, "complete": False, "strokes": executor.strokes, "entries": entries}
        assets.write_json(work / "acquisition.json", doc)
    assets.write_json(work / "acquisition.json", {**doc, "complete": True})
    executor.robot.close()
    ok = sum(e["converged"] for e in entries)
    print(
        f"{ok}/{len(entries)} lines within 1 deg and 0.5 mm as the camera saw them; {executor.strokes} strokes in all "
        f"(median {np.median([e['evaluations'] for e in entries]):.1f} per line); {time.perf_counter() - t0:.1f} s"
    )
    print(f"wrote {out / 'acquisition.json'}")


def first_lines(learner: Learner, acquisition: Path | None, first) -> np.ndarray:
    """Sample 1's alphas: from a model-free acquisition file, else by the secant method now."""
    if acquisition is not None:
        by = acquired_at(acquisition, first)
        missing = [t for t in map(tuple, learner.targets.tolist()) if t not in by]
        if missing:
            raise CpgdrawError(f"{acquisition} lacks lines {missing[:3]} ... from {list(first)}")
        return np.array([by[t] for t in map(tuple, learner.targets.tolist())])
    return acquire_secant(learner.executor, np.array(first), learner.targets).alpha_star


def run_learn_model_free(args: argparse.Namespace) -> int:
    if args.out is not None:
        refuse_overwrite(args.out, "map.json", args)
    with output_folder(args, "learn", args.seed) as (out, work):
        learn_model_free_into(args, out, work)
    return 0


def learn_model_free_into(args: argparse.Namespace, out: Path, work: Path) -> None:
    config = LearnConfig(method=args.method, max_trials=args.max_trials, lengths_mm=tuple(sorted(args.lengths)))
    learner = Learner(None, config, seed=args.seed, executor=executor_for(args))
    first = DEFAULT_STARTS_MM[0]
    t0 = time.perf_counter()
    acquisition = None if args.acquisition in (None, "none") else Path(args.acquisition)
    bar = lambda indices: tqdm(indices, desc="learn (model-free)", unit="sample", disable=args.quiet)  # noqa: E731
    learner.learn_map(args.samples, (first, first_lines(learner, acquisition, first), "secant"), progress=bar)
    strokes = learner.executor.strokes
    meta = {
        "command": command_line(args),
        "seed": args.seed,
        "method": args.method,
        "model_free": True,
        "robot_seed": args.robot_seed,
        "samples": len(learner.records),
        "strokes": strokes,
        "cost": learner.executor.robot.cost.to_dict(),
    }
    learner.coordination_map(meta).save(work / "map.json")
    assets.write_json(work / "learning.json", {**meta, "seconds": time.perf_counter() - t0, "records": learner.records})
    learner.executor.robot.close()
    cost = learner.executor.robot.cost
    print(
        f"{len(learner.records)} samples, {strokes} strokes, {cost.wipes} wipes, {cost.robot_minutes:.1f} "
        f"robot-minutes ({1000 * (time.perf_counter() - t0) / max(strokes, 1):.1f} ms per stroke here); "
        f"wrote {out / 'map.json'} and {out / 'learning.json'}"
    )
