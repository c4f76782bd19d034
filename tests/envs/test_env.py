import ast
import inspect
import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from cpgdraw import envs
from cpgdraw.envs.nao_draw_line_v0 import NaoDrawLineEnv


@pytest.fixture(scope="module")
def env():
    e = gym.make(envs.ENV_ID)
    yield e
    e.close()


def test_check_env_passes():
    e = gym.make(envs.ENV_ID)
    check_env(e.unwrapped, skip_render_check=True)
    e.close()


def test_deterministic_under_seed(env):
    results = []
    for _ in range(2):
        obs, _ = env.reset(seed=7)
        action = env.action_space.sample()
        env.action_space.seed(3)
        action = env.action_space.sample()
        obs2, reward, term, trunc, info = env.step(action)
        results.append((obs, obs2, reward, info["trace_mm"]))
    for a, b in zip(*results):
        np.testing.assert_array_equal(a, b)


def test_step_info_and_reward(env):
    env.reset(options={"start_mm": (30.0, 30.0), "target": (0.0, 15.0)})
    obs, reward, terminated, truncated, info = env.step(np.array([0.01, -0.005]))
    assert terminated and not truncated
    for key in (
        "angle_deg",
        "length_mm",
        "start_mm",
        "end_mm",
        "trace_mm",
        "angle_error_deg",
        "length_error_mm",
        "f1",
        "f2",
        "straightness_mm",
        "joint_limit_hit",
        "action_clipped",
        "sim_steps",
    ):
        assert key in info
    assert reward == pytest.approx(-(info["f1"] + info["f2"]))
    assert info["sim_steps"] == 500
    assert np.linalg.norm(info["start_mm"] - [30, 30]) < 0.5  # the pen settled where it was asked to
    trace = info["trace_mm"]
    assert trace.shape[1] == 2 and len(trace) > 100
    np.testing.assert_allclose(trace[-1], info["end_mm"])
    chord = info["end_mm"] - info["start_mm"]
    assert info["length_mm"] == pytest.approx(np.hypot(*chord))
    np.testing.assert_allclose(obs[:2], info["end_mm"], atol=0.5)
    assert not info["joint_limit_hit"] and not info["action_clipped"]


def test_sign_convention_in_physics(env):
    # alpha*_SR > 0 turns the shoulder roll up (counter-clockwise from above): the pen moves towards +y torso,
    # which is -x on the sheet
    env.reset(options={"start_mm": (30.0, 30.0), "target": (180.0, 15.0)})
    _, _, _, _, info = env.step(np.array([0.01, 0.0]))
    assert info["end_mm"][0] < info["start_mm"][0] - 5


def test_out_of_range_action_is_clipped(env):
    env.reset(options={"start_mm": (30.0, 30.0)})
    _, _, _, _, info = env.step(np.array([5.0, 0.0]))
    assert info["action_clipped"] and info["joint_limit_hit"]
    assert info["f1"] == envs.PENALTY and info["f2"] == envs.PENALTY


@pytest.mark.parametrize("action", [np.array([np.nan, 0.0]), np.array([0.0, np.inf]), np.zeros(3)])
def test_non_finite_or_misshaped_action_raises(env, action):
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(action)


@pytest.mark.parametrize(
    "options, match",
    [
        ({"start_mm": (-5.0, 30.0)}, "outside the sheet"),
        ({"start_mm": (30.0, 75.0)}, r"\[0, 60\] x \[0, 60\]"),
        ({"start_joint_rad": (3.0, -1.0)}, "within"),
        ({"start_joint_rad": (1.2, -0.1)}, "outside the sheet"),
        ({"target": (0.0, -3.0)}, "length_mm > 0"),
        ({"colour": "red"}, "known: start_mm"),
        ({"start_mm": (30, 30), "start_joint_rad": (0.5, -1.0)}, "not both"),
    ],
)
def test_bad_reset_options_raise(env, options, match):
    with pytest.raises(ValueError, match=match):
        env.reset(options=options)


def test_start_joint_rad_matches_start_mm(env):
    obs_mm, info = env.reset(options={"start_mm": (20.0, 40.0), "target": (45.0, 15.0)})
    obs_q, _ = env.reset(options={"start_joint_rad": info["start_joint_rad"], "target": (45.0, 15.0)})
    np.testing.assert_array_equal(obs_mm, obs_q)


def test_vector_env_equals_single_env():
    n = 6
    venv = gym.make_vec(envs.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    obs, info = venv.reset(seed=11)
    actions = np.random.default_rng(0).uniform(-0.04, 0.04, size=(n, 2))
    next_obs, rewards, terminated, truncated, infos = venv.step(actions)
    assert terminated.all() and not truncated.any()
    single = gym.make(envs.ENV_ID).unwrapped
    for i in range(n):
        o, _ = single.reset(options={"start_joint_rad": info["start_joint_rad"][i], "target": info["target"][i]})
        np.testing.assert_array_equal(o, obs[i])
        o2, r, *_, inf = single.step(actions[i])
        assert r == rewards[i]
        np.testing.assert_array_equal(o2, infos["final_obs"][i])
        np.testing.assert_array_equal(inf["trace_mm"], infos["final_info"]["trace_mm"][i])
    # SAME_STEP autoreset: the returned observations are new episodes' starts, not the strokes' ends
    assert not np.allclose(next_obs, infos["final_obs"])
    venv.close()
    single.close()


def test_vector_env_reset_options_as_arrays():
    venv = gym.make_vec(envs.ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    obs, _ = venv.reset(options={"start_mm": [[20, 20], [40, 40]], "target": [[0, 15], [90, 25]]})
    np.testing.assert_allclose(obs[:, :2], [[20, 20], [40, 40]], atol=0.5)
    with pytest.raises(ValueError, match="shape"):
        venv.reset(options={"start_mm": [[20, 20]]})
    with pytest.raises(ValueError):
        venv.step(np.full((2, 2), np.nan))
    venv.close()


def test_documented_defaults_equal_the_signature():
    from cpgdraw.envs.nao_draw_arc_v0 import NaoDrawArcEnv

    for env_class in (NaoDrawLineEnv, NaoDrawArcEnv):
        doc = inspect.getdoc(env_class)
        table = doc.split("## Arguments")[1].split("##")[0]
        rows = re.findall(r"\|\s*`(\w+)`\s*\|\s*([^|]+?)\s*\|", table)
        params = inspect.signature(env_class.__init__).parameters
        assert len(rows) == len(params) - 1, env_class.__name__
        for name, documented in rows:
            assert ast.literal_eval(documented) == params[name].default, (env_class.__name__, name)


def test_rgb_array_shows_ink():
    e = gym.make(envs.ENV_ID, render_mode="rgb_array", camera="top", width=160, height=120)
    e.reset(options={"start_mm": (30.0, 30.0)})
    before = e.render().astype(int)
    e.step(np.array([0.012, -0.02]))
    after = e.render().astype(int)
    assert before.shape == (120, 160, 3)
    darker = (before.sum(axis=2) - after.sum(axis=2)) > 150
    assert darker.sum() > 20  # a visible line appeared
    e.reset(options={"start_mm": (30.0, 30.0)})
    e.step(np.array([0.012, -0.02]))  # a stroke nobody looked at (its ink is painted only for a frame)
    e.reset(options={"start_mm": (30.0, 30.0)})
    assert np.abs(e.render().astype(int) - before).max() <= 2  # the reset wiped both strokes
    e.step(np.array([0.012, -0.02]))
    e.reset(options={"start_mm": (30.0, 30.0), "keep_ink": True})
    assert ((before.sum(axis=2) - e.render().astype(int).sum(axis=2)) > 150).sum() > 10  # kept ink (the pen on part)
    e.close()


def test_rgb_array_list_frames_across_the_stroke():
    e = gym.make(envs.ENV_ID, render_mode="rgb_array_list", width=96, height=72)
    e.reset(seed=0)
    e.step(np.array([0.01, 0.01]))
    frames = e.render()
    assert len(frames) >= 30 and frames[0].shape == (72, 96, 3)
    assert e.render() == []  # the list is handed over once
    e.close()
