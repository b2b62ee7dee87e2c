"""Missions that fly as planned: per-leg ground speeds, QGC altitude modes, the format
registry, origins, check-mission's limits and both rosbag2 versions."""

from __future__ import annotations

import json
import time
import tracemalloc

import numpy as np
import pytest

import uuvkit
from uuvkit.cli.main import main
from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.export.formats import Mission, qgc_plan, qgc_wpl
from uuvkit.export.mission import check_mission, export_mission, scene_origin
from uuvkit.export.registry import ExportFormat, register_format, unregister_format
from uuvkit.export.speeds import MARGIN, Schedule, leg_speeds
from uuvkit.scene import Scene, preset
from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.geodesy.frame import LocalFrame

ORIGIN = (54.33, 10.15)

#: QGroundControl's altitude modes, copied from its source: enum AltMode in
#: src/QmlControls/QGroundControlQmlGlobal.h (github.com/mavlink/qgroundcontrol), in order
#: from 0: the value an item's "AltitudeMode" and the mission's "globalPlanAltitudeMode" hold.
QGC_ALT_MODE = {"AltitudeModeMixed": 0, "AltitudeModeRelative": 1, "AltitudeModeAbsolute": 2,
                "AltitudeModeCalcAboveTerrain": 3, "AltitudeModeTerrainFrame": 4,
                "AltitudeModeNone": 5}


def cli(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture(scope="module")
def env3_plan():
    return uuvkit.plan("holed-wall", mode="robust", clearance=0.1, seed=1)


# --------------------------------------------------------------------------- speeds


def test_a_legs_speed_is_the_time_weighted_mean_of_the_plans_profile():
    # a profile V_g(s) along a 200 m straight path; legs over [0, 50], [50, 120], [120, 200] m
    s = np.linspace(0.0, 200.0, 801)
    v_g = 0.5 + 0.3 * np.sin(s / 20.0)
    schedule = Schedule.of(200.0, 0.5, 0.0, (s, v_g))
    arc = np.array([0.0, 50.0, 120.0, 200.0])
    points = np.column_stack([arc, np.zeros(4), np.full(4, -5.0)])
    legs = leg_speeds(points, arc, schedule, None, margin=10.0)  # no splitting
    # second method: march ds/dt = V_g(s) in time (RK4, 0.01 s) and average V_g over the
    # samples of each leg, uniform in time
    speed = lambda x: np.interp(x, s, v_g)  # noqa: E731
    x, dt, seen = 0.0, 0.01, []
    while x < 200.0:
        k1 = speed(x)
        k2 = speed(x + 0.5 * dt * k1)
        k3 = speed(x + 0.5 * dt * k2)
        k4 = speed(x + dt * k3)
        seen.append((x, k1))
        x += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6
    seen_arr = np.array(seen)
    for k in range(3):
        inside = (seen_arr[:, 0] >= arc[k]) & (seen_arr[:, 0] < arc[k + 1])
        assert legs.ground_speeds[k] == pytest.approx(np.mean(seen_arr[inside, 1]), rel=2e-3)
    np.testing.assert_array_equal(legs.points, points)


def _cross_jet(speed: float) -> CurrentField:
    """A northward current growing from 0 at x = 0 to ``speed`` at x = 200 m (steady)."""
    x = np.linspace(-20.0, 220.0, 49)
    north = np.clip(x / 200.0, 0.0, 1.0) * speed
    grid = np.broadcast_to(north, (1, 2, 3, x.size))
    return CurrentField.from_grid(east=np.zeros_like(grid), north=grid, time=[0.0],
                                  depth=[0.0, 50.0], v=[-50.0, 0.0, 50.0], u=x)


def test_legs_are_split_until_each_needs_at_most_the_plans_speed_plus_the_margin():
    from uuvkit.planning.travel import TravelModel, travel_report

    current = _cross_jet(0.4)
    line = np.column_stack([np.linspace(0.0, 200.0, 2001), np.zeros(2001), np.full(2001, -5.0)])
    report = travel_report(TravelModel(speed=0.5, current=current), line)
    schedule = Schedule.of(200.0, 0.5, 0.0, (report.arc_length, report.ground_speed))
    ends = line[[0, -1]]
    whole = leg_speeds(ends, np.array([0.0, 200.0]), schedule, current, margin=10.0)
    legs = leg_speeds(ends, np.array([0.0, 200.0]), schedule, current)
    # one leg at the mean ground speed would need 0.39 m/s more than V where the jet is fastest
    assert whole.needed[0] > (1 + MARGIN) * 0.5
    assert legs.points.shape[0] > 2 and not np.any(legs.adjusted)
    # re-check each piece on its own, densely, in the field itself
    for a, b, v in zip(legs.points[:-1], legs.points[1:], legs.ground_speeds, strict=True):
        u = (b - a) / np.linalg.norm(b - a)
        dense = a + np.linspace(0, 1, 400)[:, None] * (b - a)
        need = np.linalg.norm(v * u - current.velocity(dense, 0.0), axis=1)
        assert np.max(need) <= (1 + MARGIN) * 0.5 + 1e-3
    # the speed falls where the cross-current grows, and the split legs keep the plan's time
    assert np.all(np.diff(legs.ground_speeds) < 0)
    retimed = np.sum(np.linalg.norm(np.diff(legs.points, axis=0), axis=1) / legs.ground_speeds)
    assert retimed == pytest.approx(report.travel_time_s, rel=1e-3)


def test_still_water_legs_carry_the_plans_one_speed_and_the_formats_agree(env3_plan, tmp_path):
    done = {}
    for fmt in ("qgc-plan", "geojson", "csv"):
        folder = tmp_path / fmt
        folder.mkdir()
        done[fmt] = export_mission(env3_plan, fmt, folder, origin=ORIGIN, speed=0.35)
    speeds = done["qgc-plan"].mission.ground_speeds
    np.testing.assert_array_equal(speeds, 0.35)
    plan = json.loads(done["qgc-plan"].path.read_text())["mission"]
    assert plan["cruiseSpeed"] == 0.35
    speed_items = [i for i in plan["items"] if i["command"] == 178]
    assert len(speed_items) == 1 and speed_items[0]["params"][:2] == [1.0, 0.35]
    rows = done["csv"].path.read_text().splitlines()
    column = rows[0].split(",").index("leg_ground_speed_m_s")
    np.testing.assert_array_equal([float(r.split(",")[column]) for r in rows[2:]], speeds)
    features = json.loads(done["geojson"].path.read_text())["features"]
    points = [f["properties"] for f in features if f["geometry"]["type"] == "Point"]
    np.testing.assert_array_equal([p["leg_ground_speed_m_s"] for p in points[1:]], speeds)


def test_speed_items_go_where_the_speed_changes_and_read_back_per_leg(tmp_path):
    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    points = np.array([[0.0, 0, -5], [10, 0, -5], [20, 0, -5], [30, 0, -5], [40, 0, -5]])
    mission = Mission(points=points, frame=frame, speed=0.5,
                      leg_speeds=np.array([0.4, 0.4, 0.7, 0.3]))
    items = qgc_plan(mission)["mission"]["items"]
    layout = [("S", i["params"][1]) if i["command"] == 178 else ("W", None) for i in items]
    # ArduPilot runs the DO items after waypoint k when it reaches waypoint k: leg k's speed
    assert layout == [("S", 0.4), ("W", None), ("W", None), ("W", None), ("S", 0.7),
                      ("W", None), ("S", 0.3), ("W", None)]
    assert all(i["frame"] == 2 for i in items if i["command"] == 178)
    from uuvkit.export.formats import read_mission

    for name, text in (("m.plan", json.dumps(qgc_plan(mission))), ("m.waypoints",
                                                                    qgc_wpl(mission))):
        (tmp_path / name).write_text(text)
        np.testing.assert_array_equal(read_mission(tmp_path / name).leg_speeds(9.0),
                                      [0.4, 0.4, 0.7, 0.3])


# --------------------------------------------------------------------------- altitude modes


@pytest.mark.parametrize(("frame", "mav_frame", "mode"), [
    ("relative", 3, "AltitudeModeRelative"), ("terrain", 10, "AltitudeModeTerrainFrame")])
def test_qgc_altitude_modes_are_qgroundcontrols_for_both_frames(frame, mav_frame, mode):
    points = np.array([[0.0, 0, -5], [10, 0, -6]])
    mission = Mission(points=points, frame=LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1]),
                      speed=0.5, altitude_frame=frame, terrain_height=np.array([3.0, 2.0]))
    document = qgc_plan(mission)["mission"]
    waypoints = [i for i in document["items"] if i["command"] == 16]
    assert [i["frame"] for i in waypoints] == [mav_frame, mav_frame]
    assert [i["AltitudeMode"] for i in waypoints] == [QGC_ALT_MODE[mode]] * 2
    assert document["globalPlanAltitudeMode"] == QGC_ALT_MODE[mode]
    expected = [-5.0, -6.0] if frame == "relative" else [3.0, 2.0]
    assert [i["Altitude"] for i in waypoints] == [i["params"][6] for i in waypoints] == expected


# --------------------------------------------------------------------------- the registry


def test_a_new_format_is_one_writer_and_one_registration(env3_plan, tmp_path):
    from uuvkit.io import atomic_write_text

    def write_toy(export, target):
        rows = [f"{x:.3f} {y:.3f} {z:.3f} {v:.3f}" for (x, y, z), v in
                zip(export.mission.points, [*export.mission.ground_speeds, 0.0], strict=True)]
        atomic_write_text(target, "\n".join(rows) + "\n")

    register_format(ExportFormat(name="toy", filename="toy.txt", writer=write_toy,
                                 needs_earth=False))
    try:
        done = export_mission(env3_plan, "toy", tmp_path)
        table = np.loadtxt(done.path)
        np.testing.assert_allclose(table[:, :3], done.waypoints.points, atol=1e-3)
        with pytest.raises(ParameterError, match="registered already"):
            register_format(ExportFormat(name="toy", filename="x", writer=write_toy))
    finally:
        unregister_format("toy")
    with pytest.raises(ParameterError, match="unknown format 'toy': one of qgc-plan"):
        export_mission(env3_plan, "toy", tmp_path)


def test_the_cli_accepts_exactly_the_registered_formats():
    from uuvkit.cli.export import export
    from uuvkit.export.registry import FORMATS

    option = next(p for p in export.params if p.name == "fmt")
    assert all(name in option.help for name in FORMATS)


# --------------------------------------------------------------------------- origins, limits


def test_an_origin_contradicting_the_scenes_is_refused():
    from uuvkit.scene import resolve_scene

    scene = resolve_scene("harbour")
    assert scene.origin is not None
    same = (scene.origin.latitude + 1e-5, scene.origin.longitude)
    assert scene_origin(scene, same).latitude == same[0]
    swapped = (scene.origin.longitude, scene.origin.latitude)
    with pytest.raises(ParameterError, match="km from the scene's \\[origin\\]"):
        scene_origin(scene, swapped)


def test_check_mission_of_a_1000_km_leg_is_fast_small_and_unsafe(tmp_path, capsys):
    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    scene = preset("holed-wall")
    points = np.array([scene.start, [1.0e6, 0.0, -12.0], scene.goal])  # a mistyped waypoint
    file, near = tmp_path / "far.waypoints", tmp_path / "near.waypoints"
    file.write_text(qgc_wpl(Mission(points=points, frame=frame, speed=0.2)))
    near.write_text(qgc_wpl(Mission(points=np.array([scene.start, scene.goal]), frame=frame,
                                    speed=0.2)))
    # the same command on a mission inside the scene first: what is timed is the long leg,
    # not the first import and the loading of the compiled kernels
    cli(capsys, "check-mission", near, "--scene", "holed-wall", "--origin", "54.33,10.15")
    tracemalloc.start()  # numpy's buffers are traced: 1e8 samples a cm would be 2.4 GB
    start = time.perf_counter()
    code, out, _ = cli(capsys, "check-mission", file, "--scene", "holed-wall", "--origin",
                       "54.33,10.15")
    elapsed = time.perf_counter() - start
    peak_mb = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    assert code == 1 and elapsed < 2.0 and peak_mb < 200
    assert "leg 0 (waypoint 0 -> 1): UNSAFE (leaves the scene's bounds)" in out
    assert "unsafe: leg 0 (waypoint 0 -> 1), leg 1 (waypoint 1 -> 2)" in out
    # the sampling of a leg inside the bounds is capped too (100 000 samples)
    _, legs = check_mission(file, scene, origin=ORIGIN)
    assert [leg.outside for leg in legs] == [True, True]


def test_check_mission_of_a_1000_km_leg_inside_the_bounds_samples_a_capped_number(tmp_path):
    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    scene = Scene(name="a long channel", start=(0.0, 0.0, -20.0), goal=(1.0e6, 0.0, -20.0),
                  bounds_min=(-100.0, -100.0, -40.0), bounds_max=(1.0001e6, 100.0, 0.0),
                  origin=frame)
    short, long = tmp_path / "short.waypoints", tmp_path / "long.waypoints"
    short.write_text(qgc_wpl(Mission(points=np.array([scene.start, [50.0, 0.0, -20.0]]),
                                     frame=frame, speed=0.2)))
    long.write_text(qgc_wpl(Mission(points=np.array([scene.start, scene.goal]), frame=frame,
                                    speed=0.2)))
    check_mission(short, scene)  # the compiled field and certificate are loaded first
    tracemalloc.start()  # numpy's buffers are traced: 1e8 samples a cm would be 2.4 GB
    start = time.perf_counter()
    _, (leg,) = check_mission(long, scene)
    elapsed = time.perf_counter() - start
    peak_mb = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    assert not leg.outside and np.linalg.norm(leg.end - leg.start) > 0.98e6
    assert leg.safe and leg.min_margin == pytest.approx(20.0, abs=1e-6)  # 20 m to z = 0
    assert elapsed < 2.0 and peak_mb < 200


def test_a_swapped_origin_is_refused_in_one_line(tmp_path, capsys):
    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    scene = preset("holed-wall")
    file = tmp_path / "m.waypoints"
    file.write_text(qgc_wpl(Mission(points=np.array([scene.start, scene.goal]), frame=frame,
                                    speed=0.2)))
    code, _, err = cli(capsys, "check-mission", file, "--scene", "holed-wall", "--origin",
                       "10.15,54.33")
    assert code == 2 and len(err.splitlines()) == 1
    assert "every waypoint is outside the scene's bounds" in err and str(file) in err
    with pytest.raises(InvalidInputError, match="latitude first"):
        check_mission(file, scene, origin=(10.15, 54.33))


def test_an_export_origin_contradicting_the_scenes_is_refused(tmp_path, capsys):
    scene = Scene(name="tied", start=(0.0, 0.0, -5.0), goal=(20.0, 0.0, -5.0),
                  bounds_min=(-5, -5, -10), bounds_max=(25, 5, 0),
                  origin=LocalFrame(latitude=54.33, longitude=10.15))
    planned = uuvkit.plan(scene, mode="robust", seed=1)
    path = tmp_path / "path.json"
    path.write_text(json.dumps(planned.to_json()))
    code, _, err = cli(capsys, "export", path, "--format", "qgc-plan", "--origin",
                       "10.15,54.33", "--out", tmp_path / "out")
    assert code == 2 and len(err.splitlines()) == 1 and "--origin" in err, err
    assert "LATITUDE first" in err and not (tmp_path / "out").exists()


# --------------------------------------------------------------------------- rosbag2


@pytest.mark.parametrize(("distro", "version"), [("humble", 5), ("jazzy", 8)])
def test_rosbags_reads_both_distros_bags(env3_plan, tmp_path, distro, version):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore
    from ruamel.yaml import YAML

    done = export_mission(env3_plan, "rosbag2", tmp_path, ros_distro=distro)
    metadata = YAML(typ="safe").load((done.path / "metadata.yaml").read_text())
    info = metadata["rosbag2_bagfile_information"]
    assert info["version"] == version
    if version < 6:  # what Humble's rosbag2 (metadata version 5) does not know
        assert "custom_data" not in info and "ros_distro" not in info
        assert "type_description_hash" not in info["topics_with_message_count"][0][
            "topic_metadata"]
    store = get_typestore(Stores.ROS2_HUMBLE if distro == "humble" else Stores.ROS2_JAZZY)
    with Reader(done.path) as reader:
        (connection, _, raw), = list(reader.messages())
    path = store.deserialize_cdr(raw, connection.msgtype)
    assert len(path.poses) > 50 and path.header.frame_id == "map"
