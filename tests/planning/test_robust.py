"""Robust planning mode end to end: near-shortest against independent oracles, certified, smooth.

Oracles: the straight line (env 1); for vertical cylinders unbounded in z with start and goal at
one depth, the planar shortest path among discs, by a visibility graph over circumscribed
polygons (an upper bound within 2e-4 of the truth); for a holed wall, the convex problem
min |S - p1| + |p1 - p2| + |p2 - G| over p1, p2 in the hole's entry and exit discs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.sparse.csgraph import dijkstra

from uuvkit.errors import InfeasibleError, ParameterError
from uuvkit.planning import plan
from uuvkit.planning.robust import RobustOptions, smoothness
from uuvkit.planning.spline import SplinePath
from uuvkit.scene import Box, Cylinder, Disk, Scene, Sphere, preset

START, GOAL = (0.5, 0.5, -10.5), (10.0, 0.5, -10.5)
BOUNDS = dict(bounds_min=(0.0, -10.0, -20.0), bounds_max=(11.0, 13.0, 0.0))


def discs_shortest(start, goal, discs, sides: int = 180) -> float:
    """Planar shortest path from start to goal (2-D) avoiding open discs ``(cx, cy, r)``."""
    angles = 2 * np.pi * np.arange(sides) / sides
    nodes = [np.asarray(start, float), np.asarray(goal, float)]
    for cx, cy, r in discs:  # polygon vertices whose edges are tangent to the circle
        ring = r / math.cos(math.pi / sides) * (1 + 1e-12)
        nodes.extend(np.column_stack([cx + ring * np.cos(angles), cy + ring * np.sin(angles)]))
    points = np.vstack(nodes)
    a, b = points[:, None, :], points[None, :, :]
    ok = np.ones((len(points), len(points)), dtype=bool)
    for cx, cy, r in discs:
        c = np.array([cx, cy])
        ab = b - a
        t = np.clip(np.sum((c - a) * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=2), 1e-300),
                    0, 1)
        nearest = a + t[..., None] * ab
        ok &= np.linalg.norm(nearest - c, axis=2) >= r
    weights = np.where(ok, np.linalg.norm(b - a, axis=2), 0.0)
    return float(dijkstra(weights, indices=0)[1])


def holed_wall_shortest(start, goal, disk: Disk) -> float:
    """Shortest path from start to goal through the hole of a wall ``disk`` (convex problem)."""
    center, axis = np.asarray(disk.center, float), np.asarray(disk.axis, float)
    axis = axis / np.linalg.norm(axis)
    u = np.cross(axis, [0.0, 0.0, 1.0] if abs(axis[2]) < 0.9 else [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    entry, exit_ = center - axis * disk.thickness / 2, center + axis * disk.thickness / 2
    if np.dot(np.asarray(start) - center, axis) > 0:
        entry, exit_ = exit_, entry
    s, g = np.asarray(start, float), np.asarray(goal, float)

    def points(z):
        return entry + z[0] * u + z[1] * v, exit_ + z[2] * u + z[3] * v

    def length(z):
        p1, p2 = points(z)
        return np.linalg.norm(s - p1) + np.linalg.norm(p1 - p2) + np.linalg.norm(p2 - g)

    r2 = disk.hole_radius**2
    result = minimize(length, np.zeros(4), method="SLSQP", options={"ftol": 1e-12},
                      constraints=[{"type": "ineq", "fun": lambda z: r2 - z[0]**2 - z[1]**2},
                                   {"type": "ineq", "fun": lambda z: r2 - z[2]**2 - z[3]**2}])
    return float(result.fun)


def check_certified(result, scene: Scene, clearance: float) -> None:
    """The result says certified, and an independent dense check agrees."""
    assert result.collision_free
    assert result.certification.proven_min_margin_m >= clearance
    path = SplinePath(result.knots)
    points = path.position(np.linspace(0.0, 1.0, 40001))
    assert np.min(scene.signed_distance(points)) > clearance
    assert np.all(scene.inside_bounds(points))
    assert result.certification.measured_min_margin_m > 0.0
    assert result.success and result.certification.certified_distance_m == clearance


def forest() -> Scene:
    return Scene(name="forest", start=START, goal=GOAL, obstacles=(
        Cylinder((2.5, 0.2, 0.0), 0.8), Cylinder((4.5, 1.4, 0.0), 0.9),
        Cylinder((5.2, -0.6, 0.0), 0.7), Cylinder((7.5, 0.6, 0.0), 1.0),
        Cylinder((8.6, -1.5, 0.0), 0.6)), **BOUNDS)


def tilted_wall() -> Scene:
    return Scene(name="tilted", start=START, goal=GOAL, obstacles=(
        Disk((5.0, 2.0, -9.0), (1.0, 0.3, -0.2), 0.8, 40.0, 0.6),), **BOUNDS)


def mixed() -> Scene:
    return Scene(name="mixed", start=START, goal=GOAL, obstacles=(
        Sphere((2.5, 0.5, -10.3), 1.0), Box((6.5, -1.5, -12.0), (7.3, 2.5, -9.0)),
        Disk((4.5, 1.0, -9.5), (1.0, 0.2, 0.1), 0.4, 15.0, 0.7),
        Cylinder((8.8, 0.5, -10.5), 0.5, axis=(0.0, 1.0, 0.0), length=3.0),
        Cylinder((1.5, 3.0, -5.0), 0.7), Sphere((9.0, -3.0, -14.0), 1.5)), **BOUNDS)


def two_walls() -> Scene:
    return Scene(name="two-walls", start=START, goal=GOAL, obstacles=(
        Disk((3.5, 2.0, -9.0), (1.0, 0.0, 0.0), 0.5, 30.0, 0.5),
        Disk((7.0, -1.5, -12.0), (1.0, 0.1, 0.0), 0.5, 30.0, 0.5)), **BOUNDS)


def test_oracles_agree_with_the_known_preset_figures():
    # shortest paths: env 2 about 10.02 (visibility graph), env 3 about 11.17 (docs/robust.md)
    env2 = discs_shortest((0.5, 0.5), (10.0, 0.5), [(3.0, 1.0, 1.5), (7.5, -0.5, 1.5)])
    assert env2 == pytest.approx(10.02, abs=0.01)
    env3 = holed_wall_shortest(START, GOAL, preset("env3").obstacles[0])
    assert env3 == pytest.approx(11.17, abs=0.01)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_robust_mode_finds_the_hole_of_env3(seed):
    scene = preset("env3")
    result = plan(scene, mode="robust", seed=seed)
    shortest = holed_wall_shortest(START, GOAL, scene.obstacles[0])
    assert shortest - 1e-6 <= result.length <= 11.28
    assert result.length <= 1.01 * shortest
    check_certified(result, scene, 0.0)
    # it really goes through the hole: where it crosses the wall's mid-plane
    k = np.linspace(0, 1, 20001)
    points = result.path().position(k)
    mid = points[np.argmin(np.abs(points[:, 0] - 4.75))]
    assert np.hypot(mid[1] - 3.0, mid[2] + 8.5) < 0.5


@pytest.mark.parametrize("name, target", [("env1", 9.60), ("env2", 10.12)])
def test_robust_mode_meets_the_targets_of_env1_and_env2(name, target):
    scene = preset(name)
    for seed in (0, 7):
        result = plan(scene, mode="robust", seed=seed, algorithm="pso")
        assert result.length <= target
        assert result.algorithm == "pso" and result.nfev <= 3000
        check_certified(result, scene, 0.0)
    if name == "env1":
        assert result.length == pytest.approx(9.5, abs=1e-6)
    else:
        shortest = discs_shortest((0.5, 0.5), (10.0, 0.5), [(3.0, 1.0, 1.5), (7.5, -0.5, 1.5)])
        assert shortest - 1e-4 <= result.length <= 1.01 * shortest


@pytest.mark.parametrize("clearance", [0.1, 0.3])
def test_clearance_is_certified_and_respected(clearance):
    for name in ("env2", "env3"):
        scene = preset(name)
        result = plan(scene, mode="robust", clearance=clearance)
        check_certified(result, scene, clearance)
        assert result.certification.measured_min_margin_m > clearance
        assert result.certification.extra_clearance_m == clearance


def test_user_scene_forest_of_cylinders_is_near_its_planar_shortest_path():
    scene = forest()
    result = plan(scene, mode="robust")
    discs = [(o.center[0], o.center[1], o.radius) for o in scene.obstacles]
    shortest = discs_shortest(START[:2], GOAL[:2], discs)
    check_certified(result, scene, 0.0)
    assert shortest - 1e-4 <= result.length <= 1.01 * shortest


def test_user_scene_tilted_holed_wall_is_near_its_shortest_path():
    scene = tilted_wall()
    result = plan(scene, mode="robust", control_points=5)
    shortest = holed_wall_shortest(START, GOAL, scene.obstacles[0])
    check_certified(result, scene, 0.0)
    assert shortest - 1e-6 <= result.length <= 1.01 * shortest


@pytest.mark.parametrize("make", [mixed, two_walls])
@pytest.mark.parametrize("clearance", [0.0, 0.1])
def test_user_scenes_with_several_obstacle_types_are_certified(make, clearance):
    scene = make()
    result = plan(scene, mode="robust", clearance=clearance)
    check_certified(result, scene, clearance)
    straight = float(np.linalg.norm(np.subtract(GOAL, START)))
    assert straight < result.length < 1.5 * straight


def test_smoothness_report():
    result = plan(preset("env3"), mode="robust")
    report = result.robust.smoothness
    path = result.path()
    k = np.linspace(0, 1, 100001)
    assert report.max_curvature == pytest.approx(np.max(path.curvature(k)), rel=1e-3)
    assert report.max_turn_rate == pytest.approx(0.2 * report.max_curvature)
    assert report.turn_speed_m_s == 0.2
    assert report.max_curvature < 2.0  # no near-cusp at the hole's rim
    # a parabola y = x^2 / 2 run at constant speed in x (three knots: the spline is exactly it)
    # has its largest curvature, 1, at the vertex
    parabola = np.array([[-1.0, 0.5, 0.0], [0.0, 0.0, 0.0], [1.0, 0.5, 0.0]])
    report = smoothness(parabola)
    assert report.max_curvature == pytest.approx(1.0, rel=1e-12)
    assert report.max_curvature_parameter == pytest.approx(0.5)
    assert report.min_turn_radius == pytest.approx(1.0)
    line = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]])
    assert smoothness(line).max_curvature == 0.0
    assert smoothness(line).min_turn_radius is None


def test_robust_result_is_reproducible_and_json_ready():
    import json

    a = plan(preset("env2"), mode="robust", seed=3)
    b = plan(preset("env2"), mode="robust", seed=3)
    np.testing.assert_array_equal(a.knots, b.knots)
    text = json.dumps(a.to_json(), allow_nan=False)
    assert '"mode": "robust"' in text


def test_infeasible_and_invalid_requests_are_refused():
    # the margin is kept from obstacles, not from the bounds (the start is 0.5 m from x = 0)
    assert plan(preset("env1"), mode="robust", clearance=0.6).collision_free
    scene = Scene(name="tight", start=START, goal=GOAL,
                  obstacles=(Sphere((1.5, 0.5, -10.5), 0.8),), **BOUNDS)
    with pytest.raises(InfeasibleError, match="start"):
        plan(scene, mode="robust", clearance=0.3)
    with pytest.raises(ParameterError, match="clearance"):
        plan(preset("env1"), mode="robust", clearance=-1.0)
    with pytest.raises(ParameterError, match="internal_margin"):
        RobustOptions(internal_margin=0.0)


def test_plan_says_it_certified_at_the_scene_clearance_plus_the_option(capsys, tmp_path) -> None:
    """A scene's clearance is part of its field and --clearance adds to it: the line names the
    sum, and every sample of the written path is that far from the sphere (analytic)."""
    import json

    from uuvkit.cli.main import main

    scene = tmp_path / "ball.toml"
    scene.write_text('name = "ball"\nstart = [0.0, 0.0, -5.0]\ngoal = [10.0, 0.0, -5.0]\n'
                     'clearance = 0.3\n[bounds]\nmin = [-1.0, -5.0, -10.0]\n'
                     'max = [11.0, 5.0, 0.0]\n[[obstacles]]\ntype = "sphere"\n'
                     'center = [5.0, 0.0, -5.0]\nradius = 1.0\n')
    out = tmp_path / "out"
    assert main(["plan", str(scene), "--mode", "robust", "--clearance", "0.2", "--out",
                 str(out), "--no-figures"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert ("collision-free (certified) at 0.5 m from every obstacle (scene clearance 0.3 m + "
            "extra clearance (--clearance) 0.2 m); proven margin >= ") in line
    assert "measured margin" in line and "beyond the scene clearance 0.3 m" in line
    samples = np.asarray(json.loads((out / "path.json").read_text())["samples"])
    gap = np.linalg.norm(samples - [5.0, 0.0, -5.0], axis=1) - 1.0
    assert gap.min() >= 0.5
