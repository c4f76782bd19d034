"""Benchmark of the environment layer (prints its figures; not a test).

    python benchmarks/bench_env.py [--strokes 64] [--repeats 5]

Single env strokes/s, vector env strokes/s for `--strokes` strokes per step, and raw mujoco.rollout
steps/s on the same scene, batch and step count (the stroke plus the autoreset's pen settling), all in
one run on this machine, so the ratio is meaningful even on a noisy shared host.
"""

from __future__ import annotations

import argparse

from cpgdraw.envs.speed import env_speed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strokes", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()
    r = env_speed(args.strokes, args.repeats)
    print(f"machine: {r['machine']}; {r['steps_per_stroke']} physics steps per stroke (stroke + settle)")
    print(f"single env (gymnasium benchmark_step): {r['single_env_strokes_per_s']:8.1f} strokes/s")
    print(
        f"vector env, {args.strokes} strokes per step:      {r['vector_env_strokes_per_s']:8.1f} strokes/s  "
        f"({r['vector_env_steps_per_s']:,.0f} physics steps/s)"
    )
    print(
        f"raw mujoco.rollout, same batch/steps:  {r['raw_rollout_steps_per_s'] / r['steps_per_stroke']:8.1f} "
        f"strokes/s  ({r['raw_rollout_steps_per_s']:,.0f} physics steps/s)"
    )
    print(f"vector env / raw rollout ratio:        {r['vector_to_raw_ratio']:8.3f}")


if __name__ == "__main__":
    main()
