"""`cpgdraw bench`: every speed and accuracy figure in one run, and the CPG vs IK comparison."""

from __future__ import annotations

import argparse
import platform
import resource
import time
from pathlib import Path

import numpy as np

from cpgdraw.assets import write_json
from cpgdraw.envs.measure import PAPER_ANGLES_DEG
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.envs.speed import env_speed
from cpgdraw.scripts.runs import output_folder
from cpgdraw.transfer.acquisition import DEFAULT_STARTS_MM, acquired_at


def ga_speed(n_targets: int) -> dict:
    from cpgdraw.transfer.acquisition import GAConfig, acquire_line

    sim = StrokeSimulator()
    targets = [(DEFAULT_STARTS_MM[0], a, 15.0) for a in PAPER_ANGLES_DEG][:n_targets]
    runs = [acquire_line(sim, s, a, length, GAConfig(), seed=i) for i, (s, a, length) in enumerate(targets)]
    return {
        "targets": len(runs),
        "seconds_per_target_median": float(np.median([r.seconds for r in runs])),
        "evaluations_per_target_median": float(np.median([r.evaluations for r in runs])),
    }


def learning_speed(samples: int) -> dict:
    from cpgdraw import assets
    from cpgdraw.transfer.learning import LearnConfig, Learner

    sim = StrokeSimulator()
    learner = Learner(sim, LearnConfig(method="angle+length"), seed=0)
    first = DEFAULT_STARTS_MM[0]
    by = acquired_at(assets.path("acquisition.json"), first)
    learner.refine(np.array(first), np.array([by[tuple(t)] for t in learner.targets.tolist()]), "ga")
    t0 = time.perf_counter()
    for i in range(1, samples):
        learner.learn_sample(i)
    return {"samples": samples - 1, "seconds_per_sample": (time.perf_counter() - t0) / max(1, samples - 1)}


def perception_speed(letters: str = "AXYZ") -> dict:
    from cpgdraw.perception import extract_lines
    from cpgdraw.perception.patterns import figure_lines, render_pattern
    from cpgdraw.robots import camera_view

    images = [camera_view(render_pattern(figure_lines(n))) for n in letters]
    times = []
    for image in images * 3:
        t0 = time.perf_counter()
        extract_lines(image)
        times.append(time.perf_counter() - t0)
    return {"images": len(times), "ms_per_image_median": 1000 * float(np.median(times)), "size": "640x480"}


def draw_comparison(letters, out: Path, film: bool = True) -> dict:
    """Each letter drawn by the CPG (default; the v1 map alone; the v0 map alone) and by the IK baseline (same
    calibration and physics), small videos (film=False: none)."""
    from cpgdraw.drawing import DrawConfig
    from cpgdraw.drawing.figure import Drawer, draw_builtin
    from cpgdraw.drawing.output import save_drawing
    from cpgdraw.drawing.shipped import map_for
    from cpgdraw.perception.patterns import figure_lines, render_pattern
    from cpgdraw.robots import FilmConfig

    alone = DrawConfig(rehearse="off", correct_starts=False, join_strokes=False)  # the map alone, the paper's way
    drawers = {  # name: controller, map, config
        "cpg": ("cpg", "straight", DrawConfig()),  # the default: v1 map, rehearsed, starts from the ink
        "cpg-map": ("cpg", "straight", alone),
        "cpg-v0": ("cpg", "angle+length", alone),  # the paper's two alphas
        "ik": ("ik", "straight", DrawConfig()),
    }
    rows = {}
    for name, (controller, method, config) in drawers.items():
        for letter in letters:
            t0 = time.perf_counter()
            drawer = Drawer(controller, map_for(None, method))
            drawing = draw_builtin(letter, film=FilmConfig(160, 120) if film else None, drawer=drawer, config=config)
            save_drawing(out / f"{name}_{letter}", drawing, render_pattern(figure_lines(letter)), letter)
            seconds = time.perf_counter() - t0
            strokes = drawing.strokes
            rows[f"{name}:{letter}"] = {
                **drawing.metrics_vs_figure,
                "jerk_m2_s6": float(np.mean([s["truth"]["jerk_m2_s6"] for s in strokes])),
                "straightness_mm": float(np.max([s["truth"]["straightness_mm"] for s in strokes])),
                "commands_per_line": float(np.sum([s["commands"] for s in strokes]) / max(1, len(drawing.lines))),
                "commands_per_stroke": float(np.mean([s["commands"] for s in strokes])),
                "plan_ms_per_line": 1000 * float(np.mean([s["plan_s"] for s in strokes])),
                "seconds": seconds,
            }
    return rows


def run_bench(args: argparse.Namespace) -> int:
    t_start = time.perf_counter()
    with output_folder(args, "bench") as (out, work):
        return bench_into(args, out, work, t_start)


def bench_into(args: argparse.Namespace, out: Path, work: Path, t_start: float) -> int:
    quick = args.quick
    letters = ["A"] if quick else ["A", "X", "Y", "Z"]
    print("benchmarking the env ...", flush=True)
    result = {"quick": quick, "python": platform.python_version()}
    result["env"] = env_speed(64, 2 if quick else 9)
    print("GA ...", flush=True)
    result["ga"] = ga_speed(1 if quick else 8)
    print("learning ...", flush=True)
    result["learning"] = learning_speed(4 if quick else 50)
    print("perception ...", flush=True)
    result["perception"] = perception_speed("A" if quick else "AXYZ")
    print("drawing (CPG and IK) ...", flush=True)
    result["drawing"] = draw_comparison(letters, work / "draw", film=not quick)  # --quick: no videos
    result["peak_memory_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    result["duration_s"] = time.perf_counter() - t_start
    write_json(work / "bench.json", result)
    print_table(result, letters)
    print(f"wrote {out / 'bench.json'}")
    return 0


def print_table(r: dict, letters) -> None:
    e = r["env"]
    print(f"\nmachine: {e['machine']} ({e['threads']} rollout threads)")
    print(f"raw mujoco.rollout          {e['raw_rollout_steps_per_s']:>12,.0f} steps/s")
    print(
        f"vector env (64 strokes)     {e['vector_env_strokes_per_s']:>12,.1f} strokes/s = "
        f"{e['vector_env_steps_per_s']:,.0f} steps/s, ratio to raw {e['vector_to_raw_ratio']:.3f}"
    )
    print(f"single env benchmark_step   {e['single_env_strokes_per_s']:>12,.1f} strokes/s")
    print(
        f"GA                          {r['ga']['seconds_per_target_median']:>12.2f} s/target "
        f"({r['ga']['evaluations_per_target_median']:.0f} evaluations)"
    )
    print(f"learning                    {r['learning']['seconds_per_sample']:>12.3f} s/sample")
    print(f"extract_lines               {r['perception']['ms_per_image_median']:>12.1f} ms/image (640x480)")
    cpg_s = np.mean([r["drawing"][f"cpg:{x}"]["seconds"] for x in letters])
    video = "no video: --quick" if r["quick"] else "small video"
    print(f"drawing one letter (CPG)    {cpg_s:>12.2f} s ({video})")
    print(f"peak memory                 {r['peak_memory_mb']:>12.0f} MB; whole bench {r['duration_s']:.0f} s")
    print(
        f"\n{'letter':7}{'ctrl':7}{'coverage':>9}{'precision':>10}{'chamfer':>9}{'p95':>8}{'max':>8}{'max bow':>9}"
        f"{'jerk (m/s^3)^2':>16}"
        f"{'commands/line':>14}{'plan ms/line':>13}"
    )
    for key, row in r["drawing"].items():
        controller, letter = key.split(":")
        print(
            f"{letter:7}{controller:7}{100 * row['coverage']:8.1f}%{100 * row['precision']:9.1f}%"
            f"{row['chamfer_mm']:7.2f}mm{row['p95_mm']:6.2f}mm{row['max_mm']:6.2f}mm{row['straightness_mm']:7.2f}mm"
            f"{row['jerk_m2_s6']:16.3g}"
            f"{row['commands_per_line']:14.1f}"
            f"{row['plan_ms_per_line']:13.3f}"
        )
