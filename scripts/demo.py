"""`cpgdraw demo`: the main job with shipped defaults: draw the paper's letters A, X, Y, Z (Figure 8).

`--directions` draws instead the 8 paper directions from one start with GA alphas (default: the shipped
acquisition's first start, the sheet centre).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import imageio.v2 as imageio
import mujoco
import numpy as np

import assets
import envs
from scripts.io import read_json, write_json
from scripts.views import REST_RAD


def render_arm_at_rest(env, camera: str = "top") -> np.ndarray:
    """The sheet with its ink, the arm moved aside (kinematics only: the ink is already laid)."""
    data = env.data
    data.qpos[env.sim.physics.roll_qpos] = REST_RAD
    mujoco.mj_kinematics(env.model, data)
    return env.renderer.render(data, camera)


def run_demo(args: argparse.Namespace) -> int:
    if args.directions:
        return run_directions(args)
    import time

    from scripts.cli import build_parser
    from scripts.draw import run_draw

    t0, rows = time.perf_counter(), []
    for letter in args.letters:
        draw_args = build_parser().parse_args(
            [
                "draw",
                "--figure",
                letter,
                "--width",
                str(args.width),
                "--height",
                str(args.height),
                "--out",
                str(args.out / letter),
            ]
        )
        run_draw(draw_args)
        m = read_json(args.out / letter / "result.json")["metrics_vs_figure"]
        rows.append((letter, m))
    print(f"\n{'figure':8}{'coverage':>10}{'precision':>11}{'chamfer':>10}")
    for letter, m in rows:
        print(f"{letter:8}{100 * m['coverage']:9.1f}%{100 * m['precision']:10.1f}%{m['chamfer_mm']:8.2f} mm")
    print(
        f"demo done in {time.perf_counter() - t0:.0f} s: videos {args.out}/<letter>/drawing.mp4, "
        f"reports {args.out}/<letter>/result.json, pictures {args.out}/<letter>/compare.png"
    )
    return 0


def run_directions(args: argparse.Namespace) -> int:
    path = args.acquisition or assets.path("acquisition.json")
    data = read_json(path)
    entries = data.get("entries", []) if isinstance(data, dict) else []
    start = list(args.start_mm) if args.start_mm else (entries[0]["start_mm"] if entries else None)
    entries = [e for e in entries if e["length_mm"] == args.length and e["start_mm"] == start]
    if not entries:
        raise ValueError(f"{path} has no lines of {args.length:g} mm from {start}; run `cpgdraw acquire`")
    env = gym.make(envs.ENV_ID, render_mode="rgb_array_list", width=args.width, height=args.height).unwrapped
    frames, strokes = [], []
    for i, e in enumerate(entries):
        env.reset(options={"start_mm": e["start_mm"], "target": (e["angle_deg"], e["length_mm"]), "keep_ink": i > 0})
        _, _, _, _, info = env.step(np.array(e["alpha_star"]))
        frames += env.render()
        strokes.append(
            {
                k: info[k]
                for k in (
                    "angle_deg",
                    "length_mm",
                    "angle_error_deg",
                    "length_error_mm",
                    "straightness_mm",
                    "start_mm",
                    "end_mm",
                    "alpha_star",
                )
            }
        )
    args.out.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(args.out / "strokes.gif", frames[::2], duration=1000 * 2 / env.metadata["render_fps"], loop=0)
    imageio.imwrite(args.out / "strokes.png", render_arm_at_rest(env))
    write_json(args.out / "strokes.json", {"source": str(path), "strokes": strokes})
    worst = max(abs(s["angle_error_deg"]) for s in strokes)
    print(
        f"drew {len(strokes)} lines (worst |angle error| {worst:.2f} deg): "
        f"{args.out / 'strokes.png'}, {args.out / 'strokes.gif'}, {args.out / 'strokes.json'}"
    )
    env.close()
    return 0
