"""The coarse levels of the seabed and mesh kernels (issue 15, scale): voxel and brick bounds
of a mesh, block elevation ranges of a grid. They may only skip work: every collision count and
distance must equal the exact test's, on random points and on points right at the surface."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.mesh.field import Mesh, MeshField, brute_signed_distance, check_closed
from uuvkit.scene.terrain.field import TerrainField, TerrainGrid

RNG = np.random.default_rng(1515)


def _torus(trimesh) -> Mesh:
    torus = trimesh.creation.torus(major_radius=2.0, minor_radius=0.6, major_sections=24,
                                   minor_sections=12)
    return check_closed(Mesh(vertices=torus.vertices, triangles=torus.faces))


def _near_surface(mesh: Mesh, offsets: np.ndarray, count: int) -> np.ndarray:
    """Points on random triangles (random barycentric) moved along the face normal by each
    offset (m): right at the surface, and right at the offset level sets ``sd = offset``."""
    corners = mesh.corners[RNG.integers(0, mesh.triangles.shape[0], count)]
    w = RNG.dirichlet(np.ones(3), count)
    on = np.einsum("ti,tij->tj", w, corners)
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    return np.concatenate([on + o * normal for o in offsets])


@pytest.fixture(scope="module")
def torus_and_points(trimesh):
    mesh = _torus(trimesh)
    offsets = np.array([-0.3, -1e-3, -1e-7, 1e-7, 1e-3, 0.25 - 1e-6, 0.25 + 1e-6, 0.3])
    points = np.concatenate([RNG.uniform(-3.5, 3.5, (1500, 3)),
                             _near_surface(mesh, offsets, 120)])
    return mesh, points, brute_signed_distance(mesh, points)


def test_voxel_bounds_hold_at_every_point(torus_and_points):
    mesh, points, exact = torus_and_points
    c = MeshField(mesh=mesh).compiled()
    idx = np.floor((points - c.origin) / c.size).astype(np.int64)
    inside = np.all((idx >= 0) & (idx < c.voxels.shape[:3]), axis=1)
    i, j, k = idx[inside].T
    low, high = c.voxels[i, j, k, 0], c.voxels[i, j, k, 1]
    assert np.all(low <= exact[inside]) and np.all(exact[inside] <= high)
    assert np.all(c.bricks[i // 4, j // 4, k // 4] <= low)
    # the bounds are tight enough to decide most of the uniform points: the test can fail
    decided = (low >= 0.25) | (high < 0.25)
    uniform = np.flatnonzero(inside) < 1500
    assert np.mean(decided[uniform]) > 0.8


@pytest.mark.parametrize("clearance", [0.0, 0.25, 1.0])
def test_mesh_mark_equals_the_exact_inside_test(torus_and_points, clearance):
    from uuvkit.scene.mesh.kernels import mesh_mark

    mesh, points, exact = torus_and_points
    c = MeshField(mesh=mesh).compiled()
    xyz = np.ascontiguousarray(points.T)
    hit = np.zeros(points.shape[0], dtype=bool)
    hit[::7] = True  # points already hit stay hit
    mesh_mark(xyz[0], xyz[1], xyz[2], *c[:-1], clearance, hit)
    expected = (exact < clearance) | (np.arange(points.shape[0]) % 7 == 0)
    assert np.array_equal(hit, expected)


def test_mesh_min_equals_the_brute_force_distance_under_any_limit(torus_and_points):
    from uuvkit.scene.mesh.kernels import mesh_min

    mesh, points, exact = torus_and_points
    c = MeshField(mesh=mesh).compiled()
    xyz = np.ascontiguousarray(points.T)
    for limit in (np.full(points.shape[0], math.inf), RNG.uniform(-1.0, 2.0, points.shape[0])):
        for clearance in (0.0, 0.2):
            out = limit.copy()
            mesh_min(xyz[0], xyz[1], xyz[2], *c[:-1], clearance, out)
            assert np.allclose(out, np.minimum(limit, exact - clearance), rtol=0, atol=1e-12)


def _rough_grid(geographic: bool) -> tuple[TerrainGrid, LocalFrame | None]:
    n = 90
    if geographic:
        frame = LocalFrame(latitude=60.0, longitude=5.0)
        u = 5.0 + np.linspace(-0.004, 0.004, n)
        v = 60.0 + np.linspace(-0.002, 0.002, n)
    else:
        frame, u, v = None, np.linspace(-120, 120, n), np.linspace(-120, 120, n)
    gu, gv = np.meshgrid(np.arange(n), np.arange(n))
    z = -30.0 + 4.0 * np.sin(gu / 7.0) * np.cos(gv / 5.0) + RNG.normal(0.0, 0.3, (n, n))
    return TerrainGrid(u=u, v=v, elevation=z, geographic=geographic), frame


@pytest.mark.parametrize("geographic", [False, True])
def test_terrain_block_ranges_leave_counts_and_values_exact(geographic):
    from uuvkit.scene.terrain.kernels import terrain_mark, terrain_min, terrain_rows

    grid, frame = _rough_grid(geographic)
    field = TerrainField(grid=grid, frame=frame, lower=(-80, -80, -40), upper=(80, 80, 0))
    c = field.compiled()
    xy = RNG.uniform((-85, -85), (85, 85), (6000, 2))  # a few off the block lattice
    h = field.height(xy[:, 0], xy[:, 1])
    scale = 1.0 / c.inv_scale
    z = np.concatenate([RNG.uniform(-40, 0, 3000), h[3000:4000] + RNG.choice([-1e-9, 1e-9], 1000),
                        h[4000:5000] + 0.5 * scale + RNG.choice([-1e-7, 1e-7], 1000),
                        h[5000:]])
    points = np.column_stack([xy, z])
    xyz = np.ascontiguousarray(points.T)
    # the exact test: the compiled bilinear value at every point (it equals the numpy
    # definition to 1e-9, tested with the terrain)
    exact = np.empty(points.shape[0])
    terrain_rows(xyz[0], xyz[1], xyz[2], np.ones(points.shape[0], dtype=bool), *c[:10],
                 c.cover_cap, c.pyramid, c.levels, c.block, c.bend, exact)
    some = RNG.choice(points.shape[0], 300, replace=False)  # numpy searches every cell: a sample
    assert np.allclose(exact[some], field.signed_distance(points[some]), rtol=0, atol=1e-7)
    for clearance in (0.0, 0.5):
        hit = np.zeros(points.shape[0], dtype=bool)
        terrain_mark(xyz[0], xyz[1], xyz[2], *c[:-1], clearance, hit)
        assert np.array_equal(hit, exact < clearance)
        limit = RNG.uniform(-1.0, 30.0, points.shape[0])
        out = limit.copy()
        terrain_min(xyz[0], xyz[1], xyz[2], *c[:-1], clearance, out)
        assert np.allclose(out, np.minimum(limit, exact - clearance), rtol=0, atol=1e-9)
    # the blocks decide most points without a look-up: the test can fail
    i = np.floor((points[:, 0] - c.bx0) / c.bsize).astype(int)
    j = np.floor((points[:, 1] - c.by0) / c.bsize).astype(int)
    ok = (i >= 0) & (i < c.blocks.shape[1]) & (j >= 0) & (j < c.blocks.shape[0])
    low, high = c.blocks[j[ok], i[ok], 0], c.blocks[j[ok], i[ok], 1]
    assert np.all(low <= field.height(points[ok, 0], points[ok, 1]))
    assert np.all(field.height(points[ok, 0], points[ok, 1]) <= high)
    uniform = ok[:3000]
    z, low, high = points[:3000][uniform, 2], low[:np.count_nonzero(uniform)], \
        high[:np.count_nonzero(uniform)]
    assert np.mean((z < low) | (z > high + 0.5 * scale)) > 0.8
