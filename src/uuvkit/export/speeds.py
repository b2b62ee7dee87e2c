"""Per-leg ground speeds of a mission: the speeds the plan assumed, legal in the current.

A plan made with a speed through the water V in a current moves over the ground at the
profile ``V_g(s)`` (arc length s along the spline; :mod:`uuvkit.planning.travel`), so it is at
arc length s at the time ``T(s) = t_0 + int_0^s ds' / V_g(s')``. A mission's leg k runs from
waypoint k (on the spline at arc length s_k, or pushed off it by at most the tolerance) to
waypoint k + 1; it carries

    **V_k = (s_(k+1) - s_k) / (T(s_(k+1)) - T(s_k))**,

the time-weighted mean of the plan's ground speed over the stretch the leg replaces (the mean
of V_g over the time spent there). In still water ``V_g = V`` and every leg carries V.

**Legal in the current.** A vehicle holding ground speed V_k along the leg's unit direction u
in water moving at c needs the speed through the water ``|V_k u - c|``. Along each leg this is
evaluated at :func:`leg_samples` points p (the leg's own, with the spline's arc length mapped
linearly onto it) in the scene's current at the plan's times T(s); the leg is legal when the
largest need is at most ``(1 + margin) V`` (``margin`` :data:`MARGIN`, 5 %). A leg that is not
is split at its midpoint (the halves lie on the certified leg, so they stay certified) and each
half gets its own V_k, down to :data:`MIN_SPLIT_LENGTH`. A piece that is still not legal has its
speed moved into the interval of ground speeds that is (``|v u - c| <= (1 + margin) V`` at every
sample), and is reported as adjusted; when that interval is empty the current beats the vehicle
there, which is reported as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from uuvkit.arrays import BoolArray, FloatArray, IntArray
from uuvkit.errors import InfeasibleError

#: Allowed excess of the speed through the water a leg needs over the plan's V (fraction).
MARGIN = 0.05
#: Legs are not split below this length, m.
MIN_SPLIT_LENGTH = 2.0
#: Samples per leg for the check: one every SAMPLE_SPACING m, at least MIN_SAMPLES.
SAMPLE_SPACING = 1.0
MIN_SAMPLES = 9
MAX_SAMPLES = 257


@dataclass(frozen=True, kw_only=True)
class Schedule:
    """When the plan is where: the time at arc lengths along the spline.

    Attributes
    ----------
    arc_length
        ``(n,)`` increasing arc lengths from 0 to the path's length, m.
    time
        ``(n,)`` the plan's field time there, s (``start_time`` at 0).
    speed
        V, the speed through the water the plan assumed, m/s.
    uniform
        True in still water (the ground speed is V everywhere): every leg then carries V
        exactly, not V to the trapezoid rule's rounding.
    """

    arc_length: FloatArray
    time: FloatArray
    speed: float
    uniform: bool = False

    @classmethod
    def of(cls, length: float, speed: float, start_time: float = 0.0,
           profile: tuple[FloatArray, FloatArray] | None = None,
           points: int = 20_001) -> Schedule:
        """The schedule of a path of ``length`` m flown at the ground-speed ``profile``
        ``(arc length (k,) m, V_g (k,) m/s)`` (None: still water, V_g = ``speed``).

        Raises
        ------
        InfeasibleError
            Where the profile's ground speed is not positive (the current beats the vehicle).
        """
        s = np.linspace(0.0, length, points)
        if profile is None:
            v_g = np.full(points, float(speed))
        else:
            at, values = (np.asarray(a, dtype=np.float64) for a in profile)
            if np.any(values <= 0.0):
                where = float(at[int(np.argmin(values))])
                raise InfeasibleError(f"the plan's ground speed is 0 at {where:.1f} m along the "
                                      "path (the current beats the vehicle there): no ground "
                                      "speed to command", field="speed")
            v_g = np.interp(s, at, values)
        # t(s) = t_0 + int ds / V_g (trapezoid rule)
        steps = 0.5 * (1.0 / v_g[1:] + 1.0 / v_g[:-1]) * np.diff(s)
        time = start_time + np.concatenate([[0.0], np.cumsum(steps)])
        return cls(arc_length=s, time=time, speed=float(speed), uniform=profile is None)

    def at(self, s: FloatArray | float) -> FloatArray:
        """The plan's time at arc lengths ``s`` (m), s."""
        return np.asarray(np.interp(s, self.arc_length, self.time))


@dataclass(frozen=True, kw_only=True)
class LegSpeeds:
    """A mission's legs with their ground speeds (module docstring).

    Attributes
    ----------
    points
        ``(m, 3)`` waypoints after splitting, m.
    arc_lengths
        ``(m,)`` the spline arc length each waypoint stands for, m.
    ground_speeds
        ``(m - 1,)`` the ground speed of each leg, m/s.
    needed
        ``(m - 1,)`` the largest speed through the water each leg needs at it, m/s.
    adjusted
        ``(m - 1,)`` True where a leg's speed was moved off the plan's mean to be legal.
    feasible
        ``(m - 1,)`` False where no ground speed along the leg is legal.
    parents
        ``(m - 1,)`` the index of the leg (before splitting) each leg is part of.
    speed, margin
        The plan's V (m/s) and the margin (fraction) the legs were checked against.
    """

    points: FloatArray
    arc_lengths: FloatArray
    ground_speeds: FloatArray
    needed: FloatArray
    adjusted: BoolArray
    feasible: BoolArray
    parents: IntArray
    speed: float
    margin: float

    @property
    def limit(self) -> float:
        """The largest legal speed through the water, m/s: ``(1 + margin) V``."""
        return (1.0 + self.margin) * self.speed


def leg_samples(length: float) -> FloatArray:
    """``(n,)`` fractions in [0, 1] at which a leg of ``length`` m is checked."""
    n = int(min(MAX_SAMPLES, max(MIN_SAMPLES, math.ceil(length / SAMPLE_SPACING) + 1)))
    return np.linspace(0.0, 1.0, n)


def _along(a: FloatArray, b: FloatArray, s_a: float, s_b: float, schedule: Schedule,
           current: Any) -> tuple[FloatArray, FloatArray, float]:
    """Unit direction ``(3,)``, the water velocity ``(n, 3)`` at the leg's samples at the
    plan's times, and the leg's mean ground speed V_k (module docstring)."""
    chord = b - a
    length = float(np.linalg.norm(chord))
    u = chord / length if length > 0 else np.zeros(3)
    f = leg_samples(length)
    times = schedule.at(s_a + f * (s_b - s_a))
    mean = (s_b - s_a) / float(times[-1] - times[0]) if times[-1] > times[0] \
        and not schedule.uniform else schedule.speed
    if current is None:
        return u, np.zeros((f.size, 3)), float(mean)
    points = a + f[:, None] * chord
    water = np.asarray(current.velocity(points, times), dtype=np.float64).reshape(-1, 3)
    return u, water, float(mean)


def _need(v: float, u: FloatArray, water: FloatArray) -> float:
    """The largest speed through the water holding ground speed ``v`` along ``u`` needs."""
    return float(np.max(np.linalg.norm(v * u - water, axis=1)))


def _legal_interval(u: FloatArray, water: FloatArray, limit: float) -> tuple[float, float]:
    """Ground speeds v with ``|v u - c| <= limit`` at every sample: [low, high] (empty when
    low > high). Per sample it is ``c.u -+ sqrt(limit^2 - |c - (c.u) u|^2)``."""
    along = water @ u
    cross2 = np.sum(water * water, axis=1) - along * along
    disc = limit * limit - cross2
    if np.any(disc < 0.0):
        return math.inf, -math.inf
    root = np.sqrt(disc)
    return float(np.max(along - root)), float(np.min(along + root))


def leg_speeds(points: FloatArray, arc_lengths: FloatArray, schedule: Schedule, current: Any,
               *, margin: float = MARGIN, min_split: float = MIN_SPLIT_LENGTH) -> LegSpeeds:
    """Legs and their ground speeds, split where the current changes too much (module
    docstring).

    Parameters
    ----------
    points
        ``(m, 3)`` the certified waypoints, m.
    arc_lengths
        ``(m,)`` the spline arc length of each waypoint, m (increasing).
    schedule
        The plan's times along the spline (:meth:`Schedule.of`).
    current
        The water's velocity (``velocity(points (n, 3), t (n,)) -> (n, 3)``, m/s), or None.
    margin, min_split
        Allowed excess over V (fraction) and the shortest leg that is split, m.

    Returns
    -------
    LegSpeeds
        The waypoints after splitting, their arc lengths, each leg's ground speed (m/s), the
        speed through the water it needs and whether it was adjusted.
    """
    limit = (1.0 + margin) * schedule.speed
    out_points = [np.asarray(points[0], dtype=np.float64)]
    out_s = [float(arc_lengths[0])]
    rows: list[tuple[float, float, bool, bool, int]] = []
    for k in range(points.shape[0] - 1):
        stack = [(np.asarray(points[k], dtype=np.float64), np.asarray(points[k + 1],
                                                                       dtype=np.float64),
                  float(arc_lengths[k]), float(arc_lengths[k + 1]))]
        while stack:  # depth first, so the pieces come out in order along the leg
            a, b, s_a, s_b = stack.pop()
            u, water, v = _along(a, b, s_a, s_b, schedule, current)
            need = _need(v, u, water)
            if need > limit and float(np.linalg.norm(b - a)) >= 2.0 * min_split:
                middle, s_mid = 0.5 * (a + b), 0.5 * (s_a + s_b)
                stack.append((middle, b, s_mid, s_b))
                stack.append((a, middle, s_a, s_mid))
                continue
            adjusted, feasible = False, True
            if need > limit:
                low, high = _legal_interval(u, water, limit)
                feasible = low <= high and high > 0.0
                if feasible:
                    v, adjusted = min(max(v, low, 1e-3 * schedule.speed), high), True
                    need = _need(v, u, water)
            rows.append((v, need, adjusted, feasible, k))
            out_points.append(b)
            out_s.append(s_b)
    table = np.array(rows, dtype=np.float64)
    return LegSpeeds(points=np.array(out_points), arc_lengths=np.array(out_s),
                     ground_speeds=table[:, 0], needed=table[:, 1],
                     adjusted=table[:, 2].astype(bool), feasible=table[:, 3].astype(bool),
                     parents=table[:, 4].astype(np.int64), speed=schedule.speed,
                     margin=margin)
