"""Accuracy of planning arbitrary lines with a CoordinationMap, executed in the vector env (not a test).

    python scripts/eval_map.py [MAP.json ...] [--lines 200] [--seed 0]

Random lines: start in the sheet's inner region (>= 10 mm inside), angle uniform in (-180, 180],
length 12-30 mm, end on the sheet and within the arm's reach. Prints mean and 95th-percentile
|angle error| and |length error| per map.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import envs
from envs.scene import MARGIN_MM, make_sheet
from transfer.coordination_map import CoordinationMap


def random_lines(n: int, seed: int, sheet_mm=(60.0, 60.0)) -> tuple[np.ndarray, np.ndarray]:
    sheet = make_sheet(sheet_mm)
    rng = np.random.default_rng(seed)
    starts, targets = [], []
    while len(starts) < n:
        s = rng.uniform(MARGIN_MM, np.array(sheet_mm) - MARGIN_MM)
        a, length = rng.uniform(-180.0, 180.0), rng.uniform(12.0, 30.0)
        end = s + length * np.array([np.cos(np.radians(a)), np.sin(np.radians(a))])
        if sheet.contains(end) and not np.isnan(sheet.joints_for(end)).any():
            starts.append(s)
            targets.append((a, length))
    return np.array(starts), np.array(targets)


def evaluate(cmap: CoordinationMap, starts: np.ndarray, targets: np.ndarray) -> dict:
    venv = gym.make_vec(envs.ENV_ID, num_envs=len(starts), vectorization_mode="vector_entry_point")
    venv.reset(options={"start_mm": starts, "target": targets})
    actions = np.array([cmap.plan(s, a, length) for s, (a, length) in zip(starts, targets)])
    _, _, _, _, infos = venv.step(actions)
    venv.close()
    ang = np.abs(infos["final_info"]["angle_error_deg"])
    lng = np.abs(infos["final_info"]["length_error_mm"])
    return {
        "angle_mean": ang.mean(),
        "angle_p95": np.percentile(ang, 95),
        "length_mean": lng.mean(),
        "length_p95": np.percentile(lng, 95),
        "limit_hits": int(infos["final_info"]["joint_limit_hit"].sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maps", nargs="*", help="map.json files (default: the shipped map)")
    parser.add_argument("--lines", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    starts, targets = random_lines(args.lines, args.seed)
    maps = [(p, CoordinationMap.load(p)) for p in args.maps] or [("shipped", CoordinationMap.load_default())]
    print(f"{args.lines} random lines, seed {args.seed}")
    for name, cmap in maps:
        r = evaluate(cmap, starts, targets)
        print(
            f"{name} (method {cmap.method}): |angle error| mean {r['angle_mean']:.2f} p95 {r['angle_p95']:.2f} deg; "
            f"|length error| mean {r['length_mean']:.2f} p95 {r['length_p95']:.2f} mm; limit hits {r['limit_hits']}"
        )


if __name__ == "__main__":
    main()
