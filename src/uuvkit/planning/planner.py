"""`uuvkit.plan`: a spline path through a scene whose control points an optimiser places.

The arguments become one :class:`~uuvkit.planning.request.PlanRequest`, run by the pipeline of
its mode (:mod:`uuvkit.planning.pipeline`). Paper mode (section 4, eq. 59-67) minimises the
paper's cost exactly; the returned path is then checked over the whole curve (dense samples and
a certified bound, :mod:`.certify`), not only at its ``nop`` samples, because a path checked at
100 samples can cut an obstacle between them.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, Literal

from uuvkit.optimize import ALGORITHMS as REGISTRY
from uuvkit.optimize import AlgorithmOptions, Budget
from uuvkit.planning.records import Mode as PlanMode
from uuvkit.planning.request import MAX_CONTROL_POINTS, MAX_SAMPLES
from uuvkit.planning.result import PlanResult
from uuvkit.planning.travel_result import with_travel
from uuvkit.scene import Scene

#: The names ``plan`` takes (inside, a :class:`~uuvkit.planning.records.Mode` and an
#: :class:`~uuvkit.planning.objective.Objective`).
Mode = Literal["paper", "robust"]
Objective = Literal["length", "time"]
ALGORITHMS = tuple(REGISTRY)  # the names of uuvkit.optimize.ALGORITHMS
__all__ = ["ALGORITHMS", "MAX_CONTROL_POINTS", "MAX_SAMPLES", "finish", "plan"]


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
    population, options
        Population size (ICA countries, PSO particles, ABC: twice the food sources), or an
        algorithm options object (which overrides it).
    control_points, samples
        n of eq. 59-61 (default 5: 15 variables) and nop of eq. 63-66 (default 100).
    seed, callback
        Seed of every random draw; called with the optimiser's progress after each iteration.
    mode
        ``paper`` (eq. 63-67 exactly) or ``robust`` (roadmap, polish, certificate).
    clearance
        Extra clearance added around every obstacle, m (robust mode; to the scene's own).
    objective
        ``length`` (the shortest path) or ``time`` (the fastest through the scene's current at
        ``speed`` through the water; robust mode only, issue 16). Without a current the fastest
        path is the shortest and its time is length / ``speed`` (the result's message says so).
    speed
        V, the vehicle's speed through the water, m/s (> 0): needed by ``time``; with
        ``length`` the path's travel time at V is reported too.
    start_time
        When the vehicle leaves the start in a time-varying field: seconds since the field's
        first time, or an ISO 8601 date and time (``"2026-03-01T06:00"``).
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
    ParameterError, InfeasibleError
        A bad argument (the field named); robust mode: the start or goal inside the clearance,
        or (time objective) no path the vehicle can hold against the current.
    """
    from uuvkit.planning.pipeline import run_paper, run_robust
    from uuvkit.planning.request import build_request
    request = build_request(scene, mode=mode, objective=objective, speed=speed,
                            start_time=start_time, algorithm=algorithm, budget=budget,
                            population=population, control_points=control_points,
                            samples=samples, seed=seed, clearance=clearance, options=options,
                            callback=callback, vehicle=vehicle)
    planned = run_robust(request) if request.mode == PlanMode.ROBUST else run_paper(request)
    return finish(planned, request.travel, request.objective.name, request.vehicle)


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
    return dataclasses.replace(planned, objective=objective, vehicle=record, message=message)
