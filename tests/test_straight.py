"""NaoDrawLine-v1: the retimed CPG, chord deviations, the straightening refinement, v1 maps (issue 13)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import cpg
import envs
from drawing.robot import CPGAction
from envs.measure import measure_lines
from envs.simulator import StrokeSimulator
from tests.test_cli import cpgdraw
from transfer.acquisition import ik_guess
from transfer.coordination_map import CoordinationMap
from transfer.straighten import StraightenConfig, straighten

T = np.arange(500) * 0.002


def test_zero_timing_is_the_papers_action_exactly():
    a = np.array([[0.05, -0.03], [-0.2, 0.1]])
    q0 = np.array([[0.1, -0.5], [0.3, -0.9]])
    v1 = cpg.joint_targets(np.column_stack([a, np.zeros((2, 2))]), q0, T)
    assert np.array_equal(v1, cpg.joint_targets(a, q0, T))


def test_delta_delays_one_joint_and_rho_slows_the_elbow():
    q0 = np.zeros((1, 2))
    base = cpg.joint_targets(np.array([[0.1, 0.1]]), q0, T)[0]
    late = cpg.joint_targets(np.array([[0.1, 0.1, 0.0, 0.05]]), q0, T)[0]  # the elbow's pulse 50 ms later
    assert np.allclose(late[:25, 1], 0.0) and np.allclose(late[:, 0], base[:, 0])
    assert np.allclose(late[100:, 1], base[75:-25, 1], atol=1e-4)
    early = cpg.joint_targets(np.array([[0.1, 0.1, 0.0, -0.05]]), q0, T)[0]  # the shoulder's later instead
    assert np.allclose(early[:25, 0], 0.0) and np.allclose(early[:, 1], base[:, 1])
    slow = cpg.joint_targets(np.array([[0.1, 0.1, 1.0, 0.0]]), q0, T)[0]  # elbow CPG at half speed
    assert np.allclose(slow[::2][:250, 1], base[:250, 1], atol=1e-4)


def test_bad_actions_are_refused():
    with pytest.raises(ValueError, match="alphas, rho and delta"):
        cpg.joint_targets(np.zeros((1, 3)), np.zeros((1, 2)), T)
    with pytest.raises(ValueError, match="2 .v0. or 4 .v1."):
        CPGAction.from_action([0.1, 0.1, 0.0])
    with pytest.raises(ValueError, match="timing"):
        CPGAction((0.1, 0.1), timing=(np.nan, 0.0))
    assert CPGAction.from_action([0.1, 0.2, 0.3, 0.01]).action.tolist() == [0.1, 0.2, 0.3, 0.01]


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


def test_straighten_makes_a_bowed_line_straight():
    sim = StrokeSimulator()
    start = np.array([30.0, 30.0])
    q = sim.sheet.joints_for(start)
    targets = np.array([[45.0, 25.0], [135.0, 25.0]])
    first = np.array([np.concatenate([ik_guess(sim, q, start, a, L), [0, 0]]) for a, L in targets])

    def measure(s, actions, aims=None):
        return sim.evaluate(np.repeat(q[None], len(actions), 0), actions).measure

    r = straighten(measure, start, targets, first, np.ones(2, bool), StraightenConfig(max_trials=12))
    assert np.all(r.initial.straightness_mm > 0.8)  # the paper's action bows these lines
    assert np.all(r.straightness_mm < 0.2)
    assert np.all(np.abs(r.angle_deg - targets[:, 0]) < 1.0) and np.all(np.abs(r.length_mm - 25.0) < 0.5)
    assert np.all(r.trials <= 12)


def test_shipped_default_map_plans_v1_actions_and_old_files_load_as_v0(tmp_path):
    cmap = CoordinationMap.load_default()
    assert cmap.env_id == envs.ENV_ID_V1 and cmap.method == "straight"
    assert cmap.plan((30, 30), 45.0, 25.0).shape == (4,)
    cmap.save(tmp_path / "m.json")
    assert CoordinationMap.load(tmp_path / "m.json").env_id == envs.ENV_ID_V1
    import json

    old = json.loads((tmp_path / "m.json").read_text())
    old["version"] = 1
    del old["env_id"]
    (tmp_path / "old.json").write_text(json.dumps(old))
    with pytest.raises(ValueError, match="shapes"):  # a 4-component map cannot claim to be v0
        CoordinationMap.load(tmp_path / "old.json")
    paper = CoordinationMap.load(envs.__file__.replace("envs/__init__.py", "assets/coordination_map_paper.json"))
    assert paper.env_id == envs.ENV_ID and paper.plan((30, 30), 45.0, 25.0).shape == (2,)


def test_learn_straight_cli_tiny(tmp_path):
    r = cpgdraw(
        "learn", "--method", "straight", "--samples", "2", "--lengths", "15", "--max-trials", "6",
        "--quiet", "--out", str(tmp_path / "s"),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    import json

    doc = json.loads((tmp_path / "s" / "map.json").read_text())
    assert doc["env_id"] == "NaoDrawLine-v1" and len(doc["alphas"][0][0][0]) == 4
    record = json.loads((tmp_path / "s" / "learning.json").read_text())["records"][1]
    assert len(record["final_straightness_mm"]) == 8


def test_timing_moments_round_trip_and_clip():
    from transfer.coordination_map import from_moments, to_moments

    a = np.array([[0.05, -0.08, 0.3, 0.02], [0.04, 0.03, -0.5, -0.01]])
    assert np.allclose(from_moments(to_moments(a)), a)
    assert np.array_equal(to_moments(a[:, :2]), a[:, :2])  # v0 actions pass unchanged
    m = to_moments(np.array([[0.05, 0.05, 0.5, 0.05]]))
    m[0, :2] = [0.05, 0.005]  # the elbow barely moves: the same bend needs ~5x the timing
    assert np.allclose(from_moments(m)[0, 2:], [1.0, 0.1])  # clipped to the action space
    assert np.all(np.abs(from_moments(m, clip=False)[0, 2:]) > [1.0, 0.1])


def test_a_line_that_needs_a_joint_reversal_is_drawn_in_two_straight_strokes():
    from drawing import DrawConfig
    from scripts.draw import figure_drawing

    d = figure_drawing("T", config=DrawConfig(rehearse="off"))  # the map alone: NaoDrawLine-v1
    split = [w for w in d.warnings if "move out and back" in w]  # the top bar: the elbow would reverse
    assert len(split) == 1 and len(d.strokes) == 3
    assert [s["line"] for s in d.strokes].count(int(split[0].split()[1])) == 2
    assert d.metrics_vs_figure["coverage"] == 1.0 and d.metrics_vs_figure["chamfer_mm"] < 0.4
    assert max(s["straightness_mm"] for s in d.strokes) < 0.5
    d.robot.close()


def test_rehearsal_finds_the_reversing_line_and_draws_it_in_pieces_that_the_model_draws_well():
    from scripts.draw import figure_drawing

    d = figure_drawing("X")  # rehearsed by default: the nominal simulator says which lines need pieces
    split = [w for w in d.warnings if "the model draws it" in w]
    assert split and len(d.strokes) > 2 and all(s["commands"] == 1 for s in d.strokes)
    for w in split:  # every piece of a split line drew better in the model than the whole did
        line = int(w.split()[1])
        pieces = [s for s in d.strokes if s["line"] == line]
        assert len(pieces) >= 2 and max(s["rehearsal"]["model_error_mm"] for s in pieces) < float(w.split()[8])
    assert d.metrics_vs_figure["chamfer_mm"] < 0.2 and d.metrics_vs_figure["max_mm"] < 0.7
    d.robot.close()
