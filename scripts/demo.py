"""`cpgdraw demo`: the main job with shipped defaults: draw the paper's letters A, X, Y, Z (Figure 8), and an S
and a smiley, whose arcs are each one NaoDrawArc-v0 action (the paper's future work).

`--directions` draws instead the 8 paper directions from one start with GA alphas (default: the shipped
acquisition's first start, the sheet centre).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import signal
import threading
import time

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np

from cpgdraw import assets, envs
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing.figure import draw_builtin
from cpgdraw.drawing.output import save_drawing
from cpgdraw.perception.patterns import CURVED_FIGURES, builtin_figure, figure_lines
from cpgdraw.robots.protocol import REST_RAD
from cpgdraw.scripts.draw import filmed
from cpgdraw.scripts.runs import output_folder
from cpgdraw.transfer.acquisition import load_acquisition


def run_demo(args: argparse.Namespace) -> int:
    if args.directions:
        return run_directions(args)
    t0, rows = time.perf_counter(), []
    for letter in args.letters:
        if letter not in CURVED_FIGURES:
            figure_lines(letter)  # an unknown figure fails before any work
    with output_folder(args, "demo") as (out, work):
        # one figure per process, two at a time: a drawing and its film hold Python's GIL, so two processes use
        # both cores where threads would take turns (each figure's result is the same as drawn alone)
        workers = max(1, min(2, os.cpu_count() or 1, len(args.letters)))
        film_size = argparse.Namespace(width=args.width, height=args.height)  # what `filmed` reads (picklable)
        pool = mp.get_context("spawn").Pool(workers, initializer=_figure_worker)
        try:
            jobs = [(letter, work / letter, film_size) for letter in args.letters]
            for letter, metrics, strokes, seconds in pool.imap(_draw_letter_job, jobs):
                rows.append((letter, metrics))
                print(f"{letter}: {strokes} strokes, {seconds:.1f} s -> {out / letter}", flush=True)
            pool.close()
        except BaseException:  # stopped (SIGTERM, Ctrl-C, a failure): the figures being drawn are stopped at
            pool.terminate()  # once (the staging folder that holds them goes), those not begun are not drawn
            raise
        finally:
            pool.join()
    print(f"\n{'figure':8}{'coverage':>10}{'precision':>11}{'chamfer':>10}{'p95':>10}{'max':>10}")
    for letter, m in rows:
        print(f"{letter:8}{100 * m['coverage']:9.1f}%{100 * m['precision']:10.1f}%{m['chamfer_mm']:8.2f} mm"
              f"{m['p95_mm']:7.2f} mm{m['max_mm']:7.2f} mm")  # fmt: skip
    print(
        f"demo done in {time.perf_counter() - t0:.0f} s: videos {args.out}/<letter>/drawing.mp4, "
        f"reports {args.out}/<letter>/result.json, pictures {args.out}/<letter>/compare.png"
    )
    return 0


def _figure_worker() -> None:
    """A figure's process: stopped (the pool's SIGTERM), it closes its film, so that the encoder ends quietly;
    tqdm's default lock, a multiprocessing semaphore that a stopped process would leave behind (the resource
    tracker's "leaked semaphore" warning), is a thread lock: one process draws one figure."""
    from tqdm import tqdm

    signal.signal(signal.SIGTERM, _stop_figure)
    tqdm.set_lock(threading.RLock())


STOP_WITHIN_S = 10  # a stopped figure's process ends by then whatever its unwinding does


def _stop_figure(signum, frame):
    # a backstop: should the unwinding hang, SIGALRM's default action ends the process (the demo's staging
    # folder, which holds this figure's, is removed by the main process whatever happens here)
    signal.alarm(STOP_WITHIN_S)
    raise SystemExit(130)  # unwinds the figure's `with` blocks (its film is closed), with no traceback printed


def _draw_letter_job(job: tuple) -> tuple[str, dict, int, float]:
    try:
        return _draw_letter(*job)
    except SystemExit:
        # stopped, its staging folder gone: out at once, without the interpreter's finalisation, which would
        # tear down the EGL contexts while the film's thread may be inside one (a stopped process's film is
        # not finished), and join threads that have nothing left to do
        os._exit(130)


def _draw_letter(letter: str, folder, args: argparse.Namespace) -> tuple[str, dict, int, float]:
    """One built-in figure drawn, filmed (the video streams to disk: memory stays flat) and saved into folder."""
    with filmed(folder, args) as (film, staging):
        drawing = draw_builtin(letter, film=film)
        save_drawing(folder, drawing, builtin_figure(letter)[0], letter, staging)
    return letter, drawing.metrics_vs_figure, len(drawing.strokes), drawing.timing_s["total"]


def run_directions(args: argparse.Namespace) -> int:
    path = args.acquisition or assets.path("acquisition.json")
    data = load_acquisition(path)
    entries = data.get("entries", []) if isinstance(data, dict) else []
    start = list(args.start_mm) if args.start_mm else (entries[0]["start_mm"] if entries else None)
    entries = [e for e in entries if e["length_mm"] == args.length and e["start_mm"] == start]
    if not entries:
        raise CpgdrawError(f"{path} has no lines of {args.length:g} mm from {start}; run `cpgdraw acquire`")
    env = gym.make(envs.ENV_ID, render_mode="rgb_array_list", width=args.width, height=args.height).unwrapped
    frames, strokes = [], []
    keys = ("angle_deg", "length_mm", "angle_error_deg", "length_error_mm", "straightness_mm", "start_mm", "end_mm")
    for i, e in enumerate(entries):
        env.reset(options={"start_mm": e["start_mm"], "target": (e["angle_deg"], e["length_mm"]), "keep_ink": i > 0})
        _, _, _, _, info = env.step(np.array(e["alpha_star"]))
        frames += env.render()
        strokes.append({**{k: info[k] for k in keys}, "alpha_star": info["alpha_star"]})
    at_rest = env.renderer.render_pose(REST_RAD, "top")  # the ink laid, the arm moved aside
    env.close()
    with output_folder(args, "demo") as (_, work):
        imageio.mimsave(work / "strokes.gif", frames[::2], duration=1000 * 2 / env.metadata["render_fps"], loop=0)
        imageio.imwrite(work / "strokes.png", at_rest)
        assets.write_json(work / "strokes.json", {"source": str(path), "strokes": strokes})
    worst = max(abs(s["angle_error_deg"]) for s in strokes)
    print(
        f"drew {len(strokes)} lines (worst |angle error| {worst:.2f} deg): "
        f"{args.out / 'strokes.png'}, {args.out / 'strokes.gif'}, {args.out / 'strokes.json'}"
    )
    return 0
