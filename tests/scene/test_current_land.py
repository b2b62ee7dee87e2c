"""Land cells of a current grid as a solid: exact boxes, lower bound on lat/lon, the scene."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.scene.current_helpers import write_current_netcdf
from tests.scene.seabed_helpers import box_scene_toml

from uuvkit.errors import SceneError
from uuvkit.scene import load_scene
from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.current.reader import read_current
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.land.field import LandField

X = np.array([-40.0, -20.0, 0.0, 20.0, 40.0])
Y = np.array([-30.0, -10.0, 10.0, 30.0])
DEPTH = np.array([1.0, 3.0, 7.0, 15.0])


def _field_with_island(geographic: bool = False) -> CurrentField:
    """Still water but a dry column at (x, y) = (20, 10) and seabed below 7 m at x = -40."""
    shape = (1, DEPTH.size, Y.size, X.size)
    east = np.full(shape, 0.2)
    east[:, :, 2, 3] = np.nan  # dry column: all levels
    east[:, 2:, :, 0] = np.nan  # the western column: land from the 7 m level down
    return CurrentField.from_grid(east=east, north=np.where(np.isnan(east), np.nan, 0.0),
                                  time=[0.0], depth=DEPTH, v=Y, u=X)


def test_island_distance_is_the_exact_box_distance():
    land = LandField(current=_field_with_island(), lower=(-40, -30, -20), upper=(40, 30, 0),
                     reach=1e3)
    # the dry column's cell is x in [10, 30], y in [0, 20], every z
    p = np.array([[5.0, 25.0, -2.0], [20.0, 10.0, -5.0], [33.0, 10.0, -1.0]])
    expected = [math.hypot(5.0, 5.0), -10.0, 3.0]
    np.testing.assert_allclose(land.signed_distance(p), expected, atol=1e-12)
    np.testing.assert_allclose(land(p), expected, atol=1e-12)
    # the western seabed: levels 7 and 15 m, whose cells start at 5 m deep (midpoint of 3, 7)
    q = np.array([[-45.0, 0.0, -1.0], [-20.0, -25.0, -4.0]])
    np.testing.assert_allclose(land(q), [4.0, math.hypot(10.0, 1.0)], atol=1e-12)
    assert land.boxes == 1 + Y.size


def test_compiled_land_matches_the_definition_and_is_1_lipschitz():
    land = LandField(current=_field_with_island(), lower=(-40, -30, -20), upper=(40, 30, 0))
    rng = np.random.default_rng(4)
    p = rng.uniform([-60, -50, -25], [60, 50, 2], size=(3000, 3))
    np.testing.assert_allclose(land(p), land.signed_distance(p), atol=1e-12)
    q = p + rng.normal(scale=3.0, size=p.shape)
    assert np.all(np.abs(land(p) - land(q)) <= np.linalg.norm(p - q, axis=1) + 1e-12)
    assert land.guarantee.certifiable and land.guarantee.lipschitz == 1.0


def test_latlon_land_is_a_lower_bound_of_the_local_distance():
    frame = LocalFrame(latitude=60.0, longitude=5.0)
    lon = np.linspace(4.99, 5.01, 9)  # ~140 m cells
    lat = np.linspace(59.995, 60.005, 8)
    shape = (1, 1, lat.size, lon.size)
    east = np.full(shape, 0.1)
    east[..., 3:5, 5:7] = np.nan  # an island
    current = CurrentField.from_grid(east=east, north=np.where(np.isnan(east), np.nan, 0.0),
                                     time=[0.0], depth=[0.0], v=lat, u=lon, geographic=True,
                                     frame=frame)
    land = LandField(current=current, lower=(-500, -500, -20), upper=(500, 500, 0), reach=400)
    # the island's outline (cell edges in lat/lon) densely sampled, in local metres
    lo_edges = 0.5 * (lon[4] + lon[5]), 0.5 * (lon[6] + lon[7])
    la_edges = 0.5 * (lat[2] + lat[3]), 0.5 * (lat[4] + lat[5])
    s = np.linspace(0, 1, 400)
    outline_lon = np.concatenate([lo_edges[0] + s * (lo_edges[1] - lo_edges[0]),
                                  np.full(400, lo_edges[1]),
                                  lo_edges[0] + s * (lo_edges[1] - lo_edges[0]),
                                  np.full(400, lo_edges[0])])
    outline_lat = np.concatenate([np.full(400, la_edges[0]),
                                  la_edges[0] + s * (la_edges[1] - la_edges[0]),
                                  np.full(400, la_edges[1]),
                                  la_edges[0] + s * (la_edges[1] - la_edges[0])])
    ox, oy, _ = frame.from_geodetic(outline_lat, outline_lon, 0.0)
    rng = np.random.default_rng(5)
    p = rng.uniform([-480, -480, -10], [480, 480, 0], size=(400, 3))
    f = land(p)
    sampled = np.min(np.hypot(p[:, :1] - ox[None], p[:, 1:2] - oy[None]), axis=1)
    free = f > 0
    assert np.count_nonzero(free) > 200
    # the sampled outline is at most ~0.3 m beyond the true nearest point (0.6 m spacing)
    assert np.all(f[free] <= sampled[free] + 1e-9)
    assert np.all(f[free] >= np.minimum(sampled[free], 400.0) / 1.003 - 0.5)
    np.testing.assert_allclose(f, land.signed_distance(p), atol=1e-9)
    boxes = land.boxes_within((-500, -500, -20), (500, 500, 0))  # drawn: 4 cells' extent
    assert boxes.shape == (4, 2, 3)
    extent = [boxes[:, 0, :2].min(axis=0), boxes[:, 1, :2].max(axis=0)]
    np.testing.assert_allclose(extent, [[ox.min(), oy.min()], [ox.max(), oy.max()]], atol=0.5)


def test_scene_makes_land_solid_and_refuses_a_start_on_land(tmp_path):
    shape = (DEPTH.size, Y.size, X.size)
    east = np.full(shape, 0.2)
    east[:, 2, 3] = np.nan
    write_current_netcdf(tmp_path / "c.nc", u=X, v=Y, depth=DEPTH, uo=east,
                         vo=np.where(np.isnan(east), np.nan, 0.0), geographic=False,
                         fill=-32767.0)
    bounds = ((-40.0, -30.0, -15.0), (40.0, 30.0, 0.0))
    scene = load_scene(box_scene_toml(tmp_path, extra='[current]\nfile = "c.nc"\n',
                                      start=(-30.0, 0.0, -3.0), goal=(35.0, -20.0, -3.0),
                                      bounds=bounds))
    assert scene.current is not None and int(np.count_nonzero(scene.current.land)) == 4
    assert scene.collides(np.array([[20.0, 10.0, -3.0], [0.0, 0.0, -3.0]])).tolist() == \
        [True, False]
    assert scene.field().signed_distance(np.array([15.0, -5.0, -7.5])) == pytest.approx(5.0)
    assert scene.field().guarantee.certifiable
    # land -> zero velocity at its nodes
    assert np.array_equal(scene.current.velocity(np.array([20.0, 10.0, -3.0])), [0.0, 0.0, 0.0])
    with pytest.raises(SceneError, match=r"start: inside the land of the current field"):
        load_scene(box_scene_toml(tmp_path, extra='[current]\nfile = "c.nc"\n', name="b.toml",
                                  start=(20.0, 10.0, -3.0), goal=(35.0, -20.0, -3.0),
                                  bounds=bounds))


def test_fill_values_read_as_land(tmp_path):
    east = np.full((2, 3, 4), 0.1)
    east[:, 0, 0] = np.nan
    path = write_current_netcdf(tmp_path / "f.nc", u=np.arange(4.0), v=np.arange(3.0),
                                depth=np.array([0.5, 2.0]), uo=east,
                                vo=np.where(np.isnan(east), np.nan, 0.0), geographic=False,
                                fill=1e20)
    field = read_current(path)
    assert field.land[:, 0, 0].all() and np.count_nonzero(field.land) == 2
    assert field.max_speed == pytest.approx(0.1, rel=1e-6)


def test_land_boxes_for_drawing_are_cut_to_the_bounds():
    land = LandField(current=_field_with_island(), lower=(-40, -30, -20), upper=(40, 30, 0))
    boxes = land.boxes_within((-35.0, -25.0, -12.0), (35.0, 25.0, 0.0))
    expected = {((10.0, 0.0, -12.0), (30.0, 20.0, 0.0))}  # the dry column
    expected |= {((-35.0, lo, -12.0), (-30.0, hi, -5.0))  # the western seabed, row by row
                 for lo, hi in ((-25.0, -20.0), (-20.0, 0.0), (0.0, 20.0), (20.0, 25.0))}
    assert {tuple(map(tuple, b)) for b in boxes} == expected


@pytest.mark.slow  # a robust plan: about 5 s on a loaded 2-core machine
def test_a_planned_path_goes_round_the_land_and_is_certified(tmp_path):
    from uuvkit.optimize import Budget
    from uuvkit.planning import plan

    x = np.linspace(-40.0, 40.0, 9)
    east = np.full((2, 9, 9), 0.1)
    east[:, 3:6, 4] = np.nan  # a wall: x in [-5, 5], y in [-15, 15], every depth
    write_current_netcdf(tmp_path / "c.nc", u=x, v=x, depth=np.array([0.5, 20.0]), uo=east,
                         vo=np.where(np.isnan(east), np.nan, 0.0), geographic=False)
    scene = load_scene(box_scene_toml(tmp_path, extra='[current]\nfile = "c.nc"\n',
                                      start=(-25, 0, -5), goal=(25, 0, -5),
                                      bounds=((-30, -30, -15), (30, 30, 0))))
    assert scene.collides(np.array([[0.0, 0.0, -5.0]]))[0]  # the straight line is blocked
    result = plan(scene, mode="robust", seed=1, budget=Budget(max_iterations=60))
    (land,) = [s for s in scene.solids if isinstance(s, LandField)]
    assert result.collision_free
    assert np.min(land.signed_distance(result.samples)) > 0.0  # the brute-force definition
    assert result.length > 2 * math.hypot(25.0, 15.0) - 1.0  # round the wall's end
