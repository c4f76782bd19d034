"""`cpgdraw learn`: the transfer loop over N samples; map.json, learning.json, Figures 4-6."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cpgdraw import assets
from cpgdraw.assets import DEFAULT_SHEET_MM, read_json, write_json
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.measure import wrap_deg
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.scripts.plots import LEARNING_FIGURES, plot_learning
from cpgdraw.scripts.runs import command_line, output_folder, refuse_overwrite
from cpgdraw.transfer.acquisition import GAConfig, acquire_line, acquired_at, default_starts
from cpgdraw.transfer.learning import LearnConfig, Learner
from cpgdraw.transfer.som import SOMConfig


def first_alphas(learner: Learner, acquisition: Path | None, seed: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Sample 1: the GA's alphas at the acquisition start, from a file; lines it lacks are run by the GA."""
    first_start = list(default_starts(learner.executor.sheet_mm)[0])  # sample 1: the first acquisition start
    targets = [(float(a), float(length)) for a, length in learner.targets]
    by_target: dict = {}
    if acquisition is not None:
        by_target = acquired_at(acquisition, first_start)
        if not by_target:
            raise CpgdrawError(f"{acquisition} lacks lines from {first_start}; run `cpgdraw acquire`")
    missing = [t for t in targets if t not in by_target]
    for i, (a, length) in enumerate(tqdm(missing, desc="GA for sample 1", unit="line", disable=not missing)):
        line = acquire_line(learner.executor.sim, first_start, a, length, GAConfig(), seed=seed + i)
        by_target[(a, length)] = line.alpha_star
    return np.array(first_start), np.array([by_target[t] for t in targets]), "ga"


def run_learn(args: argparse.Namespace) -> int:
    if args.robot is not None or (args.robot_seed is not None and not args.model_free):
        from cpgdraw.scripts.robot_learn import run_robot_learn

        return run_robot_learn(args)
    if args.model_free:
        from cpgdraw.scripts.model_free import run_learn_model_free

        return run_learn_model_free(args)
    if args.robot_seed is not None:
        raise CpgdrawError("--robot-seed needs --model-free: the transfer places starts by the nominal model's IK")
    config = LearnConfig(
        som=SOMConfig(*args.som_grid),
        method=args.method,
        max_trials=args.max_trials,
        angle_tol_deg=args.angle_tol,
        length_tol_mm=args.length_tol,
        lengths_mm=tuple(sorted(args.lengths)),
        angles_deg=tuple(float(wrap_deg(a)) for a in args.angles),
    )
    if args.out is not None:
        refuse_overwrite(args.out, "map.json", args)
    with output_folder(args, "learn", args.seed, resumable=True, fresh=not args.resume) as (out, work):
        learn_into(args, config, out, work)
    if args.no_figures:  # the figures of a run this one continued or replaced would not show its records
        for name in LEARNING_FIGURES:
            (out / name).unlink(missing_ok=True)
    return 0


def learn_into(args: argparse.Namespace, config: LearnConfig, out: Path, work: Path) -> None:
    checkpoint = work / "checkpoint.json"
    sim = StrokeSimulator(make_sheet(tuple(args.sheet_mm)))
    learner = Learner(sim, config, seed=args.seed)
    t0 = time.perf_counter()
    if args.resume:
        if not checkpoint.exists():
            raise CpgdrawError(f"--resume: no checkpoint of an earlier run in {out}")
        learner.restore(read_json(checkpoint))
        print(f"resumed at sample {len(learner.records) + 1}")
    first = None
    if not learner.records:
        shipped = assets.path("acquisition.json") if tuple(args.sheet_mm) == DEFAULT_SHEET_MM else None
        acquisition = None if args.acquisition == "none" else Path(args.acquisition) if args.acquisition else shipped
        first = first_alphas(learner, acquisition, args.seed)
    meta = {"command": command_line(args), "seed": args.seed, "method": args.method}
    bar = lambda indices: tqdm(indices, desc=f"learn ({args.method})", unit="sample", disable=args.quiet,  # noqa: E731
                               initial=len(learner.records) or 1, total=args.samples)  # fmt: skip
    # after each sample a checkpoint: an interrupted run resumes there and loses no sample
    learner.learn_map(args.samples, first, progress=bar, after_sample=lambda lr: write_json(checkpoint, lr.state()))
    seconds = time.perf_counter() - t0
    meta["samples"] = len(learner.records)
    meta["strokes"] = learner.executor.strokes
    learner.coordination_map(meta).save(work / "map.json")
    write_json(work / "learning.json", {**meta, "seconds": seconds, "records": learner.records})
    write_json(checkpoint, learner.state())
    if not args.no_figures:
        plot_learning(learner.records, work, learner.config.angles_deg)
    summarise(learner.records, seconds)
    figures = "" if args.no_figures else " and fig4/5/6 PNGs"
    print(f"wrote {out / 'map.json'}, {out / 'learning.json'}{figures} in {out}")


def summarise(records: list[dict], seconds: float) -> None:
    late = records[80:100] if len(records) >= 100 else records[-max(1, len(records) // 5) :]
    err = [np.abs(np.array(r["initial_angle_error_deg"]))[np.array(r.get("reachable", [True] * 16))] for r in late]
    trials = np.concatenate(
        [np.array(r["trials"])[np.array(r.get("reachable", [True] * 16))] for r in records[1:]] or [[0]]
    )
    fails = sum(
        int(np.sum((np.abs(r["final_angle_error_deg"]) > 1.0) & np.array(r.get("reachable", True)))) for r in records
    )
    print(
        f"mean |initial angle error| over the last {len(late)} samples: {np.mean(np.concatenate(err)):.2f} deg "
        f"(reachable lines); trials per line median {np.median(trials):.0f}, 95th percentile "
        f"{np.percentile(trials, 95):.0f}; {fails} reachable lines left above 1 deg; {seconds:.1f} s"
    )
