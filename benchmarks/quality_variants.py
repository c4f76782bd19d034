"""The drawing defaults on robots nobody modelled: rehearsal aims and ink starts on NAO variants (not a test).

    python benchmarks/quality_variants.py [--robots 0 1 2 3 4] [--figures AXYZOS] [--postures 120]

Each variant (envs.RobotSpec.sample(seed)) is calibrated through the `Robot` interface (paper 5.3, as
`cpgdraw mismatch` does), then draws the figures with the simulation's map and that calibration:
  map alone       the paper's recipe (no rehearsal, calibration starts);
  ink starts      the map, starts corrected from the ink (robot_learning.starts);
  aim joints      + rehearsal aimed from the start joints to the calibration's joints for the end (the default);
  aim vector      + rehearsal aimed at the line's own displacement;
  aim end         + rehearsal aimed at the end point, trusting the nominal kinematics.
Accuracy from the ink the simulated pen laid against the true figures: chamfer, p95, max (mean over figures).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.drawing import DrawConfig, Drawer, draw_figure
from cpgdraw.drawing.shipped import default_map
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.perception.patterns import builtin_figure
from cpgdraw.robot_learning import calibrate
from cpgdraw.robot_learning.board import CountingRobot
from cpgdraw.robots import SimRobot

DRAWERS = {
    "map alone": DrawConfig(rehearse="off", correct_starts=False, join_strokes=False),
    "ink starts": DrawConfig(rehearse="off"),
    "aim joints": DrawConfig(rehearse="on", rehearse_aim="joints"),
    "aim vector": DrawConfig(rehearse="on", rehearse_aim="displacement"),
    "aim end": DrawConfig(rehearse="on", rehearse_aim="end"),
}


def robot_rows(seed: int, figures: str, postures: int) -> dict:
    spec = RobotSpec.sample(seed)
    with SimRobot(robot=spec) as sim:
        counting = CountingRobot(sim)
        calibration = calibrate(counting, postures, seed, focus=True).calibration
    rows = {}
    for name, config in DRAWERS.items():
        m = []
        for figure in figures:
            picture, true = builtin_figure(figure)
            with SimRobot(robot=spec) as robot:
                drawer = Drawer(cmap=default_map(), calibration=calibration)
                d = draw_figure(picture, DEFAULT_SHEET_MM, robot, drawer=drawer, config=config, reference=true)
            m.append([d.metrics_vs_figure[k] for k in ("chamfer_mm", "p95_mm", "max_mm")])
        rows[name] = np.mean(m, axis=0)
    return rows


def _cell(v) -> str:
    return " / ".join(f"{x:.2f}" for x in v)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--figures", default="AXYZOS")
    ap.add_argument("--postures", type=int, default=120)
    args = ap.parse_args()
    t0 = time.perf_counter()
    print(f"{'robot':>5}  " + "".join(f"{name:>24}" for name in DRAWERS) + "   (chamfer / p95 / max, mm)")
    every = []
    for seed in args.robots:
        rows = robot_rows(seed, args.figures, args.postures)
        every.append([rows[n] for n in DRAWERS])
        print(f"{seed:>5}  " + "".join(f"{_cell(rows[n]):>24}" for n in DRAWERS), flush=True)
    mean = np.mean(every, axis=0)
    print(f"{'mean':>5}  " + "".join(f"{_cell(v):>24}" for v in mean))
    print(f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
