"""Property tests: no obstacle or solid is ever silently dropped from a distance.

Every obstacle kind (sphere, box, cylinder, disk) and every solid kind (seabed grid, mesh, the
indexed primitives of a large scene) is built from numbers of any magnitude (1e-300 .. 1e300,
the range the scene validation accepts). Either construction refuses it with a
:class:`~uuvkit.errors.SceneError`, or its distance, numpy and compiled, is never NaN, and a
point that lies inside the solid (its centre, a point under the seabed) is reported inside: an
obstacle whose parameters turned NaN would report +inf there and drop out of every clearance
test (issue 27: a cylinder with axis ``[0, 0, 1e-200]`` certified a leg through it).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uuvkit.errors import NumericalError, SceneError
from uuvkit.scene.field import evaluate, no_nan
from uuvkit.scene.primitives.index import INDEX_MIN
from uuvkit.scene.primitives.obstacles import Box, Cylinder, Disk, Sphere
from uuvkit.scene.scene_field import SceneField

PROPERTY = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])

magnitude = st.builds(lambda sign, exponent, mantissa: sign * mantissa * 10.0**exponent,
                      st.sampled_from([-1.0, 1.0]), st.integers(-300, 300),
                      st.floats(1.0, 9.99))
number = st.one_of(st.just(0.0), magnitude, st.floats(-100.0, 100.0))
positive = st.builds(abs, magnitude).filter(lambda v: v > 0.0)
vector = st.tuples(number, number, number)


@st.composite
def obstacles(draw):
    """Any obstacle kind from numbers of any magnitude, and a point inside it (or None)."""
    kind = draw(st.sampled_from(["sphere", "box", "cylinder", "disk"]))
    center = draw(vector)
    if kind == "sphere":
        return (lambda: Sphere(center=center, radius=draw(positive))), center
    if kind == "box":
        low = draw(vector)
        size = draw(st.tuples(positive, positive, positive))
        high = tuple(a + s for a, s in zip(low, size, strict=True))
        return (lambda: Box(min=low, max=high)), None
    axis = draw(vector)
    if kind == "cylinder":
        length = draw(st.one_of(st.none(), positive))
        return (lambda: Cylinder(center=center, radius=draw(positive), axis=axis,
                                 length=length)), center
    radius = draw(positive)
    return (lambda: Disk(center=center, axis=axis, thickness=draw(positive), radius=radius)), center


def _built(make):
    try:
        return make()
    except SceneError:
        return None  # refused with a one-line error: fine


def _distances(field: SceneField, points: np.ndarray) -> list[np.ndarray]:
    """The numpy and the compiled distance, each either NaN-free or a NumericalError."""
    out = []
    for function in (field.signed_distance, field):
        try:
            values = function(points)
        except NumericalError:
            continue  # said, not silent
        assert not np.isnan(values).any()
        out.append(values)
    return out


@PROPERTY
@given(made=obstacles(), points=st.lists(vector, min_size=1, max_size=6))
def test_no_obstacle_of_any_magnitude_gives_a_nan_or_drops_out(made, points):
    make, inside = made
    obstacle = _built(make)
    if obstacle is None:
        return
    try:
        field = SceneField(obstacles=(obstacle,), clearance=0.0, lower=(-1.0,) * 3,
                           upper=(1.0,) * 3, box=False)
    except SceneError:
        return
    probe = np.array(points + ([inside] if inside is not None else []), dtype=np.float64)
    if isinstance(obstacle, Box):  # its centre is inside: half-way between the corners
        probe = np.vstack([probe, obstacle.center])
        inside = obstacle.center
    results = _distances(field, probe)
    if inside is not None and not (isinstance(obstacle, Disk) and obstacle.hole_radius > 0):
        for values in results:
            assert values[-1] <= 0.0, (obstacle, values[-1])


def test_the_issues_axes_keep_the_cylinder_in_the_field():
    unit = Cylinder(center=(5.0, 0.0, -5.0), radius=1.5, axis=(0.0, 0.0, 1.0))
    leg = np.column_stack([np.full(11, 5.0), np.linspace(-3.0, 3.0, 11), np.full(11, -5.0)])
    expected = unit.signed_distance(leg)
    for axis in ([0.0, 0.0, 1e-200], [0.0, 0.0, 1e200], [0.0, 0.0, -5e-324]):
        tiny = Cylinder(center=(5.0, 0.0, -5.0), radius=1.5, axis=axis)
        field = SceneField(obstacles=(tiny,), clearance=0.0, lower=(-1.0,) * 3,
                           upper=(1.0,) * 3, box=False)
        np.testing.assert_allclose(field(leg), expected, atol=1e-12)
        np.testing.assert_allclose(field.signed_distance(leg), expected, atol=1e-12)
    across = Cylinder(center=(5.0, 0.0, -5.0), radius=1.5, axis=(1e-200, 0.0, 0.0))
    assert across.signed_distance([5.0, 0.0, -5.0]) == -1.5


def test_a_nan_distance_is_an_error_not_a_value():
    field = SceneField(obstacles=(Sphere(center=(0.0, 0.0, 0.0), radius=1.0),), clearance=0.0,
                       lower=(-5.0,) * 3, upper=(5.0,) * 3)
    with pytest.raises(NumericalError, match="NaN"):
        evaluate(field, np.array([[0.0, math.nan, 0.0]]))
    with pytest.raises(NumericalError, match="NaN"):
        field.signed_distance([[math.nan, 0.0, 0.0]])
    assert no_nan(np.array([1.0, -math.inf]), np.zeros((2, 3)))[1] == -math.inf


@PROPERTY
@given(made=obstacles())
def test_indexed_primitives_keep_every_obstacle(made):
    # INDEX_MIN copies go into the BVH (the "primitives" solid): the same answer as one
    make, inside = made
    obstacle = _built(make)
    if obstacle is None or inside is None or isinstance(obstacle, Cylinder | Disk) and (
            getattr(obstacle, "length", 1.0) is None or getattr(obstacle, "hole_radius", 0.0)):
        return  # infinite cylinders stay out of the index; a holed disk's centre is free
    try:
        field = SceneField(obstacles=(obstacle,) * INDEX_MIN, clearance=0.0,
                           lower=(-1.0,) * 3, upper=(1.0,) * 3, box=False)
    except SceneError:
        return
    for values in _distances(field, np.array([inside], dtype=np.float64)):
        assert values[0] <= 0.0


@PROPERTY
@given(scale=positive, shift=vector, rotate=st.tuples(number, number, number),
       points=st.lists(vector, min_size=1, max_size=6))
def test_a_placed_mesh_of_any_size_never_gives_nan(scale, shift, rotate, points):
    from uuvkit.scene.mesh.field import Mesh, MeshField, check_closed, transform

    cube = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    try:
        placed = transform(cube, translate=shift, rotate_deg=rotate, scale=scale)
        mesh = check_closed(Mesh(vertices=placed, triangles=faces))
        field = SceneField(obstacles=(), clearance=0.0, lower=(-1.0,) * 3, upper=(1.0,) * 3,
                           box=False, solids=(MeshField(mesh=mesh),))
    except SceneError:
        return
    centre = placed.mean(axis=0)
    for values in _distances(field, np.vstack([np.array(points), centre])):
        assert values[-1] <= 0.0


@PROPERTY
@given(spacing=positive, origin=st.tuples(number, number), depth=number,
       relief=st.floats(0.0, 1e6), points=st.lists(vector, min_size=1, max_size=6))
def test_a_seabed_grid_of_any_size_never_gives_nan(spacing, origin, depth, relief, points):
    from uuvkit.scene.terrain.field import TerrainField, TerrainGrid

    n = 5
    rng = np.random.default_rng(0)
    u = origin[0] + spacing * np.arange(n)
    v = origin[1] + spacing * np.arange(n)
    elevation = depth + relief * rng.uniform(-1.0, 1.0, (n, n))
    try:
        grid = TerrainGrid(u=u, v=v, elevation=elevation)
        lower = (float(u[0]), float(v[0]), depth - 2.0 * relief - 1.0)
        upper = (float(u[-1]), float(v[-1]), depth + 2.0 * relief + 1.0)
        field = SceneField(obstacles=(), clearance=0.0, lower=lower, upper=upper, box=False,
                           solids=(TerrainField(grid=grid, frame=None, lower=lower,
                                                upper=upper),))
    except SceneError:
        return
    below = [float(u[2]), float(v[2]), float(np.min(elevation)) - abs(depth) - 1.0]
    if not all(math.isfinite(c) for c in below):
        return
    for values in _distances(field, np.vstack([np.array(points), below])):
        assert values[-1] <= 0.0
