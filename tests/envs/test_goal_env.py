"""NaoDrawLineGoal-v0 / -v1: the goal-conditioned view a reinforcement learner trains on."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from cpgdraw import envs  # noqa: F401
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.goal import GOAL_LENGTHS_MM, line_errors, random_lines, sample_lines
from cpgdraw.envs.scene import make_sheet
from cpgdraw.transfer.coordination_map import CoordinationMap


@pytest.mark.parametrize("env_id, dim", [("NaoDrawLineGoal-v0", 2), ("NaoDrawLineGoal-v1", 4)])
def test_the_goal_env_passes_gymnasiums_checker_and_asks_for_any_line(env_id, dim):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space.shape == (dim,) and env.action_space.dtype == np.float32
    obs, info = env.reset(seed=3)
    again, info2 = env.reset(seed=3)
    assert np.array_equal(obs, again) and np.array_equal(info["target"], info2["target"])  # same seed, same line
    assert env.observation_space.contains(obs)
    sheet = make_sheet((60.0, 60.0))
    lines = [env.reset()[1] for _ in range(30)]
    for line in lines:
        angle, length = line["target"]
        end = line["start_mm"] + length * np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
        assert sheet.contains(end) and GOAL_LENGTHS_MM[0] <= length <= GOAL_LENGTHS_MM[1]
    assert len({round(float(line["target"][0]), 3) for line in lines}) == 30  # any angle, not 8 directions
    _, reward, terminated, _, step_info = env.step(np.full(dim, 5.0, np.float32))  # clipped to the bounds
    assert terminated and reward <= 0 and "angle_error_deg" in step_info
    env.close()


def test_a_given_line_is_drawn_and_a_half_given_one_is_refused():
    env = gym.make("NaoDrawLineGoal-v1")
    obs, info = env.reset(options={"start_mm": (30.0, 30.0), "target": (90.0, 20.0)})
    assert obs[0] == pytest.approx(0.0) and obs[1] == pytest.approx(0.0) and obs[3] == pytest.approx(1.0)
    assert obs[4] == pytest.approx(2 * (20 - GOAL_LENGTHS_MM[0]) / np.ptp(GOAL_LENGTHS_MM) - 1, abs=1e-6)
    with pytest.raises(CpgdrawError, match="both start_mm and target"):
        env.reset(options={"start_mm": (30.0, 30.0)})
    env.close()


def test_with_a_map_as_prior_the_policy_acts_on_a_residual():
    cmap = CoordinationMap.load_default()  # a v1 map
    env = gym.make("NaoDrawLineGoal-v1", prior=cmap.plan)
    line = {"start_mm": (30.0, 30.0), "target": (45.0, 20.0)}
    env.reset(options=line)
    _, _, _, _, info = env.step(np.zeros(4, np.float32))  # no residual: the map's own plan
    assert np.allclose(info["alpha_star"], cmap.plan((30.0, 30.0), 45.0, 20.0)[:2])
    assert abs(info["angle_error_deg"]) < 2.0 and abs(info["length_error_mm"]) < 1.0
    env.close()


def test_evaluation_lines_are_fixed_by_their_seed_and_measured_from_the_ink():
    sheet = make_sheet((60.0, 60.0))
    starts, targets = random_lines(12, 7, sheet)
    again, _ = random_lines(12, 7, sheet)
    assert np.array_equal(starts, again) and not np.array_equal(starts, random_lines(12, 8, sheet)[0])
    assert sample_lines(np.random.default_rng(0), 3, sheet)[0].shape == (3, 2)
    cmap = CoordinationMap.load_default()
    planned = np.array([cmap.plan(s, a, length) for s, (a, length) in zip(starts, targets)])
    good = line_errors(cmap.env_id, (60.0, 60.0), starts, targets, planned)
    bad = line_errors(cmap.env_id, (60.0, 60.0), starts, targets, np.zeros_like(planned))  # no motion
    assert good["angle_mean"] < 1.5 and good["length_mean"] < 1.0 and good["angle_p95"] <= good["angle_max"]
    assert bad["length_mean"] > 5.0


def test_gymnasiums_wrappers_and_vector_envs_take_the_goal_env():
    env = gym.wrappers.RecordEpisodeStatistics(gym.wrappers.ClipAction(gym.make("NaoDrawLineGoal-v0")))
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(env.action_space.sample())
    assert terminated and info["episode"]["l"] == 1  # one stroke, one step
    venv = gym.make_vec("NaoDrawLineGoal-v1", num_envs=2, vectorization_mode="sync")
    obs, _ = venv.reset(seed=1)
    assert obs.shape == (2, 7) and not np.array_equal(obs[0], obs[1])
    _, rewards, terminated, _, _ = venv.step(venv.action_space.sample())
    assert rewards.shape == (2,) and terminated.all()
    venv.close()
