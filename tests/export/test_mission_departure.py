"""The plan's departure time (and vehicle) travel with the mission: written where the format has
room, read back by our reader and by json, and flown from by ``uuvkit fly``."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import uuvkit
from uuvkit.cli.main import main
from uuvkit.errors import InvalidInputError
from uuvkit.export.formats import (
    QGC_PLAN_KEY,
    Mission,
    dump_json,
    geojson,
    qgc_plan,
    qgc_wpl,
    read_mission,
    waypoints_csv,
)
from uuvkit.scene import resolve_scene

#: Five hours into the tidal channel's 6-hour current: the ebb, against the mission's legs.
DEPARTURE = 18_000.0


def cli(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _mission() -> Mission:
    """Two legs east along y = -40 m in the tidal channel (0.3 m/s of flood or ebb there)."""
    scene = resolve_scene("tidal-channel")
    assert scene.origin is not None
    points = np.array([[20.0, -40.0, -6.0], [70.0, -40.0, -6.0], [120.0, -40.0, -6.0]])
    return Mission(points=points, frame=scene.origin, speed=0.5,
                   leg_speeds=np.array([0.3, 0.35]), departure_time=DEPARTURE,
                   vehicle="BlueROV2")


def _files(tmp_path):
    mission = _mission()
    files = {"plan": tmp_path / "m.plan", "geojson": tmp_path / "m.geojson",
             "csv": tmp_path / "m.csv", "waypoints": tmp_path / "m.waypoints"}
    files["plan"].write_text(dump_json(qgc_plan(mission)))
    files["geojson"].write_text(dump_json(geojson(mission, mission.points)))
    files["csv"].write_text(waypoints_csv(mission))
    files["waypoints"].write_text(qgc_wpl(mission))
    return files


def test_the_departure_and_vehicle_are_written_and_read_back(tmp_path):
    files = _files(tmp_path)
    plan = json.loads(files["plan"].read_text())
    assert plan[QGC_PLAN_KEY] == {"departure_time_s": DEPARTURE,
                                  "speed_through_water_m_s": 0.5, "vehicle": "BlueROV2"}
    # what QGroundControl's PlanMasterController::loadFromFile requires is all there, with
    # its types (JsonHelper::validateExternalQGCJsonFile, validateKeys): our key is extra
    assert isinstance(plan["groundStation"], str) and plan["fileType"] == "Plan"
    assert plan["version"] == 1
    assert all(isinstance(plan[k], dict) for k in ("mission", "geoFence", "rallyPoints"))
    path_feature = json.loads(files["geojson"].read_text())["features"][0]
    assert path_feature["geometry"]["type"] == "LineString"
    assert path_feature["properties"]["departure_time_s"] == DEPARTURE
    assert path_feature["properties"]["vehicle"] == "BlueROV2"
    with files["csv"].open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert float(rows[0]["field_time_s"]) == DEPARTURE
    for row in rows:  # the field time is the departure plus the time from it
        assert float(row["field_time_s"]) == pytest.approx(DEPARTURE + float(row["time_s"]),
                                                           abs=1e-9)
    assert float(rows[-1]["time_s"]) == pytest.approx(50.0 / 0.3 + 50.0 / 0.35)
    for fmt in ("plan", "geojson"):
        back = read_mission(files[fmt])
        assert back.departure_time == DEPARTURE and back.vehicle == "BlueROV2"
    wpl = read_mission(files["waypoints"])  # QGC WPL has no place for either
    assert wpl.departure_time is None and wpl.vehicle is None


@pytest.mark.slow
def test_fly_departs_at_the_missions_time_unless_told_otherwise(tmp_path, capsys):
    files = _files(tmp_path)
    code, out, err = cli(capsys, "fly", files["plan"], "--scene", "tidal-channel",
                         "--out", tmp_path / "default")
    assert code == 0, err
    assert f"BlueROV2, it2, departing at field time {DEPARTURE:g} s (the mission's " \
           "departure)" in out
    flown = json.loads((tmp_path / "default" / "flight.json").read_text())
    assert flown["start_time_s"] == DEPARTURE and flown["vehicle"] == "BlueROV2"
    code, out, _ = cli(capsys, "fly", files["plan"], "--scene", "tidal-channel",
                       "--start-time", "0", "--out", tmp_path / "told")
    assert code == 0 and "departing at field time 0 s (--start-time)" in out
    assert json.loads((tmp_path / "told" / "flight.json").read_text())["start_time_s"] == 0.0
    code, out, _ = cli(capsys, "fly", files["waypoints"], "--scene", "tidal-channel",
                       "--out", tmp_path / "wpl")
    assert code == 0 and "0 s (no departure recorded)" in out and "mUUV-WJ-1" in out
    # the library's default is the same flight as the departure given, and the departure
    # matters: at field time 0 the flood runs with the legs, at 18 000 s the ebb against them
    scene = resolve_scene("tidal-channel")
    by_default = uuvkit.fly(files["geojson"], scene=scene)
    given = uuvkit.fly(files["geojson"], scene=scene, start_time=DEPARTURE)
    at_zero = uuvkit.fly(files["geojson"], scene=scene, start_time=0.0)
    assert by_default.start_time_s == DEPARTURE and by_default.vehicle == "BlueROV2"
    np.testing.assert_array_equal(by_default.run.thrusts, given.run.thrusts)
    assert np.mean(np.abs(by_default.run.thrusts)) > 1.2 * np.mean(np.abs(
        at_zero.run.thrusts))


def test_a_bad_departure_or_vehicle_is_refused_in_one_line(tmp_path, capsys):
    files = _files(tmp_path)
    for block, field in (({"departure_time_s": "dawn"}, "uuvkit.departure_time_s"),
                         ({"vehicle": 7}, "uuvkit.vehicle"), ([], "uuvkit")):
        data = json.loads(files["plan"].read_text())
        data[QGC_PLAN_KEY] = block
        files["plan"].write_text(json.dumps(data))
        with pytest.raises(InvalidInputError, match=field.replace(".", r"\.")):
            read_mission(files["plan"])
        code, _, err = cli(capsys, "fly", files["plan"], "--scene", "tidal-channel",
                           "--out", tmp_path / "bad")
        assert code == 2 and len(err.splitlines()) == 1 and str(files["plan"]) in err
        assert field in err and not (tmp_path / "bad").exists()
