"""What NAOqi's timing does to a drawing: `python benchmarks/naoqi_timings.py [--figures AXYZOS]`.

The nominal NAO draws the built-in figures with the shipped maps and calibration four ways: `SimRobot`
directly, and through `NaoqiRobot` over LibQi against `serve-naoqi --fast` (keyframes reached linearly, no
delay), `--naoqi 2.1` (a V5: 20 ms ALMotion cycle, smooth keyframes, 2 x 10 ms DCM delay) and `--naoqi 2.8`
(a V6: 24 ms, 2 x 12 ms). Then what a NAO owner would do on a 2.8 robot: calibrate through it (120
postures), fine-tune the shipped map through it (`transfer.fine_tune`, as `cpgdraw learn --robot URL`),
and draw with both. Every figure is measured from the ink the simulated pen laid (chamfer, p95, max against
the true figure) and against the direct drawing's ink (how far the timing moved it).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from cpgdraw.assets import DEFAULT_SHEET_MM, write_json
from cpgdraw.drawing import draw_figure
from cpgdraw.drawing.figure import Drawer
from cpgdraw.drawing.shipped import default_calibration, default_map
from cpgdraw.envs.scene import make_sheet
from cpgdraw.perception.reference import Reference
from cpgdraw.robot_learning.board import BoardExecutor, CountingRobot
from cpgdraw.robot_learning.calibrate import calibrate
from cpgdraw.robot_learning.identify import identify_arm
from cpgdraw.robots import SimRobot
from cpgdraw.robots.naoqi_robot import NaoqiRobot
from cpgdraw.robots.naoqi_server import serve
from cpgdraw.studies.mismatch import figure_of
from cpgdraw.transfer.fine_tune import FineTuneConfig, fine_tune


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--figures", default="AXYZOS")
    p.add_argument("--strokes", type=int, default=300, help="fine-tuning strokes through the 2.8 robot")
    p.add_argument("--out", type=Path, default=Path("runs/naoqi_timings"))
    return p.parse_args(argv)


class Served:
    """A NaoqiRobot on a freshly served simulated NAO (mode "direct": the SimRobot itself)."""

    def __init__(self, mode: str):
        self.mode = mode
        if mode == "direct":
            self.robot = self.truth = SimRobot()
            self.session = None
        else:
            self.session, url, self.truth = serve(SimRobot, naoqi=mode, truth=False)
            self.robot = NaoqiRobot(url, log=lambda *_: None)

    def close(self) -> None:
        if self.session is not None:
            self.robot.close()
            self.session.close()
        self.truth.close()


def draw(mode: str, name: str, cmap, calibration) -> np.ndarray:
    served = Served(mode)
    try:
        picture, _ = figure_of(name)
        served.truth.place_figure(picture)  # on the sheet, where every robot's camera sees it
        draw_figure(None, DEFAULT_SHEET_MM, robot=served.robot, drawer=Drawer(cmap=cmap, calibration=calibration))
        traces = served.truth.ink_traces()
    finally:
        served.close()
    return traces


def learn_through(mode: str, strokes: int):
    """Calibrate and fine-tune through the served robot, as a NAO owner would; (calibration, map, cost)."""
    served = Served(mode)
    try:
        robot = CountingRobot(served.robot)
        run = calibrate(robot, 120, 0, focus=True)
        robot.request_wipe()
        arm, _ = identify_arm(run.positions_mm, run.joints_rad, make_sheet())
        executor = BoardExecutor(robot, run.calibration, arm=arm, wipe_budget=5)
        cmap, _ = fine_tune(default_map(), executor, FineTuneConfig(max_strokes=strokes), 0)
        return run.calibration, cmap, robot.cost.to_dict()
    finally:
        served.close()


def main(argv=None) -> int:
    args = parse_args(argv)
    t0 = time.perf_counter()
    shipped = (default_map(), default_calibration())
    rows, reference = [], {}
    for mode in ("direct", "fast", "2.1", "2.8"):
        rows.append(measure(f"shipped, {mode}", mode, args.figures, *shipped, reference))
    calibration, tuned, cost = learn_through("2.8", args.strokes)
    for mode in ("2.8", "2.1"):
        rows.append(measure(f"calibrated + fine-tuned through 2.8, drawn on {mode}", mode, args.figures,
                            tuned, calibration, reference))  # fmt: skip
    rows.append(measure("calibrated through 2.8, shipped map (paper recipe), drawn on 2.8", "2.8", args.figures,
                        default_map(), calibration, reference))  # fmt: skip
    print("| drawer, robot | chamfer mean | p95 mean | max | ink moved from the direct drawing (mean / max) |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['label']} | {r['chamfer_mm']:.3f} mm | {r['p95_mm']:.2f} mm | {r['max_mm']:.2f} mm | "
              f"{r['moved_mm']:.3f} / {r['moved_max_mm']:.2f} mm |")  # fmt: skip
    print(f"learning through 2.8: {cost['strokes']} strokes, {cost['postures']} postures visited, "
          f"{cost['wipes']} wipes, {cost['robot_minutes']:.1f} robot-minutes")  # fmt: skip
    write_json(args.out / "naoqi_timings.json", {"rows": rows, "learning_cost": cost})
    print(f"wrote {args.out / 'naoqi_timings.json'} in {time.perf_counter() - t0:.0f} s")
    return 0


def measure(label: str, mode: str, figures: str, cmap, calibration, reference: dict) -> dict:
    per = {}
    for name in figures:
        traces = draw(mode, name, cmap, calibration)
        _, true = figure_of(name)
        ink = np.concatenate(traces)
        if name not in reference:
            reference[name] = ink  # the first drawer measured is the direct, shipped one
        moved = cKDTree(reference[name]).query(ink)[0]
        m = Reference.from_segments(true).measure(traces)
        per[name] = {**{k: m[k] for k in ("chamfer_mm", "p95_mm", "max_mm")},
                     "moved_mm": float(moved.mean()), "moved_max_mm": float(moved.max())}  # fmt: skip
    keys = ("chamfer_mm", "p95_mm", "moved_mm")
    row = {"label": label, "figures": per, **{k: float(np.mean([f[k] for f in per.values()])) for k in keys}}
    row["max_mm"] = max(f["max_mm"] for f in per.values())
    row["moved_max_mm"] = max(f["moved_max_mm"] for f in per.values())
    print(f"{label}: chamfer {row['chamfer_mm']:.3f} mm", flush=True)
    return row


if __name__ == "__main__":
    raise SystemExit(main())
