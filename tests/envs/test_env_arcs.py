"""Curves (issue 14): arc motor programs, NaoDrawArc-v0, arc primitives from images and SVG, arc maps."""

import gymnasium as gym
import numpy as np
import pytest

from cpgdraw import envs  # noqa: F401  (registers the envs)
from cpgdraw.transfer.arc_map import NOMINAL, ArcMap


def test_arc_env_draws_a_planned_circle_and_refuses_bad_options():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("NaoDrawArc-v0")
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0, options={"start_mm": (30, 25), "target": (0, 8, 360)})
    assert obs.shape == (8,) and np.allclose(info["target"], (0, 8, 360))
    plan = ArcMap(np.zeros((1, 2)), NOMINAL[None], (60, 60)).plan((30, 25), (0, 8, 360), env.unwrapped.sheet.joints_for)
    _, reward, terminated, _, info = env.step(plan)
    assert terminated and info["chamfer_mm"] < 0.8 and abs(info["radius_mm"] - 8) < 0.8, info
    assert abs(abs(info["sweep_deg"]) - 360) < 20 and reward > -2.0
    for options, match in (({"target": (0, 1, 90)}, "radius"), ({"bogus": 1}, "unknown reset option")):
        with pytest.raises(ValueError, match=match):
            env.reset(options=options)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="22 finite alphas"):
        env.step(np.zeros(4))
    env.close()
    with pytest.raises(ValueError, match="slow_down"):
        gym.make("NaoDrawArc-v0", slow_down=0.5)
    m = ArcMap(np.zeros((1, 2)), NOMINAL[None], (60, 60))
    assert m.slow_down((0, 14, 360)) == 2.0 and m.slow_down((0, 5, 90)) == 1.0  # 88 mm: at the 2x cap
    assert m.program_for((0, 10, 270)).duration_s == pytest.approx(1.6 * 1.5)  # 47 mm at <= 25 mm/s
