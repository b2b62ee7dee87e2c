"""`uuvkit.plan` in paper mode: the straight line in open water, and honest path checks."""

from __future__ import annotations

import numpy as np
import pytest

import uuvkit
from uuvkit.planning.planner import DENSE_SPACING, check_path
from uuvkit.scene import preset


@pytest.mark.parametrize(("algorithm", "tolerance"), [("ica", 0.01), ("pso", 0.01),
                                                      ("abc", 0.05)])
def test_open_water_gives_the_straight_line(algorithm, tolerance):
    result = uuvkit.plan("open-water", algorithm=algorithm, iterations=1000, seed=1)
    assert result.length == pytest.approx(9.5, abs=tolerance)
    assert result.collision_free
    # the dense path runs from start to goal with at most 5 cm between samples
    steps = np.linalg.norm(np.diff(result.samples, axis=0), axis=1)
    assert steps.max() <= DENSE_SPACING + 1e-12 <= 0.05
    np.testing.assert_allclose(result.samples[0], [0.5, 0.5, -10.5])
    np.testing.assert_allclose(result.samples[-1], [10.0, 0.5, -10.5])
    doc = result.to_json()
    for key in ("scene", "algorithm", "seed", "iterations", "nfev", "cost", "length",
                "collision_free", "min_clearance", "control_points", "samples", "history",
                "wall_time_s"):
        assert key in doc
    assert len(doc["history"]) == result.iterations + 1
    assert doc["history"][-1] == pytest.approx(result.cost)


def test_a_path_that_cuts_a_cylinder_between_samples_is_not_collision_free():
    scene = preset("two-cylinders")
    # straight through the first cylinder: the paper's cost sees it, and so does check_path
    knots = np.linspace([0.5, 0.5, -10.5], [10.0, 0.5, -10.5], 7)
    checked = check_path(scene, knots)
    assert not checked["collision_free"]
    assert checked["min_clearance"] < 0
    # a detour far from both cylinders is proven clear
    detour = np.array([[0.5, 0.5, -10.5], [2.0, 5.0, -10.5], [5.0, 6.0, -10.5],
                       [8.0, 4.0, -10.5], [10.0, 0.5, -10.5]])
    assert check_path(scene, detour)["collision_free"]


def test_same_seed_same_plan_and_other_seed_differs():
    a = uuvkit.plan("two-cylinders", iterations=50, seed=4)
    b = uuvkit.plan("two-cylinders", iterations=50, seed=4)
    c = uuvkit.plan("two-cylinders", iterations=50, seed=5)
    np.testing.assert_array_equal(a.control_points, b.control_points)
    assert a.cost == b.cost and a.nfev == b.nfev
    assert not np.array_equal(a.control_points, c.control_points)
