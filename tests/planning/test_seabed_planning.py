"""Planning over a seabed and around meshes (issue 15): certificates that catch grazing
between samples, compiled costs against their definitions, the example scenes end to end."""

from __future__ import annotations

import numpy as np
import pytest
from tests.scene.seabed_helpers import box_scene_toml, write_asc

from uuvkit.planning.certify import certify_curve
from uuvkit.planning.cost import PaperCost
from uuvkit.planning.graded import GradedCost, PlanningField
from uuvkit.scene import load_scene, resolve_scene


def _piling_scene(tmp_path, trimesh):
    piling = trimesh.creation.cylinder(radius=0.3, height=30.0, sections=32)
    piling.export(tmp_path / "piling.stl")
    x = np.arange(-30.0, 31.0, 1.0)
    write_asc(tmp_path / "flat.asc", x, x, np.full((x.size, x.size), -12.0))
    extra = ('[terrain]\nfile = "flat.asc"\n[[obstacles]]\ntype = "mesh"\nfile = "piling.stl"\n')
    return load_scene(box_scene_toml(tmp_path, extra=extra, start=(-20.0, 1.5, -5.0),
                                     goal=(20.0, 1.5, -5.0),
                                     bounds=((-25, -25, -15), (25, 25, 0))))


def _line(start, goal):
    return np.linspace(start, goal, 3)  # collinear knots: the spline is the segment


def test_certificate_catches_a_path_grazing_a_piling_between_samples(tmp_path, trimesh):
    scene = _piling_scene(tmp_path, trimesh)
    field = PlanningField(scene, 0.5)
    # a straight line passing 0.7 m from the piling's axis: 0.4 m from its surface, inside the
    # 0.5 m clearance over less than 0.6 m of its 40 m
    graze = _line((-20.0, 0.7, -5.0), (20.0, 0.7, -5.0))
    samples = np.column_stack([np.arange(-19.5, 20.0, 2.0), np.full(20, 0.7), np.full(20, -5.0)])
    # 20 samples 2 m apart that happen to miss the piling
    assert np.all(field(samples) > 0)
    assert not certify_curve(graze, field).clear
    clear = _line((-20.0, 0.3 + 0.5 + 0.1, -5.0), (20.0, 0.9, -5.0))
    certificate = certify_curve(clear, field)
    assert certificate.clear and certificate.lower_bound > 0.0


def test_certificate_catches_a_path_grazing_the_seabed_between_samples(tmp_path):
    x = np.arange(-30.0, 31.0, 1.0)
    z = np.full((x.size, x.size), -12.0)
    z[:, 30] = -9.3  # a 1 m wide ridge along y at x = 0: 2.7 m high, its crest at -9.3
    write_asc(tmp_path / "ridge.asc", x, x, z)
    scene = load_scene(box_scene_toml(tmp_path, extra='[terrain]\nfile = "ridge.asc"\n',
                                      start=(-20.5, 0.0, -9.5), goal=(19.5, 0.0, -9.5),
                                      bounds=((-25, -25, -15), (25, 25, 0))))
    field = PlanningField(scene, 0.0)
    low = _line((-20.5, 0.0, -9.5), (19.5, 0.0, -9.5))
    # 41 samples 1 m apart fall on x = -20.5, ..., 19.5: never on the crest at x = 0
    assert np.all(field(np.linspace(low[0], low[-1], 41)) > 0)
    assert not certify_curve(low, field).clear
    # 0.8 m above the crest: the bound there is 0.8 / sqrt(1 + 2.7^2) = 0.28 m (slope 2.7)
    high = _line((-20.5, 0.0, -8.5), (19.5, 0.0, -8.5))
    assert certify_curve(high, field, margin=0.2).clear


def test_costs_with_solids_match_their_definitions(tmp_path, trimesh):
    scene = _piling_scene(tmp_path, trimesh)
    cost = PaperCost(scene, n_control_points=3, samples=40)
    lower, upper = cost.bounds
    X = np.random.default_rng(0).uniform(lower, upper, (300, lower.size))
    X[:100, 2::3] = -5.0  # many candidates at the piling's depth, above the seabed
    lengths, counts = cost.parts(X)
    assert np.allclose(cost(X), cost.reference(X), rtol=1e-12)
    assert 0 < np.count_nonzero(counts) < X.shape[0]
    graded = GradedCost(PlanningField(scene, 0.5), n_control_points=3, samples=40, margin=0.1)
    fast, slow = graded.parts(X[:40]), graded.reference_parts(X[:40])
    assert np.allclose(fast[0], slow[0]) and np.allclose(fast[1], slow[1], atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["harbour", "ridge-crossing"])
def test_example_scenes_plan_and_certify(name, request):
    from uuvkit.planning.robust import plan_robust

    if name == "harbour":  # its pilings and hull are mesh files, read by trimesh
        request.getfixturevalue("trimesh")
    scene = resolve_scene(name)
    result = plan_robust(scene, seed=0)
    assert result.collision_free and result.robust.roadmap.found
    field = PlanningField(scene, 0.0)
    assert certify_curve(result.knots, field).clear  # checked again from scratch
    straight = float(np.linalg.norm(np.subtract(scene.goal, scene.start)))
    assert straight <= result.length <= 1.2 * straight


@pytest.mark.slow
def test_paper_mode_plans_in_the_harbour(trimesh):
    from uuvkit import plan
    from uuvkit.optimize import Budget

    result = plan(resolve_scene("harbour"), mode="paper", seed=0,
                  budget=Budget(max_evaluations=4000))
    assert np.isfinite(result.cost) and result.length > 100.0


def test_roadmap_says_when_it_found_no_route(tmp_path, trimesh):
    from uuvkit.planning.seeding import RoadmapOptions, roadmap_search

    wall = trimesh.creation.box(extents=(1.0, 60.0, 40.0))  # a wall across the whole box
    wall.export(tmp_path / "wall.stl")
    scene = load_scene(box_scene_toml(tmp_path, extra='[[obstacles]]\ntype = "mesh"\n'
                                      'file = "wall.stl"\n'))
    result = roadmap_search(PlanningField(scene, 0.0), RoadmapOptions(cells=500, max_cells=4000))
    assert result.route is None and result.attempts == 2
    assert "found no route" in result.message
