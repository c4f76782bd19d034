"""How many learning strokes does the self-calibration need to reach the encoders' resolution (~0.3 mm)?

For each variant: calibrate it (120 focused postures, as `cpgdraw mismatch` does), learn its dynamics in gated
rounds (robot_learning.dynamics: learning lines drawn through the Robot protocol), then correct the calibration
with the ends of the first k learning strokes (camera ink against encoders, `LearnedDynamics.self_calibrated`)
for k = 0, 5, 10, ... (outliers dropped and the kernel's reach chosen by the pairs, `starts.self_corrected`;
the columns say how many pairs were kept and the reach): the decisions use what the robot sensed only. Each
calibration is then judged against simulator truth (evaluation only): the pen is put down, on the variant, at
the joints it gives for every point of a 9 x 9 grid over the sheet (6-54 mm), and the distance from where it
lands to the point is its error.

    python benchmarks/self_calibration.py --robots 0 7
"""

from __future__ import annotations

import argparse

import numpy as np

from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.robot_learning.starts import self_corrected
from cpgdraw.studies.mismatch import MismatchConfig, learn_on_robot

ENCODER_RESOLUTION_MM = 0.3  # 4096 counts a turn: 0.088 deg, ~0.3 mm at the pen


def landing_errors(spec: RobotSpec, calibration, grid_mm: np.ndarray) -> np.ndarray:
    """|where the variant's pen lands at calibration.joints_for(p) - p| for every grid point (truth)."""
    q = np.array([calibration.joints_for(p) for p in grid_mm])
    sim = StrokeSimulator(robot=spec, nthread=1)
    try:
        _, tip, _ = sim.settle(q, readout=True)
    finally:
        sim.close()
    return np.linalg.norm(tip - grid_mm, axis=1)


def seen_end_errors(spec: RobotSpec, points_mm: np.ndarray, joints_rad: np.ndarray) -> np.ndarray:
    """(n, 2) mm: where the camera saw each pair's ink end minus where the variant's pen is at its encoder
    reading (truth, evaluation only): the camera's own error in what the self-calibration learns from."""
    sim = StrokeSimulator(robot=spec, nthread=1)
    try:
        _, tip, _ = sim.settle(joints_rad, readout=True)
    finally:
        sim.close()
    return points_mm - tip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, nargs="+", default=[0, 7], help="RobotSpec.sample seeds")
    p.add_argument("--strokes", type=int, nargs="+", default=[0, 5, 10, 20, 40, 80, 120, 240])
    args = p.parse_args()
    u = np.linspace(6.0, 54.0, 9)
    grid = np.stack(np.meshgrid(u, u), -1).reshape(-1, 2)
    config = MismatchConfig(drawers=("draw_learned",))
    print("robot  strokes  pairs  kept  sigma  RMS mm  p95 mm  max mm")
    for seed in args.robots:
        spec = RobotSpec.sample(seed)
        learned = learn_on_robot(spec, config, seed)
        samples = learned.dynamics.samples
        e = seen_end_errors(spec, *samples.pairs())
        fine = np.linalg.norm(e, axis=1) < 1.5  # the wrong blobs (3-6 mm) apart
        mean, rms = e[fine].mean(axis=0), float(np.sqrt(np.mean(np.sum(e[fine] ** 2, axis=1))))
        print(f"{seed:>5}  the camera's ink ends against truth: mean x {mean[0]:+.3f} y {mean[1]:+.3f} mm, RMS "
              f"{rms:.3f} mm, {int((~fine).sum())} of {len(e)} over 1.5 mm", flush=True)  # fmt: skip
        for k in [k for k in args.strokes if k <= len(samples)]:
            cal, report = self_corrected(learned.calibration, *samples.pairs(k))
            n_pairs = report["pairs"]
            e = landing_errors(spec, cal, grid)
            rms = float(np.sqrt(np.mean(e**2)))
            mark = "  <= encoders' resolution" if rms <= ENCODER_RESOLUTION_MM else ""
            kept, sigma = report["kept"], report["sigma_mm"]
            print(f"{seed:>5}  {k:>7}  {n_pairs:>5}  {kept:>4}  {sigma:5.0f}  {rms:6.3f}  {np.percentile(e, 95):6.3f}  "
                  f"{e.max():6.3f}{mark}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
