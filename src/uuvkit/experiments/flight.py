"""``uuvkit.fly``: a mission (a file, ours or made elsewhere, or an exported one) flown in a
scene by the closed loop with LOS guidance (:mod:`uuvkit.simulation.flight`).

This is where a mission file meets the simulation: :mod:`uuvkit.export` reads it and puts it in
the scene's frame, :mod:`uuvkit.simulation.flight` flies it. ``check-mission`` is the geometric
check of the same legs; this is the dynamic one.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from uuvkit.export.formats import ForeignMission, Mission, read_mission
from uuvkit.export.mission import Export, mission_points
from uuvkit.guidance.los import DEFAULT_ACCEPTANCE, DEFAULT_LOOKAHEAD, WaypointGuidance
from uuvkit.guidance.path import DEFAULT_SAMPLE_TIME
from uuvkit.scene import Scene, resolve_scene
from uuvkit.simulation.closed_loop import SimulationOptions
from uuvkit.simulation.flight import FlightResult, fly_route

MissionLike = str | os.PathLike[str] | Mission | Export | ForeignMission


def fly(mission: MissionLike, *, scene: Scene | str, vehicle: Any = None,
        controller: Any = "it2", origin: tuple[float, float] | None = None,
        clearance: float = 0.0, start_time: float | None = None,
        planned_time: float | None = None,
        lookahead: float = DEFAULT_LOOKAHEAD, acceptance: float = DEFAULT_ACCEPTANCE,
        sample_time: float = DEFAULT_SAMPLE_TIME,
        options: SimulationOptions | None = None) -> FlightResult:
    """Fly ``mission`` in ``scene`` the way an autopilot flies it.

    Parameters
    ----------
    mission
        A ``.plan``, ``.waypoints`` or GeoJSON file; a :class:`uuvkit.export.Mission` or an
        :class:`uuvkit.export.mission.Export` (waypoints already in the scene's frame); or a
        :class:`~uuvkit.export.formats.ForeignMission` read back.
    scene
        A :class:`uuvkit.scene.Scene`, a preset name or a scene TOML.
    vehicle
        A vehicle preset name, TOML file or model (default: the preset the mission names,
        :func:`uuvkit.vehicle.recorded_preset`).
    controller
        ``"pid"``, ``"t1"``, ``"it2"`` (the vehicle's shipped parameters) or parameters.
    origin
        (latitude, longitude) of the local origin for a mission file, degrees; default the
        scene's ``[origin]``.
    clearance
        Extra clearance beyond the scene's the flown track must keep, m.
    start_time
        Field time of the start in a time-varying current, s since its first time (default:
        the mission's departure, :func:`departure_time`).
    planned_time
        The plan's travel time to compare the arrival with, s (default the mission's
        commanded time).
    lookahead, acceptance, sample_time, options
        The LOS lookahead and acceptance radius (m), the controller's sample time (s) and how
        the loop is run (:class:`~uuvkit.simulation.SimulationOptions`).

    Returns
    -------
    FlightResult
        ``success`` (arrived and the track kept the clearance), ``message``, the arrival time,
        the track's clearance (certified or sampled), cross-track error, saturation and the
        legs whose speed was not held; ``to_json()`` is ``flight.json``.

    Raises
    ------
    InvalidInputError
        For a mission file that cannot be read, or waypoints all outside the scene's bounds.
    """
    from uuvkit.vehicle import recorded_preset, resolve_vehicle

    source = str(mission) if isinstance(mission, str | os.PathLike) else "mission"
    loaded = load_mission(mission)
    model = resolve_vehicle(recorded_preset(loaded.vehicle) if vehicle is None else vehicle)
    world = resolve_scene(scene)  # last: a scene with meshes and a seabed takes the longest
    points, speeds = _legs(loaded, world, origin, float(model.params.cruise_speed), source)
    guidance = WaypointGuidance(points=points, ground_speeds=speeds, lookahead=lookahead,
                                acceptance=acceptance)
    _check_duration(guidance, sample_time, source)
    start = departure_time(loaded) if start_time is None else start_time
    return fly_route(guidance, scene=world, vehicle=model, controller=controller,
                     start_time=start, sample_time=sample_time, clearance=clearance,
                     planned_time=planned_time, options=options)


def _check_duration(guidance: WaypointGuidance, sample_time: float, source: str) -> None:
    """Refuse, naming the mission, legs that take longer than the loop can run (a leg of
    1000 km: 8e8 samples), before the controller and the closed loop are set up: the loop's
    own check (:func:`~uuvkit.guidance.reference.check_sample_count`), worded for a mission."""
    from uuvkit.errors import InvalidInputError, TooLongError
    from uuvkit.guidance.reference import MAX_SAMPLES, check_sample_count
    from uuvkit.simulation.flight import flight_duration

    duration = flight_duration(guidance)
    try:
        check_sample_count(duration, sample_time, "legs")
    except TooLongError:
        raise InvalidInputError(
            f"its legs take {guidance.nominal_time:.4g} s at their ground speeds; the flight "
            f"(up to {duration:.4g} s) would be longer than the {MAX_SAMPLES * sample_time:g} s "
            f"the closed loop runs ({MAX_SAMPLES} samples of {sample_time:g} s)",
            source=source, field="legs") from None


def load_mission(mission: MissionLike) -> Mission | ForeignMission:
    """A mission file read (:func:`~uuvkit.export.formats.read_mission`), an export's
    mission, or the mission itself."""
    if isinstance(mission, Export):
        return mission.mission
    if isinstance(mission, str | os.PathLike):
        return read_mission(Path(mission))
    return mission


def departure_time(mission: Mission | ForeignMission) -> float:
    """The field time (s) the mission departs at: the one it records, else 0 (a
    ``.waypoints`` records none)."""
    recorded = mission.departure_time
    return 0.0 if recorded is None else float(recorded)


def _legs(mission: Mission | ForeignMission, scene: Scene,
          origin: tuple[float, float] | None, cruise: float, source: str) -> tuple[Any, Any]:
    """Waypoints ``(m, 3)`` in the scene's frame and each leg's ground speed ``(m - 1,)``."""
    if isinstance(mission, Mission):
        return mission.points, mission.ground_speeds
    points = mission_points(mission, scene, origin, source)
    return points, mission.leg_speeds(cruise)
