"""PlanResult.to_json / from_json: the path.json format (version 2: typed records only), read
back by its own stage, and the version-1 layout (figures at the top level) still read."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from uuvkit.errors import InvalidInputError
from uuvkit.optimize import Budget
from uuvkit.planning import PlanResult, plan
from uuvkit.planning.path_json import TOP_LEVEL
from uuvkit.planning.records import (
    Certification,
    PlannedVehicle,
    RobustReport,
    Travel,
    record_from_json,
    record_to_json,
)
from uuvkit.scene import preset, scene_to_mapping

VERSION1 = Path(__file__).parent / "data" / "path_v1.json"


@pytest.fixture(scope="module")
def planned() -> PlanResult:
    return plan("two-cylinders", algorithm="ica", budget=Budget.iterations(20), population=20,
                seed=3)


def test_a_written_path_reads_back_field_for_field(planned: PlanResult) -> None:
    doc = json.loads(json.dumps(planned.to_json()))  # through JSON text, as path.json is
    back = PlanResult.from_json(doc)
    for name in ("algorithm", "seed", "mode", "iterations", "nfev", "cost", "length",
                 "certification", "vehicle", "status", "message", "wall_time_s"):
        assert getattr(back, name) == getattr(planned, name), name
    for name in ("control_points", "knots", "samples", "history", "empires_history"):
        np.testing.assert_array_equal(getattr(back, name), getattr(planned, name))
    assert scene_to_mapping(back.scene) == scene_to_mapping(planned.scene)
    assert back.to_json() == doc


def test_path_json_has_only_typed_top_level_keys(planned: PlanResult) -> None:
    doc = planned.to_json()
    assert set(doc) == {"format", "version", *TOP_LEVEL} and doc["version"] == 2
    # the certified distance is written for readers: the scene's clearance + the extra one
    cert = doc["certification"]
    assert cert["certified_distance_m"] == cert["scene_clearance_m"] + cert["extra_clearance_m"]
    with pytest.raises(InvalidInputError) as info:
        PlanResult.from_json({**doc, "note": "mine"}, source="p.json")
    assert (info.value.source, info.value.field) == ("p.json", "note")
    assert "unknown field" in info.value.problem
    doc["certification"] = {**cert, "clearance": 1.0}
    with pytest.raises(InvalidInputError, match="unknown field") as info:
        PlanResult.from_json(doc)
    assert info.value.field == "certification.clearance"


def test_the_plans_vehicle_and_speed_are_recorded(planned: PlanResult) -> None:
    # no speed given: the default vehicle at its own cruise speed
    assert planned.vehicle == PlannedVehicle(name="mUUV-WJ-1", cruise_speed_m_s=0.2,
                                             speed_through_water_m_s=0.2)
    blue = plan("two-cylinders", budget=Budget.iterations(2), population=6, vehicle="BlueROV2")
    assert (blue.vehicle.name, blue.vehicle.speed_through_water_m_s) == ("BlueROV2", 0.5)
    fast = plan("two-cylinders", budget=Budget.iterations(2), population=6, vehicle="BlueROV2",
                speed=0.8)
    assert fast.vehicle.speed_through_water_m_s == 0.8 == fast.speed_through_water_m_s
    assert fast.travel.travel_time_s == pytest.approx(fast.length / 0.8, rel=1e-6)


def test_a_trimmed_path_reads_with_unknown_figures_as_nan() -> None:
    knots = [[0.5, 0.5, -10.5], [2.0, 1.0, -10.0], [3.0, 1.0, -10.0]]
    back = PlanResult.from_json({"format": "uuvkit.path", "knots": knots, "note": "mine",
                                 "scene": scene_to_mapping(preset("open-water"))})
    np.testing.assert_array_equal(back.control_points, [[2.0, 1.0, -10.0]])
    assert back.samples.shape == (0, 3) and back.history.shape == (0,)
    assert math.isnan(back.cost) and back.collision_free is False and back.nfev == 0
    assert back.travel is None and back.robust is None and back.vehicle is None
    assert math.isnan(back.certification.measured_min_margin_m)


def test_a_version1_file_reads_into_the_records() -> None:
    """A robust time plan written before the records (its figures at the top level)."""
    old = json.loads(VERSION1.read_text())
    assert "version" in old and old["version"] == 1 and "clearance_lower_bound" in old
    back = PlanResult.from_json(old, source=str(VERSION1))
    cert = back.certification
    assert cert.certified is old["collision_free"] is True
    assert (cert.scene_clearance_m, cert.extra_clearance_m) == (0.1, old["clearance"])
    assert cert.certified_distance_m == pytest.approx(0.3)
    assert cert.proven_min_margin_m == old["clearance_lower_bound"]
    assert cert.measured_min_margin_m == old["min_clearance"]
    travel = back.travel
    assert travel.travel_time_s == old["travel_time_s"] == back.travel_time_s
    assert travel.energy_J == old["energy_J"] and travel.drag_power_W == old["drag_power_W"]
    assert travel.shortest_path_travel_time_s == old["shortest_path_travel_time_s"]
    np.testing.assert_array_equal(travel.ground_speed_profile.ground_speed_m_s,
                                  old["ground_speed_profile"]["ground_speed_m_s"])
    assert back.vehicle.name == "BlueROV2" and back.vehicle.speed_through_water_m_s == 0.5
    report = back.robust
    assert report.winner == old["winner"] and report.roadmap.cells == old["roadmap"]["cells"]
    assert report.smoothness.max_curvature == old["max_curvature"]
    assert len(report.candidates) == len(old["candidates"]) == old["restarts"]
    assert report.candidates[0].proven_min_margin_m == old["candidates"][0]["lower_bound"]
    np.testing.assert_array_equal(report.shortest_path.knots, old["shortest_path"]["knots"])
    # written again it is a version-2 document that reads back the same
    again = PlanResult.from_json(json.loads(json.dumps(back.to_json())))
    assert again.to_json() == back.to_json()


def test_records_round_trip_and_refuse_a_mistyped_field() -> None:
    cert = Certification(certified=True, scene_clearance_m=0.5, extra_clearance_m=0.2,
                         proven_min_margin_m=None, measured_min_margin_m=0.3)
    assert record_from_json(Certification, record_to_json(cert), name="c") == cert
    with pytest.raises(InvalidInputError, match="must be a number") as info:
        record_from_json(Certification, {**record_to_json(cert), "extra_clearance_m": "0.2"},
                         name="certification", source="p.json")
    assert info.value.field == "certification.extra_clearance_m"
    with pytest.raises(InvalidInputError, match="missing") as info:
        record_from_json(Travel, {"speed_through_water_m_s": 0.5}, name="travel")
    assert info.value.field == "travel.start_time_s"
    with pytest.raises(InvalidInputError, match="must be an object"):
        record_from_json(RobustReport, [1, 2], name="robust")


@pytest.mark.parametrize(("change", "field", "problem"), [
    ({"format": "uuvkit.track"}, "format", "not a uuvkit path.json"),
    ({"knots": [[0, 0, 0]]}, "knots", "at least two finite"),
    ({"knots": [[0, 0, "a"], [1, 1, 1]]}, "knots", "malformed"),
    ({"samples": [[0, 0]]}, "samples", "finite [x, y, z]"),
    ({"seed": 1.5}, "seed", "must be an integer"),
    ({"version": 7}, "version", "must be 1 or 2"),
    ({"mode": "fast"}, "mode", "'paper', 'robust', 'survey'"),
])
def test_a_bad_document_names_the_field_and_the_file(planned, change, field, problem) -> None:
    doc = {**planned.to_json(), **change}
    with pytest.raises(InvalidInputError) as info:
        PlanResult.from_json(doc, source="p.json")
    assert (info.value.source, info.value.field) == ("p.json", field)
    assert problem in info.value.problem


def test_a_bad_scene_is_named_under_scene(planned: PlanResult) -> None:
    doc = planned.to_json()
    doc["scene"] = {**doc["scene"], "start": [0, 0]}
    with pytest.raises(InvalidInputError) as info:
        PlanResult.from_json(doc, source="p.json")
    assert info.value.source == "p.json" and info.value.field == "scene.start"
    del doc["scene"]
    with pytest.raises(InvalidInputError, match="scene: missing"):
        PlanResult.from_json(doc)
