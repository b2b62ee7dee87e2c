"""Property-based tests (hypothesis) over the public API: planning random valid scenes,
simulating random bounded thrusts, and optimisers staying inside their bounds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import uuvkit
from uuvkit.errors import ParameterError, SimulationDiverged
from uuvkit.optimize import Budget

FAST = settings(max_examples=25, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])

coordinate = st.floats(-50.0, 50.0, allow_nan=False)


@st.composite
def scenes(draw):
    """A valid scene: a box, start and goal inside it, and up to four obstacles (spheres and
    boxes) shrunk, where needed, so that neither start nor goal is inside one."""
    from uuvkit.scene import Scene
    from uuvkit.scene.primitives.obstacles import Box, Sphere

    low = np.array([draw(coordinate) for _ in range(3)])
    size = np.array([draw(st.floats(0.5, 30.0)) for _ in range(3)])
    high = low + size
    unit = st.floats(0.0, 1.0)
    start = low + size * np.array([draw(unit) for _ in range(3)])
    goal = low + size * np.array([draw(unit) for _ in range(3)])
    obstacles = []
    for _ in range(draw(st.integers(0, 4))):
        center = low + size * np.array([draw(unit) for _ in range(3)])
        free = min(np.linalg.norm(center - start), np.linalg.norm(center - goal))
        extent = draw(st.floats(0.05, 0.6)) * free  # never reaches start or goal
        if extent < 1e-3:
            continue
        if draw(st.booleans()):
            obstacles.append(Sphere(center=tuple(center), radius=float(extent)))
        else:
            half = extent / math.sqrt(3.0)  # the box fits in the sphere of radius extent
            obstacles.append(Box(min=tuple(center - half), max=tuple(center + half)))
    return Scene(name="random", start=tuple(start), goal=tuple(goal), bounds_min=tuple(low),
                 bounds_max=tuple(high), obstacles=tuple(obstacles))


@FAST
@given(scene=scenes(), algorithm=st.sampled_from(["ica", "pso", "abc"]),
       control_points=st.integers(1, 3), seed=st.integers(0, 2**31))
def test_random_valid_scenes_always_give_a_result(scene, algorithm, control_points, seed):
    # paper mode on a valid scene (start and goal free, inside the bounds) has no reason to
    # fail: any error here is a bug, so none is accepted
    result = uuvkit.plan(scene, algorithm=algorithm, budget=Budget.iterations(2), population=6,
                         control_points=control_points, samples=30, seed=seed)
    start, goal = np.asarray(scene.start), np.asarray(scene.goal)
    np.testing.assert_array_equal(result.knots[0], start)
    np.testing.assert_array_equal(result.knots[-1], goal)
    assert result.control_points.shape == (control_points, 3)
    low, high = np.asarray(scene.bounds_min), np.asarray(scene.bounds_max)
    assert np.all(result.control_points >= low) and np.all(result.control_points <= high)
    # the cost is the sampled length (>= the straight line) plus a non-negative penalty
    assert math.isfinite(result.cost)
    assert result.cost >= np.linalg.norm(goal - start) * (1 - 1e-12)
    assert result.length >= np.linalg.norm(goal - start) * (1 - 1e-9)
    assert np.all(np.isfinite(result.samples))
    if result.collision_free:
        assert result.certification.measured_min_margin_m >= -1e-9


@pytest.fixture(scope="module")
def model():
    return uuvkit.vehicle.preset("mUUV-WJ-1")


@settings(max_examples=150, deadline=None, derandomize=True)
@given(thrusts=st.lists(st.floats(-500.0, 500.0), min_size=6, max_size=6),
       attitude=st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3),
       speeds=st.lists(st.floats(-2.0, 2.0), min_size=6, max_size=6),
       duration=st.floats(0.05, 3.0), dt=st.sampled_from([0.002, 0.01, 0.05, 0.2]),
       switching=st.booleans())
def test_open_loop_never_returns_nan_without_raising(model, thrusts, attitude, speeds,
                                                     duration, dt, switching):
    state0 = np.array([0.0, 0.0, -10.0, *attitude, *speeds])
    kept = state0.copy()
    table = np.array(thrusts)
    schedule = (lambda t: table * (1.0 if int(t * 3) % 2 == 0 else -1.0)) if switching \
        else table
    try:
        run = uuvkit.vehicle.simulate_open_loop(model, state0, schedule, duration=duration,
                                                dt=dt)
    except SimulationDiverged as exc:  # about half the draws: 500 N spins the 2.4 kg vehicle
        assert "diverged" in str(exc) and "\n" not in str(exc)
        assert exc.time <= duration and exc.state.shape == (12,)  # type: ignore[attr-defined]
        return
    finally:
        np.testing.assert_array_equal(state0, kept)  # the input is never modified
    assert np.all(np.isfinite(run.states)) and np.all(np.isfinite(run.t))
    np.testing.assert_array_equal(run.states[0], state0)
    assert run.t[0] == 0.0 and run.t[-1] == pytest.approx(duration)
    assert run.states.shape == (run.t.size, 12)


bounds_pairs = st.integers(1, 4).flatmap(lambda d: st.tuples(
    st.lists(st.floats(-1e3, 1e3), min_size=d, max_size=d),
    st.lists(st.floats(1e-3, 1e3), min_size=d, max_size=d)))


@FAST
@given(pair=bounds_pairs, algorithm=st.sampled_from(["ica", "pso", "abc", "cmaes", "de"]),
       seed=st.integers(0, 2**31), shift=st.floats(-3.0, 3.0))
def test_optimisers_never_leave_their_bounds(pair, algorithm, seed, shift):
    """The objective only ever sees points inside the bounds, and the result is inside them,
    even when the minimum lies outside (``shift`` moves it up to three widths away)."""
    from uuvkit.optimize import minimize

    low = np.array(pair[0])
    high = low + np.array(pair[1])
    target = low + (0.5 + shift) * (high - low)
    seen = []

    def fun(X):
        seen.append(X.copy())
        return np.sum(((X - target) / (high - low)) ** 2, axis=1)

    if algorithm == "cmaes" and low.size == 1:
        # the cma package has no 1-D mode: a clear refusal, before any evaluation
        with pytest.raises(ParameterError, match="at least 2 dimensions"):
            minimize(fun, (low, high), algorithm, budget=Budget.evaluations(300), seed=seed)
        assert seen == []
        return
    result = minimize(fun, (low, high), algorithm, budget=Budget.evaluations(300), seed=seed)
    points = np.vstack(seen)
    assert np.all(points >= low) and np.all(points <= high)
    assert np.all(result.x >= low) and np.all(result.x <= high)
    assert result.nfev == points.shape[0] <= 300
    assert result.fun == pytest.approx(float(np.min(fun(points))), rel=1e-12, abs=1e-300)
    assert np.all(np.diff(result.history) <= 0.0)


@FAST
@given(pair=bounds_pairs, algorithm=st.sampled_from(["ica", "pso", "abc"]),
       seed=st.integers(0, 2**31), shift=st.floats(-3.0, 3.0))
def test_paper_optimisers_keep_their_populations_inside_without_the_guard(
        pair, algorithm, seed, shift):
    """ICA, PSO and ABC keep every candidate inside the bounds themselves (the task's clip is
    only a last guard): with the guard made a no-op, no point is out of bounds."""
    from uuvkit.optimize import minimize, task

    low = np.array(pair[0])
    high = low + np.array(pair[1])
    target = low + (0.5 + shift) * (high - low)
    seen = []
    original = task.Task.clip
    task.Task.clip = lambda self, points: np.array(points, dtype=float)  # type: ignore
    try:
        minimize(lambda X: (seen.append(X.copy()), np.sum((X - target) ** 2, axis=1))[1],
                 (low, high), algorithm, budget=Budget.evaluations(300), seed=seed)
    finally:
        task.Task.clip = original  # type: ignore
    points = np.vstack(seen)
    assert np.all(points >= low) and np.all(points <= high)
