"""Meshes of the obstacles: closed, outward, on the true surface, with the exact polygon volume."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uuvkit.report.meshes import (
    TriangleMesh,
    annulus_slab_mesh,
    box_mesh,
    clip_line_to_box,
    orthonormal_frame,
    sphere_mesh,
)
from uuvkit.report.view3d import obstacle_mesh
from uuvkit.scene import scene_from_mapping

coordinate = st.floats(-20, 20, allow_nan=False)
vectors = st.tuples(coordinate, coordinate, coordinate)
axes = vectors.filter(lambda v: np.linalg.norm(v) > 1e-3)


def directed_edges(mesh: TriangleMesh) -> Counter[tuple[int, int]]:
    """Directed edges after merging vertices that coincide (to 1e-9 m)."""
    _, canonical = np.unique(np.round(mesh.vertices, 9), axis=0, return_inverse=True)
    t = canonical.ravel()[mesh.triangles]
    edges: Counter[tuple[int, int]] = Counter()
    for a, b, c in t:
        for u, v in ((a, b), (b, c), (c, a)):
            edges[(int(u), int(v))] += 1
    return edges


def assert_closed_and_oriented(mesh: TriangleMesh) -> None:
    """Every edge is used once in each direction: closed (watertight) and consistently wound."""
    edges = directed_edges(mesh)
    assert all(n == 1 for n in edges.values()), "an edge is used twice in the same direction"
    assert all((v, u) in edges for u, v in edges), "an edge has no opposite: the mesh is open"
    areas = np.linalg.norm(np.cross(
        mesh.vertices[mesh.triangles[:, 1]] - mesh.vertices[mesh.triangles[:, 0]],
        mesh.vertices[mesh.triangles[:, 2]] - mesh.vertices[mesh.triangles[:, 0]]), axis=1)
    assert areas.min() > 0.0, "zero-area triangle"


def polygon_area(radius: float, segments: int) -> float:
    """Area of the regular polygon inscribed in a circle: (S / 2) sin(2 pi / S) r^2."""
    return 0.5 * segments * np.sin(2 * np.pi / segments) * radius**2


@settings(max_examples=40, deadline=None)
@given(center=vectors, axis=axes, inner=st.floats(0.0, 3.0), width=st.floats(0.05, 5.0),
       half=st.floats(0.05, 10.0), segments=st.integers(3, 64))
def test_annulus_slab_is_closed_with_exact_prism_volume(center, axis, inner, width, half,
                                                        segments):
    inner = 0.0 if inner < 0.2 else inner
    outer = inner + width
    mesh = annulus_slab_mesh(center, axis, inner, outer, half, segments)
    assert_closed_and_oriented(mesh)
    expected = (polygon_area(outer, segments) - polygon_area(inner, segments)) * 2 * half
    assert mesh.signed_volume() == pytest.approx(expected, rel=1e-9)


@settings(max_examples=30, deadline=None)
@given(center=vectors, radius=st.floats(0.01, 30.0), segments=st.integers(4, 64))
def test_sphere_vertices_on_sphere_closed_and_volume_below_ball(center, radius, segments):
    mesh = sphere_mesh(center, radius, segments)
    assert_closed_and_oriented(mesh)
    distance = np.linalg.norm(mesh.vertices - np.asarray(center), axis=1)
    np.testing.assert_allclose(distance, radius, rtol=1e-12, atol=1e-12)
    ball = 4.0 / 3.0 * np.pi * radius**3
    # an inscribed polyhedron has less volume than the ball it is inscribed in
    assert 0.0 < mesh.signed_volume() < ball


def test_sphere_volume_converges_to_the_ball():
    errors = [1 - sphere_mesh((0, 0, 0), 1.0, s).signed_volume() / (4 / 3 * np.pi)
              for s in (8, 16, 32, 64, 128)]
    assert all(a > b > 0 for a, b in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 1.5e-3
    # second-order convergence: doubling the resolution divides the error by about 4
    assert errors[-2] / errors[-1] == pytest.approx(4.0, rel=0.05)


@given(lower=vectors, size=st.tuples(*[st.floats(0.01, 10.0)] * 3))
def test_box_mesh_corners_closed_and_volume(lower, size):
    upper = np.add(lower, size)
    mesh = box_mesh(lower, upper)
    assert_closed_and_oriented(mesh)
    assert mesh.signed_volume() == pytest.approx(float(np.prod(size)), rel=1e-9)
    corners = {tuple(np.where([i, j, k], upper, lower)) for i in (0, 1) for j in (0, 1)
               for k in (0, 1)}
    assert {tuple(v) for v in mesh.vertices} == corners


@given(axis=axes)
def test_orthonormal_frame_is_right_handed_with_axis_last(axis):
    u, v, a = orthonormal_frame(axis)
    frame = np.stack([u, v, a])
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(frame) == pytest.approx(1.0)
    np.testing.assert_allclose(a, np.asarray(axis) / np.linalg.norm(axis), atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(point=vectors, direction=axes)
@example(point=(19.999999999999996, 0.0, 6.0), direction=(1.0, 0.0, 1.0))  # grazes a corner
def test_clip_line_to_box_matches_brute_force(point, direction):
    lower, upper = np.array([-5.0, -3.0, -8.0]), np.array([6.0, 4.0, 1.0])
    unit = np.asarray(direction) / np.linalg.norm(direction)
    t = np.linspace(-80, 80, 160_001)  # step 1e-3
    xyz = np.asarray(point) + t[:, None] * unit
    inside = np.all((xyz >= lower) & (xyz <= upper), axis=1)
    span = clip_line_to_box(point, direction, lower, upper)
    if span is None:
        assert inside.sum() <= 1
    elif not inside.any():
        # a line grazing an edge or corner (x - z = 14 through (6, y, -8)) touches the box on
        # a span shorter than the samples' step: that span is a point on the box's surface
        assert span[1] - span[0] <= 2e-3
        touch = np.asarray(point) + 0.5 * (span[0] + span[1]) * unit
        assert np.all(touch >= lower - 1e-9) and np.all(touch <= upper + 1e-9)
    else:
        assert span[0] == pytest.approx(t[inside].min(), abs=2e-3)
        assert span[1] == pytest.approx(t[inside].max(), abs=2e-3)


def test_clip_line_parallel_outside_misses():
    assert clip_line_to_box((0, 0, 5), (1, 0, 0), (-1, -1, -1), (1, 1, 1)) is None
    assert clip_line_to_box((0, 0, 0), (0, 0, 2), (-1, -1, -1), (1, 1, 1)) == (-1.0, 1.0)


SCENE = {
    "name": "all-kinds",
    "start": [0.5, 0.5, -10.5],
    "goal": [10.0, 0.5, -10.5],
    "bounds": {"min": [0.0, -10.0, -20.0], "max": [11.0, 13.0, 0.0]},
    "obstacles": [
        {"type": "sphere", "center": [5.0, 5.0, -5.0], "radius": 1.2},
        {"type": "cylinder", "center": [3.0, 1.0, -10.0], "radius": 1.5, "axis": [0, 1, 1],
         "length": 4.0},
        {"type": "box", "min": [7.0, -6.0, -18.0], "max": [9.0, -4.0, -15.0]},
        {"type": "disk", "center": [4.75, 3.0, -8.5], "axis": [1.0, 0.0, 0.0],
         "thickness": 1.5, "radius": 10.0, "hole_radius": 0.5},
        {"type": "cylinder", "center": [7.5, -0.5, 0.0], "radius": 1.5},
    ],
}


def test_obstacle_meshes_lie_on_the_scene_packages_surfaces():
    """Independent oracle: uuvkit.scene's signed distance is 0 on every vertex we draw."""
    scene = scene_from_mapping(SCENE)
    lower, upper = SCENE["bounds"]["min"], SCENE["bounds"]["max"]
    for j, (mapping, obstacle) in enumerate(zip(SCENE["obstacles"], scene.obstacles,
                                                strict=True)):
        mesh = obstacle_mesh(mapping, lower, upper, f"obstacles[{j}]")
        assert mesh is not None
        assert_closed_and_oriented(mesh)
        sd = obstacle.signed_distance(mesh.vertices)
        if mapping["type"] == "cylinder" and "length" not in mapping:
            # the infinite cylinder is cut at the bounds: wall on the surface, caps inside
            assert sd.max() <= 1e-9
            z = mesh.vertices[:, 2]
            assert (z.min(), z.max()) == pytest.approx((lower[2], upper[2]))
            wall = np.isclose(np.hypot(mesh.vertices[:, 0] - 7.5, mesh.vertices[:, 1] + 0.5), 1.5)
            np.testing.assert_allclose(sd[wall], 0.0, atol=1e-9)
        else:
            np.testing.assert_allclose(sd, 0.0, atol=1e-9)


def test_infinite_cylinder_outside_the_bounds_is_not_drawn():
    far = {"type": "cylinder", "center": [50.0, 50.0, 0.0], "radius": 1.0}
    assert obstacle_mesh(far, [0, 0, 0], [1, 1, 1]) is None
