"""Accuracy of planning arbitrary lines with a CoordinationMap, executed in the vector env (not a test).

    python benchmarks/eval_map.py [MAP.json ...] [--lines 200] [--seed 0] [--lengths 10 45]

Random lines: start in the sheet's inner region (>= 10 mm inside), angle uniform in (-180, 180],
length uniform in --lengths (10-45 mm), end on the sheet and within the arm's reach. Each map's actions
are executed in the vector env of the map's env_id (v0 or v1). Prints mean and 95th-percentile |angle
error| and |length error|, and the median and 95th percentile of straightness (max chord deviation).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

from cpgdraw import envs  # noqa: F401  (registers the envs)
from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.envs.goal import random_lines as goal_lines
from cpgdraw.envs.scene import make_sheet
from cpgdraw.transfer.coordination_map import CoordinationMap


def random_lines(n: int, seed: int, sheet_mm=DEFAULT_SHEET_MM, lengths=(10.0, 45.0)) -> tuple[np.ndarray, np.ndarray]:
    """The seed's n random lines (envs.goal.random_lines, the lines every learner is evaluated on)."""
    return goal_lines(n, seed, make_sheet(sheet_mm), lengths)


def evaluate(cmap: CoordinationMap, starts: np.ndarray, targets: np.ndarray) -> dict:
    venv = gym.make_vec(
        cmap.env_id, num_envs=len(starts), vectorization_mode="vector_entry_point", sheet_mm=tuple(cmap.sheet_mm)
    )
    venv.reset(options={"start_mm": starts, "target": targets})
    actions = np.array([cmap.plan(s, a, length) for s, (a, length) in zip(starts, targets)])
    _, _, _, _, infos = venv.step(actions)
    venv.close()
    ang = np.abs(infos["final_info"]["angle_error_deg"])
    lng = np.abs(infos["final_info"]["length_error_mm"])
    straight = infos["final_info"]["straightness_mm"]
    one = np.array([cmap.straight_in_one(s, a, length) for s, (a, length) in zip(starts, targets)])
    return {
        "not_straight_in_one": int((~one).sum()),
        "straight_p95_in_one": np.percentile(straight[one], 95) if one.any() else np.nan,
        "straight_median": np.median(straight),
        "straight_p95": np.percentile(straight, 95),
        "straight_max": straight.max(),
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
    parser.add_argument("--lengths", type=float, nargs=2, default=(10.0, 45.0), metavar=("MIN", "MAX"))
    args = parser.parse_args()
    maps = [(p, CoordinationMap.load(p)) for p in args.maps] or [("shipped", CoordinationMap.load_default())]
    sheets = {tuple(m.sheet_mm) for _, m in maps}
    if len(sheets) > 1:
        raise SystemExit(f"the maps are of different sheets {sorted(sheets)}: compare maps of one sheet")
    sheet_mm = sheets.pop()
    starts, targets = random_lines(args.lines, args.seed, sheet_mm, lengths=tuple(args.lengths))
    print(
        f"{args.lines} random lines of {args.lengths[0]:g}-{args.lengths[1]:g} mm on the {sheet_mm[0]:g} x "
        f"{sheet_mm[1]:g} mm sheet, seed {args.seed}"
    )
    for name, cmap in maps:
        r = evaluate(cmap, starts, targets)
        print(
            f"{name} (method {cmap.method}, {cmap.env_id}): |angle error| mean {r['angle_mean']:.2f} "
            f"p95 {r['angle_p95']:.2f} deg; |length error| mean {r['length_mean']:.2f} p95 {r['length_p95']:.2f} mm; "
            f"straightness median {r['straight_median']:.2f} p95 {r['straight_p95']:.2f} "
            f"max {r['straight_max']:.2f} mm; "
            f"limit hits {r['limit_hits']}; {r['not_straight_in_one']} lines need a joint to reverse "
            f"(straightness p95 without them {r['straight_p95_in_one']:.2f} mm)"
        )


if __name__ == "__main__":
    main()
