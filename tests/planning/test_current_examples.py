"""The shipped current examples (issue 16) plan within the figures docs/currents.md states."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.planning import plan
from uuvkit.scene import resolve_scene
from uuvkit.scene.current.examples import channel_velocity, gyre_velocity

#: docs/currents.md, "Examples and benchmarks": (time-optimal s, shortest path s) at 0.5 m/s,
#: measured.
STATED = {"tidal-channel": (603.8, 1087.9), "double-gyre": (556.3, 988.0)}
#: The benchmark's lattice optimum (4 m, 16 headings; benchmarks/bench_currents.py), s.
LATTICE = {"tidal-channel": 621.3, "double-gyre": 562.8}


def _polyline_time(points: np.ndarray, current, speed: float, start: float = 0.0) -> float:
    """Travel time along a dense polyline, written out independently of uuvkit's planner:
    each segment at the ground speed V_g = c.t + sqrt(V^2 - |c - (c.t) t|^2) of the current at
    its midpoint, at the time the vehicle gets there (the issue's formula). Arrival times are
    found by fixed-point iteration: the field changes over hours, the paths take minutes."""
    step = np.diff(points, axis=0)
    ds = np.linalg.norm(step, axis=1)
    keep = ds > 0.0
    step, ds, middle = step[keep], ds[keep], ((points[:-1] + points[1:]) / 2)[keep]
    tangent = step / ds[:, None]
    arrival = np.full(ds.size, start)
    for _ in range(4):
        c = current.velocity(middle, arrival)
        along = np.sum(c * tangent, axis=1)
        cross = c - along[:, None] * tangent
        ground = along + np.sqrt(speed**2 - np.sum(cross * cross, axis=1))
        assert np.all(ground > 0.0)
        dt = ds / ground
        arrival = start + np.concatenate([[0.0], np.cumsum(dt)[:-1]]) + dt / 2
    return float(np.sum(dt))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(STATED))
def test_an_example_plans_within_its_stated_figures(name: str) -> None:
    """Both travel times recomputed along the paths agree with the plan's, the documented
    figures hold, and the fastest path beats the shortest by the issue's 15 %."""
    from uuvkit.planning.spline import SplinePath

    fastest, shortest = STATED[name]
    result = plan(name, mode="robust", objective="time", speed=0.5, vehicle="BlueROV2")
    assert result.collision_free
    current = resolve_scene(name).current
    start = result.travel.start_time_s
    ours = _polyline_time(result.samples, current, 0.5, start)
    knots = result.robust.shortest_path.knots
    line = SplinePath(knots).position(np.linspace(0.0, 1.0, 20001))
    theirs = _polyline_time(line, current, 0.5, start)
    assert result.travel_time_s == pytest.approx(ours, rel=1e-5)
    assert result.shortest_path_travel_time_s == pytest.approx(theirs, rel=1e-5)
    assert result.travel_time_s == pytest.approx(fastest, rel=0.01)  # docs/currents.md
    assert result.shortest_path_travel_time_s == pytest.approx(shortest, rel=0.01)
    assert 1.0 - ours / theirs >= 0.15  # issue 16's target, on the recomputed times
    assert ours <= 1.01 * LATTICE[name]  # issue 23's target


def test_the_example_files_hold_the_documented_flows() -> None:
    """The interpolated fields reproduce the closed forms of scene.current_examples."""
    channel = resolve_scene("tidal-channel")
    points = np.array([[300.0, 0.0, -3.0], [300.0, -40.0, -8.0], [100.0, 60.0, -12.0]])
    got = channel.current.velocity(points, 3600.0)  # at a time of the file (hourly)
    depth = -points[:, 2]
    expected = channel_velocity(points[:, 1], depth, 3600.0)
    # trilinear between ~10 m cells and uneven levels, float32 storage: within 2 cm/s
    np.testing.assert_allclose(got[:, 0], expected, atol=0.02)
    np.testing.assert_allclose(got[:, 1:], 0.0, atol=2e-3)  # the grid's east is ~x
    assert channel.current.time_origin == np.datetime64("2026-03-20T06:00:00")
    gyre = resolve_scene("double-gyre")
    xy = np.array([[50.0, 100.0, -5.0], [200.0, 150.0, -5.0], [310.0, 20.0, -9.0]])
    u, v = gyre_velocity(xy[:, 0], xy[:, 1])
    np.testing.assert_allclose(gyre.current.velocity(xy)[:, :2], np.column_stack([u, v]),
                               atol=5e-3)
    assert gyre.current.steady and gyre.current.max_speed <= 0.45 + 1e-6
