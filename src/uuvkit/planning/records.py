"""The typed parts of a plan's result (``path.json`` version 2) and their one JSON codec.

A :class:`~uuvkit.planning.result.PlanResult` keeps what it measured in frozen records, not a
free mapping: :class:`Certification` (the three clearances, named apart), :class:`Travel` (the
speed through the water, times, energy and the ground-speed profile), :class:`PlannedVehicle`
(whose plan it is) and, in robust mode, :class:`RobustReport` (smoothness, roadmap, candidates,
timings). Each record is written as a JSON object of its fields by :func:`record_to_json` and
read back, field by field with its type checked, by :func:`record_from_json`: one codec, so a
new field is one line of its record.

The words: a **clearance** is a margin that is *asked for* (the scene's own ``clearance``
around every obstacle, and the robust planner's ``extra`` one); a **margin** is what a path
*has*, measured in the scene's field (the distance to the obstacles beyond the scene's
clearance, or to the bounds); the **certified distance** is the sum of the two clearances, the
distance from every obstacle that the certificate proves.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, TypeVar

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError

R = TypeVar("R")


class Mode(StrEnum):
    """How a path is planned: ``paper`` (eq. 63-67 exactly), ``robust`` (certified) or
    ``survey`` (a certified coverage path, :func:`uuvkit.survey`)."""

    PAPER = "paper"
    ROBUST = "robust"
    SURVEY = "survey"


@dataclass(frozen=True, kw_only=True)
class Certification:
    """What the whole-curve check proved and measured (:mod:`uuvkit.planning.certify`).

    Attributes
    ----------
    certified
        True when the whole curve is proven to keep ``certified_distance_m`` from every obstacle
        and to stay inside the bounds.
    scene_clearance_m
        The scene's own clearance around every obstacle, m (its ``clearance``).
    extra_clearance_m
        The clearance the planner added to it, m (robust mode's ``clearance``; paper mode: 0).
    proven_min_margin_m
        A proven lower bound of the path's margin beyond the scene's clearance along the whole
        curve, m (>= ``extra_clearance_m`` when certified; None when not certified).
    measured_min_margin_m
        The smallest margin beyond the scene's clearance on the dense samples, m (the scene's
        field there; negative: inside a grown obstacle or outside the bounds).
    """

    certified: bool
    scene_clearance_m: float
    extra_clearance_m: float
    proven_min_margin_m: float | None
    measured_min_margin_m: float

    @property
    def certified_distance_m(self) -> float:
        """The distance from every obstacle the certificate is about, m (scene + extra)."""
        return self.scene_clearance_m + self.extra_clearance_m

    def to_json(self) -> dict[str, Any]:
        """Its fields and the ``certified_distance_m`` they add up to (the ``certification``
        object of ``path.json`` and ``survey.json``)."""
        return {**record_to_json(self), "certified_distance_m": self.certified_distance_m}


@dataclass(frozen=True, kw_only=True)
class GroundSpeedProfile:
    """The ground speed a plan assumes along its path (the tracking reference follows it).

    Attributes
    ----------
    arc_length_m
        ``(k,)`` arc length of the profile points, m.
    ground_speed_m_s
        ``(k,)`` V_g there, m/s (0 where the current beats the vehicle).
    """

    arc_length_m: FloatArray
    ground_speed_m_s: FloatArray


@dataclass(frozen=True, kw_only=True)
class Travel:
    """How the vehicle covers the path at its speed through the water in the scene's current.

    Attributes
    ----------
    speed_through_water_m_s
        V, m/s.
    start_time_s
        When the vehicle leaves the start, s since the current's first time.
    travel_time_s
        The path's travel time, s (None: the current beats the vehicle somewhere on it).
    feasible
        True when the vehicle can hold the path everywhere.
    infeasible_length_m
        Length of the stretches it cannot hold, m (0 when feasible).
    drag_power_W
        Surge drag power at V, W (:func:`uuvkit.planning.travel.drag_power`).
    energy_J
        Drag energy of the travel, J (None when infeasible).
    shortest_path_travel_time_s
        Travel time of the shortest path in the same field, s (None: not planned, infeasible).
    time_saved_fraction
        ``1 - travel_time / shortest_path_travel_time`` (None when either is missing).
    ground_speed_profile
        The ground speed along the path.
    """

    speed_through_water_m_s: float
    start_time_s: float
    travel_time_s: float | None
    feasible: bool
    infeasible_length_m: float
    drag_power_W: float  # noqa: N815 - the unit's symbol
    energy_J: float | None  # noqa: N815
    shortest_path_travel_time_s: float | None
    time_saved_fraction: float | None
    ground_speed_profile: GroundSpeedProfile


@dataclass(frozen=True, kw_only=True)
class PlannedVehicle:
    """Whose plan it is: export and tracking default to this vehicle and speed (issue 22).

    Attributes
    ----------
    name
        The vehicle's name (a preset's name, or the ``name`` of a vehicle file).
    cruise_speed_m_s
        The vehicle's own cruise speed, m/s.
    speed_through_water_m_s
        The speed through the water the plan is for, m/s: the one given to the planner, else
        the vehicle's cruise speed.
    """

    name: str
    cruise_speed_m_s: float
    speed_through_water_m_s: float


@dataclass(frozen=True, kw_only=True)
class Smoothness:
    """The curvature of a path and the turn rate it asks for (:func:`.robust.smoothness`).

    Attributes
    ----------
    max_curvature
        Largest curvature, 1/m.
    max_curvature_parameter
        Curve parameter k (0..1) where it is.
    min_turn_radius
        ``1 / max_curvature``, m (None for a straight path).
    turn_speed_m_s
        Speed the turn rate is reported at, m/s.
    max_turn_rate
        ``turn_speed x max_curvature``, rad/s.
    """

    max_curvature: float
    max_curvature_parameter: float
    min_turn_radius: float | None
    turn_speed_m_s: float
    max_turn_rate: float


@dataclass(frozen=True, kw_only=True)
class RoadmapSummary:
    """What robust mode's roadmap found (:class:`uuvkit.planning.seeding.RoadmapResult`).

    ``cell_size`` m, ``cells`` and ``attempts`` of the last roadmap built; ``length`` of the
    route found, m (None: none; ``message`` says why).
    """

    found: bool
    cell_size: float
    cells: int
    attempts: int
    message: str
    length: float | None


@dataclass(frozen=True, kw_only=True)
class CandidateSummary:
    """One polished, checked curve of robust mode, as reported.

    ``length`` m, ``travel_time_s`` s (None: infeasible or no speed), ``proven_min_margin_m``
    the certificate's lower bound in the planning field, m (None: not certified),
    ``internal_margin_m`` and ``max_curvature_limit`` (1/m) of its last polish.
    """

    source: str
    objective: str
    length: float
    travel_time_s: float | None
    certified: bool
    proven_min_margin_m: float | None
    internal_margin_m: float
    max_curvature_limit: float | None
    polish_iterations: int


@dataclass(frozen=True, kw_only=True)
class Timings:
    """Wall time of robust mode's steps, s (``time_search_s``: the time objective's lattice
    search in time, :mod:`uuvkit.planning.time_search`; None with the length objective)."""

    roadmap_s: float
    global_search_s: float
    polish_and_certify_s: float
    total_s: float
    time_search_s: float | None = None


@dataclass(frozen=True, kw_only=True)
class ShortestPath:
    """The shortest certified candidate, kept beside a time-optimal path for comparison.

    ``length_m`` m, ``travel_time_s`` s (None: infeasible), ``knots`` ``(n + 2, 3)`` m.
    """

    length_m: float
    travel_time_s: float | None
    knots: FloatArray


@dataclass(frozen=True, kw_only=True)
class RobustReport:
    """How robust mode found its path (:func:`uuvkit.planning.robust.plan_robust`).

    Attributes
    ----------
    winner
        The candidate kept (its source).
    internal_margin_m
        The winner's polish margin above the extra clearance, m.
    control_points_used
        The winner's control points.
    smoothness
        Its curvature and turn rate.
    roadmap
        The topology roadmap.
    global_search_cost
        The global optimiser's best cost (length or ``V x T`` plus penalty, m).
    candidates
        Every candidate tried.
    timings
        Wall time of the steps.
    shortest_path
        With a speed through the water: the shortest certified candidate (else None).
    """

    winner: str
    internal_margin_m: float
    control_points_used: int
    smoothness: Smoothness
    roadmap: RoadmapSummary
    global_search_cost: float
    candidates: tuple[CandidateSummary, ...]
    timings: Timings
    shortest_path: ShortestPath | None = None


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return record_to_json(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None  # JSON has no inf/NaN: absent
    return value


def record_to_json(record: Any) -> dict[str, Any]:
    """A record as a JSON object: its fields by name, records nested, arrays as lists."""
    return {f.name: _plain(getattr(record, f.name)) for f in dataclasses.fields(record)}


def _bad(problem: str, name: str, source: str | None) -> InvalidInputError:
    return InvalidInputError(problem, source=source, field=name)


def _decode(kind: Any, value: Any, name: str, source: str | None) -> Any:
    """``value`` read as the annotated type ``kind`` (a field of a record), or a one-line error."""
    origin = typing.get_origin(kind)
    if origin in (types.UnionType, typing.Union):
        options = [k for k in typing.get_args(kind) if k is not type(None)]
        return None if value is None else _decode(options[0], value, name, source)
    if dataclasses.is_dataclass(kind):
        return record_from_json(kind, value, name=name, source=source)  # type: ignore[arg-type]
    if origin is tuple:
        if not isinstance(value, list):
            raise _bad(f"must be a list, got {value!r}", name, source)
        item = typing.get_args(kind)[0]
        return tuple(_decode(item, v, f"{name}[{i}]", source) for i, v in enumerate(value))
    if kind is bool:
        if not isinstance(value, bool):
            raise _bad(f"must be true or false, got {value!r}", name, source)
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _bad(f"must be an integer, got {value!r}", name, source)
        return value
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _bad(f"must be a number, got {value!r}", name, source)
        return float(value)
    if kind is str:
        if not isinstance(value, str):
            raise _bad(f"must be a string, got {value!r}", name, source)
        return value
    # FloatArray: a list of numbers, or of [x, y, z]
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise _bad("must be a list of numbers", name, source) from None
    if array.ndim not in (1, 2) or not np.all(np.isfinite(array)):
        raise _bad("must be a list of finite numbers (or of [x, y, z])", name, source)
    return array


def record_from_json(cls: type[R], data: Any, *, name: str, source: str | None = None,
                     derived: tuple[str, ...] = ()) -> R:
    """Read ``data`` (a JSON object) as the record ``cls``: every field typed, none unknown.

    ``name`` is the object's field in the document (errors say ``name.field``); keys in
    ``derived`` (written for readers, computed from the fields) are accepted and ignored.
    Optional fields (``X | None``) may be missing; fields with defaults take them.

    Raises
    ------
    InvalidInputError
        Naming ``source`` and the field: not an object, a missing or mistyped field, or a key
        that is no field.
    """
    if not isinstance(data, dict):
        raise _bad(f"must be an object, got {data!r}", name, source)
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - known - set(derived))
    if unknown:
        raise _bad(f"unknown field {unknown[0]!r}", f"{name}.{unknown[0]}", source)
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        label = f"{name}.{f.name}"
        if f.name in data:
            values[f.name] = _decode(hints[f.name], data[f.name], label, source)
        elif f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING:
            continue
        elif type(None) in typing.get_args(hints[f.name]):
            values[f.name] = None
        else:
            raise _bad("missing", label, source)
    return cls(**values)
