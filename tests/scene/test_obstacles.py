"""Exact signed distances of the obstacle primitives: known answers and a brute-force oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from uuvkit.errors import ParameterError, SceneError
from uuvkit.scene import Box, Cylinder, Disk, Sphere


def _frame(axis):
    """Orthonormal (u, e1, e2) with u along axis."""
    u = np.asarray(axis, float) / np.linalg.norm(axis)
    helper = np.array([1.0, 0, 0]) if abs(u[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1)
    return u, e1, np.cross(u, e1)


# ---------------------------------------------------------------- known answers

@pytest.mark.parametrize(
    ("point", "expected"),
    [((1, 2, 3), -2.0), ((1, 2, 6), 1.0), ((1, 2, 4), -1.0), ((4, 6, 3), 3.0), ((1, 0, 3), 0.0)],
)
def test_sphere_known(point, expected):
    assert Sphere(center=(1, 2, 3), radius=2).signed_distance(point) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("point", "expected"),
    [((3, 1, -100), -1.5), ((6, 5, 7), 3.5), ((3, 2, 0), -0.5), ((4.5, 1, 1e6), 0.0)],
)
def test_infinite_vertical_cylinder_known(point, expected):
    cylinder = Cylinder(center=(3, 1, 0), radius=1.5)
    assert cylinder.signed_distance(point) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize(
    ("point", "expected"),
    [
        ((0, 0, 0), -1.0),  # radial and axial gaps both 1
        ((0, 0, 0.5), -0.5),  # nearer the cap
        ((0.5, 0, 0.8), -0.2),
        ((0, 0, 3), 2.0),  # above the cap
        ((2, 0, 0), 1.0),  # beside the wall
        ((4, 0, 5), 5.0),  # nearest the rim: hypot(3, 4)
    ],
)
def test_capped_cylinder_known(point, expected):
    cylinder = Cylinder(center=(0, 0, 0), radius=1.0, length=2.0)
    assert cylinder.signed_distance(point) == pytest.approx(expected, abs=1e-12)


def test_tilted_cylinder_known():
    cylinder = Cylinder(center=(0, 0, 0), radius=1.0, axis=(1, 1, 0))
    assert cylinder.signed_distance((1, -1, 0)) == pytest.approx(math.sqrt(2) - 1)
    assert cylinder.signed_distance((5, 5, 0)) == pytest.approx(-1.0)
    assert cylinder.signed_distance((1e8, 1e8, 3)) == pytest.approx(2.0)  # far along the axis


@pytest.mark.parametrize(
    ("point", "expected"),
    [
        ((1, 2, 3), -1.0),
        ((1, 2, 7), 1.0),
        ((3, 5, 7), math.sqrt(3)),
        ((-1, 2, 3), 1.0),
        ((0.5, 2, 3), -0.5),
        ((3, 5, 3), math.sqrt(2)),
        ((2, 4, 6), 0.0),
    ],
)
def test_box_known(point, expected):
    box = Box(min=(0, 0, 0), max=(2, 4, 6))
    assert box.signed_distance(point) == pytest.approx(expected, abs=1e-12)


ENV3_DISK = Disk(center=(4.75, 3, -8.5), axis=(1, 0, 0), thickness=1.5, radius=10, hole_radius=0.5)


@pytest.mark.parametrize(
    ("point", "expected"),
    [
        ((4.75, 3, -8.5), 0.5),  # centre of the hole: 0.5 m to its wall
        ((0, 3, -8.5), math.sqrt(0.5**2 + 4**2)),  # in front of the hole: to the hole's rim
        ((4.75, 3, -3.5), -0.75),  # inside the wall, 5 m from the axis: nearer a face
        ((4.75, 3, -8.5 + 0.6), -0.1),  # inside, 0.1 m from the hole's wall
        ((4.75, 15, -8.5), 2.0),  # beyond the outer rim
        ((7, 3, 2.5), math.sqrt(1 + 1.5**2)),  # beyond the rim and the face
        ((4.0, 3, -2), 0.0),  # on a face
    ],
)
def test_holed_disk_known(point, expected):
    assert ENV3_DISK.signed_distance(point) == pytest.approx(expected, abs=1e-12)


def test_disk_without_hole_is_solid_at_the_axis():
    disk = Disk(center=(0, 0, 0), axis=(2, 0, 0), thickness=1.5, radius=10)  # axis not unit
    assert disk.signed_distance((0, 0, 0)) == pytest.approx(-0.75)
    assert disk.signed_distance((0.25, 0, 0.001)) == pytest.approx(-0.5)
    # same solid as a capped cylinder
    cylinder = Cylinder(center=(0, 0, 0), radius=10, axis=(1, 0, 0), length=1.5)
    points = np.random.default_rng(3).uniform(-12, 12, size=(500, 3))
    np.testing.assert_allclose(disk.signed_distance(points), cylinder.signed_distance(points))


def test_signed_distance_keeps_the_batch_shape():
    points = np.zeros((4, 5, 3))
    assert Sphere((0, 0, 0), 1).signed_distance(points).shape == (4, 5)
    with pytest.raises(ParameterError, match="points"):
        Sphere((0, 0, 0), 1).signed_distance(np.zeros((4, 2)))


# ---------------------------------------------------------------- brute-force oracle

def _sphere_surface(center, radius, n=60000):
    i = np.arange(n) + 0.5
    polar = np.arccos(1 - 2 * i / n)
    azimuth = math.pi * (1 + 5**0.5) * i
    unit = np.stack([np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar),
                     np.cos(polar)], axis=1)
    return np.asarray(center) + radius * unit


def _box_surface(low, high, step):
    low, high = np.asarray(low, float), np.asarray(high, float)
    faces = []
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        u = np.arange(low[others[0]], high[others[0]] + step / 2, step)
        v = np.arange(low[others[1]], high[others[1]] + step / 2, step)
        uu, vv = np.meshgrid(u, v, indexing="ij")
        for value in (low[axis], high[axis]):
            face = np.empty((uu.size, 3))
            face[:, axis] = value
            face[:, others[0]] = uu.ravel()
            face[:, others[1]] = vv.ravel()
            faces.append(face)
    return np.vstack(faces)


def _revolution_surface(center, axis, inner, outer, half, step):
    """Surface of inner <= radial <= outer, |axial| <= half, sampled every ~step."""
    u, e1, e2 = _frame(axis)
    rings = []  # (radial, axial) samples of the meridian rectangle's boundary
    for a in np.arange(-half, half + step / 2, step):
        rings.append((outer, a))
        if inner > 0:
            rings.append((inner, a))
    for r in np.arange(inner, outer + step / 2, step):
        rings += [(r, -half), (r, half)]
    points = []
    for r, a in rings:
        count = max(8, int(2 * math.pi * r / step) + 1)
        theta = np.linspace(0, 2 * math.pi, count, endpoint=False)
        ring = (np.asarray(center) + a * u + r * (np.cos(theta)[:, None] * e1
                                                  + np.sin(theta)[:, None] * e2))
        points.append(ring)
    return np.vstack(points)


def _inside_revolution(points, center, axis, inner, outer, half):
    u, _, _ = _frame(axis)
    d = points - np.asarray(center)
    a = d @ u
    r = np.linalg.norm(d - a[:, None] * u, axis=1)
    return (r > inner) & (r < outer) & (np.abs(a) < half)


STEP = 0.02


@pytest.mark.parametrize(
    ("obstacle", "surface", "inside", "box"),
    [
        (
            Sphere((0.3, -0.2, 0.1), 1.2),
            _sphere_surface((0.3, -0.2, 0.1), 1.2),
            lambda p: np.linalg.norm(p - [0.3, -0.2, 0.1], axis=1) < 1.2,
            (-2.0, 2.5),
        ),
        (
            Box((-1, -0.5, 0), (1, 0.5, 0.8)),
            _box_surface((-1, -0.5, 0), (1, 0.5, 0.8), STEP),
            lambda p: np.all((p > [-1, -0.5, 0]) & (p < [1, 0.5, 0.8]), axis=1),
            (-2.0, 2.0),
        ),
        (
            Cylinder((0.1, 0, 0.2), 0.7, axis=(1, 2, 2), length=1.6),
            _revolution_surface((0.1, 0, 0.2), (1, 2, 2), 0.0, 0.7, 0.8, STEP),
            lambda p: _inside_revolution(p, (0.1, 0, 0.2), (1, 2, 2), -1.0, 0.7, 0.8),
            (-1.8, 1.8),
        ),
        (
            Disk((0, 0.2, 0), axis=(0, 1, 1), thickness=0.5, radius=1.2, hole_radius=0.4),
            _revolution_surface((0, 0.2, 0), (0, 1, 1), 0.4, 1.2, 0.25, STEP),
            lambda p: _inside_revolution(p, (0, 0.2, 0), (0, 1, 1), 0.4, 1.2, 0.25),
            (-1.8, 1.8),
        ),
    ],
    ids=["sphere", "box", "capped-cylinder", "holed-disk"],
)
def test_signed_distance_matches_dense_surface(obstacle, surface, inside, box):
    rng = np.random.default_rng(11)
    points = rng.uniform(box[0], box[1], size=(4000, 3))
    sd = obstacle.signed_distance(points)
    nearest, _ = cKDTree(surface).query(points)
    # sampling the surface every STEP overestimates the distance by at most ~STEP
    assert np.all(np.abs(sd) <= nearest + 1e-12)
    assert np.all(nearest - np.abs(sd) <= STEP)
    # the sign is membership, tested by the plain inequalities
    np.testing.assert_array_equal(sd < 0, inside(points))
    assert np.sum(sd < 0) > 100 and np.sum(sd > 0) > 100  # both sides are exercised


def test_infinite_cylinder_matches_dense_surface():
    cylinder = Cylinder((0, 0, 0), 0.8, axis=(0, 1, 1))
    surface = _revolution_surface((0, 0, 0), (0, 1, 1), 0.0, 0.8, 10.0, STEP)
    surface = surface[np.abs(surface @ _frame((0, 1, 1))[0]) < 9.99]  # no caps
    u, e1, e2 = _frame((0, 1, 1))
    rng = np.random.default_rng(5)
    local = rng.uniform(-2, 2, size=(3000, 3))
    points = local[:, :1] * u + local[:, 1:2] * e1 + local[:, 2:] * e2  # |axial| < 2
    nearest, _ = cKDTree(surface).query(points)
    sd = cylinder.signed_distance(points)
    assert np.all(np.abs(sd) <= nearest + 1e-12)
    assert np.all(nearest - np.abs(sd) <= STEP)


# ---------------------------------------------------------------- validation

@pytest.mark.parametrize(
    ("make", "field", "problem"),
    [
        (lambda: Sphere((0, 0, 0), -1.0), "radius", "must be > 0, got -1.0"),
        (lambda: Sphere((0, float("nan"), 0), 1.0), "center[1]", "must be finite, got nan"),
        (lambda: Sphere((0, 0), 1.0), "center", "must be a list of 3 numbers, got 2"),
        (lambda: Cylinder((0, 0, 0), 1.0, axis=(0, 0, 0)), "axis", "zero vector"),
        (lambda: Cylinder((0, 0, 0), 1.0, length=0), "length", "must be > 0, got 0.0"),
        (lambda: Box((0, 0, 0), (1, 0, 1)), "max", "max[1] = 0.0 <= min[1] = 0.0"),
        (lambda: Disk((0, 0, 0), (1, 0, 0), 1.0, 2.0, 2.0), "hole_radius", "must be < radius"),
        (lambda: Disk((0, 0, 0), (1, 0, 0), -1.0, 2.0), "thickness", "must be > 0"),
        (lambda: Sphere((0, 0, 0), "1"), "radius", "must be a number, got string '1'"),
        (lambda: Sphere((0, 0, 0), True), "radius", "must be a number, got boolean true"),
    ],
)
def test_invalid_obstacles_name_the_field(make, field, problem):
    with pytest.raises(SceneError) as info:
        make()
    assert info.value.field == field
    assert problem in info.value.problem


def test_obstacles_are_frozen_and_normalised():
    sphere = Sphere(np.array([1, 2, 3]), 2)
    assert sphere.center == (1.0, 2.0, 3.0) and isinstance(sphere.radius, float)
    with pytest.raises(AttributeError):
        sphere.radius = 3.0  # type: ignore[misc]
