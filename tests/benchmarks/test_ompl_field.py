"""The OMPL baseline's validity adapters (benchmarks/ompl_field.py) against analytic distances
and uuvkit's own certifier, without OMPL: a motion they accept is proven clear, a graze between
samples is refused, and near-touching segments are still accepted."""

from __future__ import annotations

import numpy as np
from benchmarks.ompl_field import certify_polyline_legs, segment_clear, state_valid
from tests.scene.seabed_helpers import box_scene_toml, write_asc

from uuvkit.export.waypoints import certify_leg, segment_distances
from uuvkit.planning.graded import PlanningField
from uuvkit.scene import Scene, Sphere, load_scene

RADIUS, CLEARANCE, HALF = 1.0, 0.2, 5.0


def _sphere_field() -> PlanningField:
    scene = Scene(name="ball", start=(-4.0, 0.0, 0.0), goal=(4.0, 0.0, 0.0),
                  bounds_min=(-HALF,) * 3, bounds_max=(HALF,) * 3,
                  obstacles=(Sphere(center=(0.0, 0.0, 0.0), radius=RADIUS),),
                  clearance=CLEARANCE)
    return PlanningField(scene, 0.0)


def _oracle(a: np.ndarray, b: np.ndarray) -> float:
    """The least field value along a-b, exactly: the sphere's grown surface and the box (the
    inside-box gap is concave, so its minimum along a segment is at an end)."""
    ball = float(segment_distances(np.zeros((1, 3)), a, b)[0]) - RADIUS - CLEARANCE
    box = min(HALF - float(np.max(np.abs(a))), HALF - float(np.max(np.abs(b))))
    return min(ball, box)


def test_segments_accepted_are_clear_and_clear_ones_are_accepted_as_the_certifier_does():
    field = _sphere_field()
    rng = np.random.default_rng(0)
    ends = rng.uniform(-3.0, 3.0, (300, 2, 3))
    ends = ends[np.all(np.linalg.norm(ends, axis=2) > RADIUS + CLEARANCE, axis=1)]
    verdicts = {"accepted": 0, "refused": 0}
    for a, b in ends:
        exact = _oracle(a, b)
        ok = segment_clear(a, b, field, 1.0)
        if ok:
            assert exact > 0.0  # sound: never accepts a segment that enters the clearance
        if abs(exact) > 1e-3:
            assert ok == (exact > 0.0)  # complete away from touching
            assert ok == certify_leg(a, b, field)[0]  # uuvkit's certifier agrees
        verdicts["accepted" if ok else "refused"] += 1
    assert min(verdicts.values()) > 30  # both kinds were exercised


def test_a_graze_between_samples_is_refused_and_a_near_miss_accepted_only_with_splits():
    field = _sphere_field()
    surface = RADIUS + CLEARANCE
    # samples 1 m apart at x = -3.5 ... 3.5 all lie outside the grown sphere, yet the segment
    # passes 5 cm inside it at x = 0
    graze = np.array([-3.5, surface - 0.05, 0.0]), np.array([3.5, surface - 0.05, 0.0])
    samples = np.linspace(*graze, 8)
    assert all(state_valid(p, field) for p in samples)
    assert not segment_clear(*graze, field, 1.0, spacing=1.0)
    assert not certify_leg(*graze, field)[0]
    # 1 cm outside: a 1 m gap cannot prove it (d_i + d_i+1 < L h), halving the gaps can
    near = np.array([-3.5, surface + 0.01, 0.0]), np.array([3.5, surface + 0.01, 0.0])
    assert not segment_clear(*near, field, 1.0, spacing=1.0, max_splits=0)
    assert segment_clear(*near, field, 1.0, spacing=1.0)
    assert certify_leg(*near, field)[0]


def test_the_lipschitz_constant_enters_the_bound():
    field = _sphere_field()
    rng = np.random.default_rng(1)
    ends = rng.uniform(-3.0, 3.0, (200, 2, 3))
    loose = [segment_clear(a, b, field, 1.0, spacing=0.5, max_splits=0) for a, b in ends]
    strict = [segment_clear(a, b, field, 3.0, spacing=0.5, max_splits=0) for a, b in ends]
    assert all(lo for lo, st in zip(loose, strict, strict=True) if st)  # 3-Lipschitz: stricter
    assert sum(loose) > sum(strict)


def test_a_seabed_ridge_grazed_between_samples_is_refused(tmp_path):
    x = np.arange(-30.0, 31.0, 1.0)
    z = np.full((x.size, x.size), -12.0)
    z[:, 30] = -9.3  # a 1 m wide ridge along y at x = 0, its crest at -9.3 (slope 2.7)
    write_asc(tmp_path / "ridge.asc", x, x, z)
    scene = load_scene(box_scene_toml(tmp_path, extra='[terrain]\nfile = "ridge.asc"\n',
                                      start=(-20.5, 0.0, -9.5), goal=(19.5, 0.0, -9.5),
                                      bounds=((-25, -25, -15), (25, 25, 0))))
    field = PlanningField(scene, 0.0)
    lipschitz = field.guarantee.lipschitz
    low = np.array([-20.5, 0.0, -9.5]), np.array([19.5, 0.0, -9.5])
    assert all(state_valid(p, field) for p in np.linspace(*low, 41))  # never on the crest
    assert not segment_clear(*low, field, lipschitz)
    high = np.array([-20.5, 0.0, -8.5]), np.array([19.5, 0.0, -8.5])  # 0.8 m above the crest
    assert segment_clear(*high, field, lipschitz)
    assert certify_leg(*high, field)[0]


def test_polyline_certificate_is_that_of_its_worst_leg():
    field = _sphere_field()
    around = np.array([[-4.0, 0.0, 0.0], [-1.0, 1.5, 0.0], [1.0, 1.5, 0.0], [4.0, 0.0, 0.0]])
    clear, bound = certify_polyline_legs(around, field)
    exact = min(_oracle(a, b) for a, b in zip(around[:-1], around[1:], strict=True))
    assert clear and 0.0 < bound <= exact + 1e-12
    through = np.vstack([around[:2], [[0.0, 1.1, 0.0]], around[2:]])  # dips into the clearance
    assert certify_polyline_legs(through, field) == (False, -np.inf)


def test_the_comparison_takes_the_shortest_certified_ompl_path_only():
    from benchmarks.bench_planning_seabed import summary

    robust = [{"length": 170.0, "certified": True, "lower_bound": 0.01, "cpu_time": 2.0},
              {"length": 171.0, "certified": True, "lower_bound": 0.02, "cpu_time": 1.0}]
    ompl = {"A": [{"length": 160.5, "certified": False, "solved": True, "cpu_time": 1.0},
                  {"length": 168.0, "certified": True, "solved": True, "cpu_time": 1.0}],
            "B": [{"length": float("nan"), "certified": False, "solved": False, "cpu_time": 1.0},
                  {"length": 169.0, "certified": True, "solved": True, "cpu_time": 1.0}]}
    figures = summary("ridge-crossing", robust, ompl)  # start-goal 160.3 m apart
    assert figures["best_ompl_length"] == 168.0  # the shorter, uncertified 160.5 m is no rival
    assert figures["ratio"] == 170.0 / 168.0
    assert np.isclose(figures["ratio_bound"], 170.0 / np.hypot(160.0, 10.0))
    assert figures["ompl"]["B"]["median_length"] == 169.0  # unsolved runs have no length
    assert figures["uuvkit_cpu_time"] == 1.0  # the first run (kernels' load) is apart
