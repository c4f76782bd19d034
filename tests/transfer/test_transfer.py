import json

import numpy as np
import pytest

from cpgdraw.transfer.coordination_map import CoordinationMap
from cpgdraw.transfer.idw import angle_idw, enclosing_triangle, idw, in_triangle, triangle_area
from cpgdraw.transfer.som import SOM, SOMConfig, grid_neighbours

ANGLES = np.array([0.0, 45.0, 90.0, 135.0, 180.0, -135.0, -90.0, -45.0])


def test_idw_is_exact_at_nodes_and_constant_on_a_constant_field():
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    vals = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    for p, v in zip(pts, vals):
        np.testing.assert_array_equal(idw(pts, vals, p), v)
    const = np.tile([[0.3, -0.2]], (3, 1))
    np.testing.assert_allclose(idw(pts, const, np.array([2.0, 3.0])), [0.3, -0.2])
    mid = idw(pts, vals, np.array([5.0, 0.0]))  # equidistant from nodes 0 and 1, farther from 2
    assert vals[:, 0].min() < mid[0] < vals[:, 0].max()


def test_point_in_triangle():
    a, b, c = (0, 0), (4, 0), (0, 4)
    assert in_triangle((1, 1), a, b, c) and in_triangle((2, 0), a, b, c)
    assert not in_triangle((3, 3), a, b, c) and not in_triangle((-0.1, 1), a, b, c)


def test_enclosing_triangle_on_a_hand_made_grid():
    # 3 x 3 grid, 10 mm spacing: neuron index = row * 3 + col, weights (x = 10 col, y = 10 row)
    w = np.array([[10.0 * c, 10.0 * r] for r in range(3) for c in range(3)])
    trained = np.ones(9, bool)
    nb = lambda v: grid_neighbours((3, 3), v)  # noqa: E731
    tri = enclosing_triangle(np.array([12.0, 11.0]), w, trained, nb)
    assert tri[0] == 4  # the nearest neuron is the centre one
    assert triangle_area(*w[list(tri)]) == pytest.approx(50.0)  # a smallest one: half a 10 x 10 cell
    assert in_triangle((12.0, 11.0), *w[list(tri)])
    # with the centre's right-hand neighbours untrained, no small triangle around (12, 11) exists
    trained[[2, 5, 8]] = False
    tri = enclosing_triangle(np.array([12.0, 11.0]), w, trained, nb)
    assert tri is None
    assert enclosing_triangle(np.array([1.0, 1.0]), w, np.eye(9, dtype=bool)[0], nb) is None


def test_angle_idw_brackets_and_exactness():
    alphas = np.arange(16, dtype=float).reshape(8, 2)
    np.testing.assert_array_equal(angle_idw(45.0, ANGLES, alphas), alphas[1])
    mid = angle_idw(22.5, ANGLES, alphas)
    np.testing.assert_allclose(mid, (alphas[0] + alphas[1]) / 2)
    wrap = angle_idw(-170.0, ANGLES, alphas)  # between 180 (index 4, 10 deg away) and -135 (index 5, 35 away)
    np.testing.assert_allclose(wrap, (alphas[4] / 10 + alphas[5] / 35) / (1 / 10 + 1 / 35))
    assert angle_idw(10.0, np.array([20.0, 30.0]), alphas[:2]) is None  # nothing below


def test_som_seeding_and_update():
    a, b = SOM((10, 10, 50, 50), SOMConfig(), seed=1), SOM((10, 10, 50, 50), SOMConfig(), seed=1)
    np.testing.assert_array_equal(a.weights, b.weights)
    assert not np.array_equal(a.weights, SOM((10, 10, 50, 50), SOMConfig(), seed=2).weights)
    x = np.array([30.0, 30.0])
    u = a.winner(x)
    before = a.flat_weights[u].copy()
    assert a.update(x) == u
    np.testing.assert_allclose(a.flat_weights[u], before + 0.6 * (x - before))  # eq 10, h(u, u) = 1
    assert a.learning_rate() == pytest.approx(0.6 * 0.95)
    for _ in range(200):
        a.update(x)
    assert a.learning_rate() == 0.01 and a.sigma() == 0.3


def test_neuron_alphas_are_cluster_means():
    som = SOM((0, 0, 10, 10), SOMConfig(rows=2, cols=2, sigma=0.01, min_sigma=0.01), seed=0)
    som.weights = np.array([[[0.0, 0.0], [10.0, 0.0]], [[0.0, 10.0], [10.0, 10.0]]])
    starts = np.array([[1.0, 0.0], [0.0, 1.0], [9.0, 9.0]])
    alphas = np.array([[1.0], [3.0], [7.0]])
    values, trained = som.neuron_alphas(starts, alphas)
    assert trained.tolist() == [True, False, False, True]
    assert values[0, 0] == pytest.approx(2.0) and values[3, 0] == pytest.approx(7.0)


def make_map(value=0.02) -> CoordinationMap:
    w = np.array([[10.0 + 20 * c, 10.0 + 20 * r] for r in range(3) for c in range(3)])
    alphas = np.zeros((9, 2, 8, 2))
    for k, a in enumerate(ANGLES):
        alphas[:, 0, k] = value * np.array([np.cos(np.radians(a)), np.sin(np.radians(a))])
    alphas[:, 1] = alphas[:, 0] * 25 / 15
    return CoordinationMap(w, (3, 3), alphas, ANGLES, np.array([15.0, 25.0]), (60.0, 60.0), "paper", {"t": 1})


def test_plan_exact_at_learned_lines_and_length_scaling():
    cmap = make_map()
    np.testing.assert_allclose(cmap.plan((30, 30), 90.0, 15.0), [0.0, 0.02], atol=1e-12)
    np.testing.assert_allclose(cmap.plan((30, 30), 90.0, 20.0), [0.0, 0.02 * 20 / 15], atol=1e-12)
    np.testing.assert_allclose(cmap.plan((30, 30), 90.0, 30.0), [0.0, 0.04], atol=1e-12)  # extrapolated
    # between directions the chord correction keeps the magnitude of a field linear in the direction
    assert np.linalg.norm(cmap.plan((33, 27), 22.5, 15.0)) == pytest.approx(0.02)
    estimate, how = cmap.estimate((33.0, 27.0))
    assert how == "idw"


@pytest.mark.parametrize(
    "args, match",
    [
        (((70, 30), 0.0, 15.0), "outside the sheet"),
        (((30, 30), 0.0, 0.0), "length_mm"),
        (((30, 30), np.nan, 15.0), "angle_deg"),
    ],
)
def test_plan_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        make_map().plan(*args)


def test_save_load_round_trip_and_bad_files(tmp_path):
    cmap = make_map()
    cmap.alphas[4] = np.nan  # an untrained neuron survives the trip as NaN
    cmap.save(tmp_path / "m.json")
    back = CoordinationMap.load(tmp_path / "m.json")
    np.testing.assert_array_equal(back.alphas, cmap.alphas)
    np.testing.assert_array_equal(back.weights, cmap.weights)
    assert back.meta == {"t": 1} and back.grid_shape == (3, 3) and not back.trained[4]
    (tmp_path / "bad.json").write_text("{not json")
    (tmp_path / "foreign.json").write_text(json.dumps({"format": "something else"}))
    d = cmap.to_dict()
    d["alphas"] = d["alphas"][:3]
    (tmp_path / "short.json").write_text(json.dumps(d))
    for name, match in (
        ("bad", "not valid JSON"),
        ("foreign", "not a cpgdraw"),
        ("short", "shapes"),
        ("missing", "does not exist"),
    ):
        with pytest.raises(ValueError, match=match):
            CoordinationMap.load(tmp_path / f"{name}.json")


def test_default_map_loads_and_plans():
    cmap = CoordinationMap.load_default()
    assert "cpgdraw learn" in cmap.meta["command"]
    assert cmap.trained.sum() >= 10
    a = cmap.plan((25.0, 35.0), 30.0, 20.0)
    assert a.shape == (4,) and np.all(np.isfinite(a))  # the default map plans NaoDrawLine-v1 actions
