"""Regression guards (not timing-based): the vector env agrees with the single env, and the RG cache is used."""

import numpy as np

import cpgdraw.cpg.rhythm as rhythm
from cpgdraw import cpg
from cpgdraw.envs.simulator import StrokeSimulator


def test_rg_is_integrated_once_per_time_grid(monkeypatch):
    calls = {"n": 0}
    real = rhythm._integrate_cell

    def counting(*args, **kwargs):
        calls["n"] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(rhythm, "_integrate_cell", counting)
    rhythm._cached_response.cache_clear()
    times = np.arange(700) * 0.002
    cpg.joint_offsets(np.array([0.01]), times)
    first = calls["n"]
    assert first > 0
    for n in (10, 1000, 5000):  # populations of any size reuse the cached V(t): no further integration
        cpg.joint_offsets(np.random.default_rng(n).uniform(-0.1, 0.1, n), times)
    assert calls["n"] == first
    assert rhythm._cached_response.cache_info().hits >= 3


def test_simulator_batches_equal_single_strokes():
    sim = StrokeSimulator()
    q = np.repeat(sim.sheet.joints_for(np.array([[20.0, 30.0], [40.0, 25.0]])), 3, axis=0)
    alphas = np.random.default_rng(1).uniform(-0.05, 0.05, size=(6, 2))
    together = sim.evaluate(q, alphas, np.array([0.0, 20.0]))
    for i in range(6):
        alone = sim.evaluate(q[i : i + 1], alphas[i : i + 1], np.array([0.0, 20.0]))
        np.testing.assert_array_equal(alone.measure.traces[0], together.measure.traces[i])
        assert alone.f1[0] == together.f1[i] and alone.f2[0] == together.f2[i]
