import dataclasses

import gymnasium as gym
import numpy as np
import pytest

from cpgdraw import envs
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.transfer import GAConfig, LineProblem, acquire_line, alpha_bounds, ik_guess

TINY = GAConfig(pop_size=12, max_generations=3)


@pytest.fixture(scope="module")
def sim():
    s = StrokeSimulator()
    yield s
    s.close()


def test_same_seed_same_result(sim):
    a = acquire_line(sim, (30, 30), 45.0, 15.0, TINY, seed=3)
    b = acquire_line(sim, (30, 30), 45.0, 15.0, TINY, seed=3)
    assert a.alpha_star == b.alpha_star and a.pareto == b.pareto and a.evaluations == b.evaluations
    c = acquire_line(sim, (30, 30), 45.0, 15.0, dataclasses.replace(TINY, ik_seeded=False), seed=4)
    assert c.alpha_star != a.alpha_star


def test_batched_objectives_equal_single_env_evaluations(sim):
    problem = LineProblem(sim, (20.0, 40.0), -45.0, 15.0, alpha_bounds(sim))
    X = np.random.default_rng(0).uniform(-0.04, 0.04, size=(5, 2))
    out = {}
    problem._evaluate(X, out)
    env = gym.make(envs.ENV_ID).unwrapped
    for x, f in zip(X, out["F"]):
        env.reset(options={"start_mm": (20.0, 40.0), "target": (-45.0, 15.0)})
        _, _, _, _, info = env.step(x)
        assert (info["f1"], info["f2"]) == (f[0], f[1])
    env.close()


def test_a_joint_limit_hit_is_penalised(sim):
    bound = alpha_bounds(sim)
    problem = LineProblem(sim, (30.0, 30.0), 0.0, 15.0, bound)
    out = {}
    problem._evaluate(np.array([[bound[0], bound[1]], [0.005, 0.0]]), out)
    assert np.all(out["F"][0] == envs.PENALTY)
    assert np.all(out["F"][1] < 1.0)


def test_bounds_cover_forty_mm_lines(sim):
    bound = alpha_bounds(sim)
    assert np.all(bound > 0)
    for angle in (0.0, 90.0, -135.0):
        guess = ik_guess(sim, sim.sheet.joints_for(np.array([30.0, 30.0])), (30, 30), angle, 30.0)
        assert np.all(np.abs(guess) < bound)


def test_acquired_line_meets_the_goal_in_the_env(sim):
    # a diagonal: the GA meets the goal in 14 generations (the vertical from here takes 53, 6 s)
    a = acquire_line(sim, (30, 30), -45.0, 15.0, GAConfig(), seed=0)
    env = gym.make(envs.ENV_ID).unwrapped
    env.reset(options={"start_mm": (30, 30), "target": (-45.0, 15.0)})
    _, _, _, _, info = env.step(np.array(a.alpha_star))
    assert abs(info["angle_error_deg"]) <= 1.0 and abs(info["length_error_mm"]) <= 0.5
    assert len(a.pareto) <= round(0.35 * 50)


def test_bad_length_raises(sim):
    with pytest.raises(ValueError, match="length_mm"):
        acquire_line(sim, (30, 30), 0.0, 55.0)
