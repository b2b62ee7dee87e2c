"""The page of a planned path (``path.json``): the path in its scene, and in words its length,
its certificate (at what distance) and, for a plan through a current, its travel time and
energy beside the shortest path's."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from uuvkit.report.numbers import quantity
from uuvkit.report.pages.common import add_details, add_scene_views, scalar

if TYPE_CHECKING:
    from uuvkit.report.document import Report
    from uuvkit.report.result_view import ResultView


def path_label(data: dict[str, Any], fallback: str) -> str:
    """The legend name of a planned path: what planned it, not only the optimiser (a robust
    plan is the robust planner's, searched with ICA; a time plan is the fastest path)."""
    algorithm = str(data.get("algorithm", fallback))
    if data.get("mode") == "survey":
        return "survey path"
    if data.get("objective") == "time":
        return "fastest path"
    if data.get("mode") == "robust":
        return "robust path"
    return f"{algorithm} path"


def plan_facts(data: dict[str, Any]) -> dict[str, Any]:
    """The figures a plan page tells, flat, from a path.json of version 2 (typed records:
    ``certification``, ``travel``, ``robust``) or version 1 (flat keys)."""
    def record(key: str) -> dict[str, Any]:
        value = data.get(key)
        return value if isinstance(value, dict) else {}

    cert, travel, robust, scene = (record(k) for k in ("certification", "travel", "robust",
                                                        "scene"))
    if cert:
        certified = bool(cert.get("certified"))
        distance = scalar(cert, "certified_distance_m")
        if distance is None:
            distance = (scalar(cert, "scene_clearance_m") or 0.0) + (
                scalar(cert, "extra_clearance_m") or 0.0)
        closest = scalar(cert, "measured_min_margin_m")
    else:
        certified = bool(data.get("collision_free"))
        distance = (scalar(scene, "clearance") or 0.0) + (
            (scalar(data, "clearance") or 0.0) if data.get("mode") == "robust" else 0.0)
        closest = scalar(data, "min_clearance")
    source = travel or data
    shortest = robust.get("shortest_path") if robust else data.get("shortest_path")
    return {"length": scalar(data, "length"), "certified": certified, "distance": distance,
            "closest": closest, "travel_time_s": scalar(source, "travel_time_s"),
            "energy_J": scalar(source, "energy_J"),
            "speed": scalar(source, "speed_through_water_m_s"),
            "shortest_time_s": scalar(source, "shortest_path_travel_time_s"),
            "shortest_knots": shortest.get("knots") if isinstance(shortest, dict) else None}


def shortest_path_samples(data: dict[str, Any]) -> Any:
    """``(n, 3)`` samples of the shortest path a time plan recorded beside it, or None."""
    knots_list = plan_facts(data)["shortest_knots"]
    if knots_list is None:
        return None
    from uuvkit.planning.spline import SplinePath

    knots = np.asarray(knots_list, dtype=float)
    if knots.ndim != 2 or knots.shape[1] != 3 or knots.shape[0] < 2 or not np.all(
            np.isfinite(knots)):
        return None
    return SplinePath(knots).resample(0.5)


def survey_sentence(survey: dict[str, Any]) -> str:
    """A survey's lines, spacing, altitude and coverage in words."""
    lines = survey.get("lines") or []
    parts = [f"Survey of {len(lines)} lines"]
    for key, label, unit in (("spacing_m", "spaced", "m"), ("altitude_m", "at altitude", "m"),
                             ("trigger_distance_m", "camera every", "m")):
        value = scalar(survey, key)
        if value is not None:
            parts.append(f"{label} {quantity(value, unit)}")
    coverage = scalar(survey, "coverage")
    text = ", ".join(parts)
    return text + (f"; covers {quantity(100 * coverage, '%')} of the area." if coverage is not None
                   else ".")


def summary(data: dict[str, Any], scene: dict[str, Any]) -> list[str]:
    """The plan in sentences, with units."""
    facts = plan_facts({**data, "scene": scene})
    lines = []
    length = facts["length"]
    start, goal = np.asarray(scene["start"], float), np.asarray(scene["goal"], float)
    straight = float(np.linalg.norm(goal - start))
    if length is not None:
        longer = quantity(100 * (length / straight - 1), "%")
        lines.append(f"Path length {quantity(length, 'm')} (straight line start to goal "
                     f"{quantity(straight, 'm')}, {longer} longer).")
    margin, closest = facts["distance"] or 0.0, facts["closest"]
    if facts["certified"]:
        text = "Certified collision-free, keeping " + (
            f"at least {quantity(margin, 'm')} from" if margin > 0 else "clear of")
        text += " every obstacle, the seabed and the bounds"
        if closest is not None:
            text += f"; closest approach {quantity(closest, 'm')} beyond that"
        lines.append(text + ".")
    else:
        lines.append("NOT certified collision-free" + (
            f": the path comes within {quantity(closest, 'm')} of an obstacle (negative: inside)."
            if closest is not None else "."))
    time_s, energy, speed = facts["travel_time_s"], facts["energy_J"], facts["speed"]
    if time_s is not None and speed is not None:
        text = f"At {quantity(speed, 'm/s')} through the water: travel time {quantity(time_s, 's')}"
        if energy is not None:
            text += f", energy {quantity(energy, 'J')}"
        shortest = facts["shortest_time_s"]
        if shortest is not None and data.get("objective") == "time":
            text += (f"; the shortest path takes {quantity(shortest, 's')}, so this one saves "
                     f"{quantity(100 * (1 - time_s / shortest), '%')}")
        lines.append(text + ".")
    survey = data.get("survey")
    if isinstance(survey, dict):
        lines.append(survey_sentence(survey))
    lines.append(f"Planned by {data.get('mode', 'paper')} mode with {data.get('algorithm')}, "
                 f"seed {data.get('seed')}, {data.get('nfev')} cost evaluations.")
    return lines


def add_page(report: Report, view: ResultView) -> None:
    """Scene views (the path coloured by depth on the chart), summary, details."""
    data = view.data
    if data:
        shortest = shortest_path_samples(data)
        if shortest is not None and "shortest path" not in view.paths:
            view.paths["shortest path"] = shortest
        report.summary += summary(data, view.scene)
    add_scene_views(report, view)
    add_details(report, view)
