"""Missions out and in: real parsers read our files back, legs are certified, bad input refused."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import uuvkit
from uuvkit.cli.main import main
from uuvkit.errors import InfeasibleError
from uuvkit.export.formats import Mission, read_mission
from uuvkit.export.mission import export_mission
from uuvkit.export.waypoints import certified_waypoints, certify_leg, segment_distances
from uuvkit.planning.spline import SplinePath
from uuvkit.scene import Cylinder, Scene, preset
from uuvkit.scene.geodesy.frame import LocalFrame

ORIGIN = (54.33, 10.15)


@pytest.fixture(scope="module")
def env3_plan():
    return uuvkit.plan("holed-wall", mode="robust", clearance=0.1, seed=1)


def cli(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# --------------------------------------------------------------------------- the waypoints


def test_env3_robust_path_becomes_few_certified_legs(env3_plan):
    scene = preset("holed-wall")
    waypoints = certified_waypoints(env3_plan.knots, scene.field(clearance=0.1),
                                    clearance=0.1, tolerance=0.5)
    assert 2 <= waypoints.count <= 12
    np.testing.assert_array_equal(waypoints.points[0], scene.start)
    np.testing.assert_array_equal(waypoints.points[-1], scene.goal)
    # every leg, re-checked from scratch: certified, and brute-force sampled at 1 mm
    for a, b in zip(waypoints.points[:-1], waypoints.points[1:], strict=True):
        assert certify_leg(a, b, scene.field(clearance=0.1))[0]
        t = np.linspace(0, 1, int(np.linalg.norm(b - a) / 0.001) + 2)
        assert np.min(scene.field().signed_distance(a + t[:, None] * (b - a))) > 0.1
    # the spline stays within the tolerance of the legs
    dense = SplinePath(env3_plan.knots).resample(0.01)
    legs = np.min([segment_distances(dense, a, b) for a, b in
                   zip(waypoints.points[:-1], waypoints.points[1:], strict=True)], axis=0)
    assert np.max(legs) <= 0.5 + 1e-9
    assert waypoints.min_leg_clearance > 0.1


def _piling_scene(radius: float) -> Scene:
    return Scene(name="piling", start=(0.0, 0.0, -5.0), goal=(10.0, 0.0, -5.0),
                 bounds_min=(-1, -3, -10), bounds_max=(11, 3, 0),
                 obstacles=(Cylinder(center=(5.0, 0.0, -5.0), radius=radius),))


def test_a_leg_cutting_a_thin_piling_between_samples_is_rejected_and_a_waypoint_added():
    scene = _piling_scene(0.01)
    start, goal = np.asarray(scene.start), np.asarray(scene.goal)
    # the 100 samples of the straight leg start-goal (every 10.1 cm) all miss the 1 cm piling
    # midway between two of them ...
    line = start + np.linspace(0, 1, 100)[:, None] * (goal - start)
    assert np.min(scene.field().signed_distance(line)) > 0.0
    # ... but the leg cuts it: the certificate says so
    assert not certify_leg(start, goal, scene.field())[0]
    # a spline bowing 0.3 m round the piling is within the tolerance of that leg, so only the
    # certificate can ask for the extra waypoint
    knots = np.array([start, [2.5, 0.22, -5.0], [5.0, 0.3, -5.0], [7.5, 0.22, -5.0], goal])
    assert np.max(segment_distances(SplinePath(knots).resample(0.01), start, goal)) < 0.5
    waypoints = certified_waypoints(knots, scene.field(), clearance=0.0, tolerance=0.5)
    assert waypoints.count >= 3
    for a, b in zip(waypoints.points[:-1], waypoints.points[1:], strict=True):
        assert certify_leg(a, b, scene.field())[0]


def test_a_bend_tighter_than_the_tolerance_allows_is_refused_and_located():
    scene = _piling_scene(0.5)
    # hugging the piling at 1 cm with a 1 mm tolerance: no straight leg can follow
    knots = np.array([[0.0, 0.0, -5.0], [4.5, 0.65, -5.0], [5.0, 0.52, -5.0], [5.5, 0.65, -5.0],
                      [10.0, 0.0, -5.0]])
    field = scene.field()
    assert np.min(field.signed_distance(SplinePath(knots).resample(0.01))) > 0
    with pytest.raises(InfeasibleError, match=r"no straight leg from \("):
        certified_waypoints(knots, field, clearance=0.0, tolerance=0.001)


# --------------------------------------------------------------------------- formats


@pytest.fixture(scope="module")
def exported(env3_plan, tmp_path_factory):
    out = tmp_path_factory.mktemp("export")
    files = {}
    for fmt in ("qgc-plan", "qgc-wpl", "geojson", "csv", "rosbag2"):
        folder = out / fmt
        folder.mkdir()
        files[fmt] = export_mission(env3_plan, fmt, folder, origin=ORIGIN)
    return files


def test_wpl_reads_back_through_pymavlink(exported):
    from pymavlink import mavwp
    from pymavlink.dialects.v20 import ardupilotmega as mav

    done = exported["qgc-wpl"]
    loader = mavwp.MAVWPLoader()
    loader.load(str(done.path))
    items = [loader.wp(i) for i in range(loader.count())]
    assert items[0].command == mav.MAV_CMD_NAV_WAYPOINT  # home
    assert items[1].command == mav.MAV_CMD_DO_CHANGE_SPEED and items[1].param2 == 0.2
    points = [it for it in items[2:] if it.command == mav.MAV_CMD_NAV_WAYPOINT]
    assert len(points) == done.waypoints.count
    lat, lon = done.mission.geodetic()
    for k, item in enumerate(points):
        assert item.frame == mav.MAV_FRAME_GLOBAL_RELATIVE_ALT
        assert (item.x, item.y) == pytest.approx((lat[k], lon[k]), abs=1e-12)
        assert item.z == pytest.approx(done.waypoints.points[k, 2])  # negative: a depth


def test_qgc_plan_has_every_field_qgroundcontrol_requires(exported):
    done = exported["qgc-plan"]
    plan = json.loads(done.path.read_text())
    assert plan["fileType"] == "Plan" and plan["version"] == 1
    assert {"geoFence", "rallyPoints", "groundStation", "mission"} <= set(plan)
    mission = plan["mission"]
    assert mission["firmwareType"] == 3 and mission["vehicleType"] == 12
    assert mission["version"] == 2 and mission["cruiseSpeed"] == 0.2
    assert mission["plannedHomePosition"] == [ORIGIN[0], ORIGIN[1], 0.0]
    waypoints = [i for i in mission["items"] if i["command"] == 16]
    assert len(waypoints) == done.waypoints.count
    for n, item in enumerate(mission["items"], start=1):
        assert item["type"] == "SimpleItem" and item["doJumpId"] == n
        assert item["autoContinue"] is True and len(item["params"]) == 7
        # waypoints in MAV_FRAME_GLOBAL_RELATIVE_ALT, speed items in MAV_FRAME_MISSION (as QGC)
        assert item["frame"] == (3 if item["command"] == 16 else 2)
    # read back: the same waypoints in the local frame, to well below a millimetre
    back = read_mission(done.path).local(LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1]))
    np.testing.assert_allclose(back, done.waypoints.points, atol=1e-6)


def test_geojson_is_valid_and_longitude_first(exported):
    import geojson

    done = exported["geojson"]
    document = geojson.loads(done.path.read_text())
    assert document.is_valid
    line = document["features"][0]["geometry"]
    assert line["type"] == "LineString" and len(line["coordinates"]) > 50
    lon0, lat0, z0 = line["coordinates"][0]
    assert (lat0, lon0) == pytest.approx(done.mission.geodetic()[0][0:1].tolist()
                                         + done.mission.geodetic()[1][0:1].tolist())
    assert z0 == pytest.approx(-10.5)
    points = [f for f in document["features"] if f["geometry"]["type"] == "Point"]
    assert [p["properties"]["index"] for p in points] == list(range(done.waypoints.count))


def test_csv_rows_are_the_waypoints(exported):
    done = exported["csv"]
    rows = done.path.read_text().splitlines()
    assert rows[0].split(",")[:4] == ["index", "x_m", "y_m", "z_m"]
    table = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    np.testing.assert_array_equal(table[:, 1:4], done.waypoints.points)
    np.testing.assert_allclose(table[:, 6], -done.waypoints.points[:, 2])
    np.testing.assert_allclose(table[1:, 7], done.waypoints.leg_lengths)


def test_rosbag2_holds_one_path_along_the_tangent(exported, env3_plan):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(exported["rosbag2"].path) as reader:
        messages = list(reader.messages())
    assert len(messages) == 1
    connection, _, raw = messages[0]
    assert connection.msgtype == "nav_msgs/msg/Path"
    path = store.deserialize_cdr(raw, connection.msgtype)
    assert path.header.frame_id == "map" and len(path.poses) > 50
    spline = SplinePath(env3_plan.knots)
    positions = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z]
                          for p in path.poses])
    spacing = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    assert np.max(spacing) <= 0.1 + 1e-9
    # the body x axis of each pose (q rotating (1, 0, 0)) is the unit tangent
    k = spline.resample_parameters(0.1)
    tangents = spline.derivative(k, 1)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    for pose, t in zip(path.poses[::7], tangents[::7], strict=True):
        q = pose.pose.orientation
        x_axis = [1 - 2 * (q.y**2 + q.z**2), 2 * (q.x * q.y + q.w * q.z),
                  2 * (q.x * q.z - q.w * q.y)]
        np.testing.assert_allclose(x_axis, t, atol=1e-9)


def test_geodesy_agrees_with_pyproj_at_the_origin_and_a_kilometre_away():
    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    points = np.array([[0.0, 0.0, 0.0], [1000.0, 0.0, -10.0], [0.0, 1000.0, -10.0],
                       [700.0, -700.0, -50.0]])
    mission = Mission(points=points, frame=frame, speed=0.5)
    lat, lon = mission.geodetic()
    # the datum convention: latitude and longitude of (x, y, 0), the surface above the point
    ref_lat, ref_lon, _ = frame.to_geodetic_pyproj(points[:, 0], points[:, 1], 0.0 * points[:, 2])
    metres_per_degree = 111_320.0
    assert np.max(np.abs(lat - ref_lat)) * metres_per_degree < 1e-3
    assert np.max(np.abs(lon - ref_lon)) * metres_per_degree * math.cos(math.radians(54.33)) \
        < 1e-3


# --------------------------------------------------------------------------- the commands


def test_export_then_check_mission_exits_zero(env3_plan, tmp_path, capsys):
    path = tmp_path / "path.json"
    path.write_text(json.dumps(env3_plan.to_json()))
    code, out, err = cli(capsys, "export", path, "--format", "qgc-plan", "--origin",
                         "54.33,10.15", "--out", tmp_path / "mission")
    assert code == 0, err
    assert "every leg certified at 0.1 m from every solid (scene clearance 0 m + 0.1 m)" in out
    code, out, err = cli(capsys, "check-mission", tmp_path / "mission" / "mission.plan",
                         "--scene", "holed-wall", "--clearance", "0.1", "--origin",
                         "54.33,10.15", "--out", tmp_path / "check")
    assert code == 0, err
    findings = json.loads((tmp_path / "check" / "findings.json").read_text())
    assert findings["safe"] is True and all(leg["safe"] for leg in findings["legs"])
    assert (tmp_path / "check" / "view.html").stat().st_size > 1000


def test_check_mission_finds_the_leg_through_env3s_wall(tmp_path, capsys):
    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    scene = preset("holed-wall")
    # start -> a point before the wall -> straight through the wall, far from the hole -> goal
    points = np.array([scene.start, [3.0, -4.0, -12.0], [7.0, -4.0, -12.0], scene.goal])
    mission = Mission(points=points, frame=frame, speed=0.2)
    from uuvkit.export.formats import qgc_wpl

    file = tmp_path / "hand.waypoints"
    file.write_text(qgc_wpl(mission))
    code, out, _ = cli(capsys, "check-mission", file, "--scene", "holed-wall",
                       "--origin", "54.33,10.15", "--out", tmp_path / "check")
    assert code == 1
    assert "leg 1 (waypoint 1 -> 2): UNSAFE" in out and "leg 0 (waypoint 0 -> 1): safe" in out
    assert "unsafe: leg 1 (waypoint 1 -> 2)" in out
    findings = json.loads((tmp_path / "check" / "findings.json").read_text())
    assert [leg["safe"] for leg in findings["legs"]] == [True, False, True]
    assert findings["legs"][1]["measured_min_margin_m"] < 0


@pytest.mark.parametrize(("args", "expect"), [
    (["--format", "qgc-plan"], "origin: the scene has no [origin]"),
    (["--format", "qgc-plan", "--origin", "95,10"], "--origin: latitude must be in [-90, 90]"),
    (["--format", "qgc-plan", "--origin", "north"], "--origin: must be LATITUDE,LONGITUDE"),
    (["--format", "csv", "--origin", "54,10", "--tolerance", "0"], "tolerance: must be > 0"),
])
def test_bad_export_input_is_one_line(env3_plan, tmp_path, capsys, args, expect):
    path = tmp_path / "path.json"
    path.write_text(json.dumps(env3_plan.to_json()))
    code, _, err = cli(capsys, "export", path, *args, "--out", tmp_path / "out")
    assert code == 2 and len(err.splitlines()) == 1 and expect in err, err


@pytest.mark.parametrize(("lines", "expect"), [
    (["0\t1\t0\t16\t0\t0\t0\t0\t54.33\t10.15\t0\t1",
      "1\t0\t3\t16\t0\t0\t0\t0\t54.33\t10.15\t-5\t1"], "at least two waypoints, got 1"),
    (["0\t1\t0\t16\t0\t0\t0\t0\t54.33\t10.15\t0\t1",
      "1\t0\t0\t16\t0\t0\t0\t0\t54.33\t10.15\t-5\t1",
      "2\t0\t0\t16\t0\t0\t0\t0\t54.33001\t10.15\t-5\t1"], "frame 0 is not one ArduSub flies"),
    (["0\t1\t0\t16\t0\t0\t0\t0\t54.33\t10.15\t0\t1",
      "1\t0\t3\t16\t0\t0\t0\t0\t97.0\t10.15\t-5\t1",
      "2\t0\t3\t16\t0\t0\t0\t0\t54.33001\t10.15\t-5\t1"], "latitude must be in [-90, 90]"),
])
def test_bad_missions_are_one_line(tmp_path, capsys, lines, expect):
    file = tmp_path / "bad.waypoints"
    file.write_text("QGC WPL 110\n" + "\n".join(lines) + "\n")
    code, _, err = cli(capsys, "check-mission", file, "--scene", "holed-wall", "--origin",
                       "54.33,10.15")
    assert code == 2 and len(err.splitlines()) == 1 and expect in err, err
    assert str(file) in err


def test_no_file_is_written_on_bad_input(env3_plan, tmp_path: Path, capsys):
    path = tmp_path / "path.json"
    path.write_text(json.dumps(env3_plan.to_json()))
    code, _, _ = cli(capsys, "export", path, "--format", "qgc-plan", "--out", tmp_path / "o")
    assert code == 2 and not (tmp_path / "o").exists()


@pytest.mark.slow
@pytest.mark.parametrize(("scene", "origin"), [("harbour", None), ("ridge-crossing", "47.0,8.0")])
def test_the_seabed_examples_export_few_certified_legs_and_check_clean(scene, origin, tmp_path,
                                                                       capsys):
    planned = uuvkit.plan(scene, mode="robust", clearance=0.5, seed=1)
    assert planned.collision_free
    path = tmp_path / "path.json"
    path.write_text(json.dumps(planned.to_json()))
    where = ["--origin", origin] if origin else []
    frames = ["relative", "terrain"] if scene == "harbour" else ["relative"]
    for frame in frames:
        out = tmp_path / f"mission-{frame}"
        code, text, err = cli(capsys, "export", path, "--format", "qgc-wpl", *where,
                              "--altitude-frame", frame, "--out", out)
        assert code == 0, err
        count = int(text.split()[0])
        assert 2 <= count <= 12
        code, text, err = cli(capsys, "check-mission", out / "mission.waypoints", "--scene",
                              scene, "--clearance", "0.5", *where)
        assert code == 0, (text, err)


def test_rosbag2_reexported_into_its_own_folder_replaces_it(env3_plan, tmp_path, capsys):
    # issue 27: with --force the bag folder existed and rosbags refused it (an internal error)
    from rosbags.rosbag2 import Reader

    path = tmp_path / "path.json"
    path.write_text(json.dumps(env3_plan.to_json()))
    args = ["export", path, "--format", "rosbag2", "--origin", "54.33,10.15", "--out",
            tmp_path / "o"]
    assert cli(capsys, *args)[0] == 0
    code, _, err = cli(capsys, *args, "--force")
    assert code == 0, err
    bags = [p for p in (tmp_path / "o").iterdir() if p.is_dir()]
    assert len(bags) == 1 and not list((tmp_path / "o").glob(".*.uuvkit.tmp"))
    with Reader(bags[0]) as reader:
        assert reader.message_count == 1


def test_a_failing_bag_write_leaves_no_partial_bag(tmp_path, monkeypatch):
    from uuvkit.export import formats

    samples = np.column_stack([np.linspace(0, 5, 20), np.zeros(20), np.full(20, -3.0)])
    tangents = np.tile([1.0, 0.0, 0.0], (20, 1))
    formats.write_rosbag2(tmp_path / "bag", samples, tangents)
    before = sorted(p.name for p in (tmp_path / "bag").iterdir())

    def full_disk(self, *args, **kwargs):
        (self.path / "rosbag2.db3").write_bytes(b"partial")  # half a bag, then the disk fills
        raise OSError(28, "No space left on device")

    from rosbags.rosbag2 import Writer

    monkeypatch.setattr(Writer, "close", full_disk)
    with pytest.raises(OSError, match="No space"):
        formats.write_rosbag2(tmp_path / "bag", samples, tangents)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag"]  # the old bag, whole
    assert sorted(p.name for p in (tmp_path / "bag").iterdir()) == before
    assert "metadata.yaml" in before
