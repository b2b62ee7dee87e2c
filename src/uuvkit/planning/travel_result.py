"""A plan's travel figures (:func:`with_travel`): the :class:`~uuvkit.planning.records.Travel`
record of a path at the vehicle's speed through the water in the scene's current.

Apart from :mod:`uuvkit.planning.travel` (the travel model, which the search and the polish use)
because it builds a :class:`~uuvkit.planning.result.PlanResult`, which the travel model must not
import (no import ring).
"""

from __future__ import annotations

from typing import Any

from uuvkit.planning.result import PlanResult
from uuvkit.planning.travel import TravelModel, drag_power, travel_report


def with_travel(result: PlanResult, travel: TravelModel, objective: str,
                vehicle: Any = None) -> PlanResult:
    """``result`` (a :class:`~uuvkit.planning.result.PlanResult`) with its travel figures.

    Sets ``objective`` and ``travel`` (:class:`~uuvkit.planning.records.Travel`: the travel time
    along the dense samples, the energy of ``vehicle``'s surge drag, the shortest path's time,
    from robust mode's ``robust.shortest_path`` or, for the length objective, the path's own,
    and the ground-speed profile the tracking reference follows). The message says when there
    is no current; with the time objective ``cost`` is the travel time, s.
    """
    import dataclasses

    from uuvkit.planning.records import GroundSpeedProfile, Travel
    from uuvkit.vehicle import resolve_vehicle

    model = resolve_vehicle(vehicle)
    samples = result.samples if result.samples.size else result.path().resample(0.02)
    report = travel_report(travel, samples)
    time_s = report.travel_time_s if report.feasible else None
    shortest = result.robust.shortest_path if result.robust is not None else None
    shortest_time = shortest.travel_time_s if shortest is not None else (
        time_s if objective == "length" else None)
    power = drag_power(model.params, travel.speed)
    saved = (1.0 - time_s / shortest_time
             if shortest_time is not None and time_s is not None and shortest_time > 0 else None)
    record = Travel(
        speed_through_water_m_s=travel.speed, start_time_s=travel.start_time,
        travel_time_s=time_s, feasible=report.feasible,
        infeasible_length_m=report.infeasible_length_m, drag_power_W=power,
        energy_J=None if time_s is None else power * time_s,
        shortest_path_travel_time_s=shortest_time, time_saved_fraction=saved,
        ground_speed_profile=GroundSpeedProfile(arc_length_m=report.arc_length,
                                                ground_speed_m_s=report.ground_speed))
    message = result.message
    if travel.current is None:
        message = (f"{message}; the scene has no current: travel time = length / V"
                   if message else "the scene has no current: travel time = length / V")
    return dataclasses.replace(
        result, objective=objective, travel=record, message=message,
        cost=result.cost if objective == "length" or time_s is None else time_s)
