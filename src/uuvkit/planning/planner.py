"""`uuvkit.plan`: a spline path through a scene whose control points an optimiser places.

Paper mode (section 4, eq. 59-67) minimises the paper's cost exactly; the returned path is then
checked over the whole curve (dense samples and a certified bound, :mod:`.certify`), not only
at its ``nop`` samples, because a path checked at 100 samples can cut an obstacle between them.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any, Literal

import numpy as np

from uuvkit import validation
from uuvkit.errors import ParameterError
from uuvkit.optimize import ALGORITHMS as REGISTRY
from uuvkit.optimize import AlgorithmOptions, Budget, lookup
from uuvkit.planning.records import Mode as PlanMode
from uuvkit.planning.result import PlanResult, check_path
from uuvkit.planning.travel import start_seconds, with_travel
from uuvkit.scene import Scene

Mode = Literal["paper", "robust"]
Objective = Literal["length", "time"]
ALGORITHMS = tuple(REGISTRY)  # the names of uuvkit.optimize.ALGORITHMS
#: Largest n (control points) and nop (samples) plan() accepts: the paper uses 5 and 100; the
#: spline's matrices grow as n^2 and nop (n + 2), so absurd values would exhaust memory.
MAX_CONTROL_POINTS = 100
MAX_SAMPLES = 10_000


def plan(
    scene: Scene | str | os.PathLike[str],
    *,
    algorithm: str = "ica",
    budget: Budget | None = None,
    population: int | None = None,
    control_points: int = 5,
    samples: int = 100,
    seed: int = 0,
    mode: Mode = "paper",
    clearance: float = 0.0,
    options: AlgorithmOptions | None = None,
    callback: Callable[[Any], Any] | None = None,
    objective: Objective = "length",
    speed: float | None = None,
    start_time: float | str = 0.0,
    vehicle: Any = None,
) -> PlanResult:
    """Plan a path from the scene's start to its goal.

    Parameters
    ----------
    scene
        A :class:`uuvkit.scene.Scene`, a preset name or a TOML file path.
    algorithm
        ``ica`` (the paper's), ``pso``, ``abc``, or the baselines ``cmaes``, ``de``.
    budget
        When the optimiser stops (:class:`uuvkit.optimize.Budget`: iterations as the algorithm
        counts them and/or objective evaluations). None: 1000 iterations in paper mode, the
        robust planner's own budget in robust mode.
    population
        Population size (ICA countries, PSO particles, ABC: twice the food sources).
    control_points
        n of eq. 59-61 (default 5: 15 variables).
    samples
        nop of eq. 63-66 (default 100).
    seed
        Seed of every random draw.
    mode
        ``paper`` (eq. 63-67 exactly) or ``robust`` (graded penalty, multi-start, polish,
        certified at ``clearance``).
    clearance
        Safety margin added around every obstacle, m (robust mode).
    options
        Algorithm options object (overrides ``population``).
    callback
        Called with the optimiser's progress after each iteration.
    objective
        ``length`` (the shortest path) or ``time`` (the fastest through the scene's current at
        ``speed`` through the water; robust mode only, issue 16). Without a current the fastest
        path is the shortest and its time is length / ``speed`` (the result's message says so).
    speed
        V, the vehicle's speed through the water, m/s (> 0): needed by ``time``; with
        ``length`` the path's travel time at V is reported too.
    start_time
        When the vehicle leaves the start in a time-varying field: seconds since the field's
        first time, or an ISO 8601 date and time (``"2026-03-01T06:00"``). Steady fields ignore it.
    vehicle
        Whose plan it is (a preset name, a vehicle TOML file or a model; default the package's
        default vehicle, mUUV-WJ-1): recorded in ``PlanResult.vehicle`` with the speed through
        the water (``speed``, else its cruise speed), which export and tracking default to; its
        surge damping gives the energy.

    Returns
    -------
    PlanResult
        The path, its certificate (``certification``), its travel figures (``travel``, with a
        speed), the vehicle record and, in robust mode, the planner's report (``robust``).
        ``success`` is False when the path is not proven collision-free (``message`` says so)
        or a callback stopped the optimiser.

    Raises
    ------
    ParameterError
        A bad argument (the field named).
    InfeasibleError
        Robust mode: the start or goal inside the clearance, or, with the time objective, no
        path the vehicle can hold against the current.
    """
    from uuvkit.scene import resolve_scene

    for name, value, limit in (("control_points", control_points, MAX_CONTROL_POINTS),
                               ("samples", samples, MAX_SAMPLES)):
        if isinstance(value, int | np.integer) and not isinstance(value, bool) and value > limit:
            raise ParameterError(f"must be <= {limit}, got {value}", field=name)
    scene = resolve_scene(scene)
    validation.choice(objective, ("length", "time"), "objective", ParameterError)
    if mode not in ("paper", "robust"):
        raise ParameterError(f"unknown mode {mode!r}; choose paper or robust", field="mode")
    if objective == "time" and mode != "robust":
        raise ParameterError("the time objective needs mode 'robust' (paper mode minimises the "
                             "paper's length cost, eq. 63-67, only)", field="objective")
    if objective == "time" and speed is None:
        raise ParameterError("the time objective needs the speed through the water, m/s",
                             field="speed")
    travel = None
    if speed is not None:
        from uuvkit.planning.travel import TravelModel

        through = validation.real(speed, "speed", ParameterError)
        if through <= 0.0:
            raise ParameterError(f"must be > 0 m/s (the speed through the water), got "
                                 f"{through:g}", field="speed")
        current = getattr(scene, "current", None)
        travel = TravelModel(speed=through, current=current,
                             start_time=start_seconds(current, start_time))
    if mode == "robust":
        from uuvkit.planning.robust import plan_robust

        planned = plan_robust(scene, algorithm=algorithm, budget=budget, population=population,
                              control_points=control_points, samples=samples, seed=seed,
                              clearance=clearance, options=options, callback=callback,
                              travel=travel, objective=objective)
    else:
        planned = _plan_paper(scene, algorithm=algorithm, budget=budget, population=population,
                              control_points=control_points, samples=samples, seed=seed,
                              options=options, callback=callback)
    return finish(planned, travel, objective, vehicle)


def finish(planned: PlanResult, travel: Any, objective: str, vehicle: Any) -> PlanResult:
    """The travel figures (with a speed), the vehicle record and a message saying when the
    path is not proven collision-free (``success`` is then False)."""
    import dataclasses

    from uuvkit.planning.records import PlannedVehicle
    from uuvkit.vehicle import resolve_vehicle

    model = resolve_vehicle(vehicle)
    if travel is not None:
        planned = with_travel(planned, travel, objective, model)
    cruise = float(model.params.cruise_speed)
    record = PlannedVehicle(name=model.params.name, cruise_speed_m_s=cruise,
                            speed_through_water_m_s=cruise if travel is None else travel.speed)
    message = planned.message
    if not planned.collision_free:
        note = (f"the path is NOT proven collision-free at "
                f"{planned.certification.certified_distance_m:g} m from every obstacle "
                f"(measured margin {planned.certification.measured_min_margin_m:.4g} m)")
        message = f"{message}; {note}" if message else note
    return dataclasses.replace(planned, vehicle=record, message=message)


def _plan_paper(scene: Scene, *, algorithm: str, budget: Budget | None, population: int | None,
                control_points: int, samples: int, seed: int, options: AlgorithmOptions | None,
                callback: Callable[[Any], Any] | None) -> PlanResult:
    """Paper mode: eq. 63-67 minimised exactly, then the whole curve checked."""
    from uuvkit.optimize import minimize
    from uuvkit.optimize.task import as_budget
    from uuvkit.planning.cost import PaperCost

    budget = as_budget(budget)
    start = time.perf_counter()
    cost = PaperCost(scene, n_control_points=control_points, samples=samples)
    options = options if options is not None else lookup(algorithm).default_options(population)
    result = minimize(cost, cost.bounds, algorithm=algorithm, options=options,
                      budget=budget, seed=seed, callback=callback)
    knots = cost.knots(result.x)
    checked = check_path(scene, knots, margin=0.0)
    return PlanResult(
        scene=scene,
        algorithm=algorithm,
        seed=int(seed),
        mode=PlanMode.PAPER,
        iterations=int(result.nit),
        nfev=int(result.nfev),
        cost=float(result.fun),
        length=checked.length,
        certification=checked.certification,
        control_points=knots[1:-1],
        knots=knots,
        samples=checked.samples,
        history=np.asarray(result.history, dtype=float),
        wall_time_s=time.perf_counter() - start,
        status=result.status,
        message=result.message,
        empires_history=result.empires_history,
    )
