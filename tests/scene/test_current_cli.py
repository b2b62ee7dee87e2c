"""`[current]` on the command line: show/check lines, one-line errors (exit 2), track, view."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from tests.hardening.hardening_helpers import run_cli
from tests.scene.current_helpers import write_current_netcdf
from tests.scene.seabed_helpers import box_scene_toml

from uuvkit.scene import load_scene

X = np.linspace(-20.0, 20.0, 5)
Y = np.linspace(-15.0, 15.0, 4)
DEPTH = np.array([0.5, 5.0, 15.0])
TIMES = np.array(["2026-01-01T00:00", "2026-01-01T06:00"], dtype="datetime64[ns]")
BOUNDS = ((-10.0, -10.0, -12.0), (10.0, 10.0, 0.0))


def _grid(shape=(2, 3, 4, 5), speed=0.2):
    return np.full(shape, speed)


def _scene(tmp_path, **file_changes):
    args = {"u": X, "v": Y, "depth": DEPTH, "uo": _grid(), "vo": _grid() * 0.5,
            "times": TIMES, "geographic": False}
    args.update(file_changes)
    write_current_netcdf(tmp_path / "c.nc", **args)
    return box_scene_toml(tmp_path, extra='[current]\nfile = "c.nc"\n', bounds=BOUNDS)


def test_scene_check_and_show_report_the_field(tmp_path, capsys):
    path = _scene(tmp_path)
    run = run_cli(capsys, "scene", "check", str(path))
    assert run.code == 0, run.err
    line = next(x for x in run.out.splitlines() if "current:" in x)
    assert "5 x 4 nodes" in line and "3 depth level(s) 0.5..15 m" in line
    assert "2 time(s) over 21600 s from 2026-01-01T00:00:00" in line
    assert f"max speed {np.hypot(0.2, 0.1):.4g} m/s" in line
    shown = run_cli(capsys, "scene", "show", str(path))
    assert shown.code == 0 and '[current]\nfile = "' in shown.out
    (tmp_path / "again.toml").write_text(shown.out)
    assert load_scene(tmp_path / "again.toml") == load_scene(path)


@pytest.mark.parametrize("change, expected", [
    ({"names": ("east", "vo", "wo")}, "current.file: c.nc: no uo (nor water_u/u"),
    ({"u": np.linspace(-5.0, 20.0, 5)}, "current.file: c.nc: the grid's x -5..20 m does not cover"),
    ({"depth": np.array([0.5, 2.0, 8.0])}, "the grid's deepest level (8 m) is above"),
    ({"units": "knots"}, "has units 'knots'; expected m s-1"),
    ({"vo": np.where(np.arange(5) == 2, np.nan, 0.1) * np.ones((2, 3, 4, 5))},
     "vo has NaN at node (time, depth, row, column) = (0, 0, 0, 2) where uo has a value"),
    ({"uo": np.where(np.arange(2)[:, None, None, None] == 1, np.nan, 0.2) * np.ones(
        (2, 3, 4, 5)), "vo": np.where(np.arange(2)[:, None, None, None] == 1, np.nan, 0.1)
        * np.ones((2, 3, 4, 5))}, "NaN inside water: node (time, depth, row, column) = "
                                  "(0, 0, 0, 0) is NaN at some times only"),
    ({"uo": _grid(speed=60.0)}, "exceeds 20.0 m/s: are the velocities in m/s?"),
    ({"depth_attrs": {"units": "fathoms"}}, "depth has units 'fathoms'"),
])
def test_bad_files_give_one_line_errors(tmp_path, capsys, change, expected):
    path = _scene(tmp_path, **change)
    run = run_cli(capsys, "scene", "check", str(path))
    assert run.code == 2 and len(run.err_lines) == 1, run.err
    assert run.err_lines[0].startswith(f"uuvkit: {path}: current.file: c.nc")
    assert expected in run.err_lines[0]


@pytest.mark.parametrize("table, expected", [
    ("velocity = [0.1, 0.0]", "current.velocity: must be a list of 3 numbers, got 2"),
    ("velocity = [0.1, true, 0.0]", "current.velocity[1]: must be a number"),
    ("velocity = [30.0, 0.0, 0.0]", "current.velocity: |velocity| = 30 m/s exceeds 20.0 m/s"),
    ('velocity = [0.1, 0.0, 0.0]\nfile = "c.nc"', "current: give exactly one of"),
    ("speed = 1.0", "current.speed: unknown field"),
    ('file = "missing.nc"', "current.file: cannot read"),
    ('file = "latlon.nc"', "current.file: latlon.nc: a lat/lon grid needs an [origin] table"),
])
def test_bad_tables_give_one_line_errors(tmp_path, capsys, table, expected):
    write_current_netcdf(tmp_path / "latlon.nc", u=np.linspace(2.0, 3.0, 3),
                         v=np.linspace(50.0, 51.0, 3), depth=None, uo=np.zeros((3, 3)),
                         vo=np.zeros((3, 3)), geographic=True)
    path = box_scene_toml(tmp_path, extra=f"[current]\n{table}\n", bounds=BOUNDS)
    run = run_cli(capsys, "scene", "check", str(path))
    assert run.code == 2 and len(run.err_lines) == 1, run.err
    assert expected in run.err_lines[0] and str(path) in run.err_lines[0]


def test_track_uses_the_scenes_current(tmp_path, capsys):
    base = box_scene_toml(tmp_path, bounds=BOUNDS, name="still.toml")
    moving = box_scene_toml(tmp_path, bounds=BOUNDS, name="moving.toml",
                            extra="[current]\nvelocity = [0.0, 0.25, 0.0]\n")
    thrusts = {}
    for path in (base, moving):
        out = tmp_path / path.stem
        run = run_cli(capsys, "track", str(path), "--iterations", "3", "--controller", "pid",
                      "--vehicle", "BlueROV2", "--no-figures", "--out", str(out))
        assert run.code == 0, run.err
        doc = json.loads((out / "track.json").read_text())
        thrusts[path.stem] = doc["runs"]["pid"]
        if path is moving:
            assert "in the scene's current: constant [0, 0.25, 0] m/s" in run.out
            assert doc["scene"]["current"] == {"velocity": [0.0, 0.25, 0.0]}
    # the jets work against the cross current: more thrust than in still water
    assert thrusts["moving"]["mean_abs_thrust_N"] > 1.2 * thrusts["still"]["mean_abs_thrust_N"]


def test_view_draws_the_current_at_a_few_depths(tmp_path):
    from uuvkit.report.view3d import scene_figure
    from uuvkit.scene import scene_to_mapping

    scene = load_scene(_scene(tmp_path, uo=np.ones((2, 3, 4, 5)) * DEPTH[None, :, None, None]
                              * 0.01))
    figure = scene_figure(scene_to_mapping(scene), {"path": [[-8, 0, -3], [8, 0, -3]]})
    cones = [t for t in figure.data if t.type == "cone"]
    # named after the file (its stem) and the depth; one colour bar of speed, m/s
    stem = Path(scene.current.file).stem
    assert [c.name for c in cones] == [f"{stem} current at z = -3 m",
                                       f"{stem} current at z = -6 m",
                                       f"{stem} current at z = -9 m"]
    assert [c.showscale for c in cones] == [True, False, False]
    assert cones[0].colorbar.title.text == "current (m/s)"
    # sized in metres: the fastest arrow is 0.8 of the spacing between arrows
    peak = max(np.max(np.linalg.norm(np.column_stack([c.u, c.v, c.w]), axis=1)) for c in cones)
    spacing = min(np.ptp(cones[0].x), np.ptp(cones[0].y)) / (9 - 1)
    assert all(c.sizemode == "raw" for c in cones)
    assert peak * cones[0].sizeref == pytest.approx(0.8 * spacing)
    for cone, z in zip(cones, (-3.0, -6.0, -9.0), strict=True):
        # east = 0.01 * depth, linear between the levels 0.5, 5, 15 m
        assert np.allclose(cone.u, 0.01 * -z) and np.allclose(cone.v, 0.1)
        assert len(cone.x) == 81 and np.allclose(cone.z, z)


def test_view_draws_the_land_cells(tmp_path):
    from uuvkit.report.view3d import scene_figure
    from uuvkit.scene import scene_to_mapping

    east = _grid()
    east[:, :, 2, 3] = np.nan  # the column at (10, 5): its cell x 5..15, y 0..10
    scene = load_scene(_scene(tmp_path, uo=east, vo=np.where(np.isnan(east), np.nan, 0.1)))
    figure = scene_figure(scene_to_mapping(scene))
    (land,) = [t for t in figure.data if t.name == "land (current grid)"]
    assert (min(land.x), max(land.x), min(land.y), max(land.y), min(land.z), max(land.z)) == \
        (5.0, 10.0, 0.0, 10.0, -12.0, 0.0)  # cut to the bounds


@pytest.mark.parametrize("variables, expected", [
    ({"uo": (("depth", "y", "x"), np.zeros((3, 4, 5))), "vo": (("y", "x"), np.zeros((4, 5)))},
     "vo has dimensions ['y', 'x'], uo has ['depth', 'y', 'x']"),
    ({"uo": (("depth", "x"), np.zeros((3, 5))), "vo": (("depth", "x"), np.zeros((3, 5)))},
     "uo has dimensions ['depth', 'x']; need (time?, depth?, latitude, longitude) or"),
    ({"uo": (("y", "x", "band"), np.zeros((4, 5, 2))),
      "vo": (("y", "x", "band"), np.zeros((4, 5, 2)))},
     "uo has dimension 'band', which is none of time, depth, latitude/longitude, y/x"),
    ({"uo": (("y", "x"), np.zeros((4, 5))), "vo": (("y", "x"), np.zeros((4, 5))),
      "nav_lat": (("y", "x"), np.zeros((4, 5)))},
     "a curvilinear grid (nav_lat are 2-D) is not supported"),
])
def test_bad_shapes_give_one_line_errors(tmp_path, capsys, variables, expected):
    import xarray as xr

    coords = {"depth": DEPTH, "y": Y, "x": X}
    xr.Dataset(variables, coords=coords).to_netcdf(tmp_path / "c.nc", engine="netcdf4")
    path = box_scene_toml(tmp_path, extra='[current]\nfile = "c.nc"\n', bounds=BOUNDS)
    run = run_cli(capsys, "scene", "check", str(path))
    assert run.code == 2 and len(run.err_lines) == 1, run.err
    assert f"{path}: current.file: c.nc: {expected}" in run.err_lines[0]
