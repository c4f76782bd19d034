import numpy as np
import pytest

from cpgdraw import cpg

T = np.linspace(0.0, 3.0, 301)


def test_plateau_holds_after_the_pulse():
    v = cpg.rg_response(T, "plateau")[0]
    after = v[T >= 0.5]
    assert after.min() > 4.0  # switched to the upper branch and stays there
    assert np.ptp(after) < 0.5


def test_quiescent_returns_to_rest():
    v = cpg.rg_response(np.linspace(0, 6, 601), "quiescent")[0]
    assert abs(v[100]) > 0.3 or abs(v[20]) > 0.3  # it did respond to the pulse
    assert abs(v[-1]) < 0.02


def test_oscillation_keeps_oscillating():
    v = cpg.rg_response(np.linspace(0, 10, 2001), "oscillation")[0]
    late = v[1000:]
    crossings = np.count_nonzero(np.diff(np.sign(late)) != 0)
    assert crossings >= 4 and np.ptp(late) > 2.0


def test_almost_oscillation_is_damped():
    v = cpg.rg_response(np.linspace(0, 20, 2001), "almost-oscillation")[0]
    assert np.count_nonzero(np.diff(np.sign(v[20:])) != 0) >= 2
    assert np.abs(v[-200:]).max() < 0.5 * np.abs(v[:400]).max()


def test_extensor_mirrors_flexor():
    v = cpg.rg_response(T, "plateau")
    np.testing.assert_allclose(v[1], -v[0], atol=1e-12)


def test_sign_convention_and_odd_symmetry():
    alphas = np.array([0.05, -0.05, 0.0])
    off = cpg.joint_offsets(alphas, T)
    assert off.shape == (3, len(T))
    assert off[0, -1] > 0 and off[1, -1] < 0
    np.testing.assert_allclose(off[0], -off[1], atol=1e-12)
    np.testing.assert_allclose(off[2], 0.0, atol=1e-15)
    assert off[0, 0] == pytest.approx(0.0, abs=1e-12)  # t = 0: nothing has moved yet


def test_offset_grows_with_alpha_magnitude():
    off = cpg.joint_offsets(np.array([0.01, 0.02, 0.05, 0.1]), T)[:, -1]
    assert np.all(np.diff(off) > 0)


def test_step_size_convergence():
    times = np.arange(500) * 0.002
    coarse = cpg.joint_offsets(np.array([0.1, -0.3]), times, config=cpg.CPGConfig(rg=cpg.RGConfig(dt_max=1e-3)))
    fine = cpg.joint_offsets(np.array([0.1, -0.3]), times, config=cpg.CPGConfig(rg=cpg.RGConfig(dt_max=5e-4)))
    assert np.abs(coarse - fine).max() < 1e-6


def test_joint_targets_add_start_angles():
    q0 = np.array([[0.3, -1.0], [0.5, -0.8]])
    alpha = np.array([[0.02, -0.01], [0.0, 0.03]])
    targets = cpg.joint_targets(alpha, q0, T)
    assert targets.shape == (2, len(T), 2)
    np.testing.assert_allclose(targets[:, 0], q0, atol=1e-12)
    np.testing.assert_allclose(targets[0, :, 1] - q0[0, 1], cpg.joint_offsets(np.array([-0.01]), T)[0])


@pytest.mark.parametrize(
    "call",
    [
        lambda: cpg.joint_offsets(np.array([np.nan]), T),
        lambda: cpg.joint_offsets(np.zeros((2, 2)), T),
        lambda: cpg.joint_offsets(np.zeros(1), np.array([-1.0, 0.0])),
        lambda: cpg.joint_offsets(np.zeros(1), T, pattern="chaos"),
        lambda: cpg.joint_targets(np.zeros((2, 2)), np.zeros((3, 2)), T),
    ],
)
def test_bad_input_raises_value_error(call):
    with pytest.raises(ValueError):
        call()


def test_unknown_pattern_lists_valid_names():
    with pytest.raises(ValueError, match="plateau"):
        cpg.get_pattern("nope")


def test_the_cell_receiving_minus_i_is_the_mirror_of_the_other_to_the_bit():
    import dataclasses

    from cpgdraw.cpg import rhythm
    from cpgdraw.cpg.patterns import PATTERNS

    nodes = np.union1d(np.linspace(0.0, 3.0, 301), [0.2]).tolist()
    for cell in PATTERNS.values():
        amplitude = cell.current_factor
        plus = rhythm._integrate_cell(nodes, amplitude, cell, rhythm.RGConfig())
        minus = rhythm._integrate_cell(nodes, -amplitude, cell, rhythm.RGConfig())
        assert minus == [-v for v in plus], cell.name
    shifted = dataclasses.replace(rhythm.RGConfig(), E_s=0.3)  # not odd: both cells integrated
    v = cpg.rg_response(np.linspace(0.0, 3.0, 31), "plateau", shifted)
    assert not np.allclose(v[0], -v[1])
