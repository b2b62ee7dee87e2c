"""Seabed grids, mesh obstacles and the geodetic frame (issue 15): analytic shapes, oracles,
the Lipschitz constants declared, every format from files written here, and the bad inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.scene.seabed_helpers import (
    box_scene_toml,
    write_asc,
    write_geotiff,
    write_netcdf,
    write_xyz,
)

from uuvkit.errors import SceneError
from uuvkit.scene import load_scene
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.mesh.field import Mesh, MeshField, brute_signed_distance, check_closed, transform
from uuvkit.scene.terrain.field import TerrainField, TerrainGrid

RNG = np.random.default_rng(15)


# ------------------------------------------------------------------------------- geodesy

def test_geodesy_round_trip_against_pyproj():
    frame = LocalFrame(latitude=54.33, longitude=10.15)
    x, y, z = RNG.uniform(-5000, 5000, (3, 200))
    z = z / 100.0
    lat, lon, h = frame.to_geodetic(x, y, z)
    lat_p, lon_p, h_p = frame.to_geodetic_pyproj(x, y, z)
    assert np.max(np.abs(lat - lat_p)) < 1e-10 and np.max(np.abs(lon - lon_p)) < 1e-10
    assert np.max(np.abs(h - h_p)) < 1e-6
    back = frame.from_geodetic_pyproj(lat, lon, h)
    for a, b in zip(back, (x, y, z), strict=True):
        assert np.max(np.abs(a - b)) < 1e-6
    mine = frame.from_geodetic(lat_p, lon_p, h_p)
    for a, b in zip(mine, (x, y, z), strict=True):
        assert np.max(np.abs(a - b)) < 1e-6


def test_compiled_geodesy_matches_numpy():
    from uuvkit.scene.terrain.kernels import local_to_geodetic

    frame = LocalFrame(latitude=-33.9, longitude=151.2)
    for x, y in RNG.uniform(-2000, 2000, (20, 2)):
        lon, lat = local_to_geodetic(x, y, frame.rotation(), frame.ecef_origin())
        lat_n, lon_n, _ = frame.to_geodetic(x, y, 0.0)
        assert abs(lat - lat_n) < 1e-11 and abs(lon - lon_n) < 1e-11


# ------------------------------------------------------------------------------- terrain

def _plane_grid(a=0.3, b=-0.2, c=-10.0, n=81, half=40.0):
    u = np.linspace(-half, half, n)
    v = np.linspace(-half, half, n)
    gu, gv = np.meshgrid(u, v)
    return TerrainGrid(u=u, v=v, elevation=a * gu + b * gv + c), (a, b, c)


def test_plane_grid_gives_the_exact_distance():
    grid, (a, b, c) = _plane_grid()
    field = TerrainField(grid=grid, frame=None, lower=(-20, -20, -30), upper=(20, 20, 0))
    p = RNG.uniform((-20, -20, -30), (20, 20, 0), (2000, 3))
    exact = (p[:, 2] - (a * p[:, 0] + b * p[:, 1] + c)) / math.sqrt(1 + a * a + b * b)
    exact = np.minimum(exact, field.reach)
    assert np.allclose(field(p), exact, atol=1e-9)
    assert np.allclose(field.signed_distance(p), field(p), atol=1e-12)
    assert field.slope == pytest.approx(math.hypot(a, b), rel=1e-9)


def _dome_grid(radius=15.0, n=121, half=30.0):
    u = np.linspace(-half, half, n)
    gu, gv = np.meshgrid(u, u)
    return TerrainGrid(u=u, v=u, elevation=np.sqrt(np.maximum(radius**2 - gu**2 - gv**2, 0.0))
                       - 20.0)


def _refined_distance(grid, points, foot, stages=((0.15, 31), (0.01, 21), (0.001, 21))):
    """Distance (m) from ``points (m, 3)`` to the bilinear surface, refined from a first surface
    point ``foot (m, 2)`` by brute force over ever finer patches of (u, v) around the best so
    far: each value is the distance to a point of the surface (so never below the true
    distance), within about a tenth of a millimetre of the local minimum."""
    rows = np.arange(points.shape[0])[:, None]
    for half, n in stages:
        offsets = np.linspace(-half, half, n)
        du, dv = (a.ravel() for a in np.meshgrid(offsets, offsets))
        u, v = foot[:, :1] + du, foot[:, 1:] + dv
        gap2 = ((u - points[:, :1]) ** 2 + (v - points[:, 1:2]) ** 2
                + (grid.at(u, v) - points[:, 2:]) ** 2)
        best = np.argmin(gap2, axis=1)[:, None]
        foot = np.column_stack([u[rows, best][:, 0], v[rows, best][:, 0]])
    return np.sqrt(gap2[rows, best][:, 0])


def test_sphere_grid_is_a_lower_bound_of_the_distance():
    """A dome (sphere cap) as a grid: never above the distance to the bilinear surface (found
    by brute force: the nearest of 0.1 m samples, then refined to 0.1 mm around it; the samples
    alone overstate it by up to 7 cm), and within the stated bound of the sphere's analytic
    distance."""
    grid = _dome_grid()
    field = TerrainField(grid=grid, frame=None, lower=(-20, -20, -25), upper=(20, 20, 0))
    su = np.linspace(-30, 30, 601)
    gu, gv = np.meshgrid(su, su)
    surface = np.column_stack([gu.ravel(), gv.ravel(), grid.at(gu, gv).ravel()])
    from scipy.spatial import cKDTree

    tree = cKDTree(surface)
    p = RNG.uniform((-15, -15, -19), (15, 15, 0), (3000, 3))
    p = p[field(p) > 0]
    sampled, nearest = tree.query(p)  # >= the true distance to the surface
    refined = _refined_distance(grid, p, surface[nearest, :2])
    assert np.all(refined <= sampled + 1e-12)
    assert np.max(sampled - refined) > 0.01  # the samples alone were not the oracle
    value = field(p)
    assert np.all(value <= refined + 1e-9)
    # and tight where the dome is flat: at the top the bound is the gap over sqrt(1 + L^2)
    top = np.array([[0.0, 0.0, -1.0]])
    assert field(top)[0] == pytest.approx((-1.0 - (15.0 - 20.0)) / math.sqrt(1 + field.slope**2))


@pytest.mark.parametrize("geographic", [False, True])
def test_terrain_lipschitz_constant_holds_by_sampling(geographic):
    n = 60
    if geographic:
        frame = LocalFrame(latitude=60.0, longitude=5.0)
        u = 5.0 + np.linspace(-0.004, 0.004, n)
        v = 60.0 + np.linspace(-0.002, 0.002, n)
    else:
        frame = None
        u = v = np.linspace(-120, 120, n)
    rough = RNG.normal(0.0, 3.0, (n, n)) - 30.0
    grid = TerrainGrid(u=u, v=v, elevation=rough, geographic=geographic)
    field = TerrainField(grid=grid, frame=frame, lower=(-80, -80, -40), upper=(80, 80, 0))
    assert field.guarantee.kind == "lower_bound"
    lipschitz = field.guarantee.lipschitz
    p = RNG.uniform((-80, -80, -40), (80, 80, 0), (20000, 3))
    q = p + RNG.normal(0.0, 0.5, p.shape)
    ratio = np.abs(field(p) - field(q)) / np.linalg.norm(p - q, axis=1)
    assert np.max(ratio) <= lipschitz * (1 + 1e-9)
    assert np.max(ratio) > 0.5  # the test can fail: the field does vary that fast
    assert np.max(np.abs(field(p) - field.signed_distance(p))) < 1e-9


# ------------------------------------------------------------------------------- meshes

def _sphere_mesh(trimesh, radius=1.0, subdivisions=3):
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return check_closed(Mesh(vertices=sphere.vertices, triangles=sphere.faces))


def test_sphere_mesh_distance_against_brute_force_and_the_sphere(trimesh):
    mesh = _sphere_mesh(trimesh)
    field = MeshField(mesh=mesh)
    p = RNG.uniform(-2.0, 2.0, (1500, 3))
    compiled = field(p)
    assert np.max(np.abs(compiled - brute_signed_distance(mesh, p))) < 1e-12
    # the mesh surface lies between the radius of its nearest face plane and 1: the distance
    # differs from the sphere's by at most that gap (the Hausdorff distance)
    corners = mesh.corners
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    inner = np.min(np.abs(np.einsum("ij,ij->i", corners[:, 0], normal))
                   / np.linalg.norm(normal, axis=1))
    sphere = np.linalg.norm(p, axis=1) - 1.0
    assert np.max(np.abs(compiled - sphere)) <= (1.0 - inner) + 1e-12
    assert field.guarantee.kind == "exact"


def test_plane_as_a_box_mesh_and_inside_test(trimesh):
    box = trimesh.creation.box(extents=(40.0, 40.0, 10.0))  # top face: the plane z = 5
    mesh = check_closed(Mesh(vertices=box.vertices, triangles=box.faces))
    field = MeshField(mesh=mesh)
    p = np.column_stack([RNG.uniform(-5, 5, 500), RNG.uniform(-5, 5, 500),
                         RNG.uniform(5.01, 9.0, 500)])
    assert np.allclose(field(p), p[:, 2] - 5.0, atol=1e-12)
    inside = np.column_stack([RNG.uniform(-19, 19, 500), RNG.uniform(-19, 19, 500),
                              RNG.uniform(-4.9, 4.9, 500)])
    expected = -np.min(np.column_stack([20 - np.abs(inside[:, 0]), 20 - np.abs(inside[:, 1]),
                                        5 - np.abs(inside[:, 2])]), axis=1)
    assert np.allclose(field(inside), expected, atol=1e-12)


def test_inside_test_agrees_with_winding_number_on_a_concave_mesh(trimesh):
    torus = trimesh.creation.torus(major_radius=2.0, minor_radius=0.6, major_sections=24,
                                   minor_sections=12)
    mesh = check_closed(Mesh(vertices=torus.vertices, triangles=torus.faces))
    p = RNG.uniform(-3, 3, (1500, 3))
    brute = brute_signed_distance(mesh, p)
    assert np.array_equal(MeshField(mesh=mesh)(p) < 0, brute < 0)
    assert np.any(brute < 0)


def test_transform_is_zyx():
    v = np.array([[1.0, 0.0, 0.0]])
    out = transform(v, translate=(1, 2, 3), rotate_deg=(0, 0, 90), scale=2.0)
    assert np.allclose(out, [[1.0, 4.0, 3.0]])  # yaw 90: x -> y
    out = transform(np.array([[0.0, 0.0, 1.0]]), rotate_deg=(0.0, 90.0, 0.0))
    assert np.allclose(out, [[1.0, 0.0, 0.0]])  # pitch 90: z -> x


def test_compiled_mark_matches_distance(trimesh):
    from uuvkit.scene.mesh.kernels import mesh_mark

    field = MeshField(mesh=_sphere_mesh(trimesh))
    c = field.compiled()
    p = RNG.uniform(-2, 2, (4000, 3))
    for clearance in (0.0, 0.3):
        hit = np.zeros(p.shape[0], dtype=bool)
        xyz = np.ascontiguousarray(p.T)
        mesh_mark(xyz[0], xyz[1], xyz[2], *c[:-1], clearance, hit)
        assert np.array_equal(hit, field(p) < clearance)


# ------------------------------------------------------------------------------- formats

def _grid_axes():
    x = np.arange(-20.0, 21.0, 2.0)
    y = np.arange(-16.0, 17.0, 2.0)
    gx, gy = np.meshgrid(x, y)
    return x, y, -10.0 + 0.1 * gx - 0.05 * gy


@pytest.mark.parametrize("kind", ["asc", "asc-center", "xyz", "nc", "tif"])
def test_every_terrain_format_round_trips(tmp_path, kind):
    from uuvkit.scene.terrain.reader import read_terrain

    x, y, z = _grid_axes()
    path = {"asc": lambda: write_asc(tmp_path / "g.asc", x, y, z),
            "asc-center": lambda: write_asc(tmp_path / "g.asc", x, y, z, center=True),
            "xyz": lambda: write_xyz(tmp_path / "g.xyz", x, y, z),
            "nc": lambda: write_netcdf(tmp_path / "g.nc", x, y, z, geographic=False),
            "tif": lambda: write_geotiff(tmp_path / "g.tif", x, y, z)}[kind]()
    grid = read_terrain(path)
    assert np.allclose(grid.u, x) and np.allclose(grid.v, y)
    assert np.allclose(grid.elevation, z)


def test_esri_corner_and_center_differ_by_half_a_cell(tmp_path):
    from uuvkit.scene.terrain.reader import read_terrain

    text = "ncols 2\nnrows 2\n{k}x 0.0\n{k}y 0.0\ncellsize 10.0\n1 2\n3 4\n"
    (tmp_path / "a.asc").write_text(text.format(k="xllcorner").replace("x 0.0\nxllcornery",
                                                                      "x 0.0\nyllcorner"))
    (tmp_path / "a.asc").write_text("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n"
                                    "1 2\n3 4\n")
    (tmp_path / "b.asc").write_text("ncols 2\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 10\n"
                                    "1 2\n3 4\n")
    a, b = read_terrain(tmp_path / "a.asc"), read_terrain(tmp_path / "b.asc")
    assert np.allclose(a.u, [5, 15]) and np.allclose(a.v, [5, 15])
    assert np.allclose(b.u, [0, 10]) and np.allclose(b.v, [0, 10])
    # the first data row is the northern edge
    assert np.allclose(a.elevation, [[3, 4], [1, 2]])


@pytest.mark.parametrize("suffix", ["stl", "obj", "ply"])
def test_mesh_formats_and_placement(tmp_path, suffix, trimesh):
    cube = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    cube.export(tmp_path / f"cube.{suffix}")
    extra = (f'[[obstacles]]\ntype = "mesh"\nfile = "cube.{suffix}"\n'
             'translate = [2.0, 0.0, -6.0]\nrotate_deg = [0.0, 0.0, 90.0]\nscale = 2.0\n')
    scene = load_scene(box_scene_toml(tmp_path, extra=extra))
    lo, hi = scene.meshes[0].data.bounding_box
    assert np.allclose(lo, [0.0, -1.0, -9.0]) and np.allclose(hi, [4.0, 1.0, -3.0])
    # inside the placed box: negative; the exact distance above its top face
    assert scene.field(bounds=False)(np.array([2.0, 0.0, -6.0])) < 0
    assert scene.field(bounds=False)(np.array([2.0, 0.0, -2.5])) == pytest.approx(0.5)


def test_latlon_netcdf_scene_and_round_trip(tmp_path):
    frame = LocalFrame(latitude=54.33, longitude=10.15)
    lat = 54.33 + np.linspace(-0.001, 0.001, 41)
    lon = 10.15 + np.linspace(-0.002, 0.002, 41)
    glon, glat = np.meshgrid(lon, lat)
    write_netcdf(tmp_path / "s.nc", lon, lat, -20.0 + 1000.0 * (glat - 54.33),
                 geographic=True)
    extra = ('[origin]\nlatitude = 54.33\nlongitude = 10.15\n'
             '[terrain]\nfile = "s.nc"\n')
    scene = load_scene(box_scene_toml(tmp_path, extra=extra,
                                      bounds=((-50, -50, -25), (50, 50, 0))))
    solid = scene.solids[0]
    x, y = RNG.uniform(-50, 50, (2, 100))
    lat_p, lon_p, _ = frame.to_geodetic_pyproj(x, y, 0.0)
    expected = -20.0 + 1000.0 * (lat_p - 54.33)  # bilinear of a function linear in lat
    assert np.allclose(solid.height(x, y), expected, atol=1e-6)
    from uuvkit.scene import save_scene

    copy = tmp_path / "sub"
    copy.mkdir()
    save_scene(scene, copy / "again.toml")
    assert load_scene(copy / "again.toml") == scene
    assert '"../s.nc"' in (copy / "again.toml").read_text()


# ------------------------------------------------------------------------------- bad input

def _flat(tmp_path, name="g.asc", z=-10.0, nodata_at=None):
    x = np.arange(-20.0, 21.0, 2.0)
    y = np.arange(-20.0, 21.0, 2.0)
    values = np.full((y.size, x.size), z)
    if nodata_at is not None:
        values[nodata_at] = -9999.0
    return write_asc(tmp_path / name, x, y, values, nodata=-9999.0)


def _error(tmp_path, extra, **kwargs) -> str:
    with pytest.raises(SceneError) as info:
        load_scene(box_scene_toml(tmp_path, extra=extra, **kwargs))
    message = str(info.value)
    assert "\n" not in message and "scene.toml" in message
    return message


def test_bad_inputs_give_one_line_errors(tmp_path, monkeypatch, trimesh):
    _flat(tmp_path)
    assert "cannot read" in _error(tmp_path, '[terrain]\nfile = "missing.asc"\n')
    assert "does not cover" in _error(tmp_path, '[terrain]\nfile = "g.asc"\n',
                                      bounds=((-30, -10, -12), (10, 10, 0)))
    _flat(tmp_path, "hole.asc", nodata_at=(10, 10))
    assert "nodata" in _error(tmp_path, '[terrain]\nfile = "hole.asc"\n')
    assert "inside the seabed" in _error(tmp_path, '[terrain]\nfile = "g.asc"\n',
                                         start=(-8.0, 0.0, -11.0))
    lat = 54.0 + np.linspace(-0.01, 0.01, 5)
    write_netcdf(tmp_path / "ll.nc", lat - 44.0, lat, np.full((5, 5), -30.0), geographic=True)
    assert "[origin]" in _error(tmp_path, '[terrain]\nfile = "ll.nc"\n')
    # an open mesh: a box without one face
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    trimesh.Trimesh(box.vertices, box.faces[:-1], process=False).export(tmp_path / "open.stl")
    message = _error(tmp_path, '[[obstacles]]\ntype = "mesh"\nfile = "open.stl"\n')
    assert "body 0 is not closed: 3 open edge(s)" in message and "obstacles[0]" in message
    # a degenerate triangle
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [2, 0, 0]], float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2], [0, 1, 4]])
    trimesh.Trimesh(vertices, faces, process=False).export(tmp_path / "flat.ply")
    assert "degenerate" in _error(tmp_path, '[[obstacles]]\ntype = "mesh"\nfile = "flat.ply"\n')
    trimesh.creation.box(extents=(2.0, 2.0, 2.0)).export(tmp_path / "cube.stl")
    assert "inside the mesh" in _error(
        tmp_path, '[[obstacles]]\ntype = "mesh"\nfile = "cube.stl"\ntranslate = [-8, 0, -3]\n')
    from uuvkit.scene import files

    monkeypatch.setattr(files, "MAX_FILE_BYTES", 100)
    assert "over the limit" in _error(tmp_path, '[terrain]\nfile = "g.asc"\n')


def test_closed_check_names_the_open_body(trimesh):
    a = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    b = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    b.apply_translation([5.0, 0.0, 0.0])
    vertices = np.vstack([a.vertices, b.vertices])
    faces = np.vstack([a.faces, b.faces[:-2] + len(a.vertices)])
    with pytest.raises(SceneError, match=r"body 1 is not closed: 4 open edge\(s\)"):
        check_closed(Mesh(vertices=vertices, triangles=faces, name="two.stl"))
