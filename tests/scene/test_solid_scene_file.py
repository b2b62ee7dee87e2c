"""A new solid kind in a scene FILE (issue 26): registered in one line (and its view in one
more), the toy floor of ``toy_solid.py`` is read from a scene's ``[toy_floor]`` table, planned
through (robust mode, certified), written to path.json and read back, drawn in the 3-D view;
an unknown table is refused with one line naming the file and the table.
"""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest
import toy_solid

import uuvkit
from uuvkit.errors import SceneError, UnknownKindError
from uuvkit.planning.result import PlanResult
from uuvkit.report.solid_views import SOLID_VIEWS, SolidView, register_solid_view
from uuvkit.scene import load_scene, save_scene, scene_to_mapping
from uuvkit.scene.solids import SOLIDS, SolidKind, register_solid
from uuvkit.scene.tables import SceneTable

FLOOR = -6.0
SCENE = textwrap.dedent(f"""\
    name = "toy-floor-scene"
    start = [-8.0, 0.0, -5.5]
    goal = [8.0, 0.0, -5.5]
    clearance = 0.25

    [bounds]
    min = [-10.0, -10.0, -10.0]
    max = [10.0, 10.0, 0.0]

    [toy_floor]
    height = {FLOOR}

    [[obstacles]]
    type = "sphere"
    center = [0.0, 0.0, -4.5]
    radius = 1.5
    """)


@pytest.fixture
def toy_kind():
    """The toy kind and its view, each registered in one line, removed afterwards (the view
    line is optional: without it the kind is drawn by its level set)."""
    register_solid(toy_solid.KIND, SolidKind(compiled=toy_solid.CompiledFloor, distance=toy_solid.floor_min, collision=toy_solid.floor_mark, order=0, table=SceneTable(key="toy_floor", read=toy_solid.floor_from_table, write=toy_solid.floor_to_table)))  # noqa: E501 - the one line
    register_solid_view(toy_solid.KIND, SolidView(traces=toy_solid.floor_traces))
    yield
    SOLIDS.unregister(toy_solid.KIND)
    SOLID_VIEWS.unregister(toy_solid.KIND)


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "floor.toml"
    path.write_text(SCENE)
    return path


def _sphere(points: np.ndarray) -> np.ndarray:
    return np.linalg.norm(points - [0.0, 0.0, -4.5], axis=-1) - 1.5


def test_the_toy_table_is_read_into_the_scene_and_its_field(toy_kind, scene_file) -> None:
    scene = load_scene(scene_file)
    assert scene.layers == (toy_solid.ToyFloor(height=FLOOR),)
    points = np.random.default_rng(3).uniform(-10.0, 0.0, size=(2000, 3))
    expected = np.minimum(_sphere(points), points[:, 2] - FLOOR) - 0.25
    np.testing.assert_allclose(scene.signed_distance(points), expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(scene.collides(points), expected < 0.0)
    # the scene file written back and read again gives the same scene
    again = load_scene(save_scene(scene, scene_file.with_name("again.toml")))
    assert again == scene
    assert scene_to_mapping(scene)["toy_floor"] == {"height": FLOOR}


def test_scene_check_names_the_layer_and_show_prints_its_table(toy_kind, scene_file) -> None:
    from click.testing import CliRunner

    from uuvkit.cli.main import cli

    checked = CliRunner().invoke(cli, ["scene", "check", str(scene_file)])
    assert checked.exit_code == 0, checked.output
    assert "  layers[0]: toy-floor: toy floor\n" in checked.output
    shown = CliRunner().invoke(cli, ["scene", "show", str(scene_file)])
    assert shown.exit_code == 0, shown.output
    assert f"[toy_floor]\nheight = {FLOOR}\n" in shown.output


def test_a_start_in_the_toy_floor_is_refused_naming_it(toy_kind, scene_file) -> None:
    scene_file.write_text(SCENE.replace("[-8.0, 0.0, -5.5]", "[-8.0, 0.0, -5.9]"))
    with pytest.raises(SceneError, match=r"floor\.toml: start: inside the toy floor: distance "
                                         r"-0\.15 m \(clearance 0\.25 m included\)"):
        load_scene(scene_file)


def test_a_plan_through_the_toy_floor_is_certified_and_its_path_json_reads_back(
        toy_kind, scene_file, tmp_path) -> None:
    result = uuvkit.plan(str(scene_file), mode="robust", seed=0)
    assert result.certification.certified
    # the shortest way past the sphere is under it (0.75 m down, against 1.4 m aside), which
    # the floor closes: the path goes beside the sphere, clear of the floor ...
    assert result.certification.measured_min_margin_m >= 0.0
    assert np.min(result.samples[:, 2]) >= FLOOR + 0.25 - 1e-6
    assert np.max(np.abs(result.samples[:, 1])) > 1.0
    np.testing.assert_array_less(-1e-6, np.minimum(_sphere(result.samples),
                                                   result.samples[:, 2] - FLOOR) - 0.25)
    # ... where the same scene without the floor is passed under
    open_scene = scene_file.with_name("open.toml")
    open_scene.write_text(SCENE.replace(f"[toy_floor]\nheight = {FLOOR}\n", ""))
    assert np.min(uuvkit.plan(str(open_scene), mode="robust", seed=0).samples[:, 2]) < -6.25
    path = tmp_path / "path.json"
    uuvkit.io.atomic_write_json(path, result.to_json())
    document = json.loads(path.read_text())
    assert document["scene"]["toy_floor"] == {"height": FLOOR}
    back = PlanResult.from_json(document, source=str(path))
    assert back.scene == result.scene
    assert back.scene.layers == (toy_solid.ToyFloor(height=FLOOR),)
    np.testing.assert_array_equal(back.knots, result.knots)
    # the scene read back is the same field: the toy's kernels through the compiled field
    np.testing.assert_array_equal(back.scene.field()(result.samples),
                                  result.scene.field()(result.samples))


def test_the_toy_is_drawn_by_its_view_and_without_one_by_its_level_set(toy_kind,
                                                                       scene_file) -> None:
    from uuvkit.report.solid_views import LEVEL_SET_NODES, solid_view
    from uuvkit.report.view3d import scene_figure

    mapping = scene_to_mapping(load_scene(scene_file))
    (floor,) = [t for t in scene_figure(mapping).data if t.name == "toy floor"]
    assert floor.type == "surface"
    np.testing.assert_array_equal(np.asarray(floor.z), [[FLOOR, FLOOR], [FLOOR, FLOOR]])
    SOLID_VIEWS.unregister(toy_solid.KIND)
    try:
        # the one solid line alone: drawn as the zero level set of its distance field
        (level,) = [t for t in scene_figure(mapping).data if t.name == "toy floor"]
        assert level.type == "isosurface" and level.isomin == level.isomax == 0.0
        z, value = np.asarray(level.z), np.asarray(level.value)
        assert z.size == value.size == LEVEL_SET_NODES ** 3
        np.testing.assert_allclose(value, z - FLOOR)  # the floor's distance, by hand
        # a kind that is not a solid at all is still refused
        ghost = type("Ghost", (), {"solid_kind": "ghost", "label": "ghost"})()
        with pytest.raises(UnknownKindError, match="'ghost'"):
            solid_view(ghost)
    finally:
        register_solid_view(toy_solid.KIND, SolidView(traces=toy_solid.floor_traces))


def test_an_unknown_table_is_refused_in_one_line_naming_file_and_table(scene_file) -> None:
    assert toy_solid.KIND not in SOLIDS  # no fixture: the kind is not registered
    with pytest.raises(SceneError) as info:
        load_scene(scene_file)
    message = str(info.value)
    assert "\n" not in message
    assert message == (f"{scene_file}: toy_floor: unknown table; a scene's tables are "
                       "bounds, origin, terrain, current, obstacles")


def test_a_table_key_cannot_be_taken_twice(toy_kind) -> None:
    table = SceneTable(key="terrain", read=toy_solid.floor_from_table,
                       write=toy_solid.floor_to_table)
    with pytest.raises(UnknownKindError, match="table key 'terrain' is taken by terrain"):
        register_solid("another", SolidKind(compiled=toy_solid.CompiledFloor,
                                            distance=toy_solid.floor_min,
                                            collision=toy_solid.floor_mark, order=0,
                                            table=table))
    with pytest.raises(UnknownKindError, match="taken by the scene itself"):
        register_solid("another", SolidKind(compiled=toy_solid.CompiledFloor,
                                            distance=toy_solid.floor_min,
                                            collision=toy_solid.floor_mark, order=0,
                                            table=SceneTable(key="bounds", read="x:y",
                                                             write="x:y")))
    assert "another" not in SOLIDS
