"""The tight seabed distance (issue 23): against a brute-force distance to the bilinear surface.

The oracle (:func:`uuvkit.scene.terrain.cover.surface_distance`) searches the surface densely
around each point (every node of a 201 x 201 lattice over the square the vertical gap bounds)
and polishes the best sample with Nelder-Mead: a distance to actual surface points, so never
below the true distance. The field must stay
below it (a lower bound) and reach 95 % of it everywhere, 99 % at the median, within 10 m of
the seabed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uuvkit.scene.examples import quay_elevation, quay_grid
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.terrain.cover import surface_distance as brute_distance
from uuvkit.scene.terrain.field import TerrainField, TerrainGrid

RNG = np.random.default_rng(23)


def surface_distance(field: TerrainField, point: np.ndarray) -> float:
    """The brute-force distance to the field's bilinear surface (m)."""
    return brute_distance(field.height, point)


def _local(elevation, half: float = 30.0, cell: float = 1.0) -> TerrainField:
    u = np.arange(-half, half + cell / 2, cell)
    gu, gv = np.meshgrid(u, u)
    grid = TerrainGrid(u=u, v=u, elevation=elevation(gu, gv))
    return TerrainField(grid=grid, frame=None, lower=(-20, -20, -30), upper=(20, 20, 0))


def _latlon_quay() -> TerrainField:
    frame = LocalFrame(latitude=54.33, longitude=10.15)
    lon, lat, elevation = quay_grid(frame, half=45.0)
    grid = TerrainGrid(u=lon, v=lat, elevation=elevation, geographic=True)
    return TerrainField(grid=grid, frame=frame, lower=(-30, -30, -20), upper=(30, 28, 0))


GRIDS = {
    "quay wall": lambda: _local(lambda x, y: quay_elevation(x, y + 12.0)),  # wall at y = 8
    "rock outcrop": lambda: _local(lambda x, y: quay_elevation(x + 10.0, y - 15.0)),
    "slope 1:2": lambda: _local(lambda x, y: -15.0 + 0.5 * x),
    "slope 5:1": lambda: _local(lambda x, y: -15.0 + 5.0 * np.clip(x, -3.0, 3.0)),
    "diagonal ridge": lambda: _local(
        lambda x, y: -15.0 + 4.0 * np.exp(-((x + y) / math.sqrt(2) / 3.0) ** 2), cell=1.5),
    "flat": lambda: _local(lambda x, y: np.full(x.shape, -12.0)),
    "lat/lon quay": _latlon_quay,
}


def _atol(field: TerrainField) -> float:
    """Kernel vs numpy: 1e-9 m, or 1e-7 m on a lat/lon grid (the Jacobian is a forward
    difference of geodetic conversions that agree to about 1e-12 degrees)."""
    return 1e-7 if field.grid.geographic else 1e-9


def _points_near(field: TerrainField, n: int, lo=(-15.0, -15.0), hi=(15.0, 15.0)) -> np.ndarray:
    xy = RNG.uniform(lo, hi, (n, 2))
    z = field.height(xy[:, 0], xy[:, 1]) + RNG.uniform(0.3, 10.0, n)
    return np.column_stack([xy, z])


@pytest.mark.parametrize("name", list(GRIDS))
def test_tight_and_below_the_brute_force_distance(name):
    field = GRIDS[name]()
    points = _points_near(field, 60)
    value = field(points)
    exact = np.array([surface_distance(field, p) for p in points])
    assert np.all(value <= exact + 1e-6), "not a lower bound"
    ratio = value / exact
    assert ratio.min() >= 0.95
    assert np.median(ratio) >= 0.99
    # the compiled kernel is the numpy definition (which searches every cell, no pruning)
    assert np.allclose(value, field.signed_distance(points), rtol=0, atol=_atol(field))


def test_the_slope_bound_alone_would_fail_at_the_wall():
    """The test above can fail: near the quay wall the regional slope bound (L = 5) gives a
    fifth of the distance; the cover search gives it back."""
    field = GRIDS["quay wall"]()
    point = np.array([0.0, 6.5, quay_elevation(np.array(0.0), np.array(18.5)) + 1.3])
    exact = surface_distance(field, point)
    old = 1.3 / math.sqrt(1 + field.slope**2)
    assert field.slope == pytest.approx(5.0)
    assert old < 0.3 * exact
    assert field(point[None])[0] == pytest.approx(exact, rel=1e-3)


def test_planes_are_exact():
    """On a plane (no twist) the cover is the solid itself: the field is the plane distance."""
    field = GRIDS["slope 1:2"]()
    points = _points_near(field, 400, lo=(-8.0, -8.0), hi=(8.0, 8.0))
    exact = (points[:, 2] - (-15.0 + 0.5 * points[:, 0])) / math.sqrt(1.25)
    assert np.allclose(field(points), np.minimum(exact, field.compiled().cover_cap), atol=1e-9)


@pytest.mark.parametrize("name", ["quay wall", "diagonal ridge", "lat/lon quay"])
def test_compiled_mark_and_min_agree_with_the_value(name):
    from uuvkit.scene.terrain.kernels import terrain_mark, terrain_min

    field = GRIDS[name]()
    c = field.compiled()
    xy = RNG.uniform(-20, 20, (3000, 2))
    z = field.height(xy[:, 0], xy[:, 1]) + RNG.uniform(-1.0, 14.0, 3000)
    xyz = np.ascontiguousarray(np.column_stack([xy, z]).T)
    value = field(xyz.T)
    some = xyz.T[:100]  # the numpy definition searches every cell: a sample
    assert np.allclose(value[:100], field.signed_distance(some), rtol=0, atol=_atol(field))
    for clearance in (0.0, 0.5, 2.0):
        hit = np.zeros(3000, dtype=bool)
        terrain_mark(xyz[0], xyz[1], xyz[2], *c[:-1], clearance, hit)
        assert np.array_equal(hit, value < clearance)
        limit = RNG.uniform(-1.0, 15.0, 3000)
        out = limit.copy()
        terrain_min(xyz[0], xyz[1], xyz[2], *c[:-1], clearance, out)
        assert np.allclose(out, np.minimum(limit, value - clearance), rtol=0, atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), cell=st.floats(0.5, 3.0), relief=st.floats(0.0, 8.0))
def test_lipschitz_and_lower_bound_on_random_grids(seed, cell, relief):
    rng = np.random.default_rng(seed)
    u = cell * np.arange(-6, 7)
    grid = TerrainGrid(u=u, v=u, elevation=-10.0 + relief * rng.uniform(-1, 1, (13, 13)))
    field = TerrainField(grid=grid, frame=None, lower=(-2 * cell, -2 * cell, -20),
                         upper=(2 * cell, 2 * cell, 0))
    p = rng.uniform((-2 * cell, -2 * cell, -20), (2 * cell, 2 * cell, 0), (200, 3))
    q = p + rng.normal(0.0, 0.3, p.shape)
    ratio = np.abs(field(p) - field(q)) / np.linalg.norm(p - q, axis=1)
    assert np.max(ratio) <= 1.0 + 1e-9
    above = p[(field(p) > 0.05)][:5]
    for point in above:
        assert field(point[None])[0] <= surface_distance(field, point) + 1e-6


def test_gentle_grid_uses_the_slope_bound_alone_and_stays_99_percent_tight():
    """L <= 0.1425 (1 / sqrt(1 + L^2) >= SLOPE_TIGHT): no cover search, the field is the slope
    bound, and that is still >= 99 % of the brute-force distance (the gap bounds it)."""
    from uuvkit.scene.terrain.field import SLOPE_TIGHT

    field = _local(lambda x, y: -20.0 + 0.02 * y + 1.5 * np.sin(x / 17.0) * np.cos(y / 23.0))
    assert 1.0 / math.sqrt(1.0 + field.slope**2) >= SLOPE_TIGHT
    assert field.compiled().cover_cap == 0.0
    points = _points_near(field, 40)
    gap = points[:, 2] - field.height(points[:, 0], points[:, 1])
    value = field(points)
    assert np.allclose(value, gap / math.sqrt(1.0 + field.slope**2), rtol=0, atol=1e-12)
    exact = np.array([surface_distance(field, p) for p in points])
    assert np.all(value <= exact + 1e-6)
    assert (value / exact).min() >= SLOPE_TIGHT
    steeper = _local(lambda x, y: -20.0 + 0.2 * x)  # L = 0.2: the cover is searched
    assert steeper.compiled().cover_cap > 0.0


def test_pyramid_search_is_the_unpruned_definition_across_levels_and_edges():
    """Fine rough cells (0.25 m, a 9-level pyramid) and points also past the grid's edges
    (clamped cells): the compiled pyramid search equals the numpy definition that takes every
    cell within the radius."""
    rng = np.random.default_rng(5)
    u = 0.25 * np.arange(-60, 61)
    gu, gv = np.meshgrid(u, u)
    elevation = -10.0 + 2.0 * np.sin(gu / 3.0) * np.cos(gv / 2.0) + 0.3 * rng.uniform(-1, 1,
                                                                                       gu.shape)
    grid = TerrainGrid(u=u, v=u, elevation=elevation)
    field = TerrainField(grid=grid, frame=None, lower=(-14, -14, -30), upper=(14, 14, 0))
    assert field.compiled().levels.shape[0] >= 5
    xy = rng.uniform(-21.0, 21.0, (150, 2))  # the grid ends at +-15 m
    z = field.height(xy[:, 0], xy[:, 1]) + rng.uniform(0.05, 12.0, 150)
    points = np.column_stack([xy, z])
    assert np.allclose(field(points), field.signed_distance(points), rtol=0, atol=1e-9)
