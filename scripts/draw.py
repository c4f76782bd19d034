"""`cpgdraw draw`: show the robot a figure; it perceives the lines and draws each with one CPG stroke.

image -> lines (perception) -> plan (CoordinationMap, Calibration) -> motor program -> simulator -> ink
-> measurement. Between lines the pen lifts and the arm moves to the next start (shown kinematically in
the video: nothing can ink while the pen is lifted); each stroke is full physics from a settled start.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import imageio.v2 as imageio
import mujoco
import numpy as np

import assets
from envs.ik_baseline import ik_line
from envs.nao_draw_line_v0 import NaoDrawLineEnv
from envs.scene import DEFAULT_SHEET_MM, make_sheet
from perception import perceive
from perception.calibration import Calibration
from perception.evaluate import drawing_metrics
from perception.patterns import figure_lines, render_pattern
from scripts.io import write_json
from scripts.perceive import check_lines
from scripts.views import REST_RAD, camera_view, read_image
from transfer.coordination_map import CoordinationMap

MAPS = {"angle+length": "coordination_map.json", "paper": "coordination_map_paper.json"}


@dataclass(frozen=True)
class DrawConfig:
    min_stroke_mm: float = 5.0  # shorter lines are skipped: the CPG stroke cannot draw them reliably
    lift_mm: float = 12.0  # pen lift between lines (video only)
    transfer_frames: int = 10
    fps: int = 30


def resolve_sheet(sheet_mm, fit: bool, learned_mm) -> tuple[tuple[float, float], str | None]:
    """The sheet to draw on. It must be reachable and inside the sheet the map and calibration were learned
    on; with fit, a larger one is scaled down (same aspect ratio) until it is."""
    w, h = float(sheet_mm[0]), float(sheet_mm[1])
    if not (w > 0 and h > 0):
        raise ValueError(f"--sheet-mm must be positive, got {w:g} x {h:g}")
    scale = min(1.0, learned_mm[0] / w, learned_mm[1] / h)
    if scale == 1.0:
        make_sheet((w, h))  # reachable (always, inside the learned sheet)
        return (w, h), None
    if not fit:
        raise ValueError(
            f"the {w:g} x {h:g} mm figure is larger than the sheet the robot learned to reach "
            f"({learned_mm[0]:g} x {learned_mm[1]:g} mm); pass --fit to scale it into that sheet"
        )
    fitted = (w * scale, h * scale)
    return fitted, f"the {w:g} x {h:g} mm figure was scaled by {scale:.3f} to {fitted[0]:.1f} x {fitted[1]:.1f} mm"


def to_frame(p_mm, from_sheet, to_sheet) -> np.ndarray:
    """Sheets are centred on the same board point: shift a point between two sheets' frames."""
    return np.asarray(p_mm, float) + (np.subtract(to_sheet, from_sheet) / 2.0)


def order_strokes(lines, start_mm: np.ndarray):
    """Greedy tour: the next line is the one with an end nearest the pen; it is drawn from that end."""
    todo = list(range(len(lines)))
    pen, order = np.asarray(start_mm, float), []
    while todo:
        best = min(
            (
                (np.linalg.norm(np.subtract(end, pen)), i, k)
                for i in todo
                for k, end in enumerate((lines[i].start_mm, lines[i].end_mm))
            ),
            key=lambda t: t[0],
        )
        _, i, k = best
        a, b = (lines[i].start_mm, lines[i].end_mm) if k == 0 else (lines[i].end_mm, lines[i].start_mm)
        order.append((i, np.array(a), np.array(b)))
        pen = np.array(b)
        todo.remove(i)
    return order


class Film:
    """Frames of the drawing: the env's stroke frames plus kinematic pen-up transfers."""

    def __init__(self, env: NaoDrawLineEnv, config: DrawConfig):
        self.env, self.config = env, config
        self.data = mujoco.MjData(env.model)
        self.frames: list[np.ndarray] = []
        self.q = np.array(REST_RAD)

    def _pose(self, q, lifted: bool, camera: str = "overview") -> np.ndarray:
        m, d, phys = self.env.model, self.data, self.env.sim.physics
        mujoco.mj_resetDataKeyframe(m, d, phys.home_key)
        d.qpos[phys.roll_qpos] = q
        d.qpos[phys.pen_qpos] = self.config.lift_mm / 1000.0 if lifted else 0.0
        mujoco.mj_forward(m, d)
        return self.env.renderer.render(d, camera)

    def transfer(self, q_to) -> None:
        for t in np.linspace(0, 1, self.config.transfer_frames):
            self.frames.append(self._pose((1 - t) * self.q + t * np.asarray(q_to), lifted=True))
        self.q = np.asarray(q_to, float)

    def still(self, camera: str) -> np.ndarray:
        return self._pose(np.array(REST_RAD), lifted=True, camera=camera)


def run_draw(args: argparse.Namespace) -> int:
    config = DrawConfig()
    timing, warnings, t_all = {}, [], time.perf_counter()
    if (args.pattern is None) == (args.figure is None):
        raise ValueError("give a PATTERN.png or --figure NAME, not both or neither")
    cmap = CoordinationMap.load(args.map) if args.map else CoordinationMap.load(assets.ASSETS_DIR / MAPS[args.method])
    cal = Calibration.load(args.calibration) if args.calibration else Calibration.load_default()
    learned = np.minimum(cmap.sheet_mm, _cal_sheet(cal))
    sheet_mm, message = resolve_sheet(args.sheet_mm, args.fit, learned)
    if message:
        print(message)
        warnings.append(message)
    true_lines = None
    if args.figure is not None:
        scale = sheet_mm[0] / 60.0
        true_lines = figure_lines(args.figure, sheet_mm, box_mm=tuple(np.array([16.0, 16.0, 44.0, 44.0]) * scale))
        pattern = render_pattern(true_lines, sheet_mm)
    else:
        pattern = read_image(args.pattern)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)

    t0 = time.perf_counter()
    camera = camera_view(pattern, sheet_mm)
    seen = perceive(camera, sheet_mm)
    check_lines(seen, sheet_mm)
    timing["perceive"] = time.perf_counter() - t0

    env = NaoDrawLineEnv(render_mode="rgb_array_list", sheet_mm=sheet_mm, width=args.width, height=args.height)
    env.renderer.set_pattern(pattern)
    film = Film(env, config)
    strokes, t_plan, t_sim = [], 0.0, 0.0
    home = env.sheet.pen_mm(np.array([0.349, -0.96]))
    for i, a, b in order_strokes(seen.lines, home):
        length = float(np.linalg.norm(b - a))
        if length < config.min_stroke_mm:
            warnings.append(
                f"line {i} ({length:.1f} mm) is shorter than the shortest drawable stroke "
                f"({config.min_stroke_mm:g} mm): skipped"
            )
            continue
        angle = float(np.degrees(np.arctan2(*(b - a)[::-1])))
        stroke, plan_s, sim_s = draw_line(env, film, args.controller, cmap, cal, sheet_mm, a, b, angle, length)
        stroke["line"] = i
        strokes.append(stroke)
        t_plan, t_sim = t_plan + plan_s, t_sim + sim_s
    timing["plan"], timing["simulate"] = t_plan, t_sim
    for w in warnings:
        print(f"warning: {w}")

    t0 = time.perf_counter()
    film.transfer(np.array(REST_RAD))
    write_outputs(out, film, camera, pattern, env, config, args)
    timing["render"] = time.perf_counter() - t0
    ink = np.concatenate([np.array(s["trace_mm"]).reshape(-1, 2) for s in strokes]) if strokes else np.zeros((0, 2))
    detected = np.array([[ln.start_mm, ln.end_mm] for ln in seen.lines])
    result = {
        "sheet_mm": list(sheet_mm),
        "lines_detected": [ln.to_dict() for ln in seen.lines],
        "strokes": strokes,
        "metrics": drawing_metrics(ink, detected),
        "timing_s": timing,
        "controller": args.controller,
        "method": cmap.method,
        "warnings": warnings,
    }
    if true_lines is not None:
        result["figure"] = args.figure
        result["metrics_vs_figure"] = drawing_metrics(ink, true_lines)
    timing["total"] = time.perf_counter() - t_all
    write_json(out / "result.json", result)
    m = result.get("metrics_vs_figure", result["metrics"])
    print(
        f"drew {len(strokes)} of {len(seen.lines)} lines: coverage {100 * m['coverage']:.1f}%, precision "
        f"{100 * m['precision']:.1f}% (within 2 mm), chamfer {m['chamfer_mm']:.2f} mm; {timing['total']:.1f} s"
    )
    print(f"wrote {out}/result.json, drawing.mp4, drawing.gif, final.png, camera.png, compare.png")
    env.close()
    return 0


def draw_line(env, film: Film, controller: str, cmap, cal, sheet_mm, a, b, angle: float, length: float):
    """One line: start joints from the calibration, one CPG action (or IK waypoints), physics, film."""
    t0 = time.perf_counter()
    q_start = cal.joints_for(to_frame(a, sheet_mm, _cal_sheet(cal)))
    if controller == "cpg":
        alpha, commands = cmap.plan(to_frame(a, sheet_mm, cmap.sheet_mm), angle, length), 1
    else:
        ik = ik_line(env.sheet, a, b, env.sim.n_steps)
        alpha, commands = None, ik.commands
    plan_s = time.perf_counter() - t0
    film.transfer(q_start)
    t0 = time.perf_counter()
    env.reset(options={"start_joint_rad": q_start, "target": (angle, length), "keep_ink": True})
    _, _, _, _, info = env.step(alpha) if controller == "cpg" else env.stroke_targets(ik.targets)
    sim_s = time.perf_counter() - t0
    film.frames += env.render()
    film.q = info_q(env)
    stroke = {
        "alpha_star": None if alpha is None else alpha.tolist(),
        "start_joint_rad": q_start.tolist(),
        "trace_mm": info["trace_mm"].tolist(),
        "angle_deg": info["angle_deg"],
        "length_mm": info["length_mm"],
        "target_start_mm": a.tolist(),
        "target_end_mm": b.tolist(),
        "angle_error_deg": info["angle_error_deg"],
        "length_error_mm": info["length_error_mm"],
        "straightness_mm": info["straightness_mm"],
        "joint_limit_hit": info["joint_limit_hit"],
        "commands": commands,
        "plan_s": plan_s,
        "jerk_m2_s6": mean_squared_jerk(info["trace_mm"], env.model.opt.timestep),
    }
    return stroke, plan_s, sim_s


def mean_squared_jerk(trace_mm, dt: float) -> float:
    """Mean squared jerk of the pen tip along the ink, (m/s^3)^2, third differences at the physics step."""
    p = np.asarray(trace_mm, float) / 1000.0
    if len(p) < 4:
        return float("nan")
    jerk = np.diff(p, n=3, axis=0) / dt**3
    return float(np.mean(np.sum(jerk**2, axis=1)))


def _cal_sheet(cal: Calibration) -> tuple[float, float]:
    return tuple(cal.meta.get("sheet_mm", DEFAULT_SHEET_MM))


def info_q(env: NaoDrawLineEnv) -> np.ndarray:
    return env.data.qpos[env.sim.physics.roll_qpos].copy()


def write_outputs(
    out: Path, film: Film, camera: np.ndarray, pattern: np.ndarray, env, config: DrawConfig, args
) -> None:
    imageio.imwrite(out / "camera.png", camera)
    imageio.imwrite(out / "final.png", film.frames[-1])
    imageio.mimsave(out / "drawing.mp4", film.frames, fps=config.fps, macro_block_size=8)
    small = [
        cv2.resize(f, (f.shape[1] * 2 // 3, f.shape[0] * 2 // 3), interpolation=cv2.INTER_AREA)
        for f in film.frames[::2]
    ]
    imageio.mimsave(out / "drawing.gif", small, duration=1000 * 2 / config.fps, loop=0)
    overlay = env.renderer.sheet_scan()
    env.renderer.set_pattern_visible(False)  # the ink alone, as laid by the simulated pen
    ink = env.renderer.sheet_scan()
    env.renderer.set_pattern_visible(True)
    size = (ink.shape[1] * 2, ink.shape[0] * 2)
    panels = [cv2.resize(p, size, interpolation=cv2.INTER_AREA) for p in (pattern, ink, overlay)]
    gap = np.full((size[1], 8, 3), 160, np.uint8)
    imageio.imwrite(out / "compare.png", np.concatenate([panels[0], gap, panels[1], gap, panels[2]], axis=1))
