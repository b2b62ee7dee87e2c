"""``uuvkit view``: reading path.json / track.json / folders, and one-line errors (exit 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from uuvkit.cli.main import main
from uuvkit.errors import InvalidInputError
from uuvkit.optimize import Budget
from uuvkit.report.results import read_result, read_results
from uuvkit.scene import preset, scene_to_mapping

SCENE = {
    "name": "one-sphere",
    "start": [0.0, 0.0, -5.0],
    "goal": [10.0, 0.0, -5.0],
    "bounds": {"min": [-1.0, -5.0, -10.0], "max": [11.0, 5.0, 0.0]},
    "obstacles": [{"type": "sphere", "center": [5.0, 2.0, -5.0], "radius": 1.0}],
}
SAMPLES = [[0.0, 0.0, -5.0], [5.0, -1.0, -5.0], [10.0, 0.0, -5.0]]


def write(path, obj) -> str:
    path.write_text(json.dumps(obj))
    return str(path)


def path_json(tmp_path, **changes):
    data = {"scene": SCENE, "algorithm": "ica", "seed": 3, "cost": 10.2, "samples": SAMPLES,
            "control_points": [[5.0, -1.0, -5.0]], "history": [11.0, 10.2]}
    data.update(changes)
    return write(tmp_path / "path.json", data)


def test_path_json_gives_path_points_and_summary(tmp_path):
    view = read_result(path_json(tmp_path))
    assert view.scene == SCENE
    np.testing.assert_array_equal(view.paths["ica path"], SAMPLES)
    np.testing.assert_array_equal(view.points["ica path control points"], [[5.0, -1.0, -5.0]])
    assert dict(view.summary) == {"algorithm": "ica", "seed": 3, "cost": 10.2}


def test_preset_name_is_resolved_by_the_scene_package(tmp_path):
    view = read_result(path_json(tmp_path, scene="env3"))
    assert view.scene == scene_to_mapping(preset("holed-wall"))
    with pytest.raises(InvalidInputError, match="unknown preset") as info:
        read_result(path_json(tmp_path, scene="env9"))
    assert info.value.field == "scene" and info.value.source.endswith("path.json")


def test_track_json_inline_and_from_sibling_csv(tmp_path):
    track = {"scene": SCENE, "controller": "IT2FLC", "path_samples": SAMPLES,
             "trajectory": [[0, 0, -5], [1, 0.1, -5.1]]}
    view = read_result(write(tmp_path / "track.json", track))
    np.testing.assert_array_equal(view.paths["planned path"], SAMPLES)
    np.testing.assert_array_equal(view.trajectories["IT2FLC"], [[0, 0, -5], [1, 0.1, -5.1]])
    del track["trajectory"]
    (tmp_path / "trajectory.csv").write_text("t,x,y,z,roll\n0,0,0,-5,0\n0.01,0.5,0.25,-5.5,0\n")
    view = read_result(write(tmp_path / "track.json", track))
    np.testing.assert_array_equal(view.trajectories["IT2FLC"], [[0, 0, -5], [0.5, 0.25, -5.5]])
    assert view.sources[-1].endswith("trajectory.csv")


def test_folder_merges_results_on_the_same_scene(tmp_path):
    path_json(tmp_path)
    write(tmp_path / "track.json", {"scene": SCENE, "controller": "PID",
                                    "path_samples": SAMPLES, "trajectory": SAMPLES})
    write(tmp_path / "settings.json", {"runs": 3})  # not a result: ignored
    other = dict(SCENE, name="other")
    write(tmp_path / "zz.json", {"scene": other, "samples": SAMPLES})
    views = read_results(tmp_path)
    assert [v.name for v in views] == ["one-sphere", "other"]
    assert set(views[0].paths) == {"ica path", "planned path"}
    assert set(views[0].trajectories) == {"PID"}
    assert ("path.cost", 10.2) in views[0].summary and ("track.controller", "PID") in \
        views[0].summary


@pytest.mark.parametrize(
    ("content", "field", "message"),
    [
        ('{"scene": "env1", "samples": [[0, 0, 0], [1, 2]]}', "samples[1]", "3 numbers"),
        ('{"scene": "env1", "samples": [[0, 0, 0], [1, 2, true]]}', "samples[1][2]", "number"),
        ('{"scene": "env1", "samples": [[0, 0, 0]]}', "samples", "at least 2"),
        ('{"samples": [[0, 0, 0], [1, 1, 1]]}', "scene", "missing"),
        ('{"scene": 3, "samples": [[0, 0, 0], [1, 1, 1]]}', "scene", "preset name"),
        ('{"scene": {"name": "x"}, "samples": [[0, 0, 0], [1, 1, 1]]}', "scene.bounds",
         "missing"),
        ('{"runs": 25, "table": []}', "samples", "not a path.json"),
        ('[1, 2]', None, "JSON object"),
        ('{"format": "uuvkit.table6", "samples": []}', "format", "not a result"),
        ('{"format": "uuvkit.path", "scene": "env1"}', "samples", "missing"),
        ('{"scene": "env1", "path_samples": [[0, 0, 0], [1, 1, 1]]}', "trajectory",
         "trajectory.csv"),
        ('{"scene": "env1", "samples": [[0, 0, 0], [1, 1, 1]], "samples": []}', None,
         "duplicated key"),
        ('{"scene": "env1", "samples": [[0, 0, NaN], [1, 1, 1]]}', None, "NaN"),
        ('{"scene": "env1", "samples": [[0, 0, 0], [1, 1, 1]', None, "malformed JSON"),
    ],
)
def test_cli_bad_input_is_one_line_naming_file_and_field(tmp_path, capsys, content, field,
                                                         message):
    result = tmp_path / "result.json"
    result.write_text(content)
    assert main(["view", str(result)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith(f"uuvkit: {result}: ")
    if field is not None:
        assert f": {field}: " in err
    assert message in err
    assert not (tmp_path / "view.html").exists()


def test_cli_bad_trajectory_csv_names_row_and_column(tmp_path, capsys):
    write(tmp_path / "track.json", {"scene": SCENE, "path_samples": SAMPLES})
    (tmp_path / "trajectory.csv").write_text("t,x,y,z\n0,0,0,-5\n0.1,1,nan,-5\n")
    assert main(["view", str(tmp_path / "track.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"uuvkit: {tmp_path / 'trajectory.csv'}: row 2 column y: must be a finite "
                   "number, got 'nan'")
    (tmp_path / "trajectory.csv").write_text("t,x,y\n0,0,0\n1,1,1\n")
    assert main(["view", str(tmp_path / "track.json")]) == 2
    assert "column z: needs columns x, y, z" in capsys.readouterr().err


def test_cli_missing_result_and_empty_folder(tmp_path, capsys):
    assert main(["view", str(tmp_path / "nothing.json")]) == 2
    assert capsys.readouterr().err.strip() == f"uuvkit: {tmp_path / 'nothing.json'}: file or " \
        "folder not found"
    assert main(["view", str(tmp_path)]) == 2
    assert "no path.json or track.json" in capsys.readouterr().err


def test_cli_writes_page_beside_result_or_to_out(tmp_path, capsys, monkeypatch):
    result = path_json(tmp_path)
    assert main(["view", result]) == 0
    page = tmp_path / "view.html"
    assert capsys.readouterr().out.strip() == f"wrote {page}"
    text = page.read_text()
    assert "<div class=\"uuvkit-view fill\" id=\"view-1\"" in text and "one-sphere" in text
    opened = []
    monkeypatch.setattr("webbrowser.open", lambda url: opened.append(url) or True)
    out = tmp_path / "pages" / "mine.html"
    assert main(["view", str(tmp_path), "--out", str(out), "--open"]) == 0
    assert out.is_file() and opened == [out.resolve().as_uri()]


def test_reads_what_the_planner_writes(tmp_path):
    import uuvkit
    from uuvkit.io import atomic_write_json

    result = uuvkit.plan("two-cylinders", budget=Budget.iterations(3), population=10, seed=2)
    atomic_write_json(tmp_path / "path.json", result.to_json())
    view = read_result(tmp_path / "path.json")
    assert view.name == "two-cylinders"
    # named for what planned it: the paper mode's optimiser
    np.testing.assert_allclose(view.paths[f"{result.algorithm} path"], result.samples)
    np.testing.assert_allclose(view.points[f"{result.algorithm} path control points"],
                               result.control_points)
    assert ("length", result.length) in view.summary
