"""`uuvkit.plan` in paper mode: the straight line in open water, and honest path checks."""

from __future__ import annotations

import numpy as np
import pytest

import uuvkit
from uuvkit.optimize import Budget
from uuvkit.planning import PaperCost
from uuvkit.planning.result import DENSE_SPACING, check_path
from uuvkit.planning.spline import path_samples
from uuvkit.scene import Cylinder, Scene


@pytest.mark.parametrize(("algorithm", "tolerance"), [("ica", 0.01), ("pso", 0.01),
                                                      ("abc", 0.05)])
def test_open_water_gives_the_straight_line(algorithm, tolerance):
    result = uuvkit.plan("open-water", algorithm=algorithm, budget=Budget.iterations(1000), seed=1)
    assert result.length == pytest.approx(9.5, abs=tolerance)
    assert result.collision_free
    # the dense path runs from start to goal with at most 5 cm between samples
    steps = np.linalg.norm(np.diff(result.samples, axis=0), axis=1)
    assert steps.max() <= DENSE_SPACING + 1e-12 <= 0.05
    np.testing.assert_allclose(result.samples[0], [0.5, 0.5, -10.5])
    np.testing.assert_allclose(result.samples[-1], [10.0, 0.5, -10.5])
    doc = result.to_json()
    for key in ("scene", "algorithm", "seed", "iterations", "nfev", "cost", "length",
                "certification", "control_points", "samples", "history", "wall_time_s",
                "vehicle"):
        assert key in doc
    assert doc["certification"]["certified"] is True
    assert len(doc["history"]) == result.iterations + 1
    assert doc["history"][-1] == pytest.approx(result.cost)


def test_a_path_that_cuts_a_cylinder_between_samples_is_not_collision_free():
    # a thin piling exactly between two of the paper's 100 samples of a straight path: every
    # sample is clear (the paper's cost sees nothing), the curve itself is not
    start, goal = np.array([0.0, 0.0, -5.0]), np.array([9.9, 0.0, -5.0])
    spacing = 9.9 / 99
    piling = Cylinder(center=(49.5 * spacing, 0.0, -5.0), radius=0.02)
    scene = Scene(name="piling", start=start, goal=goal, bounds_min=(-1, -2, -10),
                  bounds_max=(11, 2, 0), obstacles=(piling,))
    controls = np.linspace(start, goal, 7)[1:-1]
    samples = path_samples(controls[None], start, goal, 100)[0]
    assert not scene.collides(samples).any()
    assert PaperCost(scene=scene, n_control_points=5)(controls.reshape(-1)) == pytest.approx(9.9)
    checked = check_path(scene, np.vstack([start, controls, goal]))
    assert not checked.collision_free and checked.certification.proven_min_margin_m is None
    assert checked.certification.measured_min_margin_m == pytest.approx(-0.02, abs=1e-3)
    # moved 3 cm off the line, the piling is proven clear (by 1 cm)
    clear = Scene(name="piling", start=start, goal=goal, bounds_min=(-1, -2, -10),
                  bounds_max=(11, 2, 0), obstacles=(Cylinder(center=(4.95, 0.03, -5.0),
                                                             radius=0.02),))
    proven = check_path(clear, np.vstack([start, controls, goal])).certification
    assert proven.certified and 0.0 < proven.proven_min_margin_m <= 0.01 + 1e-9
    assert proven.proven_min_margin_m <= proven.measured_min_margin_m


def test_same_seed_same_plan_and_other_seed_differs():
    a = uuvkit.plan("two-cylinders", budget=Budget.iterations(50), seed=4)
    b = uuvkit.plan("two-cylinders", budget=Budget.iterations(50), seed=4)
    c = uuvkit.plan("two-cylinders", budget=Budget.iterations(50), seed=5)
    np.testing.assert_array_equal(a.control_points, b.control_points)
    assert a.cost == b.cost and a.nfev == b.nfev
    assert not np.array_equal(a.control_points, c.control_points)
