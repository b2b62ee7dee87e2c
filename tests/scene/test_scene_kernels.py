"""The numba kernels of uuvkit.scene.kernels equal the numpy definitions."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.scene import Box, Cylinder, Disk, Scene, Sphere, kernels, preset

OBSTACLES = (
    Sphere((1, 2, -3), 1.5),
    Cylinder((0, 0, -4), 1.0, axis=(1, 2, 3), length=4.0),
    Cylinder((2, -1, 0), 0.7),
    Box((-2, -1, -6), (0, 1, -4)),
    Disk((3, 3, -5), (0, 1, 1), 0.5, 3.0, 1.0),
    Disk((-3, 3, -5), (1, 0, 0), 0.5, 2.0),
)


def _scene(clearance):
    return Scene(name="mixed", start=(5, 5, -1), goal=(6, -5, -1), bounds_min=(-6, -6, -10),
                 bounds_max=(8, 8, 0), obstacles=OBSTACLES, clearance=clearance)


def _points(n=50000, seed=0):
    return np.random.default_rng(seed).uniform([-7, -7, -11], [9, 9, 1], size=(n, 3))


@pytest.mark.parametrize("clearance", [0.0, 0.3])
def test_compiled_equals_numpy(clearance):
    scene = _scene(clearance)
    points = _points()
    np.testing.assert_allclose(kernels.signed_distance(scene, points),
                               scene.signed_distance(points), rtol=0, atol=1e-12)
    expected = scene.collides(points)
    assert 0.05 < expected.mean() < 0.95
    np.testing.assert_array_equal(kernels.collides(scene, points), expected)


def test_each_primitive_alone():
    points = _points(20000, 1)
    for obstacle in OBSTACLES:
        scene = Scene(name="one", start=(7, 7, -0.5), goal=(7, 6, -0.5), bounds_min=(-6, -6, -10),
                      bounds_max=(8, 8, 0), obstacles=(obstacle,))
        np.testing.assert_allclose(kernels.signed_distance(scene, points),
                                   obstacle.signed_distance(points), atol=1e-12)
        np.testing.assert_array_equal(kernels.collides(scene, points), scene.collides(points))


def test_no_obstacle():
    scene = preset("open-water")
    points = _points(1000)
    assert np.all(np.isinf(kernels.signed_distance(scene, points)))
    np.testing.assert_array_equal(kernels.collides(scene, points), scene.collides(points))


def test_batch_shape_and_packed_input():
    scene = _scene(0.0)
    points = _points(60).reshape(3, 4, 5, 3)
    out = kernels.collides(scene.packed(), points)
    assert out.shape == (3, 4, 5)
    np.testing.assert_array_equal(out, scene.collides(points))


@pytest.mark.parametrize("name", ["env1", "env2", "env3"])
def test_polyline_length_and_collisions(name):
    scene = _scene(0.2) if name == "env1" else preset(name)
    rng = np.random.default_rng(7)
    nop, pop = 40, 300
    polylines = rng.uniform([-1, -11, -21], [12, 14, 1], size=(pop, nop, 3))  # some out of bounds
    vertices = np.ascontiguousarray(polylines.transpose(1, 2, 0))  # (nop, 3, pop)
    lengths, counts = kernels.polyline_length_and_collisions(vertices, *scene.packed()[:5])
    expected_lengths = np.linalg.norm(np.diff(polylines, axis=1), axis=2).sum(axis=1)
    np.testing.assert_allclose(lengths, expected_lengths, rtol=1e-13)
    np.testing.assert_array_equal(counts, scene.collides(polylines).sum(axis=1))
    assert counts.min() < counts.max()


def test_vertical_cylinders_agree_with_the_general_projection_on_their_surfaces():
    # the kernel's vertical-axis branch (axial = dz, radial^2 = dx^2 + dy^2) against the general
    # projection evaluated in numpy in the kernel's order, on points at the surface and caps,
    # one ulp either side, where any difference in rounding would flip the answer
    cylinder = Cylinder((2.0, -1.0, -5.0), 0.7, length=3.0)
    hollow = Disk((-1.0, 2.0, -5.0), (0.0, 0.0, 1.0), thickness=2.0, radius=1.1, hole_radius=0.4)
    radii = np.array([0.4, 0.7, 1.1])
    angles = np.linspace(0.0, 2.0 * np.pi, 97)
    heights = np.array([-1.5, -1.0, 0.0, 1.0, 1.5])
    points = []
    for cx, cy, cz in ((2.0, -1.0, -5.0), (-1.0, 2.0, -5.0)):
        for r in radii:
            for rr in (np.nextafter(r, 0.0), r, np.nextafter(r, 2.0)):
                for h in heights:
                    for hh in (np.nextafter(h, -9.0), h, np.nextafter(h, 9.0)):
                        points.append(np.column_stack([cx + rr * np.cos(angles),
                                                       cy + rr * np.sin(angles),
                                                       np.full(angles.size, cz + hh)]))
    points = np.vstack(points)
    for obstacle in (cylinder, hollow):
        scene = Scene(name="one", start=(7, 7, -0.5), goal=(7, 6, -0.5), bounds_min=(-6, -6, -10),
                      bounds_max=(8, 8, 0), obstacles=(obstacle,))
        code, p = obstacle.packed()
        assert tuple(p[3:6]) == (0.0, 0.0, 1.0)  # the vertical branch is the one tested
        dx, dy, dz = (points[:, 0] - p[0], points[:, 1] - p[1], points[:, 2] - p[2])
        axial = dx * p[3] + dy * p[4] + dz * p[5]
        rx, ry, rz = dx - axial * p[3], dy - axial * p[4], dz - axial * p[5]
        radial2 = rx * rx + ry * ry + rz * rz
        general = ((radial2 < p[7] * p[7]) & ((p[6] <= 0.0) | (radial2 > p[6] * p[6]))
                   & (np.abs(axial) < p[8]))
        assert 0.05 < general.mean() < 0.95
        np.testing.assert_array_equal(kernels.collides(scene, points), general)
