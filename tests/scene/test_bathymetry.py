"""The bathymetry people have (issue 23): BAG with uncertainty, projected rasters, depths
positive down, and units sanity. Every file is written here; GDAL (rasterio) reads the same
files as a second reader."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pyproj  # the seabed extra (in dev): never skipped
import pytest
import rasterio
from tests.scene.seabed_helpers import box_scene_toml, write_asc

from uuvkit.errors import SceneError
from uuvkit.scene import load_scene
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.terrain.bag import bag_bytes, read_bag
from uuvkit.scene.terrain.reader import read_terrain

FRAME = LocalFrame(latitude=54.33, longitude=10.15)
UTM = pyproj.CRS.from_epsg(32632)
ORIGIN = f"[origin]\nlatitude = {FRAME.latitude}\nlongitude = {FRAME.longitude}\n"
BOUNDS = ((-40.0, -40.0, -30.0), (40.0, 40.0, 0.0))


def _utm_nodes(half: float = 80.0, cell: float = 2.0):
    """UTM 32N node coordinates around the frame's origin and a sloping seabed (m) on them."""
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", UTM, always_xy=True)
    e0, n0 = to_utm.transform(FRAME.longitude, FRAME.latitude)
    x = round(e0) - half + cell * np.arange(int(2 * half / cell) + 1)
    y = round(n0) - half + cell * np.arange(int(2 * half / cell) + 1)
    gx, gy = np.meshgrid(x, y)
    return x, y, -20.0 + 0.05 * (gx - e0) + 0.02 * (gy - n0), (e0, n0)


def _seabed_at(local_xy, centre):
    """The sloping seabed's elevation (m) at local points, through pyproj (independently)."""
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", UTM, always_xy=True)
    lat, lon, _ = FRAME.to_geodetic(local_xy[:, 0], local_xy[:, 1], 0.0)
    e, n = to_utm.transform(lon, lat)
    return -20.0 + 0.05 * (np.asarray(e) - centre[0]) + 0.02 * (np.asarray(n) - centre[1])


def _plans_certified(path):
    from uuvkit.planning.robust import plan_robust

    scene = load_scene(path)
    result = plan_robust(scene, seed=0)
    assert result.collision_free
    return scene, result


def _write_bag(path, x, y, z, uncertainty):
    path.write_bytes(bag_bytes(x, y, z, uncertainty, UTM.to_wkt()))
    return path


# ------------------------------------------------------------------------------------ BAG

def test_bag_round_trip_and_gdal_reads_it_the_same(tmp_path):
    x, y, z, _ = _utm_nodes(half=10.0)
    spread = 0.1 + 0.01 * np.arange(z.size).reshape(z.shape) / z.size
    path = _write_bag(tmp_path / "s.bag", x, y, z, spread)
    bag = read_bag(path)
    assert np.array_equal(bag.x, x) and np.array_equal(bag.y, y)
    assert np.allclose(bag.elevation, z.astype(np.float32), atol=0)
    assert np.allclose(bag.uncertainty, spread.astype(np.float32), atol=0)
    assert pyproj.CRS.from_user_input(bag.crs).to_epsg() == 32632
    with rasterio.open(path) as src:  # GDAL's BAG driver: north row first, cell corners
        assert src.crs.to_epsg() == 32632
        assert src.transform.c == pytest.approx(x[0] - 1.0) and src.transform.a == 2.0
        assert src.transform.f == pytest.approx(y[-1] + 1.0) and src.transform.e == -2.0
        assert np.array_equal(src.read(1)[::-1], bag.elevation.astype(np.float32))
        assert np.array_equal(src.read(2)[::-1], bag.uncertainty.astype(np.float32))


def test_reads_a_bag_that_gdal_wrote(tmp_path):
    from rasterio.transform import from_origin

    values = (np.arange(12, dtype=np.float32).reshape(3, 4) - 20.0)
    path = tmp_path / "gdal.bag"
    with rasterio.open(path, "w", driver="BAG", height=3, width=4, count=2, dtype="float32",
                       transform=from_origin(500000.0, 6000030.0, 10.0, 10.0), crs=UTM) as dst:
        dst.write(values, 1)
        dst.write(np.full((3, 4), 0.5, np.float32), 2)
    bag = read_bag(path)
    assert np.array_equal(bag.x, 500005.0 + 10.0 * np.arange(4))
    assert np.array_equal(bag.y, 6000005.0 + 10.0 * np.arange(3))
    assert np.array_equal(bag.elevation, values[::-1])  # row 0 is the south
    assert np.all(bag.uncertainty == 0.5)


def test_bag_with_uncertainty_plans_certified_against_the_raised_seabed(tmp_path):
    x, y, z, centre = _utm_nodes()
    spread = np.full(z.shape, 0.4)
    _write_bag(tmp_path / "survey.bag", x, y, z, spread)
    extra = ORIGIN + '[terrain]\nfile = "survey.bag"\nuncertainty = 2.5\n'
    path = box_scene_toml(tmp_path, extra=extra, start=(-30.0, 0.0, -10.0),
                          goal=(30.0, 5.0, -10.0), bounds=BOUNDS, clearance=0.5)
    scene, _ = _plans_certified(path)
    from uuvkit.scene.terrain.field import TerrainField

    seabed = TerrainField(grid=scene.terrain.data, frame=FRAME, lower=BOUNDS[0],
                          upper=BOUNDS[1])
    local = np.array([[3.0, -7.0], [-20.0, 15.0]])
    raised = _seabed_at(local, centre) + 2.5 * 0.4
    assert np.allclose(seabed.height(local[:, 0], local[:, 1]), raised, atol=2e-3)
    # 1.5 m above the surveyed seabed is only 0.5 m above the raised one: inside the clearance
    point = np.column_stack([local, _seabed_at(local, centre) + 1.5])
    expected = 0.5 / math.sqrt(1 + 0.05**2 + 0.02**2) - 0.5
    assert np.allclose(scene.field(bounds=False)(point), expected, atol=5e-3)


def test_nan_uncertainty_inside_the_bounds_is_refused(tmp_path):
    x, y, z, _ = _utm_nodes()
    spread = np.full(z.shape, 0.4)
    spread[z.shape[0] // 2, z.shape[1] // 2] = np.nan  # at the origin: inside the bounds
    _write_bag(tmp_path / "survey.bag", x, y, z, spread)
    with_k = ORIGIN + '[terrain]\nfile = "survey.bag"\nuncertainty = 1.0\n'
    with pytest.raises(SceneError, match=r"terrain\.uncertainty: .*no uncertainty \(NaN\)"):
        load_scene(box_scene_toml(tmp_path, extra=with_k, bounds=BOUNDS))
    without = ORIGIN + '[terrain]\nfile = "survey.bag"\n'
    load_scene(box_scene_toml(tmp_path, extra=without, bounds=BOUNDS, name="plain.toml"))


def test_uncertainty_needs_a_layer_and_a_non_negative_factor(tmp_path):
    xs = np.arange(-20.0, 21.0, 2.0)
    write_asc(tmp_path / "g.asc", xs, xs, np.full((xs.size, xs.size), -12.0))
    extra = '[terrain]\nfile = "g.asc"\nuncertainty = 1.0\n'
    with pytest.raises(SceneError, match=r"terrain\.uncertainty: g\.asc has no uncertainty"):
        load_scene(box_scene_toml(tmp_path, extra=extra))
    extra = '[terrain]\nfile = "g.asc"\nuncertainty = -1.0\n'
    with pytest.raises(SceneError, match=r"terrain\.uncertainty"):
        load_scene(box_scene_toml(tmp_path, extra=extra))


# ------------------------------------------------------------------------ projected rasters

def _write_utm_geotiff(path, x, y, z):
    from rasterio.transform import from_origin

    with rasterio.open(path, "w", driver="GTiff", height=y.size, width=x.size, count=1,
                       dtype="float64", crs=UTM,
                       transform=from_origin(x[0] - 1.0, y[-1] + 1.0, 2.0, 2.0)) as dst:
        dst.write(z[::-1], 1)
    return path


def test_utm_geotiff_is_resampled_onto_the_local_frame(tmp_path):
    x, y, z, centre = _utm_nodes()
    path = _write_utm_geotiff(tmp_path / "utm.tif", x, y, z)
    grid = read_terrain(path, frame=FRAME)
    assert not grid.geographic and grid.du == pytest.approx(2.0)
    local = np.random.default_rng(3).uniform(-40, 40, (50, 2))
    assert np.allclose(grid.at(local[:, 0], local[:, 1]), _seabed_at(local, centre), atol=1e-6)
    # GDAL samples the same file at the same places (nearest node: within a cell's slope)
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", UTM, always_xy=True)
    lat, lon, _ = FRAME.to_geodetic(local[:, 0], local[:, 1], 0.0)
    e, n = to_utm.transform(lon, lat)
    with rasterio.open(path) as src:
        gdal = np.array([v[0] for v in src.sample(zip(e, n, strict=True))])
    # GDAL's value is the node of the pixel holding the point: at most a half cell (1 m) away
    # along each axis, on slopes 0.05 and 0.02
    assert np.allclose(grid.at(local[:, 0], local[:, 1]), gdal, atol=0.05 + 0.02 + 1e-6)


def test_utm_geotiff_plans_certified(tmp_path):
    x, y, z, _ = _utm_nodes()
    _write_utm_geotiff(tmp_path / "utm.tif", x, y, z)
    extra = ORIGIN + '[terrain]\nfile = "utm.tif"\n'
    _plans_certified(box_scene_toml(tmp_path, extra=extra, start=(-30.0, 0.0, -10.0),
                                    goal=(30.0, 5.0, -10.0), bounds=BOUNDS, clearance=0.5))


def test_projected_grid_needs_an_origin(tmp_path):
    x, y, z, _ = _utm_nodes()
    _write_utm_geotiff(tmp_path / "utm.tif", x, y, z)
    with pytest.raises(SceneError, match=r"projected CRS .*needs an \[origin\]"):
        load_scene(box_scene_toml(tmp_path, extra='[terrain]\nfile = "utm.tif"\n'))


def test_netcdf_with_a_crs_grid_mapping_reads_like_the_geotiff(tmp_path):
    import xarray as xr

    x, y, z, _ = _utm_nodes()
    tif = read_terrain(_write_utm_geotiff(tmp_path / "utm.tif", x, y, z), frame=FRAME)
    data = xr.Dataset({"elevation": (("y", "x"), z, {"grid_mapping": "crs", "units": "m"}),
                       "crs": ((), 0, {"crs_wkt": UTM.to_wkt()})},
                      coords={"x": x, "y": y})
    data.to_netcdf(tmp_path / "utm.nc", engine="netcdf4")
    nc = read_terrain(tmp_path / "utm.nc", frame=FRAME)
    assert np.array_equal(nc.u, tif.u) and np.array_equal(nc.v, tif.v)
    assert np.allclose(nc.elevation, tif.elevation, equal_nan=True, atol=1e-9)
    cf = xr.Dataset({"elevation": (("y", "x"), z, {"grid_mapping": "utm"}),
                     "utm": ((), 0, {k: v for k, v in UTM.to_cf().items() if k != "crs_wkt"})},
                    coords={"x": x, "y": y})
    cf.to_netcdf(tmp_path / "cf.nc", engine="netcdf4")  # CF attributes, no WKT
    assert np.allclose(read_terrain(tmp_path / "cf.nc", frame=FRAME).elevation, tif.elevation,
                       equal_nan=True, atol=1e-6)


# -------------------------------------------------------------------------- positive down

def _depth_netcdf(path, positive="down"):
    import xarray as xr

    xs = np.arange(-40.0, 41.0, 2.0)
    gx, gy = np.meshgrid(xs, xs)
    depth = 18.0 + 0.1 * gx
    attrs = {"units": "m", "positive": positive} if positive else {"units": "m"}
    xr.Dataset({"depth": (("y", "x"), depth, attrs)}, coords={"x": xs, "y": xs}).to_netcdf(
        path, engine="netcdf4")
    return xs, depth


def test_positive_down_netcdf_plans_certified(tmp_path):
    xs, depth = _depth_netcdf(tmp_path / "depth.nc")
    grid = read_terrain(tmp_path / "depth.nc")
    assert np.array_equal(grid.elevation, -depth)
    extra = '[terrain]\nfile = "depth.nc"\n'
    scene, _ = _plans_certified(box_scene_toml(
        tmp_path, extra=extra, start=(-30.0, 0.0, -10.0), goal=(30.0, 0.0, -10.0),
        bounds=((-35, -35, -25), (35, 35, 0)), clearance=0.5))
    point = np.array([[0.0, 0.0, -10.0]])
    assert scene.field(bounds=False)(point)[0] == pytest.approx(8.0 / math.sqrt(1.01) - 0.5,
                                                                rel=1e-6)


def test_positive_key_and_conflicts(tmp_path):
    xs, depth = _depth_netcdf(tmp_path / "plain.nc", positive=None)
    assert np.array_equal(read_terrain(tmp_path / "plain.nc", positive="down").elevation, -depth)
    write_asc(tmp_path / "d.asc", xs, xs, depth)
    assert np.array_equal(read_terrain(tmp_path / "d.asc", positive="down").elevation, -depth)
    _depth_netcdf(tmp_path / "down.nc")
    with pytest.raises(SceneError, match=r"terrain\.positive: down\.nc says positive = 'down'"):
        read_terrain(tmp_path / "down.nc", positive="up")
    with pytest.raises(SceneError, match=r"terrain\.positive: must be 'up' or 'down'"):
        read_terrain(tmp_path / "d.asc", positive="depth")


# ---------------------------------------------------------------------------- units sanity

def test_grid_in_degrees_read_as_metres_names_the_cause_and_the_key(tmp_path):
    import xarray as xr

    lon = 10.15 + 1e-5 * np.arange(-50, 51)
    lat = 54.33 + 1e-5 * np.arange(-50, 51)
    xr.Dataset({"elevation": (("y", "x"), np.full((101, 101), -15.0))},
               coords={"x": lon, "y": lat}).to_netcdf(tmp_path / "deg.nc", engine="netcdf4")
    with pytest.raises(SceneError, match=r'degrees read as metres.*crs = "EPSG:4326"'):
        load_scene(box_scene_toml(tmp_path, extra='[terrain]\nfile = "deg.nc"\n'))
    extra = ORIGIN + '[terrain]\nfile = "deg.nc"\ncrs = "EPSG:4326"\n'
    scene = load_scene(box_scene_toml(tmp_path, extra=extra, bounds=((-30, -30, -20),
                                                                      (30, 30, 0))))
    assert scene.terrain.data.geographic


def _pier(tmp_path, scale_to_mm: bool):
    trimesh = pytest.importorskip("trimesh")
    piling = trimesh.creation.cylinder(radius=0.3, height=12.0, sections=16)
    if scale_to_mm:
        piling.apply_scale(1000.0)
    piling.export(tmp_path / "pier.stl")


def test_mesh_in_millimetres_is_refused_with_the_scale_key(tmp_path):
    _pier(tmp_path, scale_to_mm=True)
    extra = '[[obstacles]]\ntype = "mesh"\nfile = "pier.stl"\n'
    with pytest.raises(SceneError, match=r"obstacles\[0\]\.scale: pier\.stl spans .*"
                                         r"millimetres.*set scale = 0\.001"):
        load_scene(box_scene_toml(tmp_path, extra=extra))
    fixed = extra + "scale = 0.001\n"
    load_scene(box_scene_toml(tmp_path, extra=fixed, name="fixed.toml"))


def test_mesh_wholly_outside_the_bounds_warns(tmp_path):
    _pier(tmp_path, scale_to_mm=False)
    extra = '[[obstacles]]\ntype = "mesh"\nfile = "pier.stl"\ntranslate = [500.0, 0.0, -6.0]\n'
    with pytest.warns(UserWarning, match=r"obstacles\[0\]: pier\.stl lies wholly outside"):
        load_scene(box_scene_toml(tmp_path, extra=extra))
    inside = '[[obstacles]]\ntype = "mesh"\nfile = "pier.stl"\ntranslate = [0.0, 5.0, -6.0]\n'
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_scene(box_scene_toml(tmp_path, extra=inside, name="in.toml"))


def test_terrain_keys_round_trip_through_save(tmp_path):
    from uuvkit.scene import resolve_scene
    from uuvkit.scene.serialize import save_scene

    scene = resolve_scene("bag-survey")
    assert scene.terrain.uncertainty == 2.0
    path = save_scene(scene, tmp_path / "copy.toml")
    assert 'uncertainty = 2.0' in path.read_text()
    again = load_scene(path)
    assert again.terrain == scene.terrain
    assert np.array_equal(again.terrain.data.elevation, scene.terrain.data.elevation,
                          equal_nan=True)


def test_bag_declaring_a_huge_grid_is_refused_before_its_values_are_read(tmp_path):
    """Issue 27: an HDF5 shape is metadata; a 100000 x 100000 layer that holds no chunks is a
    few KB on disk and must be refused from its shape, not after a 75 GB read."""
    import resource

    import h5py

    path = tmp_path / "huge.bag"
    with h5py.File(path, "w") as handle:
        root = handle.create_group("BAG_root")
        root.create_dataset("elevation", shape=(100_000, 100_000), dtype="f4",
                            chunks=(100, 100), fillvalue=0.0)
    assert path.stat().st_size < 1_000_000
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(SceneError, match="100000 x 100000 = 10000000000 grid nodes"):
        read_bag(path)
    grown_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert grown_kib < 200_000
