"""The topology roadmap: it finds the hole of env 3, routes stay in free water, fits are exact."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.errors import ParameterError
from uuvkit.planning.graded import PlanningField
from uuvkit.planning.seeding import RoadmapOptions, fit_control_points, roadmap_route
from uuvkit.planning.spline import SplinePath
from uuvkit.scene import Disk, Scene, preset


def dense(polyline: np.ndarray, spacing: float = 0.005) -> np.ndarray:
    pieces = [np.linspace(a, b, max(2, int(np.linalg.norm(b - a) / spacing) + 1))
              for a, b in zip(polyline[:-1], polyline[1:], strict=True)]
    return np.vstack(pieces)


def crossing(polyline: np.ndarray, x: float) -> np.ndarray:
    """Where the polyline crosses the plane of abscissa x (first crossing)."""
    for a, b in zip(polyline[:-1], polyline[1:], strict=True):
        if (a[0] - x) * (b[0] - x) <= 0 and a[0] != b[0]:
            return a + (x - a[0]) / (b[0] - a[0]) * (b - a)
    raise AssertionError("no crossing")


@pytest.mark.parametrize("clearance", [0.0, 0.1])
def test_env3_route_goes_through_the_hole(clearance):
    field = PlanningField(preset("env3"), clearance)
    route = roadmap_route(field)
    assert route is not None
    np.testing.assert_array_equal(route[0], preset("env3").start)
    np.testing.assert_array_equal(route[-1], preset("env3").goal)
    for x in (4.0, 4.75, 5.5):  # entry face, middle, exit face of the wall
        point = crossing(route, x)
        assert np.hypot(point[1] - 3.0, point[2] + 8.5) < 0.5 - clearance
    length = np.sum(np.linalg.norm(np.diff(route, axis=0), axis=1))
    assert length < 12.0  # a detour round the disk is >= 17.3 m
    # free along its whole length up to the sampled check's resolution
    assert field.signed_distance(dense(route)).min() > -0.01


def test_a_hole_narrower_than_the_grid_is_still_found():
    # a 0.25 m hole in a thin tilted wall, cells of about 0.55 m
    scene = Scene(name="narrow", start=(0.5, 0.5, -10.5), goal=(10.0, 0.5, -10.5),
                  bounds_min=(0.0, -10.0, -20.0), bounds_max=(11.0, 13.0, 0.0),
                  obstacles=(Disk((5.0, 1.5, -9.7), (1.0, 0.3, 0.2), 0.6, 40.0, 0.25),))
    field = PlanningField(scene, 0.0)
    route = roadmap_route(field, RoadmapOptions(cells=30_000))
    assert route is not None
    assert np.sum(np.linalg.norm(np.diff(route, axis=0), axis=1)) < 11.0
    assert field.signed_distance(dense(route)).min() > -0.01


def test_open_water_route_is_the_straight_line():
    route = roadmap_route(PlanningField(preset("env1"), 0.0))
    np.testing.assert_array_equal(route, np.array([preset("env1").start, preset("env1").goal]))


def test_no_route_through_a_closed_wall():
    scene = Scene(name="closed", start=(0.5, 0.5, -10.5), goal=(10.0, 0.5, -10.5),
                  bounds_min=(0.0, -10.0, -20.0), bounds_max=(11.0, 13.0, 0.0),
                  obstacles=(Disk((5.0, 0.0, -10.0), (1.0, 0.0, 0.0), 0.5, 50.0),))
    assert roadmap_route(PlanningField(scene, 0.0), RoadmapOptions(cells=4000)) is None


def test_fit_reproduces_a_constant_speed_line_and_a_spline():
    start, goal = np.array([0.0, 0.0, 0.0]), np.array([3.0, 6.0, -2.0])
    points = fit_control_points(np.array([start, goal]), 5)
    np.testing.assert_allclose(points, np.linspace(start, goal, 7)[1:-1], atol=1e-12)
    # a polyline that samples a spline at equal arc length is fitted back close to that spline
    knots = np.array([[0, 0, 0], [2, 1, 0], [4, 1.5, 0.5], [6, 1, 0], [8, 0, 0.0]])
    path = SplinePath(knots)
    fitted = fit_control_points(path.resample(0.01), 5)
    refit = SplinePath(np.vstack([knots[0], fitted, knots[-1]]))
    k = np.linspace(0, 1, 400)
    # same curve, parameterised by arc length instead: compare as point sets
    gap = np.min(np.linalg.norm(refit.position(k)[:, None] - path.resample(0.01)[None], axis=2),
                 axis=1)
    assert gap.max() < 0.01


def test_roadmap_options_are_validated():
    with pytest.raises(ParameterError, match="cells"):
        RoadmapOptions(cells=2)
    with pytest.raises(ParameterError, match="offset"):
        RoadmapOptions(offset=0.0)


@pytest.mark.parametrize("name", ["env2", "env3"])
@pytest.mark.parametrize("rounds", [1, 64])
def test_segment_check_jumps_but_decides_as_every_sample(name, rounds, monkeypatch):
    """The Lipschitz jumps of the segment check skip only samples proven free: the decisions
    equal those of evaluating every sample, on segments that graze, cross and miss (also when
    the rounds run out after one and the rest are evaluated at once)."""
    from uuvkit.planning import seeding
    from uuvkit.planning.seeding import _segments_free

    monkeypatch.setattr(seeding, "SKIP_ROUNDS", rounds)
    field = PlanningField(preset(name), 0.05)
    rng = np.random.default_rng(7)
    lower, upper = np.asarray(field.scene.bounds_min), np.asarray(field.scene.bounds_max)
    a = rng.uniform(lower, upper, (400, 3))
    b = rng.uniform(lower, upper, (400, 3))
    b[:100] = a[:100] + rng.normal(0.0, 0.3, (100, 3))  # short ones too
    for samples in (2, 40, 2000):
        t = np.arange(1, samples) / samples
        every = np.all(field(a[None] + t[:, None, None] * (b - a)[None]) > 0.0, axis=0)
        assert np.array_equal(_segments_free(field, a, b, samples, 0.0), every)
        if samples == 2000:
            assert 0.1 < np.mean(every) < 0.9
