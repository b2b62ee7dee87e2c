"""The BVH over many primitives (issue 15, scale) against the brute-force loop over all of them:
the same distances and the same collision decisions, its boxes holding their primitives, and the
small scenes (the paper's) left on the loop."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.scene import Box, Cylinder, Disk, Scene, Sphere, kernels, preset
from uuvkit.scene.primitives.index import INDEX_MIN, bounding_boxes
from uuvkit.scene.scene_field import _pack

RNG = np.random.default_rng(2015)
LOWER, UPPER = np.array([0.0, 0.0, -20.0]), np.array([40.0, 30.0, 0.0])


def _unit(v):
    return tuple(np.asarray(v) / np.linalg.norm(v))


def _obstacles(n: int):
    out = []
    for k in range(n):
        c = tuple(RNG.uniform(LOWER, UPPER))
        kind = k % 5
        if kind == 0:
            out.append(Sphere(center=c, radius=float(RNG.uniform(0.2, 1.5))))
        elif kind == 1:
            h = RNG.uniform(0.1, 1.0, 3)
            out.append(Box(min=tuple(np.subtract(c, h)), max=tuple(np.add(c, h))))
        elif kind == 2:
            out.append(Cylinder(center=c, radius=float(RNG.uniform(0.1, 0.6)),
                                axis=_unit(RNG.normal(size=3)),
                                length=float(RNG.uniform(0.5, 4.0))))
        elif kind == 3:
            out.append(Disk(center=c, axis=_unit(RNG.normal(size=3)),
                            thickness=float(RNG.uniform(0.05, 0.4)), radius=1.2,
                            hole_radius=float(RNG.choice([0.0, 0.5]))))
        else:  # axis along a grid axis: zero components times the half length
            out.append(Cylinder(center=c, radius=0.3, axis=(0.0, 1.0, 0.0), length=2.0))
    # two infinite cylinders: no finite box, they stay in the loop
    out.append(Cylinder(center=(5.0, 5.0, -10.0), radius=0.5))
    out.append(Cylinder(center=(20.0, 5.0, -10.0), radius=0.4, axis=_unit((1.0, 1.0, 0.2))))
    return tuple(out)


@pytest.fixture(scope="module")
def scene_and_points():
    scene = Scene(name="many", start=(0.5, 0.5, -0.5), goal=(39.5, 29.5, -19.5),
                  bounds_min=tuple(LOWER), bounds_max=tuple(UPPER),
                  obstacles=_obstacles(3 * INDEX_MIN), clearance=0.1)
    points = RNG.uniform(LOWER - 1.0, UPPER + 1.0, (20000, 3))
    # points at the surfaces too: centres of the spheres moved out to their radius
    spheres = [o for o in scene.obstacles if isinstance(o, Sphere)]
    direction = RNG.normal(size=(len(spheres), 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    radius = np.array([s.radius for s in spheres]) * (1.0 + RNG.choice([-1e-9, 1e-9],
                                                                       len(spheres)))
    surface = np.array([s.center for s in spheres]) + direction * radius[:, None]
    return scene, np.concatenate([points, surface])


def test_large_scenes_are_indexed_and_the_paper_scenes_are_not(scene_and_points):
    scene, _ = scene_and_points
    compiled = scene.packed()
    assert [s.kind for s in compiled.solids] == ["primitives"]
    assert compiled.codes.size == 2  # the two infinite cylinders
    for name in ("env1", "env2", "env3"):
        packed = preset(name).packed()
        assert packed.solids == () and packed.codes.size == len(preset(name).obstacles)


def _loop(scene: Scene):
    """The scene's compiled field with every primitive in the loop (no index)."""
    codes, params = _pack(scene.obstacles)
    return scene.packed()._replace(codes=codes, params=params, solids=())


def test_indexed_distances_equal_the_loop(scene_and_points):
    scene, points = scene_and_points
    for extra in (0.0, 0.4):
        field = scene.field(clearance=extra)
        loop = kernels.field_distance(_loop(scene)._replace(clearance=0.1 + extra), points)
        assert np.array_equal(field(points), loop)
        assert np.allclose(field.signed_distance(points), loop, rtol=0, atol=1e-12)
    unbounded = scene.field(bounds=False)
    loop = kernels.field_distance(_loop(scene)._replace(box=False), points)
    assert np.array_equal(unbounded(points), loop)
    assert np.any(loop < 0.0) and np.any(loop > 0.0)


def test_indexed_collisions_equal_the_loop(scene_and_points):
    scene, points = scene_and_points
    for clearance in (0.0, 0.1, 0.7):
        packed = scene.packed()._replace(clearance=clearance)
        hit = kernels.collides(packed, points)
        assert np.array_equal(hit, kernels.collides(_loop(scene)._replace(clearance=clearance),
                                                    points))
        assert 0.02 < np.mean(hit) < 0.9


def test_paper_and_graded_costs_equal_the_loop(scene_and_points):
    from uuvkit.planning.cost import PaperCost
    from uuvkit.planning.graded import GradedCost, PlanningField
    from uuvkit.planning.graded_kernels import length_and_penetration
    from uuvkit.planning.spline import sample_planes

    scene, _ = scene_and_points
    cost = PaperCost(scene, n_control_points=4, samples=60)
    lower, upper = cost.bounds
    X = RNG.uniform(lower, upper, (300, lower.size))
    lengths, counts = cost.parts(X)
    loop = _loop(scene)
    planes = sample_planes(X.reshape(300, 4, 3), scene.start, scene.goal, 60)
    ref_lengths, ref_counts = kernels.polyline_length_and_collisions(
        planes, loop.codes, loop.params, loop.clearance, loop.lower, loop.upper)
    assert np.array_equal(counts, ref_counts) and np.allclose(lengths, ref_lengths, rtol=1e-14)
    assert np.any(counts > 0) and np.any(counts == 0)
    graded = GradedCost(PlanningField(scene, 0.2), n_control_points=4, samples=60, margin=0.05)
    _, penalties = graded.parts(X)
    _, ref = length_and_penetration(planes, loop.codes, loop.params, loop.clearance + 0.2,
                                    loop.lower, loop.upper, 0.05)
    assert np.allclose(penalties, ref, rtol=1e-12, atol=0)


def test_bounding_boxes_hold_their_primitives(scene_and_points):
    scene, _ = scene_and_points
    codes, params = _pack(scene.obstacles)
    lower, upper = bounding_boxes(codes, params)
    for k, obstacle in enumerate(scene.obstacles[: 5 * 20]):
        # points inside the primitive lie inside its box: sample around the box and check
        box_lo, box_hi = lower[k], upper[k]
        span = box_hi - box_lo
        p = RNG.uniform(box_lo - 0.3 * span, box_hi + 0.3 * span, (4000, 3))
        inside = obstacle.signed_distance(p) < 0.0
        assert np.any(inside)
        assert np.all((p[inside] >= box_lo) & (p[inside] <= box_hi))
        # and the box is tight: its faces are touched (within 2 % of its size)
        near = p[obstacle.signed_distance(p) < 0.02 * span.max()]
        assert np.all(near.min(axis=0) < box_lo + 0.1 * span)
