"""The planning pipeline (issue 26): steps one can test and replace, objectives, one request,
and no function over 80 lines in planning/."""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import uuvkit
from uuvkit.errors import ParameterError
from uuvkit.planning.objective import (
    COVERAGE,
    LENGTH,
    OBJECTIVES,
    TIME,
    LengthObjective,
    resolve_objective,
)
from uuvkit.planning.pipeline import (
    RobustSteps,
    candidates_step,
    global_search_step,
    robust_context,
    run_robust,
    seed_step,
    select_step,
)
from uuvkit.planning.request import PlanRequest, build_request
from uuvkit.planning.robust import Candidate
from uuvkit.scene import preset

PLANNING = Path(uuvkit.__file__).parent / "planning"
LONGEST = 80


def test_no_function_in_planning_is_longer_than_80_lines() -> None:
    """Every function and method of planning/ and its subpackages (survey/), docstring
    included, from ``def`` to its last line."""
    long = []
    for module in sorted(PLANNING.rglob("*.py")):
        for node in ast.walk(ast.parse(module.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                size = node.end_lineno - node.lineno + 1
                if size > LONGEST:
                    where = f"{module.relative_to(PLANNING)}:{node.lineno}"
                    long.append(f"{where} {node.name} ({size} lines)")
    assert long == []


def test_objectives_are_resolved_by_name_and_unknown_ones_refused() -> None:
    assert resolve_objective("length") is LENGTH and resolve_objective("time") is TIME
    assert resolve_objective(TIME) is TIME and resolve_objective("coverage") is COVERAGE
    assert list(OBJECTIVES) == ["length", "time", "coverage"]
    with pytest.raises(ParameterError, match="must be one of length, time, coverage") as info:
        resolve_objective("energy")
    assert info.value.field == "objective"
    # coverage is an area's objective: plan() points to the survey
    with pytest.raises(ParameterError, match="planned by uuvkit.survey") as info:
        uuvkit.plan("env2", mode="robust", objective="coverage", speed=0.5)
    assert info.value.field == "objective"
    request = build_request("env2", mode="robust", objective="length")
    assert request.objective is LENGTH and request.mode == "robust"
    with pytest.raises(ParameterError, match="needs mode 'robust'"):
        build_request("env2", objective="time", speed=0.5)


def test_the_coverage_objective_keeps_the_fastest_sweep_and_the_first_of_equals() -> None:
    sweeps = [(0.0, 30.0), (15.0, 20.5), (30.0, 20.5), (45.0, math.inf)]
    assert COVERAGE.best_sweep(sweeps) == (15.0, 20.5)
    assert COVERAGE.best_sweep([(90.0, math.inf)]) == (90.0, math.inf)  # the survey refuses it
    knots = np.zeros((3, 3))
    fast = Candidate("a", knots, 12.0, True, 0.1, 0.01, None, 3, 40.0, "time")
    assert COVERAGE.score(fast) == 40.0 and COVERAGE.cost(fast) == 40.0


def test_the_seed_step_fits_the_roadmap_route_with_each_control_point_count() -> None:
    ctx = robust_context(PlanRequest(scene=preset("env3"), mode="robust"))
    seeds = seed_step(ctx)
    assert [s for s, _ in seeds.shortest] == ["roadmap, 5 control points",
                                             "roadmap, 7 control points"]
    assert [p.shape for _, p in seeds.shortest] == [(5, 3), (7, 3)]
    assert seeds.fastest == []  # no travel model: no fastest route
    # the route goes through the hole of env 3 (radius 0.5 m about (4.75, 3, -8.5) in the wall)
    route = seeds.roadmap.route
    inside_wall = (route[:, 0] > 4.0) & (route[:, 0] < 5.5)
    hole = np.hypot(route[inside_wall, 1] - 3.0, route[inside_wall, 2] + 8.5)
    assert inside_wall.any() and np.all(hole < 0.5)


def candidate(source: str, length: float, certified: bool, lower: float = 0.0,
              time_s: float = math.inf) -> Candidate:
    return Candidate(source, np.zeros((3, 3)), length, certified, lower, 0.01, None, 1, time_s)


def test_the_select_step_takes_the_objectives_best_certified_candidate() -> None:
    ctx = robust_context(PlanRequest(scene=preset("env1"), mode="robust"))
    pool = [candidate("a", 10.0, True), candidate("b", 9.0, False, -1.0),
            candidate("c", 9.5, True)]
    assert select_step(ctx, pool).source == "c"  # the shortest certified one
    # none certified: the one nearest to clear
    assert select_step(ctx, [candidate("x", 9.0, False, -0.5),
                             candidate("y", 9.9, False, -0.1)]).source == "y"


def test_a_replaced_global_search_is_the_one_used() -> None:
    """A step is a function: swap the global search for one that returns a given curve."""
    calls = []

    def mine(ctx):
        calls.append(ctx.request.seed)
        result = global_search_step(ctx)
        return result

    steps = dataclasses.replace(RobustSteps(), global_search=mine)
    request = PlanRequest(scene=preset("env2"), mode="robust", seed=5)
    replaced = run_robust(request, steps)
    plain = run_robust(request)
    assert calls == [5]
    np.testing.assert_array_equal(replaced.knots, plain.knots)  # the same function, same path


def test_a_replaced_candidates_step_changes_the_winner() -> None:
    def only_the_global_curve(ctx, seeds, search):
        n = ctx.request.control_points
        return [ctx.polish_candidate("mine", search.x.reshape(n, 3))]

    request = PlanRequest(scene=preset("env2"), mode="robust")
    result = run_robust(request, dataclasses.replace(RobustSteps(),
                                                     candidates=only_the_global_curve))
    assert result.robust.winner == "mine" and len(result.robust.candidates) == 1
    assert [c.source for c in candidates_step(robust_context(request), *_seeds_and_search(
        request))][:2] == ["roadmap, 5 control points", "roadmap, 7 control points"]


def _seeds_and_search(request: PlanRequest):
    ctx = robust_context(request)
    return seed_step(ctx), global_search_step(ctx)


class Longest(LengthObjective):
    """A toy third objective: the longest certified candidate (shows the seam)."""

    name = "longest"

    def score(self, candidate: Candidate) -> float:
        return -candidate.length


def test_a_new_objective_is_one_subclass() -> None:
    result = uuvkit.plan("env2", mode="robust", objective=Longest())
    lengths = [c.length for c in result.robust.candidates if c.certified]
    assert len(lengths) >= 2 and result.objective == "longest"
    winner = next(c for c in result.robust.candidates if c.source == result.robust.winner)
    assert winner.length == max(lengths) > min(lengths)
