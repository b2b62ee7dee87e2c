"""The spline of eq. 59-61: the matrix form against scipy, exact reproduction, arc length."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline

from uuvkit.errors import ParameterError
from uuvkit.planning.spline import (
    SplinePath,
    knot_parameters,
    moment_matrix,
    path_samples,
    sample_matrix,
    sample_planes,
    spline_matrix,
)


@pytest.mark.parametrize("n_knots", range(2, 12))
@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_spline_matrix_equals_scipy_not_a_knot(n_knots, order):
    rng = np.random.default_rng(n_knots * 10 + order)
    knots = rng.normal(scale=5.0, size=(n_knots, 3))
    params = rng.uniform(0, 1, 200)
    if order < 3:  # the third derivative jumps at inner knots: no two-sided value there
        params = np.concatenate([params, knot_parameters(n_knots), [0.0, 1.0]])
    reference = CubicSpline(knot_parameters(n_knots), knots, bc_type="not-a-knot")(params, order)
    ours = spline_matrix(n_knots, params, order) @ knots
    scale = 5.0 * (n_knots - 1) ** order
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-11 * scale)


def test_values_at_knots_are_the_knots():
    for n_knots in range(2, 10):
        matrix = spline_matrix(n_knots, knot_parameters(n_knots))
        np.testing.assert_allclose(matrix, np.eye(n_knots), atol=1e-13)


@pytest.mark.parametrize("n_knots", [4, 5, 7, 10])
def test_a_cubic_is_reproduced_exactly(n_knots):
    # not-a-knot splines reproduce cubic polynomials: an oracle independent of any spline code
    t = knot_parameters(n_knots)
    cubic = np.stack([1 + 2 * t - t**3, 4 * t**2 - 3 * t**3, -t + t**2 + 2 * t**3], axis=1)
    k = np.linspace(0, 1, 57)
    exact = [np.stack([1 + 2 * k - k**3, 4 * k**2 - 3 * k**3, -k + k**2 + 2 * k**3], axis=1),
             np.stack([2 - 3 * k**2, 8 * k - 9 * k**2, -1 + 2 * k + 6 * k**2], axis=1),
             np.stack([-6 * k, 8 - 18 * k, 2 + 12 * k], axis=1)]
    for order in range(3):
        np.testing.assert_allclose(spline_matrix(n_knots, k, order) @ cubic, exact[order],
                                   atol=1e-10)


def test_three_knots_give_the_parabola_and_two_the_line():
    # MATLAB's spline falls back to the interpolating parabola / line (n = 1 / n = 0)
    k = np.linspace(0, 1, 11)
    parabola = spline_matrix(3, k) @ np.array([0.0, 0.25, 1.0])
    np.testing.assert_allclose(parabola, k**2, atol=1e-14)
    line = spline_matrix(2, k) @ np.array([2.0, 5.0])
    np.testing.assert_allclose(line, 2 + 3 * k, atol=1e-14)
    assert np.all(moment_matrix(2) == 0)


def test_matrices_are_cached_and_read_only():
    assert sample_matrix(7, 100) is sample_matrix(7, 100)
    with pytest.raises(ValueError):
        sample_matrix(7, 100)[0, 0] = 1.0
    with pytest.raises(ValueError):
        moment_matrix(7)[0, 0] = 1.0


def test_bad_arguments():
    with pytest.raises(ParameterError, match="n_knots"):
        spline_matrix(1, [0.5])
    with pytest.raises(ParameterError, match="order"):
        spline_matrix(4, [0.5], order=4)
    with pytest.raises(ParameterError, match="params"):
        spline_matrix(4, [np.nan])
    with pytest.raises(ParameterError, match="samples"):
        sample_matrix(4, 1)
    with pytest.raises(ParameterError, match="knots"):
        SplinePath(np.zeros((1, 3)))
    with pytest.raises(ParameterError, match="knots"):
        SplinePath(np.array([[0, 0, 0], [1, np.inf, 0]]))


# ---------------------------------------------------------------- batched samples

def test_batched_samples_equal_per_candidate_evaluation():
    rng = np.random.default_rng(4)
    pop, n, nop = 37, 5, 100
    control = rng.uniform(-10, 10, size=(pop, n, 3))
    start, goal = np.array([0.5, 0.5, -10.5]), np.array([10.0, 0.5, -10.5])
    samples = path_samples(control, start, goal, nop)
    assert samples.shape == (pop, nop, 3)
    planes = sample_planes(control, start, goal, nop)
    assert planes.shape == (nop, 3, pop) and planes.flags.c_contiguous
    o = np.linspace(0, 1, nop)  # eq. 65
    for c in range(pop):
        knots = np.vstack([start, control[c], goal])
        reference = CubicSpline(np.linspace(0, 1, n + 2), knots, bc_type="not-a-knot")(o)
        np.testing.assert_allclose(samples[c], reference, atol=1e-11)
        np.testing.assert_allclose(SplinePath(knots).position(o), reference, atol=1e-11)


def test_batched_samples_with_one_and_two_control_points():
    rng = np.random.default_rng(8)
    for n in (1, 2):
        control = rng.uniform(-1, 1, size=(3, n, 3))
        samples = path_samples(control, [0, 0, 0], [1, 1, 1], 20)
        for c in range(3):
            knots = np.vstack([[0, 0, 0], control[c], [1, 1, 1]])
            reference = CubicSpline(np.linspace(0, 1, n + 2), knots, bc_type="not-a-knot")(
                np.linspace(0, 1, 20))
            np.testing.assert_allclose(samples[c], reference, atol=1e-12)


# ---------------------------------------------------------------- SplinePath

def test_straight_line_length_is_the_distance():
    start, goal = np.array([0.5, 0.5, -10.5]), np.array([10.0, 0.5, -10.5])
    knots = np.linspace(start, goal, 7)  # uniformly spaced on the segment
    path = SplinePath(knots)
    assert path.length == pytest.approx(9.5, rel=1e-13)
    assert path.arc_length(0.25, 0.75) == pytest.approx(4.75, rel=1e-13)
    np.testing.assert_allclose(path.speed(np.linspace(0, 1, 9)), 9.5, rtol=1e-12)
    np.testing.assert_allclose(path.curvature(np.linspace(0, 1, 9)), 0.0, atol=1e-12)


def test_path_accessors_and_shapes():
    knots = np.random.default_rng(1).normal(size=(7, 3))
    path = SplinePath.from_points(knots[0], knots[1:-1], knots[-1])
    np.testing.assert_array_equal(path.knots, knots)
    np.testing.assert_array_equal(path.control_points, knots[1:-1])
    assert path.position(0.5).shape == (3,)
    assert path.position(np.zeros((2, 4))).shape == (2, 4, 3)
    assert path.derivative(np.zeros(5), order=2).shape == (5, 3)
    np.testing.assert_allclose(path.position([0.0, 1.0]), knots[[0, -1]], atol=1e-14)
    with pytest.raises(ValueError):
        path.knots[0, 0] = 1.0  # read-only copy
    with pytest.raises(ParameterError, match="order"):
        path.derivative(0.5, order=0)


def test_curvature_of_a_twisted_cubic():
    # knots on f(k) = (k, k^2, k^3): the spline is that curve, with known curvature
    t = knot_parameters(6)
    path = SplinePath(np.stack([t, t**2, t**3], axis=1))
    k = np.linspace(0, 1, 21)
    exact = np.sqrt(36 * k**4 + 36 * k**2 + 4) / (1 + 4 * k**2 + 9 * k**4) ** 1.5
    np.testing.assert_allclose(path.curvature(k), exact, rtol=1e-9)


def test_curvature_is_inf_where_the_speed_vanishes():
    path = SplinePath(np.zeros((4, 3)))
    assert np.all(np.isinf(path.curvature([0.0, 0.5])))
    assert path.length == 0.0
    np.testing.assert_array_equal(path.resample(0.1), np.zeros((2, 3)))


def test_arc_length_against_a_fine_polyline():
    knots = np.random.default_rng(2).uniform(-5, 5, size=(7, 3))
    path = SplinePath(knots)
    fine = CubicSpline(knot_parameters(7), knots, bc_type="not-a-knot")(np.linspace(0, 1, 400001))
    polyline = np.linalg.norm(np.diff(fine, axis=0), axis=1).sum()
    assert path.length == pytest.approx(polyline, rel=1e-9)
    assert path.arc_length(1.0, 0.0) == -path.length


@settings(max_examples=40, deadline=None)
@given(st.floats(0, 1), st.floats(0, 1), st.integers(0, 2**32 - 1))
def test_arc_length_is_additive(a, b, seed):
    path = SplinePath(np.random.default_rng(seed).uniform(-5, 5, size=(5, 3)))
    lo, hi = min(a, b), max(a, b)
    assert path.arc_length(0, lo) + path.arc_length(lo, hi) + path.arc_length(hi, 1) == (
        pytest.approx(path.length, rel=1e-11)
    )


@pytest.mark.parametrize("spacing", [0.05, 0.3, 1.7])
def test_resample_by_arc_length(spacing):
    knots = np.random.default_rng(3).uniform(-5, 5, size=(7, 3))
    path = SplinePath(knots)
    k = path.resample_parameters(spacing)
    points = path.resample(spacing)
    count = len(points) - 1
    assert count == math.ceil(path.length / spacing * (1 + 1e-9))
    np.testing.assert_array_equal(points[[0, -1]], knots[[0, -1]])
    assert np.all(np.diff(k) > 0)
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert chords.max() <= spacing
    # equal arc lengths between consecutive points
    arcs = np.array([path.arc_length(a, b) for a, b in zip(k[:-1], k[1:], strict=True)])
    np.testing.assert_allclose(arcs, path.length / count, rtol=1e-8)
    with pytest.raises(ParameterError, match="spacing"):
        path.resample(0.0)


@pytest.mark.parametrize("n_knots", [2, 3, 4, 7])
def test_piece_coefficients_are_scipys_not_a_knot_cubics(n_knots):
    from scipy.interpolate import CubicSpline

    knots = np.random.default_rng(n_knots).normal(size=(n_knots, 3))
    coefficients, breaks = SplinePath(knots).piece_coefficients()
    reference = CubicSpline(np.linspace(0, 1, n_knots), knots, bc_type="not-a-knot", axis=0)
    np.testing.assert_allclose(breaks, reference.x, atol=1e-15)
    padded = np.zeros_like(coefficients)  # scipy stores low-degree fits with fewer rows
    padded[4 - reference.c.shape[0]:] = reference.c
    np.testing.assert_allclose(coefficients, padded, atol=1e-10)


@pytest.mark.parametrize("n_knots", [2, 3, 4, 7])
def test_horner_evaluation_equals_the_spline_matrix(n_knots):
    knots = np.random.default_rng(10 + n_knots).normal(size=(n_knots, 3))
    path = SplinePath(knots)
    k = np.concatenate([np.random.default_rng(1).uniform(-0.2, 1.2, 500),
                        np.linspace(0.0, 1.0, n_knots)])  # outside [0, 1] and on the knots
    for order in range(4):
        expected = spline_matrix(n_knots, k, order) @ knots
        got = path.position(k) if order == 0 else path.derivative(k, order)
        np.testing.assert_allclose(got, expected, rtol=1e-11, atol=1e-11, err_msg=str(order))


@pytest.mark.parametrize("n_knots", [257, 5000])
def test_long_splines_are_scipys_not_a_knot_cubics(n_knots):
    """Beyond BANDED_KNOTS the moments come from the compiled tridiagonal solve."""
    knots = np.random.default_rng(n_knots).normal(size=(n_knots, 3))
    coefficients, _ = SplinePath(knots).piece_coefficients()
    reference = CubicSpline(np.linspace(0, 1, n_knots), knots, bc_type="not-a-knot", axis=0)
    scale = np.abs(reference.c).max(axis=(0, 1))
    np.testing.assert_allclose(coefficients / scale, reference.c / scale, atol=1e-12)


def _survey_like(n_knots: int) -> np.ndarray:
    """A smooth winding path of ``n_knots`` knots about a metre apart (as a survey's)."""
    t = np.linspace(0.0, 1.0, n_knots)
    return np.column_stack([400.0 * np.cos(7.0 * t) + 30.0 * np.sin(90.0 * t),
                            300.0 * np.sin(5.0 * t), -20.0 + 5.0 * np.sin(40.0 * t)])


def test_length_of_a_path_of_many_knots_against_a_fine_polyline():
    # 40000 knots: the arc-length table has fewer sub-intervals per knot interval
    knots = _survey_like(40_000)
    path = SplinePath(knots)
    fine = CubicSpline(knot_parameters(len(knots)), knots, bc_type="not-a-knot")(
        np.linspace(0, 1, 4_000_001))
    polyline = np.linalg.norm(np.diff(fine, axis=0), axis=1).sum()
    assert path.length == pytest.approx(polyline, rel=1e-9)
    lo, hi = 0.123456, 0.7654321
    assert path.arc_length(0, lo) + path.arc_length(lo, hi) + path.arc_length(hi, 1) == (
        pytest.approx(path.length, rel=1e-12))


def test_resample_of_a_path_of_many_knots():
    path = SplinePath(_survey_like(40_000))
    spacing = path.length / 50_000
    k = path.resample_parameters(spacing)
    points = path.position(k)
    assert len(points) - 1 == math.ceil(path.length / spacing * (1 + 1e-9))
    assert np.linalg.norm(np.diff(points, axis=0), axis=1).max() <= spacing
    some = np.random.default_rng(0).choice(len(k) - 1, 200, replace=False)
    arcs = np.array([path.arc_length(k[i], k[i + 1]) for i in some])
    np.testing.assert_allclose(arcs, path.length / (len(k) - 1), rtol=1e-8)
