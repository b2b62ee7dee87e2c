"""Current fields: constant and gridded, numpy vs compiled vs scipy, files in both layouts."""

from __future__ import annotations

import numpy as np
import pytest
from tests.scene.current_helpers import write_current_netcdf
from tests.scene.seabed_helpers import box_scene_toml

from uuvkit.errors import SceneError
from uuvkit.scene import load_scene, save_scene
from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.current.reader import read_current
from uuvkit.scene.geodesy.frame import LocalFrame


def _random_grid(rng: np.random.Generator, shape=(3, 4, 5, 6)) -> CurrentField:
    return CurrentField.from_grid(
        east=rng.normal(size=shape), north=rng.normal(size=shape),
        up=0.1 * rng.normal(size=shape), time=[0.0, 10.0, 30.0][:shape[0]],
        depth=[0.5, 1.5, 3.0, 7.0][:shape[1]], v=np.arange(shape[2]) * 10.0 - 20.0,
        u=np.arange(shape[3]) * 20.0 - 50.0)


def _reference(field: CurrentField, points: np.ndarray, t: np.ndarray) -> np.ndarray:
    """scipy's RegularGridInterpolator on the clamped grid coordinates (independent code)."""
    from scipy.interpolate import RegularGridInterpolator

    depth, v, u = field.grid_coordinates(points)
    axes = (field.time, field.depth, field.v, field.u)
    columns = [np.clip(c, a[0], a[-1]) for c, a in zip((t, depth, v, u), axes, strict=True)]
    return RegularGridInterpolator(axes, field.values)(np.stack(columns, axis=-1))


def test_constant_field_is_uniform_and_packs_one_node():
    field = CurrentField.constant([0.3, -0.1, 0.02])
    points = np.random.default_rng(0).uniform(-1e3, 1e3, size=(50, 3))
    expected = np.tile([0.3, -0.1, 0.02], (50, 1))
    assert np.array_equal(field.velocity(points, 123.0), expected)
    assert np.array_equal(field.compiled_velocity(points, 123.0), expected)
    pack = field.packed()
    assert pack.values.shape == (1, 1, 1, 1, 3) and field.steady
    assert field.max_speed == pytest.approx(np.linalg.norm([0.3, -0.1, 0.02]))


def test_grid_interpolation_matches_scipy_and_the_kernel():
    rng = np.random.default_rng(1)
    field = _random_grid(rng)
    # inside the grid and beyond every edge (clamped)
    points = rng.uniform([-70.0, -30.0, -9.0], [70.0, 40.0, 1.0], size=(2000, 3))
    t = rng.uniform(-5.0, 40.0, size=2000)
    numpy_value = field.velocity(points, t)
    np.testing.assert_allclose(numpy_value, _reference(field, points, t), atol=1e-12)
    np.testing.assert_allclose(field.compiled_velocity(points, t), numpy_value, atol=1e-12)
    assert field.max_speed == pytest.approx(np.max(np.linalg.norm(field.values, axis=-1)))


def test_trilinear_reproduces_a_linear_field_and_linear_time():
    # c = (a . (x, y, depth) + b t) is reproduced exactly by (quadri)linear interpolation
    x = np.array([0.0, 30.0, 100.0])
    y = np.array([-50.0, 0.0, 50.0, 80.0])
    depth = np.array([0.0, 2.0, 10.0, 25.0])  # uneven levels
    times = np.array([0.0, 600.0, 3600.0])
    T, D, Y, X = np.meshgrid(times, depth, y, x, indexing="ij")
    east = 0.001 * X - 0.002 * Y + 0.01 * D + 1e-4 * T
    north = 0.05 + 0.0 * X
    field = CurrentField.from_grid(east=east, north=north, time=times, depth=depth, v=y, u=x)
    rng = np.random.default_rng(2)
    p = rng.uniform([0, -50, -25], [100, 80, 0], size=(500, 3))
    t = rng.uniform(0, 3600, size=500)
    expected = 0.001 * p[:, 0] - 0.002 * p[:, 1] + 0.01 * (-p[:, 2]) + 1e-4 * t
    np.testing.assert_allclose(field.compiled_velocity(p, t)[:, 0], expected, atol=1e-12)
    np.testing.assert_allclose(field.velocity(p, t)[:, 1], 0.05, atol=1e-15)
    assert not field.steady and field.duration == 3600.0


def test_scene_with_a_constant_current_round_trips(tmp_path):
    path = box_scene_toml(tmp_path, extra="[current]\nvelocity = [0.2, -0.1, 0.0]\n")
    scene = load_scene(path)
    assert scene.current == CurrentField.constant([0.2, -0.1, 0.0])
    again = load_scene(save_scene(scene, tmp_path / "again.toml"))
    assert again == scene and again.current is not None
    assert np.array_equal(again.current.values, scene.current.values)
    assert load_scene(box_scene_toml(tmp_path, name="still.toml")).current is None


def _layout_fields(tmp_path, geographic: bool):
    """A field c = linear in (east m, north m, depth, t) written in one layout."""
    frame = LocalFrame(latitude=45.0, longitude=-3.0) if geographic else None
    depth = np.array([0.5, 3.0, 10.0, 30.0])
    times = np.array(["2026-03-01T00:00", "2026-03-01T01:00", "2026-03-01T03:00"],
                     dtype="datetime64[ns]")
    if geographic:
        u = np.linspace(-3.003, -2.997, 7)
        v = np.linspace(44.997, 45.003, 6)
    else:
        u = np.linspace(-300.0, 300.0, 7)
        v = np.linspace(-250.0, 250.0, 6)
    T, D, V, U = np.meshgrid((times - times[0]) / np.timedelta64(1, "s"), depth, v, u,
                             indexing="ij")
    east = 0.1 + 0.02 * (D / 30.0) + 0.05 * T / 10800.0
    north = 0.3 * (U - u[0]) / (u[-1] - u[0])
    up = np.full(east.shape, 0.001)
    path = write_current_netcdf(tmp_path / f"c{int(geographic)}.nc", u=u, v=v, depth=depth,
                                uo=east, vo=north, wo=up, times=times, geographic=geographic)
    return read_current(path, frame=frame), (u, v, depth, T, east, north)


@pytest.mark.parametrize("geographic", [False, True])
def test_reading_both_layouts(tmp_path, geographic):
    field, (u, v, depth, T, east, north) = _layout_fields(tmp_path, geographic)
    assert field.geographic == geographic and field.time.tolist() == [0.0, 3600.0, 10800.0]
    assert field.time_origin == np.datetime64("2026-03-01T00:00:00")
    # depth-and-time part of the east component, independently of the horizontal mapping
    p = np.array([[0.0, 0.0, -6.5], [0.0, 0.0, -20.0]])
    t = np.array([1800.0, 7200.0])
    expected = 0.1 + 0.02 * (-p[:, 2] / 30.0) + 0.05 * t / 10800.0
    value = field.compiled_velocity(p, t)
    np.testing.assert_allclose(value[:, 0], expected, rtol=2e-3)
    np.testing.assert_allclose(value[:, 2], 0.001, rtol=2e-3)
    np.testing.assert_allclose(field.velocity(p, t), value, atol=1e-12)
    rng = np.random.default_rng(3)
    points = rng.uniform([-200, -200, -40], [200, 200, 0], size=(300, 3))
    times = rng.uniform(0, 10800, size=300)
    np.testing.assert_allclose(field.velocity(points, times), _reference(field, points, times),
                               atol=1e-12)
    if geographic:  # north grows linearly with longitude: with the frame's x, to 1e-3
        x_east = field.frame.from_geodetic(45.0, u, 0.0)[0]
        probe = np.array([[x_east[2], 0.0, -1.0]])
        assert field.velocity(probe)[0, 1] == pytest.approx(north[0, 0, 0, 2], rel=1e-3)


def test_scene_reads_the_file_relative_to_itself_and_round_trips(tmp_path):
    _layout_fields(tmp_path, False)
    path = box_scene_toml(tmp_path, extra='[current]\nfile = "c0.nc"\n',
                          bounds=((-200.0, -200.0, -30.0), (200.0, 200.0, 0.0)))
    scene = load_scene(path)
    assert scene.current is not None and scene.current.depth.size == 4
    (tmp_path / "sub").mkdir()
    again = load_scene(save_scene(scene, tmp_path / "sub" / "again.toml"))
    assert again == scene
    assert 'file = "../c0.nc"' in (tmp_path / "sub" / "again.toml").read_text()


def test_hycom_variants_read_the_same_field(tmp_path):
    # 0..360 longitudes, latitude stored north to south, depth as negative heights
    # (positive = "up"), cm/s, HYCOM's names: the same numbers as the plain CMEMS layout
    frame = LocalFrame(latitude=-33.0, longitude=-70.0)  # -70 E = 290 E
    lon = np.linspace(289.99, 290.01, 5)
    lat = np.linspace(-33.01, -32.99, 4)
    depth = np.array([0.0, 10.0, 40.0])
    rng = np.random.default_rng(7)
    east, north = rng.normal(size=(2, 3, 4, 5)) * 0.3
    plain = read_current(write_current_netcdf(
        tmp_path / "plain.nc", u=lon - 360.0, v=lat, depth=depth, uo=east, vo=north,
        geographic=True), frame=frame)
    hycom = read_current(write_current_netcdf(
        tmp_path / "hycom.nc", u=lon, v=lat, depth=-depth, uo=100 * east, vo=100 * north,
        geographic=True, units="cm/s", names=("water_u", "water_v", "water_w"),
        depth_attrs={"units": "m", "positive": "up"}, descending_v=True), frame=frame)
    points = rng.uniform([-800, -800, -40], [800, 800, 0], size=(200, 3))
    np.testing.assert_allclose(hycom.compiled_velocity(points), plain.velocity(points),
                               atol=1e-12)
    assert hycom.steady and hycom.time_origin is None


def test_surface_only_file_and_field_time(tmp_path):
    times = np.array(["2026-03-01T00:00", "2026-03-02T00:00"], dtype="datetime64[ns]")
    path = write_current_netcdf(tmp_path / "s.nc", u=np.array([-10.0, 10.0]),
                                v=np.array([-10.0, 10.0]), depth=None,
                                uo=np.array([0.1, 0.3])[:, None, None] * np.ones((2, 2, 2)),
                                vo=np.zeros((2, 2, 2)), times=times, geographic=False)
    field = read_current(path)
    assert field.depth.size == 1  # uniform in depth
    start = field.field_time("2026-03-01T12:00")
    assert start == 43200.0
    assert field.velocity(np.array([[0.0, 0.0, -50.0]]), start)[0, 0] == pytest.approx(0.2)
    with pytest.raises(SceneError, match="start_time: must be an ISO 8601 date"):
        field.field_time("noon")
    with pytest.raises(SceneError, match="has no dates"):
        CurrentField.constant([0, 0, 0]).field_time("2026-03-01")


@pytest.mark.parametrize("geographic", [False, True])
def test_written_fields_read_back_equal(tmp_path, geographic):
    from uuvkit.scene.current.reader import write_current

    rng = np.random.default_rng(8)
    shape = (2, 3, 4, 5)
    east = rng.normal(size=shape) * 0.2
    east[:, 1:, 0, 0] = np.nan
    frame = LocalFrame(latitude=60.0, longitude=5.0) if geographic else None
    v = np.linspace(59.99, 60.01, 4) if geographic else np.linspace(-30, 30, 4)
    u = np.linspace(4.98, 5.02, 5) if geographic else np.linspace(-40, 40, 5)
    field = CurrentField.from_grid(
        east=east, north=np.where(np.isnan(east), np.nan, 0.1), up=np.where(
            np.isnan(east), np.nan, 0.01), time=[0.0, 1800.0], depth=[0.5, 4.0, 9.0], v=v, u=u,
        geographic=geographic, frame=frame, time_origin=np.datetime64("2026-05-01T00:00"))
    back = write_current(field, tmp_path / "w.nc")
    np.testing.assert_allclose(back.values, field.values, atol=1e-15)
    assert np.array_equal(back.land, field.land) and back.time_origin == field.time_origin
    with pytest.raises(SceneError, match="has no file to name: write it"):
        from uuvkit.scene import scene_to_mapping
        from uuvkit.scene.scene import Scene

        scene_to_mapping(Scene(name="s", start=(0, 0, -1), goal=(1, 0, -1), current=field,
                               bounds_min=(-1, -1, -5), bounds_max=(2, 1, 0), origin=frame))


def test_latlon_components_follow_each_nodes_east_and_north():
    # a due-east current, 10 km east of an origin at 60 N, points along the local image of
    # the parallel there (pyproj finite differences): 0.16 degrees off the x axis
    frame = LocalFrame(latitude=60.0, longitude=5.0)
    lon = np.linspace(5.0, 5.4, 41)
    lat = np.linspace(59.9, 60.1, 21)
    ones = np.ones((1, 1, lat.size, lon.size))
    field = CurrentField.from_grid(east=ones, north=0 * ones, time=[0.0], depth=[0.0], v=lat,
                                   u=lon, geographic=True, frame=frame)
    node_lat, node_lon = lat[10], lon[18]  # a node ~10 km east
    x0, y0, _ = frame.from_geodetic_pyproj(node_lat, node_lon)
    x1, y1, _ = frame.from_geodetic_pyproj(node_lat, node_lon + 1e-6)
    direction = np.array([x1 - x0, y1 - y0]) / np.hypot(x1 - x0, y1 - y0)
    value = field.velocity(np.array([[float(x0), float(y0), 0.0]]))[0]
    np.testing.assert_allclose(value, [*direction, 0.0], atol=1e-7)  # horizontal, 1 m/s
    assert np.degrees(np.arctan2(value[1], value[0])) == pytest.approx(0.155, abs=0.002)
