"""`cpgdraw acquire`: NSGA-II acquisition for every (start, angle, length) target; Figure 2."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from cpgdraw import envs
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.assets.io import write_json
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.scripts.plots import plot_acquisition
from cpgdraw.scripts.runs import command_line, output_folder, refuse_overwrite
from cpgdraw.transfer.acquisition import ACQUISITION_FORMAT, GAConfig, acquire_line, default_starts, load_acquisition


def redraw(env, start_mm, angle_deg, length_mm, alpha_star) -> dict:
    """Execute alphas in the env from a fresh reset: the measured line, not the GA's record."""
    env.reset(options={"start_mm": start_mm, "target": (angle_deg, length_mm)})
    _, _, _, _, info = env.step(np.asarray(alpha_star))
    return {
        "angle_deg": info["angle_deg"],
        "length_mm": info["length_mm"],
        "angle_error_deg": info["angle_error_deg"],
        "length_error_mm": info["length_error_mm"],
        "straightness_mm": info["straightness_mm"],
    }


def run_acquire(args: argparse.Namespace) -> int:
    if args.model_free:
        from cpgdraw.scripts.model_free import run_acquire_model_free

        return run_acquire_model_free(args)
    if args.robot_seed is not None:
        raise CpgdrawError("--robot-seed needs --model-free: the GA's IK seeding and bounds use the nominal model")
    sheet = make_sheet(tuple(args.sheet_mm))
    starts = [tuple(s) for s in (args.start_mm or default_starts(args.sheet_mm))]
    base = GAConfig.paper() if args.paper else GAConfig()
    generations = args.max_generations or base.max_generations
    config = dataclasses.replace(base, max_generations=generations, pop_size=args.pop_size)
    for length in args.lengths:
        if not 0 < length <= config.max_line_mm:
            raise CpgdrawError(f"--lengths must be in (0, {config.max_line_mm:g}] mm, got {length:g}")
    if args.out is not None:
        refuse_overwrite(args.out, "acquisition.json", args)
    sim = StrokeSimulator(sheet)
    env = gym.make(envs.ENV_ID, sheet_mm=tuple(args.sheet_mm)).unwrapped
    for s in starts:  # fail before any work on a bad start
        env.reset(options={"start_mm": s})
    targets = [(s, a, length) for s in starts for length in args.lengths for a in args.angles]
    meta = {
        "format": ACQUISITION_FORMAT,
        "version": 1,
        "command": command_line(args),
        "seed": args.seed,
        "ga": dataclasses.asdict(config),
        "sheet_mm": [sim.sheet.width_mm, sim.sheet.height_mm],
    }
    with output_folder(args, "acquire", args.seed, resumable=True, fresh=not args.resume) as (out, work):
        entries = resumed_entries(work / "acquisition.json", meta) if args.resume else []
        done = {(tuple(e["start_mm"]), e["angle_deg"], e["length_mm"]) for e in entries}
        for i, (start, angle, length) in enumerate(tqdm(targets, desc="acquire", unit="line", disable=args.quiet)):
            if (tuple(float(v) for v in start), float(angle), float(length)) in done:
                continue
            result = acquire_line(sim, start, angle, length, config, seed=args.seed + i)
            entry = dataclasses.asdict(result)
            entry["drawn"] = redraw(env, start, angle, length, result.alpha_star)
            entries.append(entry)
            # every finished line is kept (an interrupted run resumes with --resume), marked incomplete
            write_json(work / "acquisition.json", {**meta, "complete": False, "entries": entries})
        write_json(work / "acquisition.json", {**meta, "complete": True, "entries": entries})
        plot_acquisition(entries, front_traces(sim, entries), meta["sheet_mm"], work / "acquisition.png")
        summarise(entries)
        print(f"wrote {out / 'acquisition.json'} and {out / 'acquisition.png'}")
    return 0


def resumed_entries(path: Path, meta: dict) -> list[dict]:
    """The finished lines of an earlier run with the same settings (CpgdrawError if the settings differ)."""
    if not path.exists():
        raise CpgdrawError(f"--resume: no earlier acquisition in {path.parent}")
    old = load_acquisition(path)
    if old.get("ga") != meta["ga"] or old.get("seed") != meta["seed"]:
        raise CpgdrawError("--resume: the earlier acquisition used another seed or GA settings")
    return list(old["entries"])


def front_traces(sim: StrokeSimulator, entries: list[dict]) -> dict:
    """Ink of every kept front member and of the final solution, re-run in one batch per target."""
    traces = {}
    for e in entries:
        front = np.array(e["pareto"])[:, :2]
        alphas = np.vstack([front, e["alpha_star"]])
        q = np.repeat(sim.sheet.joints_for(np.array(e["start_mm"]))[None], len(alphas), 0)
        batch = sim.evaluate(q, alphas)
        key = (tuple(e["start_mm"]), e["angle_deg"], e["length_mm"])
        traces[key] = {"front": batch.measure.traces[:-1], "final": batch.measure.traces[-1]}
    return traces


def summarise(entries: list[dict]) -> None:
    ang = np.array([abs(e["drawn"]["angle_error_deg"]) for e in entries])
    lng = np.array([abs(e["drawn"]["length_error_mm"]) for e in entries])
    secs = np.array([e["seconds"] for e in entries])
    evals = np.array([e["evaluations"] for e in entries])
    ok = np.sum((ang <= 1.0) & (lng <= 0.5))
    print(
        f"{ok}/{len(entries)} lines within 1 deg and 0.5 mm (re-run in the env); "
        f"max |angle error| {ang.max():.3f} deg, max |length error| {lng.max():.3f} mm"
    )
    print(f"median {np.median(secs):.2f} s and {np.median(evals):.0f} evaluations per line; total {secs.sum():.1f} s")
