"""Test functions against scalar textbook definitions and their known minima."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uuvkit.optimize.testfunctions import BENCHMARKS, ackley, rastrigin, rosenbrock, sphere


def _scalar(name: str, x: list[float]) -> float:
    d = len(x)
    if name == "sphere":
        return sum(v * v for v in x)
    if name == "rosenbrock":
        return sum(100 * (x[i + 1] - x[i] ** 2) ** 2 + (1 - x[i]) ** 2 for i in range(d - 1))
    if name == "rastrigin":
        return 10 * d + sum(v * v - 10 * math.cos(2 * math.pi * v) for v in x)
    s1 = math.sqrt(sum(v * v for v in x) / d)
    s2 = sum(math.cos(2 * math.pi * v) for v in x) / d
    return -20 * math.exp(-0.2 * s1) - math.exp(s2) + 20 + math.e


@pytest.mark.parametrize("name", sorted(BENCHMARKS))
def test_vectorised_equals_scalar_definition(name):
    rng = np.random.default_rng(3)
    points = rng.uniform(-3, 3, (7, 4))
    got = BENCHMARKS[name].fun(points)
    assert got.shape == (7,)
    want = [_scalar(name, list(p)) for p in points]
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", sorted(BENCHMARKS))
@pytest.mark.parametrize("dim", [2, 5, 10])
def test_known_minimum(name, dim):
    bench = BENCHMARKS[name]
    x_star = bench.minimiser(dim)
    assert bench.fun(x_star[None])[0] == pytest.approx(bench.minimum, abs=1e-14)
    # every nearby point is worse
    rng = np.random.default_rng(dim)
    near = x_star + rng.normal(scale=1e-3, size=(50, dim))
    assert (bench.fun(near) > bench.minimum).all()
    lower, upper = bench.bounds(dim)
    assert (lower < x_star).all() and (x_star < upper).all()


def test_hand_values():
    assert sphere(np.array([[1.0, 2.0, 3.0]]))[0] == 14.0
    assert rosenbrock(np.zeros((1, 4)))[0] == 3.0  # (1 - 0)^2 per term
    assert rastrigin(np.ones((1, 3)))[0] == pytest.approx(3.0)  # 10 d + d (1 - 10)
    assert ackley(np.zeros((1, 6)))[0] == 0.0
