"""The paper's cost (eq. 63-67): batched kernel against the plain definition and analytic cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uuvkit.errors import NumericalError, ParameterError
from uuvkit.planning import cost as cost_module
from uuvkit.planning.cost import COLLISION_PENALTY, PaperCost
from uuvkit.scene import preset

#: Control points of a collision-free detour beside the env-3 disk (y < -7), for every preset.
DETOUR = np.array([[1.5, -4, -10.5], [3, -8, -10.5], [4.75, -8.5, -10.5], [6.5, -8, -10.5],
                   [8.5, -4, -10.5]]).ravel()


def _straight(n=5):
    """Control points evenly spaced on the start-goal segment, flat point-major."""
    start, goal = np.array([0.5, 0.5, -10.5]), np.array([10.0, 0.5, -10.5])
    return np.linspace(start, goal, n + 2)[1:-1].ravel()


@pytest.mark.parametrize("name", ["env1", "env2", "env3"])
def test_batched_cost_equals_the_plain_definition(name):
    cost = PaperCost(preset(name))
    lower, upper = cost.bounds
    rng = np.random.default_rng(0)
    X = rng.uniform(lower, upper, size=(300, 15))
    X[:50] = DETOUR + rng.normal(scale=0.2, size=(50, 15))  # some collision-free ones
    batched, reference = cost(X), cost.reference(X)
    np.testing.assert_allclose(batched, reference, rtol=1e-12)
    assert np.any(batched < COLLISION_PENALTY) and np.any(batched >= COLLISION_PENALTY)


def test_straight_line_in_open_water_costs_its_length():
    cost = PaperCost(preset("open-water"))
    assert cost(_straight()) == pytest.approx(9.5, rel=1e-13)
    assert isinstance(cost(_straight()), float)


def test_straight_line_through_the_cylinders_is_penalised_by_its_sample_count():
    # y = 0.5 crosses both cylinders of eq. 83; the samples of a straight line are known exactly
    cost = PaperCost(preset("two-cylinders"))
    x = 0.5 + 9.5 * np.linspace(0, 1, 100)  # eq. 65 on the segment
    inside = ((x - 3) ** 2 + 0.25 < 2.25) | ((x - 7.5) ** 2 + 1.0 < 2.25)
    count = int(inside.sum())
    assert 20 < count < 60
    value = cost(_straight())
    assert value >= COLLISION_PENALTY
    assert value == pytest.approx(9.5 + COLLISION_PENALTY + count, abs=1e-5)
    lengths, counts = cost.parts(_straight()[None])
    assert counts[0] == count and lengths[0] == pytest.approx(9.5, rel=1e-13)


def test_straight_line_through_the_holed_wall_misses_the_hole():
    cost = PaperCost(preset("holed-wall"))
    x = 0.5 + 9.5 * np.linspace(0, 1, 100)
    count = int(((4 < x) & (x < 5.5)).sum())  # eq. 84: (y, z) = (0.5, -10.5) is in the ring
    assert cost(_straight()) == pytest.approx(9.5 + COLLISION_PENALTY + count, abs=1e-5)


def test_leaving_the_bounds_is_a_collision():
    cost = PaperCost(preset("open-water"))
    x = _straight().reshape(5, 3)
    x[2, 2] = 1.0  # the middle point 1 m above the surface
    lengths, counts = cost.parts(x.ravel()[None])
    samples = cost.decode(x.ravel()).position(np.linspace(0, 1, 100))
    assert counts[0] == np.sum(samples[:, 2] > 0) > 0
    assert cost(x.ravel()) == pytest.approx(lengths[0] + COLLISION_PENALTY + counts[0])


def test_colliding_cost_is_length_plus_penalty_plus_count():
    cost = PaperCost(preset("env2"))
    lower, upper = cost.bounds
    X = np.random.default_rng(1).uniform(lower, upper, size=(200, 15))
    lengths, counts = cost.parts(X)
    values = cost(X)
    collide = counts > 0
    np.testing.assert_array_equal(values[~collide], lengths[~collide])
    np.testing.assert_allclose(values[collide], lengths[collide] + COLLISION_PENALTY
                               + counts[collide], rtol=1e-15)
    assert np.all(values[collide] >= COLLISION_PENALTY)
    # counts against the numpy scene on the decoded paths
    o = np.linspace(0, 1, 100)
    for row in range(0, 200, 20):
        path = cost.decode(X[row])
        assert counts[row] == cost.scene.collides(path.position(o)).sum()


def test_chunks_do_not_change_the_result(monkeypatch):
    cost = PaperCost(preset("env3"))
    lower, upper = cost.bounds
    X = np.random.default_rng(2).uniform(lower, upper, size=(1100, 15))
    whole = cost(X)
    monkeypatch.setattr(cost_module, "CHUNK", 7)
    np.testing.assert_array_equal(cost(X), whole)
    np.testing.assert_array_equal([cost(x) for x in X[:30]], whole[:30])


@pytest.mark.parametrize(("n", "samples"), [(1, 10), (2, 50), (7, 200)])
def test_other_sizes_match_the_plain_definition(n, samples):
    cost = PaperCost(preset("env2"), n_control_points=n, samples=samples)
    lower, upper = cost.bounds
    assert lower.shape == upper.shape == (3 * n,)
    X = np.random.default_rng(n).uniform(lower, upper, size=(40, 3 * n))
    np.testing.assert_allclose(cost(X), cost.reference(X), rtol=1e-12)


def test_bounds_decode_and_variable_order():
    cost = PaperCost(preset("env3"))
    lower, upper = cost.bounds
    np.testing.assert_array_equal(lower, np.tile([0.0, -10.0, -20.0], 5))
    np.testing.assert_array_equal(upper, np.tile([11.0, 13.0, 0.0], 5))
    x = np.arange(15.0)
    knots = cost.knots(x)
    np.testing.assert_array_equal(knots[1:-1], [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9, 10, 11],
                                                [12, 13, 14]])  # point-major
    np.testing.assert_array_equal(knots[[0, -1]], [[0.5, 0.5, -10.5], [10.0, 0.5, -10.5]])
    path = cost.decode(x)
    np.testing.assert_array_equal(path.knots, knots)
    assert cost.dimension == 15


def test_bad_input():
    cost = PaperCost(preset("env1"))
    with pytest.raises(ParameterError, match=r"must have shape \(pop, 15\)"):
        cost(np.zeros((3, 14)))
    bad = np.zeros((3, 15))
    bad[1, 4] = math.nan
    with pytest.raises(NumericalError, match=r"rows \[1\]"):
        cost(bad)
    with pytest.raises(ParameterError, match="n_control_points"):
        PaperCost(preset("env1"), n_control_points=0)
    with pytest.raises(ParameterError, match="samples"):
        PaperCost(preset("env1"), samples=1)
    with pytest.raises(ParameterError, match="scene"):
        PaperCost("env1")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="one candidate"):
        cost.knots(np.zeros((2, 15)))


def test_cost_pickles():
    import pickle

    cost = PaperCost(preset("env2"))
    clone = pickle.loads(pickle.dumps(cost))
    x = _straight()
    assert clone(x) == cost(x)


@pytest.mark.parametrize("name", ["env1", "env2", "env3"])
def test_the_one_compiled_call_equals_the_product_then_the_kernel(name):
    from uuvkit.planning.cost_kernels import paper_parts
    from uuvkit.planning.spline import knot_planes, sample_matrix
    from uuvkit.scene.kernels import polyline_length_and_collisions

    cost = PaperCost(preset(name))
    scene = cost.scene
    packed = scene.packed()
    lower, upper = cost.bounds
    rng = np.random.default_rng(11)
    for pop in (0, 1, 90, 257):
        points = rng.uniform(lower, upper, size=(pop, 15)).reshape(pop, 5, 3)
        matrix = sample_matrix(7, cost.samples)
        start, goal = np.array(scene.start), np.array(scene.goal)
        planes = knot_planes(matrix, points, start, goal)  # numpy's product, then the kernel
        expected = polyline_length_and_collisions(planes, *packed[:5])
        lengths, counts = paper_parts(points, matrix, start, goal, *packed[:5])
        np.testing.assert_array_equal(counts, expected[1])
        np.testing.assert_array_equal(lengths, expected[0])  # the same dgemm: the same bits
        assert lengths.shape == counts.shape == (pop,)
