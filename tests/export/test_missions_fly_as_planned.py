"""Issue 22's done-when: the tidal-channel time plan exported, read back, re-timed and flown;
the harbour mission carries its vehicle's speed."""

from __future__ import annotations

import json

import numpy as np
import pytest

import uuvkit
from uuvkit.export.formats import read_mission
from uuvkit.export.mission import export_mission, mission_points


@pytest.mark.slow
def test_the_tidal_channel_time_plan_flies_as_planned(tmp_path):
    plan = uuvkit.plan("tidal-channel", mode="robust", objective="time", speed=0.5,
                       vehicle="BlueROV2", seed=0)
    assert plan.travel_time_s is not None and plan.shortest_path_travel_time_s is not None
    done = export_mission(plan, "qgc-plan", tmp_path)
    document = json.loads(done.path.read_text())
    assert document["mission"]["cruiseSpeed"] == 0.5  # the BlueROV2's speed through the water
    # the departure the leg speeds assume and the vehicle travel with the mission
    assert document["uuvkit"]["departure_time_s"] == plan.travel.start_time_s
    back = read_mission(done.path)
    assert back.departure_time == plan.travel.start_time_s and back.vehicle == "BlueROV2"
    points = mission_points(back, plan.scene, None, str(done.path))
    speeds = back.leg_speeds(0.5)
    # straight-leg re-timing in the plan's current: each leg at its commanded ground speed,
    # which the vehicle can hold there (at most 5 % over its speed through the water)
    times = np.concatenate([[plan.travel.start_time_s], plan.travel.start_time_s + np.cumsum(
        np.linalg.norm(np.diff(points, axis=0), axis=1) / speeds)])
    for k in range(points.shape[0] - 1):
        a, b = points[k], points[k + 1]
        u = (b - a) / np.linalg.norm(b - a)
        f = np.linspace(0.0, 1.0, 11)
        water = plan.scene.current.velocity(a + f[:, None] * (b - a),
                                            times[k] + f * (times[k + 1] - times[k]))
        assert np.max(np.linalg.norm(speeds[k] * u - water, axis=1)) <= 0.5 * 1.05 + 0.02
    retimed = times[-1] - times[0]
    assert retimed == pytest.approx(plan.travel_time_s, rel=0.05)
    assert retimed < plan.shortest_path_travel_time_s
    # flown with the vehicle and departure the file records
    flight = uuvkit.fly(done.path, scene=plan.scene, planned_time=plan.travel_time_s)
    assert flight.vehicle == "BlueROV2" and flight.start_time_s == plan.travel.start_time_s
    assert flight.success and flight.clearance_kind == "certified"
    assert flight.proven_min_margin_m is not None and flight.proven_min_margin_m >= 0.0
    assert flight.arrival_time_s == pytest.approx(plan.travel_time_s, rel=0.05)


@pytest.mark.slow
def test_the_harbour_mission_for_bluerov2_heavy_cruises_at_its_speed(tmp_path):
    plan = uuvkit.plan("harbour", mode="robust", clearance=0.5, seed=1, vehicle="BlueROV2-Heavy")
    done = export_mission(plan, "qgc-plan", tmp_path)
    assert json.loads(done.path.read_text())["mission"]["cruiseSpeed"] == 0.5
