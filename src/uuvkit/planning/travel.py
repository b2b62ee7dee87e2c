"""Travel time of paths through a current field: the time objective of robust mode (issue 16).

A path sampled at points ``p_0 .. p_m`` is a polyline; on chord j (tangent ``t_j``, length
``ds_j``) the vehicle moves at the ground speed ``V_g`` of
:func:`uuvkit.planning.ground_speed.ground_speed` in the current at the chord's midpoint. The
travel time is the integral of ``ds / V_g``: on the chords (midpoint rule, error O(ds^2))::

    T = sum_j ds_j / V_g(c(m_j, tau_j), t_j),      m_j = (p_j + p_{j+1}) / 2

**Time-varying fields.** The field's time along the path is the vehicle's: ``t_{j+1} = t_j +
ds_j / V_g`` from ``t_0 = start_time`` (seconds since the field's first time), the chord's
current taken at ``tau_j = (t_j + t_{j+1}) / 2``. The times are found by fixed-point (Picard)
sweeps, each evaluating the field at all chords at once: the error contracts by about
``T |dc/dt| / V`` per sweep (under 0.01 for tides over a path of an hour), and the sweeps stop
when no time moves by more than ``TIME_TOLERANCE``.

**The optimiser's objective** is ``V x sum_j ds_j sigma_j / V`` = ``sum_j ds_j sigma_j`` (m: the
length of still water that takes as long), with the floored, graded slowness sigma of
:mod:`uuvkit.planning.ground_speed`: finite everywhere and growing with how far the current
exceeds what the vehicle can stem, so a search that starts in an infeasible stretch feels its
way out. The *reported* time is the true one (infinite when a stretch is infeasible).

**Energy.** At speed V through the water the vehicle's drag is the surge damping of eq. 25,
``D(V) = D_u V + D_|u|u V^2`` (N), whatever the current does to the ground speed; the power
``D(V) V`` (W) is therefore constant along the path and the energy is ``D(V) V T`` (J): the
time-optimal path is also the energy-optimal one (the mechanical drag energy; thruster losses
scale it by a constant factor at constant thrust).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.planning.ground_speed import EXCESS_WEIGHT, FLOOR

#: The Picard sweeps of a time-varying field stop when no time moves by more than this, s.
TIME_TOLERANCE = 1e-6
#: Most Picard sweeps (each evaluates the field once at every chord).
MAX_SWEEPS = 30
#: Picard sweeps after the first of robust mode's search and polish (the first, the field at
#: the start time, is off by the field's change over the path, 0.5 % in the tidal channel; the
#: error contracts by about T |dc/dt| / V per sweep, 0.2 there; the reported time is swept to
#: TIME_TOLERANCE, and the candidates are compared on it).
SEARCH_SWEEPS = 1
#: Points of the ground-speed profile written with a plan (the reference interpolates it).
PROFILE_POINTS = 2001


@dataclass(frozen=True)
class Chords:
    """Per-chord figures of a population of polylines (:meth:`TravelModel.chords`).

    Attributes
    ----------
    lengths
        ``(pop, m - 1)`` chord lengths, m.
    sigma
        ``(pop, m - 1)`` the optimiser's slowness (dimensionless; 1 in still water).
    ground_speed
        ``(pop, m - 1)`` V_g, m/s (0 where infeasible).
    excess
        ``(pop, m - 1)`` by how much the current exceeds what V can stem, m/s (< 0: feasible).
    times
        ``(pop, m)`` the time at each point along the path, s since the field's first time
        (with the floored slowness where infeasible).
    currents
        ``(pop, m - 1, 3)`` water velocity at the chords, m/s.
    """

    lengths: FloatArray
    sigma: FloatArray
    ground_speed: FloatArray
    excess: FloatArray
    times: FloatArray
    currents: FloatArray

    @property
    def feasible(self) -> FloatArray:
        """``(pop,)`` True where every chord is feasible."""
        return np.all(self.ground_speed > 0.0, axis=1)

    def cost(self) -> FloatArray:
        """``(pop,)`` the optimiser's still-water-equivalent length ``sum ds sigma``, m."""
        return np.sum(self.lengths * self.sigma, axis=1)

    def travel_time(self) -> FloatArray:
        """``(pop,)`` the true travel time, s (inf where a chord is infeasible)."""
        with np.errstate(divide="ignore"):
            per = np.where(self.ground_speed > 0.0, self.lengths / self.ground_speed,
                           np.where(self.lengths > 0.0, np.inf, 0.0))
        return np.sum(per, axis=1)


@dataclass(frozen=True, kw_only=True)
class TravelModel:
    """How fast a vehicle moving at ``speed`` through the water covers paths in ``current``.

    Parameters
    ----------
    speed
        V, the speed through the water, m/s (> 0).
    current
        The water's velocity: an object with ``velocity(points (n, 3), t) -> (n, 3)`` (m/s;
        ``t`` s, a float or ``(n,)``) and ``steady``
        (:class:`uuvkit.scene.current.field.CurrentField`), or None for still water (the travel
        time is then length / V).
    start_time
        Time of the start in the field's time, s since its first time (ignored when steady).
    floor, weight
        The slowness's floor and excess weight (:mod:`uuvkit.planning.ground_speed`).
    tolerance
        The Picard sweeps stop when no time moves by more than this, s.
    sweeps
        None: sweep until ``tolerance`` (the reported times). A number: exactly that many
        sweeps after the first (robust mode's search and polish use ``SEARCH_SWEEPS``): a
        fixed number makes the objective a smooth function of the path, which the polish's
        finite differences need, and it costs a bounded number of field evaluations.
    """

    speed: float
    current: Any = None
    start_time: float = 0.0
    floor: float = FLOOR
    weight: float = EXCESS_WEIGHT
    tolerance: float = TIME_TOLERANCE
    sweeps: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", validation.real(self.speed, "speed", ParameterError,
                                                          low=0.0, low_open=True))
        object.__setattr__(self, "start_time", validation.real(
            self.start_time, "start_time", ParameterError))
        object.__setattr__(self, "floor", validation.real(self.floor, "floor", ParameterError,
                                                          low=0.0, high=1.0, low_open=True))
        object.__setattr__(self, "weight", validation.real(self.weight, "weight", ParameterError,
                                                           low=0.0))
        object.__setattr__(self, "tolerance", validation.real(
            self.tolerance, "tolerance", ParameterError, low=0.0, low_open=True))
        if self.sweeps is not None:
            validation.integer(self.sweeps, "sweeps", ParameterError, low=0, high=MAX_SWEEPS)

    @property
    def steady(self) -> bool:
        """True when the current does not change in time (or there is none)."""
        return self.current is None or bool(self.current.steady)

    def _velocity(self, points: FloatArray, times: FloatArray | float) -> FloatArray:
        flat = points.reshape(-1, 3)
        if self.current is None:
            return np.zeros_like(flat)
        t = times if np.isscalar(times) else np.asarray(times, dtype=np.float64).ravel()
        # the compiled interpolation when the field has one (CurrentField), same numbers
        evaluate = getattr(self.current, "compiled_velocity", self.current.velocity)
        return np.asarray(evaluate(flat, t), dtype=np.float64).reshape(flat.shape)

    def chords(self, points: ArrayLike) -> Chords:
        """Figures of each chord of the polylines ``points (pop, m, 3)`` (or ``(m, 3)``)."""
        from uuvkit.planning.ground_speed_kernels import chord_slowness

        array = np.asarray(points, dtype=np.float64)
        polylines = array[None] if array.ndim == 2 else array
        polylines = np.ascontiguousarray(polylines)
        pop, m = polylines.shape[0], polylines.shape[1]
        middle = 0.5 * (polylines[:, 1:] + polylines[:, :-1])
        V = self.speed

        def sweep(chord_times: FloatArray | float) -> tuple[Any, ...]:
            currents = self._velocity(middle, chord_times).reshape(pop, m - 1, 3)
            return (*chord_slowness(polylines, np.ascontiguousarray(currents), V, self.floor,
                                    self.weight), currents)

        def times_of(lengths: FloatArray, sigma: FloatArray) -> FloatArray:
            steps = lengths * sigma / V
            return self.start_time + np.concatenate(
                [np.zeros((pop, 1)), np.cumsum(steps, axis=1)], axis=1)

        if self.steady:
            lengths, sigma, v_g, excess, currents = sweep(self.start_time)
            times = times_of(lengths, sigma)
        else:
            # the first sweep takes the field as it is at the start everywhere
            lengths, sigma, v_g, excess, currents = sweep(self.start_time)
            times = times_of(lengths, sigma)
            for _ in range(MAX_SWEEPS if self.sweeps is None else self.sweeps):
                lengths, sigma, v_g, excess, currents = sweep(0.5 * (times[:, 1:] + times[:, :-1]))
                new = times_of(lengths, sigma)
                moved = float(np.max(np.abs(new - times)))
                times = new
                if self.sweeps is None and moved <= self.tolerance:
                    break
        return Chords(lengths, sigma, v_g, excess, times, currents)

    def snapshot(self, points: ArrayLike) -> FloatArray:
        """The current ``(n, 3)`` (m/s) at points ``(n, 3)`` at the start time."""
        return self._velocity(np.asarray(points, dtype=np.float64), self.start_time)


@dataclass(frozen=True, kw_only=True)
class TravelReport:
    """Travel figures of one path (:func:`travel_report`).

    Attributes
    ----------
    travel_time_s
        True travel time, s (inf when infeasible).
    feasible
        True when the vehicle can hold the path everywhere.
    infeasible_length_m
        Length of the stretches it cannot hold, m.
    worst_excess_m_s
        Largest excess of the current over what V can stem, m/s (< 0: the smallest margin).
    worst_point
        ``(3,)`` where that is, m.
    arc_length
        ``(k,)`` arc length of the profile points, m.
    ground_speed
        ``(k,)`` V_g there, m/s (the chords' values, 0 where infeasible).
    """

    travel_time_s: float
    feasible: bool
    infeasible_length_m: float
    worst_excess_m_s: float
    worst_point: FloatArray
    arc_length: FloatArray
    ground_speed: FloatArray


def travel_report(model: TravelModel, samples: ArrayLike,
                  profile_points: int = PROFILE_POINTS) -> TravelReport:
    """Travel time, feasibility and the ground-speed profile of the polyline ``samples (m, 3)``.

    ``samples`` are a path's dense samples (spacing a few cm): the midpoint rule on them is the
    integral of ``ds / V_g`` to O(spacing^2). The profile is thinned to ``profile_points``.
    """
    points = np.asarray(samples, dtype=np.float64)
    chords = model.chords(points)
    worst = int(np.argmax(chords.excess[0]))
    arc = np.concatenate([[0.0], np.cumsum(chords.lengths[0])])
    middle = 0.5 * (arc[1:] + arc[:-1])
    v_g = chords.ground_speed[0]
    if middle.size > profile_points:
        keep = np.unique(np.rint(np.linspace(0, middle.size - 1, profile_points)).astype(int))
        middle, v_g = middle[keep], v_g[keep]
    infeasible = chords.ground_speed[0] <= 0.0
    return TravelReport(
        travel_time_s=float(chords.travel_time()[0]),
        feasible=bool(chords.feasible[0]),
        infeasible_length_m=float(np.sum(chords.lengths[0][infeasible])),
        worst_excess_m_s=float(chords.excess[0][worst]),
        worst_point=0.5 * (points[worst] + points[worst + 1]),
        arc_length=middle,
        ground_speed=v_g,
    )


def drag_power(params: Any, speed: float) -> float:
    """Drag power (W) of a vehicle moving at ``speed`` (m/s) through the water in surge.

    ``(D_u V + D_|u|u V^2) V`` with the surge entries of ``linear_damping`` and
    ``quadratic_damping`` (eq. 25) of :class:`uuvkit.vehicle.VehicleParams`: the vehicle is taken
    to head along its velocity through the water (it crabs over the ground, not through water).
    """
    linear = float(params.linear_damping[0])
    quadratic = float(params.quadratic_damping[0])
    return (linear * speed + quadratic * speed * abs(speed)) * speed


def energy(params: Any, speed: float, travel_time: float) -> float:
    """Drag energy (J) of ``travel_time`` s at ``speed`` through the water (inf stays inf)."""
    return drag_power(params, speed) * travel_time if math.isfinite(travel_time) else math.inf


def start_seconds(current: Any, start_time: float | str) -> float:
    """``start_time`` as seconds since the current's first time.

    A number is taken as seconds already; a string as an ISO 8601 date and time, converted by
    :meth:`uuvkit.scene.current.field.CurrentField.field_time` (a field without dates refuses it).
    """
    if not isinstance(start_time, str):
        return validation.real(start_time, "start_time", ParameterError)
    if current is None:
        raise ParameterError(f"{start_time!r} is a date, but the scene has no current; give "
                             "seconds", field="start_time")
    return float(current.field_time(start_time))
