"""Reading ``path.json`` back into a :class:`~uuvkit.planning.result.PlanResult`.

Version 2 keeps every figure in a typed record (:mod:`uuvkit.planning.records`) and refuses a key
that is no field. Version 1 (written before the records) had the figures at the top level, the
robust report and the travel profile spread into it from an untyped ``extra``; it is read into
the same records (:func:`_version1_records`), its other keys ignored.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, UuvkitError
from uuvkit.planning.objective import OBJECTIVES
from uuvkit.planning.records import (
    CandidateSummary,
    Certification,
    GroundSpeedProfile,
    Mode,
    PlannedVehicle,
    RoadmapSummary,
    RobustReport,
    ShortestPath,
    Smoothness,
    Timings,
    Travel,
    record_from_json,
)
from uuvkit.planning.survey.records import SurveyReport
from uuvkit.scene import Scene, scene_from_mapping

#: Most knots a path.json may hold: plan writes at most 102, a survey one a metre or less
#: apart (a 200 km survey). Reading, certifying and exporting then take O(knots) time and
#: bounded memory (the spline works in blocks).
MAX_KNOTS = 200_000
#: The top-level keys of version 2 (``format`` and ``version`` besides).
TOP_LEVEL = ("scene", "algorithm", "mode", "objective", "seed", "iterations", "nfev", "status",
             "message", "cost", "length", "certification", "control_points", "knots",
             "samples", "history", "empires_history", "wall_time_s", "travel", "vehicle",
             "robust", "survey")


class _Reader:
    """Typed look-ups in one document, each error naming the file and the field."""

    def __init__(self, data: dict[str, Any], source: str | None) -> None:
        self.data = data
        self.source = source

    def bad(self, problem: str, name: str) -> InvalidInputError:
        return InvalidInputError(problem, source=self.source, field=name)

    def points(self, name: str, minimum: int) -> FloatArray | None:
        data = self.data
        if name not in data and minimum:
            raise self.bad("missing", name)
        if data.get(name) is None and not minimum:
            return None
        try:
            array = np.asarray(data[name], dtype=float)
        except (TypeError, ValueError) as exc:
            raise self.bad(f"malformed: {exc}", name) from None
        if array.size == 0 and minimum == 0:
            return np.zeros((0, 3))
        if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] < minimum or not np.all(
                np.isfinite(array)):
            least = "at least two " if minimum == 2 else ""
            raise self.bad(f"must be a list of {least}finite [x, y, z]", name)
        return array

    def number(self, name: str, default: float) -> float:
        value = self.data.get(name)
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.bad(f"must be a number, got {value!r}", name)
        return float(value)

    def optional(self, name: str) -> float | None:
        return None if self.data.get(name) is None else self.number(name, math.nan)

    def integer(self, name: str) -> int:
        value = self.data.get(name, 0)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.bad(f"must be an integer, got {value!r}", name)
        return value

    def text(self, name: str, default: str) -> str:
        value = self.data.get(name, default)
        if not isinstance(value, str):
            raise self.bad(f"must be a string, got {value!r}", name)
        return value

    def flag(self, name: str) -> bool:
        value = self.data.get(name, False)
        if not isinstance(value, bool):
            raise self.bad(f"must be true or false, got {value!r}", name)
        return value

    def history(self) -> FloatArray:
        history = self.data.get("history") or []
        try:
            return np.asarray([np.nan if v is None else v for v in history], dtype=float)
        except (TypeError, ValueError) as exc:
            raise self.bad(f"must be a list of numbers ({exc})", "history") from None

    def record(self, cls: type[Any], name: str, derived: tuple[str, ...] = ()) -> Any:
        value = self.data.get(name)
        return None if value is None else record_from_json(cls, value, name=name,
                                                           source=self.source, derived=derived)


def _scene(data: dict[str, Any], source: str | None) -> Scene:
    if "scene" not in data:
        raise InvalidInputError("missing", source=source, field="scene")
    try:
        return scene_from_mapping(data["scene"])
    except UuvkitError as exc:
        if source is not None:
            exc.with_source(source)
        raise exc.with_prefix("scene") from None


def read_plan(cls: type[Any], data: Any, source: str | None) -> Any:
    """``data`` (a parsed ``path.json``) as ``cls`` (:class:`PlanResult`); see its ``from_json``."""
    if not isinstance(data, dict) or data.get("format") != "uuvkit.path":
        raise InvalidInputError("not a uuvkit path.json (format must be 'uuvkit.path')",
                                source=source, field="format")
    read = _Reader(data, source)
    version = read.integer("version") or 1
    if version not in (1, 2):
        raise read.bad(f"must be 1 or 2, got {version}", "version")
    scene = _scene(data, source)
    knots = read.points("knots", 2)
    assert knots is not None
    if knots.shape[0] > MAX_KNOTS:
        raise read.bad(f"at most {MAX_KNOTS} knots, got {knots.shape[0]} (the certificate and "
                       "the export subdivide every knot interval)", "knots")
    control = read.points("control_points", 0)
    samples = read.points("samples", 0)
    mode = read.text("mode", "paper")
    if mode not in tuple(Mode):
        raise read.bad(f"must be one of {', '.join(map(repr, map(str, Mode)))}, got {mode!r}",
                       "mode")
    objective = read.text("objective", "length")
    if objective not in OBJECTIVES:
        raise read.bad(f"must be one of {', '.join(OBJECTIVES)}, got {objective!r}",
                       "objective")
    if version == 2:
        unknown = sorted(set(data) - set(TOP_LEVEL) - {"format", "version"})
        if unknown:
            raise read.bad("unknown field (path.json version 2 has no free keys)", unknown[0])
        records = {"certification": read.record(Certification, "certification",
                                                derived=("certified_distance_m",)),
                   "travel": read.record(Travel, "travel"),
                   "vehicle": read.record(PlannedVehicle, "vehicle"),
                   "robust": read.record(RobustReport, "robust"),
                   "survey": read.record(SurveyReport, "survey")}
    else:
        records = _version1_records(read, scene)
    if records["certification"] is None:
        records["certification"] = Certification(
            certified=False, scene_clearance_m=float(scene.clearance), extra_clearance_m=0.0,
            proven_min_margin_m=None, measured_min_margin_m=math.nan)
    empires = data.get("empires_history")
    return cls(
        scene=scene, algorithm=read.text("algorithm", ""), seed=read.integer("seed"),
        mode=Mode(mode), objective=objective, iterations=read.integer("iterations"),
        nfev=read.integer("nfev"), status=read.integer("status"),
        message=read.text("message", ""), cost=read.number("cost", math.nan),
        length=read.number("length", math.nan),
        control_points=knots[1:-1] if control is None else control, knots=knots,
        samples=np.zeros((0, 3)) if samples is None else samples, history=read.history(),
        empires_history=None if empires is None else np.asarray(empires, dtype=np.int64),
        wall_time_s=read.number("wall_time_s", math.nan), **records)


def _version1_records(read: _Reader, scene: Scene) -> dict[str, Any]:
    """The records of a version-1 document (figures at the top level, ``extra`` spread in)."""
    data = read.data
    extra = read.number("clearance", 0.0)
    proven = read.optional("clearance_lower_bound")
    certification = Certification(
        certified=read.flag("collision_free"), scene_clearance_m=float(scene.clearance),
        extra_clearance_m=extra, proven_min_margin_m=proven,
        measured_min_margin_m=read.number("min_clearance", math.nan))
    travel = vehicle = None
    speed = read.optional("speed_through_water_m_s")
    if speed is not None:
        profile = data.get("ground_speed_profile") or {"arc_length_m": [],
                                                         "ground_speed_m_s": []}
        time_s = read.optional("travel_time_s")
        travel = Travel(
            speed_through_water_m_s=speed, start_time_s=read.number("start_time_s", 0.0),
            travel_time_s=time_s,
            feasible=bool(data.get("feasible_in_current", time_s is not None)),
            infeasible_length_m=read.number("infeasible_length_m", 0.0),
            drag_power_W=read.number("drag_power_W", math.nan),
            energy_J=read.optional("energy_J"),
            shortest_path_travel_time_s=read.optional("shortest_path_travel_time_s"),
            time_saved_fraction=read.optional("time_saved_fraction"),
            ground_speed_profile=record_from_json(GroundSpeedProfile, profile,
                                                  name="ground_speed_profile",
                                                  source=read.source))
    name = data.get("vehicle")
    if isinstance(name, str) and speed is not None:
        vehicle = PlannedVehicle(name=name, cruise_speed_m_s=_cruise_speed(name, speed),
                                 speed_through_water_m_s=speed)
    robust = _version1_robust(read) if data.get("mode") == "robust" and "winner" in data \
        else None
    return {"certification": certification, "travel": travel, "vehicle": vehicle,
            "robust": robust}


def _cruise_speed(name: str, default: float) -> float:
    """A preset vehicle's cruise speed (version 1 recorded only the name), else ``default``."""
    from uuvkit.vehicle import resolve_vehicle

    try:
        return float(resolve_vehicle(name).params.cruise_speed)
    except UuvkitError:
        return default


def _version1_robust(read: _Reader) -> RobustReport:
    """Robust mode's report as version 1 spread it into the top level."""
    data = read.data
    roadmap = data.get("roadmap") or {}
    timings = data.get("timings") or {}
    shortest = data.get("shortest_path")

    def nan_or(value: Any) -> float:
        return float(value) if isinstance(value, int | float) else math.nan

    return RobustReport(
        winner=read.text("winner", ""),
        internal_margin_m=read.number("internal_margin", math.nan),
        control_points_used=read.integer("control_points_used"),
        smoothness=Smoothness(
            max_curvature=read.number("max_curvature", math.nan),
            max_curvature_parameter=read.number("max_curvature_parameter", math.nan),
            min_turn_radius=read.optional("min_turn_radius"),
            turn_speed_m_s=read.number("cruise_speed", math.nan),
            max_turn_rate=read.number("max_turn_rate", math.nan)),
        roadmap=RoadmapSummary(
            found=bool(roadmap.get("found", data.get("roadmap_found", False))),
            cell_size=nan_or(roadmap.get("cell_size")), cells=int(roadmap.get("cells", 0)),
            attempts=int(roadmap.get("attempts", 0)), message=str(roadmap.get("message", "")),
            length=read.optional("roadmap_length")),
        global_search_cost=read.number("global_search_cost", math.nan),
        candidates=tuple(CandidateSummary(
            source=str(c.get("source", "")), objective=str(c.get("objective", "length")),
            length=nan_or(c.get("length")), travel_time_s=c.get("travel_time_s"),
            certified=bool(c.get("certified", False)),
            proven_min_margin_m=c.get("lower_bound"),
            internal_margin_m=nan_or(c.get("internal_margin")),
            max_curvature_limit=c.get("max_curvature_limit"),
            polish_iterations=int(c.get("polish_iterations", 0)))
            for c in data.get("candidates") or [] if isinstance(c, dict)),
        timings=Timings(**{k: nan_or(timings.get(k)) for k in
                           ("roadmap_s", "global_search_s", "polish_and_certify_s", "total_s")}),
        shortest_path=None if not isinstance(shortest, dict) else ShortestPath(
            length_m=nan_or(shortest.get("length_m")),
            travel_time_s=shortest.get("travel_time_s"),
            knots=np.asarray(shortest.get("knots", np.zeros((0, 3))), dtype=np.float64)))
