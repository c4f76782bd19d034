"""NaoDrawLine-v1: the retimed CPG, chord deviations, the straightening refinement, v1 maps (issue 13)."""

from dataclasses import replace

import numpy as np
import pytest

from cpgdraw import envs
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.transfer.acquisition import ik_guess
from cpgdraw.transfer.coordination_map import CoordinationMap
from cpgdraw.transfer.straighten import StraightenConfig, straighten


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


def test_probing_ahead_refines_to_the_same_actions_in_one_batch_less():
    """probe_ahead measures the probes with the first strokes: the same refinement to the bit, one batch fewer;
    a line already within tolerance keeps its first stroke (its probes discarded uncounted)."""
    sim = StrokeSimulator(nthread=2)
    start = np.array([30.0, 30.0])
    q = sim.sheet.joints_for(start)
    targets = np.array([[45.0, 25.0], [135.0, 25.0]])
    first = np.array([np.concatenate([ik_guess(sim, q, start, a, L), [0, 0]]) for a, L in targets])
    calls = []

    def measure(s, actions, aims=None):
        calls.append(len(actions))
        return sim.evaluate(np.repeat(q[None], len(actions), 0), actions).measure

    config = StraightenConfig(max_trials=6)
    after = straighten(measure, start, targets, first, np.ones(2, bool), config)
    batches = len(calls)
    ahead = straighten(measure, start, targets, first, np.ones(2, bool), config, probe_ahead=True)
    assert calls[batches] == 2 + 2 * 4 and len(calls) - batches == batches - 1
    for field in ("action", "angle_deg", "length_mm", "straightness_mm", "trials"):
        np.testing.assert_array_equal(getattr(ahead, field), getattr(after, field))
    np.testing.assert_array_equal(ahead.jacobian, after.jacobian)
    loose = StraightenConfig(angle_tol_deg=90.0, length_tol_mm=50.0, straight_tol_mm=50.0)
    done = straighten(measure, start, targets, first, np.ones(2, bool), loose, probe_ahead=True)
    np.testing.assert_array_equal(done.action, first)
    assert np.all(done.trials == 0)


def test_a_line_that_stalls_stops_after_patience_steps_and_keeps_its_best():
    """A drawn line that no step makes better (here: the first stroke is the best there is) is given up after
    `patience` steps in a row; without patience it runs to max_trials."""
    sim = StrokeSimulator()
    start = np.array([30.0, 30.0])
    q = sim.sheet.joints_for(start)
    first = np.concatenate([ik_guess(sim, q, start, 45.0, 25.0), [0, 0]])[None]
    best = sim.evaluate(q[None], first).measure
    target = np.array([[best.angle_deg[0], best.length_mm[0] + 0.3]])  # 0.3 mm longer than the best draws it

    def measure(s, actions, aims=None):  # any other action draws the first one's line, 1 mm shorter
        n = len(actions)
        rows = {
            f: np.repeat(getattr(best, f), n, axis=0)
            for f in ("start_mm", "end_mm", "angle_deg", "length_mm", "straightness_mm", "deviation_mm", "n_inked")
        }
        rows["length_mm"] = np.where(np.all(actions == first, axis=1), rows["length_mm"], rows["length_mm"] - 1.0)
        return replace(best, traces=best.traces * n, **rows)

    stalled = straighten(measure, start, target, first, np.ones(1, bool), StraightenConfig(max_trials=12, patience=2))
    endless = straighten(measure, start, target, first, np.ones(1, bool), StraightenConfig(max_trials=12))
    assert stalled.trials[0] == 4 + 2 and endless.trials[0] == 12  # the probes, then two steps no better
    np.testing.assert_array_equal(stalled.action, first)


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


def test_timing_moments_round_trip_and_clip():
    from cpgdraw.transfer.coordination_map import from_moments, to_moments

    a = np.array([[0.05, -0.08, 0.3, 0.02], [0.04, 0.03, -0.5, -0.01]])
    assert np.allclose(from_moments(to_moments(a)), a)
    assert np.array_equal(to_moments(a[:, :2]), a[:, :2])  # v0 actions pass unchanged
    m = to_moments(np.array([[0.05, 0.05, 0.5, 0.05]]))
    m[0, :2] = [0.05, 0.005]  # the elbow barely moves: the same bend needs ~5x the timing
    assert np.allclose(from_moments(m)[0, 2:], [1.0, 0.1])  # clipped to the action space
    assert np.all(np.abs(from_moments(m, clip=False)[0, 2:]) > [1.0, 0.1])
