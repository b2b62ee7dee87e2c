"""uuvkit fly: LOS guidance in the compiled loop, checked against closed forms and the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import uuvkit
from uuvkit.cli.main import main
from uuvkit.export.formats import Mission, qgc_wpl
from uuvkit.guidance import los
from uuvkit.guidance.los import WaypointGuidance
from uuvkit.scene import Scene, preset
from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.simulation.flight import fly_route

ORIGIN = (54.33, 10.15)


def cli(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_the_compiled_guidance_step_is_the_plain_one():
    from uuvkit.simulation.kernels import los_row as compiled

    rng = np.random.default_rng(3)
    route = np.array([[0.0, 0.0, -5.0], [20.0, 0.0, -5.0], [20.0, 15.0, -8.0],
                      [0.0, 15.0, -8.0]])
    speeds = np.array([0.5, 0.3, 0.7])
    plain_memory, fast_memory = los.new_memory(0.0), los.new_memory(0.0)
    for _ in range(400):
        position = rng.uniform([-2, -2, -9], [22, 17, -4])
        a, b = np.empty(12), np.empty(12)
        done_a = los.los_row(position, route, speeds, 2.0, 1.5, 0.01, plain_memory, a)
        done_b = compiled(position, route, speeds, 2.0, 1.5, 0.01, fast_memory, b)
        assert done_a == done_b
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(plain_memory, fast_memory)


def test_guidance_switches_legs_at_the_circle_of_acceptance_and_steers_by_lookahead():
    route = np.array([[0.0, 0.0, -5.0], [10.0, 0.0, -5.0], [10.0, 10.0, -5.0]])
    speeds = np.array([0.5, 0.25])
    memory, row = los.new_memory(0.0), np.empty(12)
    # 1 m left of leg 0 with a 2 m lookahead: chi = alpha + atan(-e / Delta) (Fossen eq. 10.73)
    los.los_row(np.array([3.0, 1.0, -5.0]), route, speeds, 2.0, 1.0, 0.01, memory, row)
    assert memory[los.MEMORY_LEG] == 0
    assert row[5] == pytest.approx(math.atan2(-1.0, 2.0))
    np.testing.assert_allclose(row[6:9], [0.5, 0.0, 0.0])
    # the target moved V dt along the leg from its start
    np.testing.assert_allclose(row[:3], [0.005, 0.0, -5.0])
    # inside the 1 m circle round waypoint 1: leg 1 is active; the target stays continuous,
    # held at most Delta (along the legs) ahead of the vehicle's projection on leg 1
    memory[los.MEMORY_TARGET] = 9.999
    los.los_row(np.array([9.5, 0.5, -5.0]), route, speeds, 2.0, 1.0, 0.01, memory, row)
    assert memory[los.MEMORY_LEG] == 1 and memory[los.MEMORY_TARGET_LEG] == 1
    np.testing.assert_allclose(row[:3], [10.0, 0.004, -5.0], atol=1e-12)
    np.testing.assert_allclose(row[6:9], [0.0, 0.25, 0.0])
    for _ in range(2000):  # the vehicle stalls at (9.5, 0.5): the target stops Delta ahead
        los.los_row(np.array([9.5, 0.5, -5.0]), route, speeds, 2.0, 1.0, 0.01, memory, row)
    np.testing.assert_allclose(row[:3], [10.0, 2.5, -5.0])
    done = los.los_row(np.array([10.2, 9.3, -5.0]), route, speeds, 2.0, 1.0, 0.01, memory, row)
    assert done


def _open_scene(current: tuple[float, float, float] | None) -> Scene:
    return Scene(name="open water", start=(0.0, 0.0, -10.0), goal=(100.0, 0.0, -10.0),
                 bounds_min=(-20, -30, -40), bounds_max=(140, 30, 0),
                 current=None if current is None else CurrentField.constant(current))


@pytest.mark.parametrize("current", [None, (0.2, 0.0, 0.0), (-0.15, 0.1, 0.0)])
def test_a_straight_leg_arrives_when_the_closed_form_says(current):
    # BlueROV2 at a commanded 0.5 m/s over the ground on a 100 m leg: the circle of acceptance
    # (R = 2 m) is reached after (L - R) / V_g, plus the start from rest (a lag that settles)
    scene = _open_scene(current)
    guidance = WaypointGuidance(points=np.array([scene.start, scene.goal]),
                                ground_speeds=np.array([0.5]))
    result = fly_route(guidance, scene=scene, vehicle="BlueROV2", controller="it2")
    expected = (100.0 - guidance.acceptance) / 0.5
    assert result.arrived and result.success
    assert expected <= result.arrival_time_s <= expected + 3.0
    # the leg's speed was held against the current, on the line
    assert result.legs[0].held and result.legs[0].flown_m_s == pytest.approx(0.5, rel=0.03)
    assert result.cross_track_max_m < 0.1
    assert result.clearance_kind == "certified"
    # the track keeps at least 10 m from the bounds (y = +-30 m, z = -40..0 m)
    assert result.proven_min_margin_m == pytest.approx(10.0, abs=0.15)
    # the controller by its registered name, as the command line takes it (was "IT2Params")
    assert result.controller == "it2"
    from uuvkit.control.controllers import controller_name
    from uuvkit.simulation.tuning import shipped_params

    assert [controller_name(shipped_params(c, "BlueROV2")) for c in ("pid", "t1", "it2")] == [
        "pid", "t1", "it2"]
    assert controller_name(object()) == "object"


@pytest.fixture(scope="module")
def env3_plan():
    return uuvkit.plan("holed-wall", mode="robust", clearance=0.1, seed=1)


def _holed_wall_mission(tmp_path, plan, through_wall: bool):
    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    scene = preset("holed-wall")
    middle = [[3.0, -4.0, -12.0], [7.0, -4.0, -12.0]] if through_wall else []
    from uuvkit.export.mission import plan_mission

    points = np.array([scene.start, *middle, scene.goal]) if through_wall else \
        plan_mission(plan, "qgc-wpl", origin=ORIGIN).mission.points
    file = tmp_path / "mission.waypoints"
    file.write_text(qgc_wpl(Mission(points=points, frame=frame, speed=0.2)))
    return file


def test_fly_exits_0_on_a_clear_mission_1_through_a_wall_and_2_on_bad_input(env3_plan, tmp_path,
                                                                            capsys):
    good = _holed_wall_mission(tmp_path, env3_plan, through_wall=False)
    code, out, err = cli(capsys, "fly", good, "--scene", "holed-wall", "--origin",
                         "54.33,10.15", "--acceptance", "0.5", "--out", tmp_path / "good")
    assert code == 0, err
    assert "arrived after" in out and "certified margin" in out
    flight = json.loads((tmp_path / "good" / "flight.json").read_text())
    assert flight["format"] == "uuvkit.flight" and flight["success"] is True
    assert flight["clearance_kind"] == "certified" and flight["proven_min_margin_m"] > 0
    track = np.asarray(flight["track"]["position"])
    assert np.linalg.norm(track[0] - np.asarray(flight["waypoints"][0])) < 1e-9
    assert np.linalg.norm(track[-1] - np.asarray(flight["waypoints"][-1])) <= 0.5 + 1e-6
    bad_dir = tmp_path / "wall"
    bad_dir.mkdir()
    bad = _holed_wall_mission(bad_dir, env3_plan, through_wall=True)
    code, out, _ = cli(capsys, "fly", bad, "--scene", "holed-wall", "--origin", "54.33,10.15",
                       "--out", tmp_path / "bad")
    assert code == 1 and "does NOT keep" in out
    flight = json.loads((tmp_path / "bad" / "flight.json").read_text())
    assert flight["success"] is False and flight["measured_min_margin_m"] < 0
    # latitude and longitude swapped: every waypoint 5000 km off, refused in one line
    code, _, err = cli(capsys, "fly", good, "--scene", "holed-wall", "--origin",
                       "10.15,54.33", "--out", tmp_path / "swapped")
    assert code == 2 and len(err.splitlines()) == 1 and "outside the scene's bounds" in err
    assert not (tmp_path / "swapped").exists()


def test_the_three_formats_fly_the_same_legs(env3_plan, tmp_path):
    from uuvkit.export.mission import plan_mission

    plan = env3_plan
    arrivals = []
    for fmt in ("qgc-plan", "qgc-wpl", "geojson"):
        folder = tmp_path / fmt
        folder.mkdir()
        done = plan_mission(plan, fmt, origin=ORIGIN, speed=0.3).write(folder)
        result = uuvkit.fly(done.path, scene="holed-wall", origin=ORIGIN, acceptance=0.5)
        np.testing.assert_allclose(result.guidance.points, done.mission.points, atol=1e-6)
        np.testing.assert_allclose(result.guidance.ground_speeds, 0.3)
        arrivals.append(result.arrival_time_s)
    assert max(arrivals) - min(arrivals) < 0.02
