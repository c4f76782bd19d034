import numpy as np
import pytest

from cpgdraw.perception.calibration import MLP, Calibration, TrainConfig, trainbr


def test_jacobian_matches_finite_differences():
    net = MLP(2, 6, 2)
    rng = np.random.default_rng(0)
    w, X = net.init(rng), rng.normal(size=(7, 2))
    J = net.jacobian(w, X)
    eps = 1e-6
    for k in range(net.n_params):
        d = np.zeros(net.n_params)
        d[k] = eps
        num = (net.forward(w + d, X) - net.forward(w - d, X)).ravel() / (2 * eps)
        np.testing.assert_allclose(J[:, k], num, atol=1e-7)


def test_trainbr_fits_a_smooth_map_and_reports_effective_parameters():
    rng = np.random.default_rng(1)
    X = rng.uniform(-1, 1, (150, 2))
    Y = np.column_stack([np.tanh(X[:, 0] + 0.5 * X[:, 1]), 0.3 * X[:, 0] - X[:, 1] ** 2])
    res = trainbr(MLP(2, 6, 2), X, Y + rng.normal(scale=0.01, size=Y.shape), TrainConfig(epochs=300))
    assert res.mse < 5e-4
    assert 2 < res.gamma <= 32  # regularisation prunes the effective number below the 32 weights


def test_calibration_round_trip_and_region(tmp_path):
    rng = np.random.default_rng(2)
    P = rng.uniform(0, 60, (80, 2))
    Q = np.column_stack([0.01 * P[:, 0], -1 + 0.005 * P[:, 1]])
    cal, _ = Calibration.fit(P, Q, TrainConfig(epochs=200))
    np.testing.assert_allclose(cal.joints_for(np.array([30.0, 30.0])), [0.3, -0.85], atol=2e-3)
    cal.save(tmp_path / "c.json")
    back = Calibration.load(tmp_path / "c.json")
    np.testing.assert_array_equal(back.joints_for(P[:5]), cal.joints_for(P[:5]))
    with pytest.raises(ValueError, match="outside the calibrated region"):
        cal.joints_for(np.array([200.0, 30.0]))
    (tmp_path / "bad.json").write_text('{"format": "other"}')
    with pytest.raises(ValueError, match="not a cpgdraw calibration"):
        Calibration.load(tmp_path / "bad.json")
    with pytest.raises(ValueError, match="cpgdraw calibrate"):
        Calibration.load(tmp_path / "missing.json")


def test_shipped_calibration_reaches_points_in_the_simulator():
    from cpgdraw.envs.simulator import StrokeSimulator

    cal = Calibration.load_default()
    assert cal.meta["accuracy"]["rms_mm"] <= 1.0 and "cpgdraw calibrate" in cal.meta["command"]
    sim = StrokeSimulator()
    targets = np.array([[15.0, 15.0], [30.0, 30.0], [45.0, 20.0], [20.0, 48.0]])
    states = sim.settle(cal.joints_for(targets))
    import mujoco

    d = mujoco.MjData(sim.model)
    for target, state in zip(targets, states):
        mujoco.mj_setState(sim.model, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_kinematics(sim.model, d)
        assert np.linalg.norm(sim.sheet.to_sheet(d.site("pen_tip").xpos[:2]) - target) < 1.5


# ten postures a served NAO variant gave `cpgdraw calibrate --samples 10`: trainbr from seed 0 drives every
# weight to zero on them (a constant map; every start the same), from the next seed it fits
TEN_POSITIONS_MM = [[14.37, 52.98], [32.33, 7.12], [32.95, 0.37], [46.03, 20.52], [27.05, 14.71], [35.11, 35.78],
                    [52.74, 60.97], [10.2, 39.18], [43.03, 41.9], [-1.6, 0.68]]  # fmt: skip
TEN_JOINTS_RAD = [
    [0.382, -0.6581],
    [0.6519, -1.3514],
    [0.6888, -1.4312],
    [0.4679, -1.1566],
    [0.6366, -1.2579],
    [0.428, -0.9495],
    [0.0675, -0.4157],
    [0.5384, -0.902],
    [0.3283, -0.8391],
    [0.9143, -1.4128],
]


def test_a_collapsed_fit_is_started_again_and_never_kept():
    import cpgdraw.perception.calibration as calibration
    from cpgdraw.perception.calibration import Calibration

    P, Q = np.array(TEN_POSITIONS_MM), np.array(TEN_JOINTS_RAD)
    X = 2 * (P - P.min(0)) / np.ptp(P, 0) - 1
    Y = 2 * (Q - Q.min(0)) / np.ptp(Q, 0) - 1
    assert calibration.trainbr(calibration.MLP(2, 6, 2), X, Y).mse > 0.3  # seed 0 collapses
    cal, result = Calibration.fit(P, Q)
    assert result.mse < calibration.COLLAPSED_MSE and result.gamma > 5
    np.testing.assert_allclose(cal.joints_for(P), Q, atol=2e-3)  # a map, not a constant


def test_a_fit_that_collapses_from_every_start_is_refused(monkeypatch):
    import cpgdraw.perception.calibration as calibration

    def collapsed(net, X, Y, config):
        return calibration.TrainResult(np.zeros(net.n_params), 0.0, 1e9, 1.0, 3, 0.37)

    monkeypatch.setattr(calibration, "trainbr", collapsed)
    with pytest.raises(ValueError, match="collapsed from 8 starts.*take more postures"):
        calibration.Calibration.fit(np.array(TEN_POSITIONS_MM), np.array(TEN_JOINTS_RAD))
