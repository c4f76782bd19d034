"""Issue 16: every bad input answered, nothing half-written, nothing bad passed off as good."""

import os
import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from assets.errors import CpgdrawError


def cpgdraw(*args, cwd=None):
    env = {**os.environ, "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-m", "scripts.cli", *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=300)  # fmt: skip


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gymnasium_sync_and_async_vector_envs_batch_strokes_of_any_length(mode):
    venv = gym.make_vec("NaoDrawLine-v0", num_envs=2, vectorization_mode=mode)
    venv.reset(seed=0)
    _, rewards, terminated, _, info = venv.step(np.array([[0.01, -0.01], [0.02, 0.015]]))
    assert terminated.all() and np.all(rewards < 0)
    traces = [np.asarray(t) for t in info["trace_mm"]]
    assert all(t.ndim == 2 and t.shape[1] == 2 for t in traces)
    venv.close()


def test_env_steps_only_between_reset_and_its_one_stroke():
    env = gym.make("NaoDrawLine-v0").unwrapped
    with pytest.raises(CpgdrawError, match="reset"):
        env.step([0.0, 0.0])
    env.reset(seed=1)
    env.step([0.01, 0.01])
    with pytest.raises(CpgdrawError, match="reset"):
        env.step([0.01, 0.01])  # it used to stroke on from the last end, off the sheet
    venv = gym.make_vec("NaoDrawLine-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(CpgdrawError, match="reset"):
        venv.step(np.zeros((2, 2)))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"lengths_mm": ()}, "lengths_mm"),
        ({"lengths_mm": (-3.0,)}, "lengths_mm"),
        ({"lengths_mm": (1e4,)}, "lengths_mm"),
        ({"duration_s": float("nan")}, "duration_s"),
        ({"duration_s": 1e6}, "duration_s"),
    ],
)
def test_env_arguments_out_of_range(kwargs, match):
    with pytest.raises(CpgdrawError, match=match):
        gym.make("NaoDrawLine-v0", **kwargs)


def test_keep_ink_must_be_a_bool_and_the_env_pickles():
    env = gym.make("NaoDrawLine-v0").unwrapped
    with pytest.raises(CpgdrawError, match="keep_ink"):
        env.reset(options={"keep_ink": "no"})
    copy = pickle.loads(pickle.dumps(env))
    copy.reset(seed=2)
    env.reset(seed=2)
    assert copy.step([0.01, 0.01])[1] == env.step([0.01, 0.01])[1]
