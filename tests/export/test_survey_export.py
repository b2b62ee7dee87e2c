"""A survey path exported (issue 24): a waypoint at each line's ends, the camera switched on at
its start and off at its end (MAV_CMD_DO_SET_CAM_TRIGG_DIST), read back from the written file;
a mission over --max-items refused in one line; the path.json read back whole."""

from __future__ import annotations

import json

import numpy as np
import pytest
from tests.hardening.hardening_helpers import run_cli
from tests.planning.survey_helpers import flat, survey_scene

import uuvkit
from uuvkit.export.mission import plan_mission
from uuvkit.planning.result import PlanResult

ORIGIN = (54.0, 10.0)
AREA = "5,5 45,5 45,30 5,30"


@pytest.fixture(scope="module")
def surveyed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("survey")
    scene = survey_scene(folder, flat(15.0))
    result = uuvkit.survey(scene, AREA, altitude=3.0, fov=70.0, angle=0)
    path = folder / "path.json"
    path.write_text(json.dumps(result.path.to_json()))
    return result, path


def test_camera_is_triggered_from_each_line_start_to_its_end(surveyed, tmp_path):
    result, _ = surveyed
    done = plan_mission(result.path, "qgc-plan", origin=ORIGIN).write(tmp_path)
    items = json.loads(done.path.read_text())["mission"]["items"]
    camera = 206  # MAV_CMD_DO_SET_CAM_TRIGG_DIST in pymavlink's dialect
    from uuvkit.export.formats import mavlink

    assert int(mavlink().MAV_CMD_DO_SET_CAM_TRIGG_DIST) == camera
    lines = result.path.survey.lines
    triggers = [(n, item["params"][0]) for n, item in enumerate(items)
                if item["command"] == camera]
    assert len(triggers) == 2 * len(lines) == 2 * result.lines
    distances = [d for _, d in triggers]
    assert distances == [result.spacing_m, 0.0] * len(lines)
    frame = done.mission.frame
    for (n, _), end in zip(triggers, [p for line in lines for p in (line.start, line.end)],
                           strict=True):
        # the camera item follows its waypoint (after a speed item, if any: both are DO items
        # ArduPilot runs on reaching that waypoint)
        waypoint = next(items[k] for k in range(n - 1, -1, -1) if items[k]["command"] == 16)
        assert all(items[k]["command"] in (178, camera) for k in range(items.index(waypoint)
                                                                           + 1, n))
        lat, lon, alt = waypoint["params"][4:7]
        x, y, z = frame.from_geodetic(lat, lon, 0.0)
        # the waypoint is the line's end (certified legs may push it off by the tolerance)
        assert np.hypot(float(x) - end[0], float(y) - end[1]) <= 0.5 + 1e-6
        assert abs(alt - end[2]) <= 0.5 + 1e-6


def test_more_items_than_the_limit_is_refused_in_one_line(surveyed, tmp_path, capsys):
    _, path = surveyed
    run = run_cli(capsys, "export", path, "--format", "qgc-plan", "--origin", "54,10",
                  "--max-items", "10", "--out", tmp_path / "out")
    assert run.code == 2 and len(run.err_lines) == 1
    assert "--max-items" in run.err and "more than 10" in run.err
    assert not (tmp_path / "out").exists()


def test_the_survey_path_reads_back_whole(surveyed):
    result, path = surveyed
    back = PlanResult.from_json(json.loads(path.read_text()), source=str(path))
    assert str(back.mode) == "survey" and back.collision_free
    assert back.survey is not None and len(back.survey.lines) == result.lines
    np.testing.assert_array_equal(back.knots, result.path.knots)
    assert back.survey.coverage == result.coverage
    np.testing.assert_array_equal(back.survey.lines[3].end, result.path.survey.lines[3].end)
