"""Benchmark of the environment layer (prints its figures; not a test).

    python scripts/bench_env.py [--strokes 64] [--repeats 5]

Single env strokes/s, vector env strokes/s for `--strokes` strokes per step, and raw mujoco.rollout
steps/s on the same scene, batch and step count (the stroke plus the autoreset's pen settling), all in
one run on this machine, so the ratio is meaningful even on a noisy shared host.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.utils.performance import benchmark_step
from mujoco import rollout

import envs


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strokes", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    n = args.strokes

    venv = gym.make_vec(envs.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-0.04, 0.04, size=(n, 2))
    venv.step(actions)  # warm-up
    t_vec = best_of(lambda: venv.step(actions), args.repeats)
    sim = venv.unwrapped.sim
    steps_per_stroke = sim.n_steps + sim.settle_steps

    # raw: the same model, threads, batch and step count, controls precomputed, nothing else
    model = sim.model
    datas = [mujoco.MjData(model) for _ in range(sim.nthread)]
    states = np.repeat(sim.settle(sim.sheet.joints_for(np.array([30.0, 30.0])))[:1], n, 0)
    ctrl = np.repeat(model.key_ctrl[0][None, None], n, 0).repeat(steps_per_stroke, 1)
    state_out = np.empty((n, steps_per_stroke, sim.nstate))
    sens_out = np.empty((n, steps_per_stroke, model.nsensordata))
    with rollout.Rollout(nthread=sim.nthread) as pool:
        run = lambda: pool.rollout(model, datas, states, ctrl, state=state_out, sensordata=sens_out)  # noqa: E731
        run()
        t_raw = best_of(run, args.repeats)

    single = gym.make(envs.ENV_ID)
    single_sps = benchmark_step(single, target_duration=3, seed=0)

    raw_sps = n * steps_per_stroke / t_raw
    vec_sps = n * steps_per_stroke / t_vec
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, mujoco {mujoco.__version__}")
    print(f"steps per stroke: {sim.n_steps} stroke + {sim.settle_steps} settle, dt {model.opt.timestep} s")
    print(f"single env (gymnasium benchmark_step): {single_sps:8.1f} strokes/s")
    print(f"vector env, {n} strokes per step:      {n / t_vec:8.1f} strokes/s  ({vec_sps:,.0f} physics steps/s)")
    print(f"raw mujoco.rollout, same batch/steps:  {n / t_raw:8.1f} strokes/s  ({raw_sps:,.0f} physics steps/s)")
    print(f"vector env / raw rollout ratio:        {vec_sps / raw_sps:8.3f}")
    venv.close()


if __name__ == "__main__":
    main()
