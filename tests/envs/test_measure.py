import numpy as np

from cpgdraw.envs.measure import PENALTY, measure_lines, objectives, wrap_deg


def test_wrap_deg_range():
    np.testing.assert_allclose(wrap_deg([180, -180, 190, -190, 360, 45]), [180, 180, -170, 170, 0, 45])


def test_objectives_eq9():
    f1, f2 = objectives(170.0, 16.0, -170.0, 15.0)
    assert np.isclose(f1, 20 / 180) and np.isclose(f2, 0.01)
    assert PENALTY > 1


def test_measure_straight_and_bent_lines():
    t = np.linspace(0, 1, 51)
    straight = np.stack([10 + 10 * t, 10 + 10 * t], axis=1)
    bent = np.stack([10 + 20 * t, 10 + 3 * np.sin(np.pi * t)], axis=1)
    inked = np.ones((2, 51), bool)
    inked[1, :5] = False  # the first inked point is where the line starts
    m = measure_lines(np.stack([straight, bent]), inked)
    assert np.isclose(m.angle_deg[0], 45.0) and np.isclose(m.length_mm[0], np.sqrt(200))
    assert m.straightness_mm[0] < 1e-9
    np.testing.assert_allclose(m.start_mm[1], bent[5])
    assert 2.0 < m.straightness_mm[1] <= 3.0
    assert len(m.traces[1]) == 46


def test_no_ink_gives_zero_length():
    m = measure_lines(np.zeros((1, 5, 2)), np.zeros((1, 5), bool))
    assert m.length_mm[0] == 0 and m.n_inked[0] == 0
