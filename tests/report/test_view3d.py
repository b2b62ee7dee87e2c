"""The plotly figure of a scene: what it draws, where, and what it refuses."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uuvkit.errors import InvalidInputError, SceneError
from uuvkit.report.view3d import decimate, scene_figure

SCENE = {
    "name": "mixed",
    "start": [0.5, 0.5, -10.5],
    "goal": [10.0, 0.5, -10.5],
    "bounds": {"min": [0.0, -10.0, -20.0], "max": [11.0, 13.0, 0.0]},
    "obstacles": [
        {"type": "cylinder", "center": [3.0, 1.0, 0.0], "radius": 1.5},
        {"type": "sphere", "center": [7.0, 2.0, -12.0], "radius": 1.0},
        {"type": "box", "min": [8.0, -3.0, -15.0], "max": [9.0, -2.0, -14.0]},
        {"type": "disk", "center": [4.75, 3.0, -8.5], "axis": [1.0, 0.0, 0.0],
         "thickness": 1.5, "radius": 10.0, "hole_radius": 0.5},
        {"type": "cylinder", "center": [50.0, 50.0, 0.0], "radius": 1.0},  # outside: not drawn
    ],
}


def traces_of(figure, kind):
    return [t for t in figure.data if t.type == kind]


def test_figure_draws_obstacles_paths_trajectories_start_goal():
    path = np.column_stack([np.linspace(0.5, 10, 30), np.full(30, 0.5), np.full(30, -10.5)])
    trajectory = path + [0.0, 0.1, -0.05]
    figure = scene_figure(SCENE, {"ICA": path}, {"IT2FLC": trajectory},
                          {"control points": path[::10]})
    meshes = traces_of(figure, "mesh3d")
    assert len(meshes) == 4
    assert [m.showlegend for m in meshes] == [True, False, False, False]  # one legend entry
    assert all(m.legendgroup == "obstacles" for m in meshes)
    assert "radius 1.5 m, infinite" in meshes[0].hovertemplate
    assert "hole radius 0.5 m" in meshes[3].hovertemplate
    lines = {t.name: t for t in traces_of(figure, "scatter3d")}
    # drawn in float32 (half the page size): 1e-7 relative, 0.06 mm at 600 m
    np.testing.assert_allclose(np.column_stack([lines["ICA"].x, lines["ICA"].y,
                                                lines["ICA"].z]), path, rtol=1e-6)
    assert lines["ICA"].line.dash == "solid" and lines["IT2FLC"].line.dash == "dash"
    np.testing.assert_allclose(lines["IT2FLC"].z, trajectory[:, 2], rtol=1e-6)
    assert (lines["start"].x[0], lines["start"].y[0], lines["start"].z[0]) == (0.5, 0.5, -10.5)
    assert (lines["goal"].x[0], lines["goal"].z[0]) == (10.0, -10.5)
    assert len(lines["control points"].x) == 3 and lines["control points"].mode == "markers"
    # true proportions: 11 x 23 x 20 m bounds are tall already, no exaggeration
    assert figure.layout.scene.aspectmode == "manual"
    ratio = figure.layout.scene.aspectratio
    assert (ratio.x, ratio.y, ratio.z) == pytest.approx((11.0 / 23.0, 1.0, 20.0 / 23.0))
    assert figure.layout.title.text == "mixed"
    # the bounds box: 12 edges, each 2 points and a break
    bounds = lines["bounds"]
    assert len(bounds.x) == 36
    xs = {x for x in bounds.x if x is not None}
    assert xs == {0.0, 11.0}


def test_infinite_cylinder_spans_the_bounds_height():
    mesh = traces_of(scene_figure(SCENE), "mesh3d")[0]
    assert (min(mesh.z), max(mesh.z)) == pytest.approx((-20.0, 0.0))
    radial = np.hypot(np.asarray(mesh.x) - 3.0, np.asarray(mesh.y) - 1.0)
    assert radial.max() == pytest.approx(1.5)


def test_figure_does_not_change_its_inputs():
    scene = copy.deepcopy(SCENE)
    path = np.zeros((5, 3))
    path[:, 0] = np.arange(5)
    before = path.copy()
    scene_figure(scene, {"p": path})
    assert scene == SCENE
    np.testing.assert_array_equal(path, before)


@pytest.mark.parametrize(
    ("change", "field", "message"),
    [
        (lambda s: s["obstacles"][1].pop("radius"), "obstacles[1].radius", "missing"),
        (lambda s: s["obstacles"][1].update(radius=-1), "obstacles[1].radius", "> 0"),
        (lambda s: s["obstacles"][0].update(type="cone"), "obstacles[0].type", "unknown"),
        (lambda s: s["obstacles"][3].update(hole_radius=10.0), "obstacles[3].hole_radius",
         "< radius"),
        (lambda s: s["obstacles"][3].update(axis=[0, 0, 0]), "obstacles[3].axis", "zero"),
        (lambda s: s["obstacles"][2].update(max=[8.0, 0.0, 0.0]), "obstacles[2].max", "> min"),
        (lambda s: s["bounds"].update(max=[11.0, 13.0, -30.0]), "bounds.max", "bounds.min"),
        (lambda s: s.update(start=[0.5, "a", 1.0]), "start[1]", "number"),
        (lambda s: s.update(goal=[0.5, 1.0]), "goal", "3 numbers"),
        (lambda s: s.pop("bounds"), "bounds", "missing"),
    ],
)
def test_bad_scene_names_the_field(change, field, message):
    scene = copy.deepcopy(SCENE)
    change(scene)
    with pytest.raises(SceneError, match=message) as info:
        scene_figure(scene)
    assert info.value.field == field


def test_bad_path_names_the_path():
    with pytest.raises(InvalidInputError, match="finite") as info:
        scene_figure(SCENE, {"ICA": [[0, 0, 0], [1, float("nan"), 0]]})
    assert info.value.field == "path 'ICA'[1][1]"
    with pytest.raises(InvalidInputError, match="at least 2") as info:
        scene_figure(SCENE, trajectories={"PID": [[0, 0, 0]]})
    assert info.value.field == "trajectory 'PID'"


@given(n=st.integers(1, 3000), max_points=st.integers(2, 500))
def test_decimate_keeps_ends_order_and_limit(n, max_points):
    points = np.column_stack([np.arange(n), np.zeros(n), np.zeros(n)]).astype(float)
    kept = decimate(points, max_points)
    assert kept[0, 0] == 0 and kept[-1, 0] == n - 1
    assert np.all(np.diff(kept[:, 0]) > 0)
    if n <= max_points:
        np.testing.assert_array_equal(kept, points)
    else:
        assert len(kept) <= max_points
        # evenly thinned: no gap more than twice the ideal spacing
        assert np.diff(kept[:, 0]).max() <= 2 * (n - 1) / (max_points - 1) + 1


def test_the_chart_draws_the_current_as_arrows_coloured_by_speed():
    from uuvkit.report.chart import chart_figure
    from uuvkit.scene import resolve_scene, scene_to_mapping

    scene = resolve_scene("tidal-channel")
    mapping = scene_to_mapping(scene)
    path = np.array([scene.start, scene.goal], dtype=float)
    figure = chart_figure(mapping, {"fastest path": path})
    arrows = [t for t in figure.data if t.name and t.name.startswith("current at z")]
    assert len(arrows) == 1
    arrow = arrows[0]
    assert arrow.marker.symbol == "arrow" and arrow.marker.showscale
    assert arrow.marker.colorbar.title.text == "current (m/s)"
    points = np.column_stack([arrow.x, arrow.y, np.full(len(arrow.x), path[0, 2])])
    velocity = np.asarray(scene.current.velocity(points, 0.0))[:, :2]
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    assert len(points) >= 100 and np.allclose(arrow.marker.color, speed, rtol=1e-6)
    assert arrow.marker.cmin == 0.0 and arrow.marker.cmax == pytest.approx(speed.max())
    # each arrow points downstream: its angle is clockwise from north (plotly's markers)
    heading = np.radians(np.asarray(arrow.marker.angle, dtype=float))
    unit = velocity / speed[:, None]
    assert np.allclose(np.column_stack([np.sin(heading), np.cos(heading)]), unit, atol=1e-5)
    # a scene without a current has no arrows
    still = chart_figure(scene_to_mapping(resolve_scene("harbour")), {"p": path})
    assert not [t for t in still.data if t.name and t.name.startswith("current")]
