"""NaoDrawLine-v1: the retimed CPG, chord deviations, the straightening refinement, v1 maps (issue 13)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from cpgdraw import envs
from cpgdraw.envs.measure import measure_lines


def test_chord_deviation_is_signed_and_read_where_it_passes():
    t = np.linspace(0, 1, 101)
    arc = np.stack([20 * t, 2.0 * np.sin(np.pi * t)], axis=1)  # bulges left of +x by 2 mm at its middle
    m = measure_lines(np.stack([arc, arc * [1, -1]]), np.ones((2, 101), bool))
    assert m.deviation_mm[0] == pytest.approx([2 * np.sin(np.pi / 4), 2.0, 2 * np.sin(np.pi / 4)], abs=1e-3)
    assert m.deviation_mm[1] == pytest.approx(-m.deviation_mm[0], abs=1e-9)
    assert m.straightness_mm[0] == pytest.approx(2.0)


def test_v1_env_checks_and_matches_v0_with_zero_timing():
    env1, env0 = gym.make(envs.ENV_ID_V1), gym.make(envs.ENV_ID)
    check_env(env1.unwrapped)
    assert env1.action_space.shape == (4,)
    options = {"start_mm": (30, 30), "target": (45, 25)}
    env1.reset(options=options)
    env0.reset(options=options)
    *_, info1 = env1.step(np.array([0.05, 0.06, 0.0, 0.0]))
    *_, info0 = env0.step(np.array([0.05, 0.06]))
    assert info1["straightness_mm"] == info0["straightness_mm"] and info1["timing"].tolist() == [0, 0]
    venv = gym.make_vec(envs.ENV_ID_V1, num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(options={"start_mm": [[30, 30]] * 2, "target": [[45, 25]] * 2})
    *_, infos = venv.step(np.array([[0.05, 0.06, 0.0, 0.0]] * 2))
    assert infos["final_info"]["straightness_mm"][0] == info0["straightness_mm"]
    with pytest.raises(ValueError, match="shape"):
        env1.reset(options=options)
        env1.step(np.zeros(2))
