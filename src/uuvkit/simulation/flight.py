"""A mission flown the way an autopilot flies it: straight legs, LOS guidance, the closed loop.

:func:`fly_route` runs the compiled closed loop (:func:`uuvkit.simulation.closed_loop.simulate`)
with waypoint guidance (:mod:`uuvkit.guidance.los`): the vehicle starts at rest on the first
waypoint heading along the first leg, each leg is flown at its commanded ground speed, the
scene's current acts at the vehicle's position and time, and the thrusters are held to their
limits. It reports what a mission's user needs to know (:class:`FlightResult`): when it arrived
against the plan, how close the flown track came to the scene's solids, how far it strayed from
its legs, how often the thrusters saturated and on which legs the commanded ground speed could
not be held.

**Clearance of the flown track.** The track is the polyline of the states at the controller's
sample time. Its smallest distance is measured at the samples; where the scene's field is
certifiable (``exact`` or ``lower_bound`` with Lipschitz constant L) each segment a-b of the
polyline keeps at least ``(f(a) + f(b)) / 2 - L |b - a| / 2`` (the bound of
:mod:`uuvkit.planning.certify` for one segment), so the smallest of these is a **certified**
lower bound of the flown track's clearance; else the figure is only **sampled**.

**A leg's speed is held** when the vehicle's mean along-track ground speed over it (the
progress of its projection on the leg between the first and last sample on that leg, over the
time between them) reaches :data:`HELD_FRACTION` of the commanded speed: the allowance covers
the start from rest and the turn onto each leg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from uuvkit import validation
from uuvkit.errors import ParameterError
from uuvkit.guidance.los import WaypointGuidance, cross_track
from uuvkit.guidance.path import DEFAULT_SAMPLE_TIME
from uuvkit.guidance.reference import Reference, check_sample_count
from uuvkit.scene.field import evaluate
from uuvkit.simulation.closed_loop import ClosedLoopResult, SimulationOptions, simulate

#: A leg's commanded ground speed counts as held above this share of it (module docstring).
HELD_FRACTION = 0.9
#: The longest run: this factor times the commanded time, plus :data:`TIME_ALLOWANCE`.
TIME_FACTOR = 1.5
#: Extra time allowed beyond the commanded one for the start and the last approach, s.
TIME_ALLOWANCE = 60.0
#: Largest interval between the samples of the track written to track.json, s.
TRACK_INTERVAL = 0.1


#: flight.json's version: 2 names the three clearances apart (``scene_clearance_m``,
#: ``extra_clearance_m``, ``measured_min_margin_m``, ``proven_min_margin_m``; version 1 said
#: ``clearance_m``, ``min_clearance_m``, ``clearance_bound_m``, still read by the fly page).
FLIGHT_VERSION = 2


@dataclass(frozen=True, kw_only=True)
class LegFlight:
    """How one leg was flown.

    Attributes
    ----------
    index
        The leg (0: from waypoint 0 to waypoint 1).
    length_m
        Its length, m.
    commanded_m_s
        The commanded ground speed, m/s.
    flown_m_s
        The mean along-track ground speed over it, m/s (NaN when never active).
    held
        True when ``flown_m_s >= HELD_FRACTION x commanded_m_s``.
    """

    index: int
    length_m: float
    commanded_m_s: float
    flown_m_s: float
    held: bool

    def to_json(self) -> dict[str, Any]:
        """The leg as JSON values."""
        return {"leg": self.index, "length_m": self.length_m,
                "commanded_ground_speed_m_s": self.commanded_m_s,
                "flown_ground_speed_m_s": None if math.isnan(self.flown_m_s) else self.flown_m_s,
                "held": self.held}


@dataclass(frozen=True, kw_only=True)
class FlightResult:
    """A mission flown in the closed loop (module docstring).

    Attributes
    ----------
    success
        True when the vehicle reached the last waypoint and the flown track kept the clearance.
    message
        One line saying what happened.
    arrived
        True when the vehicle came within the acceptance radius of the last waypoint.
    arrival_time_s
        When it did, s from the start (None when it did not within the longest run).
    planned_time_s
        The plan's travel time when known, else the mission's commanded time, s.
    commanded_time_s
        Sum of leg length / commanded ground speed, s.
    scene_clearance_m
        The scene's own clearance, m.
    extra_clearance_m
        The extra clearance the track had to keep beyond the scene's own, m.
    measured_min_margin_m
        Smallest distance of the track's samples to the solids and bounds beyond the scene's
        clearance and ``extra_clearance_m``, m (negative: inside).
    proven_min_margin_m
        Certified lower bound of that distance along the whole polyline, m (None when the
        scene's field cannot certify). The three names are those of a plan's
        :class:`~uuvkit.planning.records.Certification`.
    clearance_kind
        ``"certified"`` or ``"sampled"``: which figure decides ``success``.
    sample_spacing_m
        Largest distance between consecutive samples of the track, m.
    cross_track_rms_m, cross_track_max_m
        RMS and largest distance from the active leg's line, m.
    saturated_fraction
        Share of samples at which some thruster sat at a limit.
    legs
        How each leg was flown.
    run
        The closed-loop run (states, thrusts, the reference flown, the active leg per sample).
    guidance
        The legs and guidance settings flown.
    vehicle, controller
        Names of the vehicle and the controller family.
    start_time_s
        Field time of the start, s since the current's first time.
    """

    success: bool
    message: str
    arrived: bool
    arrival_time_s: float | None
    planned_time_s: float
    commanded_time_s: float
    scene_clearance_m: float
    extra_clearance_m: float
    measured_min_margin_m: float
    proven_min_margin_m: float | None
    clearance_kind: Literal["certified", "sampled"]
    sample_spacing_m: float
    cross_track_rms_m: float
    cross_track_max_m: float
    saturated_fraction: float
    legs: tuple[LegFlight, ...]
    run: ClosedLoopResult
    guidance: WaypointGuidance
    vehicle: str
    controller: str
    start_time_s: float = 0.0

    def __repr__(self) -> str:
        arrival = "not arrived" if self.arrival_time_s is None else \
            f"arrived {self.arrival_time_s:.2f} s"
        return (f"FlightResult(success={self.success}, {arrival}, planned "
                f"{self.planned_time_s:.2f} s, measured margin {self.measured_min_margin_m:.4f} m "
                f"({self.clearance_kind}))")

    @property
    def legs_not_held(self) -> tuple[int, ...]:
        """Indices of the legs whose commanded ground speed was not held."""
        return tuple(leg.index for leg in self.legs if not leg.held)

    def to_json(self) -> dict[str, Any]:
        """The ``flight.json`` document (docs/export.md, "uuvkit fly")."""
        run = self.run
        step = max(1, int(round(TRACK_INTERVAL / max(run.reference.dt, 1e-12))))
        keep = np.unique(np.append(np.arange(0, run.t.size, step), run.t.size - 1))
        assert run.legs is not None
        return {
            "format": "uuvkit.flight", "version": FLIGHT_VERSION,
            "success": self.success, "message": self.message,
            "vehicle": self.vehicle, "controller": self.controller,
            "start_time_s": self.start_time_s,
            "arrived": self.arrived, "arrival_time_s": self.arrival_time_s,
            "planned_time_s": self.planned_time_s, "commanded_time_s": self.commanded_time_s,
            "scene_clearance_m": self.scene_clearance_m,
            "extra_clearance_m": self.extra_clearance_m,
            "measured_min_margin_m": self.measured_min_margin_m,
            "proven_min_margin_m": self.proven_min_margin_m,
            "clearance_kind": self.clearance_kind,
            "sample_spacing_m": self.sample_spacing_m,
            "cross_track_rms_m": self.cross_track_rms_m,
            "cross_track_max_m": self.cross_track_max_m,
            "saturated_fraction": self.saturated_fraction,
            "legs_not_held": list(self.legs_not_held),
            "guidance": {"law": "line-of-sight", "lookahead_m": self.guidance.lookahead,
                         "acceptance_radius_m": self.guidance.acceptance,
                         "sample_time_s": run.reference.dt},
            "waypoints": self.guidance.points.tolist(),
            "legs": [leg.to_json() for leg in self.legs],
            "track": {"t": run.t[keep].tolist(), "position": run.states[keep, :3].tolist(),
                      "yaw": run.states[keep, 5].tolist(),
                      "leg": run.legs[keep].tolist(),
                      "reference": run.reference.position[keep].tolist()},
        }


def flight_duration(guidance: WaypointGuidance) -> float:
    """The longest the loop runs for ``guidance``'s legs, s: :data:`TIME_FACTOR` times their
    commanded time plus :data:`TIME_ALLOWANCE`."""
    return TIME_FACTOR * guidance.nominal_time + TIME_ALLOWANCE


def fly_route(guidance: WaypointGuidance, *, scene: Any, vehicle: Any = None,
              controller: Any = "it2", current: Any = "scene", start_time: float = 0.0,
              sample_time: float = DEFAULT_SAMPLE_TIME, clearance: float = 0.0,
              planned_time: float | None = None,
              options: SimulationOptions | None = None) -> FlightResult:
    """Fly ``guidance``'s legs in ``scene`` with the closed loop (module docstring).

    Parameters
    ----------
    guidance
        The waypoints (scene frame), their legs' ground speeds, lookahead and acceptance radius.
    scene
        The :class:`uuvkit.scene.Scene` (its solids, bounds, clearance and current).
    vehicle
        A vehicle preset name, TOML file or model (default mUUV-WJ-1).
    controller
        ``"pid"``, ``"t1"``, ``"it2"`` (the shipped parameters for the vehicle) or parameters.
    current
        ``"scene"`` (the scene's current, or still water), None (still water) or a field.
    start_time
        Field time of the start, s since the current's first time.
    sample_time
        Controller sample time, s.
    clearance
        Extra clearance beyond the scene's the track must keep, m (>= 0).
    planned_time
        The plan's travel time to compare the arrival with, s (default the commanded time).
    options
        How the loop is run (thrust limits, saturation, ...).
    """
    from uuvkit.control.controllers import controller_name
    from uuvkit.simulation.tuning import shipped_params
    from uuvkit.vehicle import resolve_vehicle

    model = resolve_vehicle(vehicle)
    params = shipped_params(controller, model) if isinstance(controller, str) else controller
    clearance = validation.real(clearance, "clearance", ParameterError, low=0.0)
    start_time = validation.finite_real(start_time, "start_time", ParameterError)
    field = scene.current if isinstance(current, str) and current == "scene" else current
    commanded = guidance.nominal_time
    duration = flight_duration(guidance)
    n = check_sample_count(duration, sample_time, "sample_time")
    placeholder = np.zeros((n, 3))
    reference = Reference(t=np.arange(n, dtype=np.float64) * sample_time, position=placeholder,
                          attitude=placeholder, velocity=placeholder, attitude_rate=placeholder)
    state0 = np.zeros(12)
    state0[:3] = guidance.points[0]
    state0[5] = guidance.initial_yaw()
    run = simulate(model, params, reference, initial_state=state0, options=options,
                   current_field=field, start_time=start_time, guidance=guidance)
    # the loop stops early exactly when the guidance saw the last waypoint reached
    arrived = run.t.size < n or bool(
        np.linalg.norm(run.states[-1, :3] - guidance.points[-1]) <= guidance.acceptance)
    return _assess(run, guidance, scene, clearance, planned_time, commanded, arrived,
                   vehicle=model.params.name, controller=controller_name(params),
                   start_time=start_time)


def _assess(run: ClosedLoopResult, guidance: WaypointGuidance, scene: Any, clearance: float,
            planned_time: float | None, commanded: float, arrived: bool, *, vehicle: str,
            controller: str, start_time: float) -> FlightResult:
    """The figures of a finished run (module docstring)."""
    assert run.legs is not None
    positions = run.states[:, :3]
    arrival = float(run.t[-1]) if arrived else None
    field = scene.field(clearance=clearance) if clearance > 0 else scene.field()
    distance = evaluate(field, positions)
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    spacing = float(np.max(steps)) if steps.size else 0.0
    guarantee = field.guarantee
    bound: float | None = None
    if guarantee.certifiable:
        per_segment = 0.5 * (distance[1:] + distance[:-1]) - 0.5 * guarantee.lipschitz * steps
        bound = float(np.min(per_segment)) if per_segment.size else float(distance[0])
    kind: Literal["certified", "sampled"] = "certified" if bound is not None else "sampled"
    smallest = float(np.min(distance))
    keeps = (bound if bound is not None else smallest) >= 0.0
    xte = cross_track(positions, guidance.points, run.legs)
    legs = _leg_flights(run, guidance)
    planned = commanded if planned_time is None else float(planned_time)
    success = arrived and keeps
    if not arrived:
        message = (f"did not reach the last waypoint within {run.t[-1]:.1f} s "
                   f"({TIME_FACTOR:g} x the commanded {commanded:.1f} s + {TIME_ALLOWANCE:g} s)")
    else:
        message = f"arrived after {arrival:.2f} s (planned {planned:.2f} s)"
    shown = bound if bound is not None else smallest
    message += (f"; the flown track {'keeps' if keeps else 'does NOT keep'} "
                f"{scene.clearance + clearance:g} m from every solid (scene clearance "
                f"{scene.clearance:g} m + {clearance:g} m): {kind} margin {shown:.4f} m")
    return FlightResult(
        success=success, message=message, arrived=arrived, arrival_time_s=arrival,
        planned_time_s=planned, commanded_time_s=commanded,
        scene_clearance_m=float(scene.clearance), extra_clearance_m=clearance,
        measured_min_margin_m=smallest, proven_min_margin_m=bound, clearance_kind=kind,
        sample_spacing_m=spacing, cross_track_rms_m=float(np.sqrt(np.mean(xte ** 2))),
        cross_track_max_m=float(np.max(xte)),
        saturated_fraction=float(np.mean(run.saturated())), legs=legs, run=run,
        guidance=guidance, vehicle=vehicle, controller=controller, start_time_s=start_time)


def _leg_flights(run: ClosedLoopResult, guidance: WaypointGuidance) -> tuple[LegFlight, ...]:
    """Commanded against flown along-track ground speed of each leg (module docstring)."""
    assert run.legs is not None
    out = []
    lengths = guidance.leg_lengths
    for k, (length, commanded) in enumerate(zip(lengths, guidance.ground_speeds, strict=True)):
        on = np.flatnonzero(run.legs == k)
        flown = math.nan
        if on.size >= 2 and length > 0:
            a, b = guidance.points[k], guidance.points[k + 1]
            u = (b - a) / length
            first, final = run.states[on[0], :3], run.states[on[-1], :3]
            elapsed = float(run.t[on[-1]] - run.t[on[0]])
            if elapsed > 0:
                flown = float((final - first) @ u) / elapsed
        held = bool(not math.isnan(flown) and flown >= HELD_FRACTION * float(commanded))
        out.append(LegFlight(index=k, length_m=float(length), commanded_m_s=float(commanded),
                             flown_m_s=flown, held=held))
    return tuple(out)

