"""The Task's rules: bounds, budget, exact counting, truncation and checks on the objective."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.errors import InfeasibleError, NumericalError, ParameterError
from uuvkit.optimize import Budget, minimize, parse_bounds
from uuvkit.optimize.task import DEFAULT_MAX_ITERATIONS, TILED_ROWS, Task, make_rng

BOX = (np.zeros(3), np.ones(3))


def test_parse_bounds_forms():
    lower, upper = parse_bounds(([0, 1], [2, 3]))
    assert lower.tolist() == [0.0, 1.0] and upper.tolist() == [2.0, 3.0]

    class Like:
        lb = [0.0]
        ub = [1.0]

    assert parse_bounds(Like())[1].tolist() == [1.0]


@pytest.mark.parametrize(
    ("bounds", "field"),
    [
        (([0, 1], [1, 1]), "bounds[1]"),
        (([0, 2], [1, 1]), "bounds[1]"),
        (([0, np.nan], [1, 2]), "bounds"),
        (([0, -np.inf], [1, 2]), "bounds"),
        (([0, 0], [1]), "bounds"),
        (([], []), "bounds"),
        (([0], [1], [2]), "bounds"),
        (5, "bounds"),
    ],
)
def test_bad_bounds_are_refused(bounds, field):
    with pytest.raises(ParameterError) as info:
        parse_bounds(bounds)
    assert info.value.field == field


@pytest.mark.parametrize("name", ["max_iterations", "max_evaluations"])
def test_zero_budget_is_infeasible(name):
    with pytest.raises(InfeasibleError, match="budget of 0") as info:
        minimize(lambda x: x[:, 0], BOX, "pso", budget=Budget(**{name: 0}))
    assert info.value.field == name


@pytest.mark.parametrize("value", [-1, 2.5, True, "10"])
def test_malformed_budget(value):
    with pytest.raises(ParameterError) as info:
        Task(lambda x: x[:, 0], BOX, algorithm="x", budget=Budget(max_iterations=value))
    assert info.value.field == "max_iterations"


@pytest.mark.parametrize("algorithm", ["ica", "pso", "abc", "de"])
def test_budget_smaller_than_the_initial_population(algorithm):
    with pytest.raises(InfeasibleError, match="initial population"):
        minimize(lambda x: x[:, 0], BOX, algorithm, budget=Budget(max_evaluations=10))


def test_default_budget_is_the_papers_iterations():
    assert DEFAULT_MAX_ITERATIONS == 1000
    result = minimize(lambda x: x[:, 0], BOX, "pso")
    assert result.nit == 1000


@pytest.mark.parametrize("algorithm", ["ica", "pso", "abc", "de"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_cost_raises_naming_the_algorithm(algorithm, bad):
    def cost(x):
        out = x.sum(axis=1)
        out[x[:, 0] > 0.7] = bad
        return out

    with pytest.raises(NumericalError, match=f"^fun: {algorithm}: the objective returned"):
        minimize(cost, BOX, algorithm, budget=Budget(max_iterations=5))


@pytest.mark.parametrize("shape", [(1,), (2, 1)])
def test_wrong_shape_is_refused(shape):
    def cost(x):
        return np.zeros(shape if shape != (2, 1) else (x.shape[0], 1))

    with pytest.raises(ParameterError, match=r"ica: the objective returned shape"):
        minimize(cost, BOX, "ica", budget=Budget(max_iterations=2))


def test_objective_cannot_corrupt_the_population():
    calls = []

    def vandal(x):
        calls.append(x.copy())
        value = x.sum(axis=1)
        x[:] = 1e9  # an objective that writes into its argument
        return value

    result = minimize(vandal, BOX, "ica", budget=Budget(max_iterations=3))
    assert all(((c >= 0) & (c <= 1)).all() for c in calls)
    assert ((result.x >= 0) & (result.x <= 1)).all()


def test_truncated_batch_and_counting():
    task = Task(lambda x: x[:, 0], BOX, algorithm="x", budget=Budget(max_evaluations=7))
    rng = make_rng(0)
    assert task.evaluate(task.random_points(rng, 5)).shape == (5,)
    assert task.evaluate(task.random_points(rng, 5)).shape == (2,)
    assert task.evaluate(task.random_points(rng, 5)).shape == (0,)
    assert task.nfev == 7 and task.done


def test_seed_validation():
    for bad in (-1, 1.5, "3", None, True):
        with pytest.raises(ParameterError) as info:
            make_rng(bad)
        assert info.value.field == "seed"
    a = make_rng(np.random.SeedSequence(5)).random()
    assert a == np.random.default_rng(np.random.SeedSequence(5)).random()


def test_callback_sees_progress_and_can_stop():
    seen = []

    def watch(progress):
        seen.append((progress.nit, progress.nfev, progress.fun))
        return progress.nit == 4

    result = minimize(lambda x: (x**2).sum(axis=1), BOX, "pso", callback=watch)
    assert result.nit == 4 and result.message == "stopped by the callback"
    assert [s[0] for s in seen] == [1, 2, 3, 4]
    assert [s[1] for s in seen] == [200, 300, 400, 500]
    assert [s[2] for s in seen] == result.history[1:].tolist()


def test_clip_equals_numpys_clip_for_every_batch_size():
    lower, upper = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 5.0, 2.5])
    task = Task(lambda x: np.zeros(len(x)), (lower, upper), algorithm="t")
    rng = np.random.default_rng(4)
    for rows in (1, 90, 7, 300, TILED_ROWS, TILED_ROWS + 1, 2):  # grows, shrinks, broadcasts
        points = rng.normal(size=(rows, 3)) * 4.0
        clipped = task.clip(points)
        np.testing.assert_array_equal(clipped, np.clip(points, lower, upper))
        assert clipped is not points and np.shares_memory(clipped, points) is False
    np.testing.assert_array_equal(task.clip(np.array([9.0, -9.0, 0.0])), [1.0, 0.0, 2.0])


def test_finite_costs_whose_sum_overflows_are_accepted():
    task = Task(lambda x: np.full(len(x), 1e308), BOX, algorithm="t")
    costs = task.evaluate(np.full((3, 3), 0.5))  # the sum is inf, every cost finite
    assert costs.tolist() == [1e308] * 3 and task.nfev == 3


def test_best_point_of_a_batch_evaluated_inside_is_a_copy():
    # the ICA's compiled decade passes its reused buffer (already clipped) with inside=True
    task = Task(lambda x: x[:, 0], BOX, algorithm="t")
    buffer = np.full((4, 3), 0.5)
    buffer[2, 0] = 0.125
    assert task.evaluate(buffer, inside=True).tolist() == [0.5, 0.5, 0.125, 0.5]
    buffer[:] = 0.75  # the next decade overwrites the buffer
    assert task.best_x.tolist() == [0.125, 0.5, 0.5] and task.best_fun == 0.125
