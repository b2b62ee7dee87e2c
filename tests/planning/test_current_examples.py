"""The shipped current examples (issue 16) plan within the figures docs/currents.md states."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.planning import plan
from uuvkit.scene import resolve_scene
from uuvkit.scene.current_examples import channel_velocity, gyre_velocity

#: docs/currents.md, "Examples and benchmarks": (time-optimal s, shortest path s) at 0.5 m/s,
#: measured; the lattice optimum of the benchmark is 621.3 s and 562.8 s.
STATED = {"tidal-channel": (620.5, 1087.9), "double-gyre": (556.3, 988.0)}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(STATED))
def test_an_example_plans_within_its_stated_figures(name: str) -> None:
    fastest, shortest = STATED[name]
    result = plan(name, mode="robust", objective="time", speed=0.5, vehicle="BlueROV2")
    assert result.collision_free
    assert result.travel_time_s <= fastest * 1.01
    assert result.shortest_path_travel_time_s == pytest.approx(shortest, rel=0.01)
    assert 1.0 - result.travel_time_s / result.shortest_path_travel_time_s >= 0.15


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
