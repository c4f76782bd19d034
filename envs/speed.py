"""How fast strokes run: the single env, the native vector env and raw mujoco.rollout on the same scene.

`env_speed` measures them back to back (`cpgdraw bench`, benchmarks/bench_env.py print it).
"""

from __future__ import annotations

import os
import platform
import time

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.utils.performance import benchmark_step
from mujoco import rollout

from cpgdraw import envs


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def env_speed(n: int = 64, repeats: int = 5) -> dict:
    """Single env, vector env and raw rollout rates measured back to back (same scene, batch, steps)."""
    venv = gym.make_vec(envs.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-0.04, 0.04, size=(n, 2))
    venv.step(actions)  # warm-up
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
        # interleaved, best of each: a burst of load on the shared host then hits both sides alike
        t_vec, t_raw = np.inf, np.inf
        for _ in range(repeats):
            t_vec = min(t_vec, best_of(lambda: venv.step(actions), 1))
            t_raw = min(t_raw, best_of(run, 1))
    single = gym.make(envs.ENV_ID)
    single_sps = benchmark_step(single, target_duration=3 if repeats > 2 else 0.3, seed=0)  # --quick: a smoke run
    venv.close()
    single.close()
    return {
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, mujoco {mujoco.__version__}",
        "threads": sim.nthread,
        "steps_per_stroke": steps_per_stroke,
        "single_env_strokes_per_s": single_sps,
        "vector_env_strokes": n,
        "vector_env_strokes_per_s": n / t_vec,
        "vector_env_steps_per_s": n * steps_per_stroke / t_vec,
        "raw_rollout_steps_per_s": n * steps_per_stroke / t_raw,
        "vector_to_raw_ratio": t_raw / t_vec,
    }
