"""Constant-speed reference along a planned curve (eq. 68-70).

The vehicle is to travel the curve f(k), k in [0, 1], at constant speed V_d. Eq. 68 says
``|f'(k)| dk/dt = V_d``; rather than integrating eq. 70 step by step, we tabulate the arc
length s(k) once on a fine grid and invert ``s(k(t)) = V_d t``: the result is the same k(t)
without any drift of an ODE integrator. Desired signals (eq. 69)::

    x_d, y_d, z_d = f(k(t));  yaw_d = atan2(f_y'(k), f_x'(k)) (continuous);  roll_d = pitch_d = 0

with time derivatives ``v_d = V_d f'/|f'|`` and ``yaw_d' = (f_x' f_y'' - f_y' f_x'') /
(f_x'^2 + f_y'^2) dk/dt``. After the curve ends the reference holds at the goal, at rest.

**A planned ground-speed profile** (issue 16). A path planned for time through a current is
flown at a constant speed V *through the water*, so over the ground at ``V_g(s)`` (the plan's
``ground_speed_profile``). Given that profile, the reference moves along the curve at
``ds/dt = V_g(s)`` instead of ``V_d``: the time of arc length s is
``t(s) = int_0^s ds' / V_g(s')`` (trapezoid rule on the arc-length table), inverted like
``s = V_d t`` above, and the velocity reference is ``V_g f' / |f'|``. Between the profile's
points V_g is interpolated linearly (held at its ends).

**A yaw the vehicle can follow.** At a cusp or a near-cusp of the curve (a knot close to the
start, a tight loop) eq. 69's heading swings by up to pi in a fraction of a second: the
env-2 path of the paper's cost (seed 1) asks for 13 rad/s at t = 0.4 s. No thruster can produce
that, and the tracking cost J would then be decided by one start transient. So the desired yaw
follows the tangent heading through a rate limiter: each sample it moves towards the (wrapped)
heading by at most ``max_yaw_rate * T_c``, and the yaw-rate reference is the limiter's rate.
Where the curve turns slower than the limit, this is eq. 69 exactly. The position reference is
unchanged (the vehicles can sway), so the path itself is still flown.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.guidance.reference import Reference, check_sample_count

#: Default cruise speed V_d along the path, m/s (section 5 of the paper).
DEFAULT_SPEED = 0.2
#: Default controller sample time, s (100 Hz).
DEFAULT_SAMPLE_TIME = 0.01
#: Below this sine of the angle between the tangent and the vertical, yaw_d holds its last
#: value (eq. 69's atan2 is undefined on a vertical tangent and ill-conditioned near one).
VERTICAL_SINE = 0.05
#: Default largest yaw rate asked of the vehicle, rad/s (about 29 deg/s: a small vehicle's
#: brisk turn; the paper's paths turn at below 0.1 rad/s away from their cusps).
DEFAULT_MAX_YAW_RATE = 0.5
#: Grid points of the arc-length table; trapezoid error ~ (1/n)^2, about 1e-10 relative.
_TABLE_POINTS = 100_001


class Curve(Protocol):
    """What guidance needs of a path: position and derivatives at parameters k in [0, 1]."""

    def position(self, k: FloatArray) -> FloatArray: ...  # (n,) -> (n, 3)

    def derivative(self, k: FloatArray, order: int = 1) -> FloatArray: ...  # (n,) -> (n, 3)


@dataclass(frozen=True)
class ArcLengthTable:
    """Arc length s(k) of a curve on a fine grid, and its inverse k(s).

    Attributes
    ----------
    k
        (M,) parameter grid on [0, 1].
    s
        (M,) arc length from k = 0, m, non-decreasing.
    """

    k: FloatArray
    s: FloatArray

    @classmethod
    def of(cls, curve: Curve, points: int = _TABLE_POINTS) -> ArcLengthTable:
        """Tabulate s(k) by the trapezoid rule on the curve's speed |f'(k)|."""
        k = np.linspace(0.0, 1.0, points)
        speed = np.linalg.norm(curve.derivative(k, 1), axis=1)
        s = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(k))])
        return cls(k=k, s=s)

    @property
    def length(self) -> float:
        """Total arc length, m."""
        return float(self.s[-1])

    def parameter_at(self, s: FloatArray) -> FloatArray:
        """k at arc lengths ``s`` (m), clipped to [0, length]."""
        return np.interp(np.clip(s, 0.0, self.length), self.s, self.k)


def _held(values: FloatArray, valid: NDArray[np.bool_]) -> FloatArray:
    """``values`` with each invalid entry replaced by the last valid one before it (the first
    valid one for a leading run); unchanged where every entry is invalid."""
    if not np.any(valid) or np.all(valid):
        return values
    index = np.where(valid, np.arange(values.size), 0)
    np.maximum.accumulate(index, out=index)
    first = int(np.argmax(valid))
    index[: first] = first
    return values[index]


def rate_limited(yaw: FloatArray, yaw_rate: FloatArray, max_rate: float,
                 sample_time: float) -> tuple[FloatArray, FloatArray]:
    """A yaw signal that follows ``yaw`` (rad, continuous) moving at most ``max_rate`` (rad/s).

    Sample by sample: the step towards the target is clipped to ``max_rate * sample_time``;
    where the target moves slower than the limit and has been caught up, the output is the
    target itself and its rate ``yaw_rate``; elsewhere the rate is the limiter's. Returns the
    limited yaw (rad) and its rate (rad/s). A sequential recurrence (each sample depends on the
    previous), run once per reference.
    """
    out = np.array(yaw, dtype=float)
    rate = np.array(yaw_rate, dtype=float)
    step = max_rate * sample_time
    for i in range(1, out.size):
        target = yaw[i]
        previous = out[i - 1]
        # the target is continuous (unwrapped), so the way round is the plain difference
        change = target - previous
        if abs(change) <= step and abs(yaw_rate[i]) <= max_rate:
            out[i] = target
        else:
            move = min(max(change, -step), step)
            out[i] = previous + move
            rate[i] = move / sample_time
    return out, rate


def _profile(ground_speed: tuple[FloatArray, FloatArray]) -> tuple[FloatArray, FloatArray]:
    """A ground-speed profile's arc lengths and speeds, checked (increasing, finite, > 0)."""
    try:
        at, v_g = (np.asarray(a, dtype=np.float64) for a in ground_speed)
    except (TypeError, ValueError):
        raise ParameterError("must be (arc lengths, ground speeds)",
                             field="ground_speed") from None
    if at.ndim != 1 or at.shape != v_g.shape or at.size < 1:
        raise ParameterError(f"arc lengths and speeds must be two 1-D arrays of one length, got "
                             f"{at.shape} and {v_g.shape}", field="ground_speed")
    if not (np.all(np.isfinite(at)) and np.all(np.isfinite(v_g))):
        raise ParameterError("must be finite", field="ground_speed")
    if np.any(np.diff(at) <= 0.0):
        raise ParameterError("arc lengths must increase", field="ground_speed")
    if np.any(v_g <= 0.0):
        raise ParameterError(f"ground speeds must be > 0 m/s (the plan is infeasible in its "
                             f"current where not), got {float(np.min(v_g)):.4g}",
                             field="ground_speed")
    return at, v_g


def path_reference(
    curve: Curve,
    *,
    speed: float = DEFAULT_SPEED,
    sample_time: float = DEFAULT_SAMPLE_TIME,
    hold: float = 5.0,
    max_yaw_rate: float = DEFAULT_MAX_YAW_RATE,
    ground_speed: tuple[FloatArray, FloatArray] | None = None,
) -> Reference:
    """Reference signals for travelling ``curve`` at constant ``speed`` (eq. 68-70), or at a
    planned ground-speed profile.

    Parameters
    ----------
    curve
        Path with ``position(k)`` and ``derivative(k, order)`` for k in [0, 1].
    speed
        V_d, m/s (> 0).
    sample_time
        Spacing of the samples (the controller's sample time), s (> 0).
    hold
        Extra time at the goal after the curve ends, s (>= 0): the reference holds there.
    max_yaw_rate
        Largest yaw rate of the reference, rad/s (> 0; ``inf``: eq. 69 unlimited). See the
        module docstring.
    ground_speed
        None: constant ``speed``. Else ``(arc_length (k,), V_g (k,))``: the ground speed (m/s,
        > 0) at arc lengths (m, increasing) along the curve, which the reference follows
        (module docstring); ``speed`` is then not used.

    Returns
    -------
    Reference sampled at ``t = 0, sample_time, ...`` up to the travel time plus ``hold``
    (``length / speed + hold`` at constant speed).
    """
    for name, value, low in (("speed", speed, 0.0), ("sample_time", sample_time, 0.0)):
        if not np.isfinite(value) or value <= low:
            raise ParameterError(f"must be a finite number > 0, got {value}", field=name)
    if np.isnan(max_yaw_rate) or max_yaw_rate <= 0:
        raise ParameterError(f"must be > 0 (or inf), got {max_yaw_rate}", field="max_yaw_rate")
    if not np.isfinite(hold) or hold < 0:
        raise ParameterError(f"must be a finite number >= 0, got {hold}", field="hold")
    table = ArcLengthTable.of(curve)
    if table.length <= 0:
        raise ParameterError("the path has zero length", field="path")
    if ground_speed is None:
        travel = table.length / speed
        n = check_sample_count(travel + hold, sample_time, "speed")
        t = np.arange(n, dtype=float) * sample_time
        moving = speed * t < table.length * (1.0 - 1e-12)  # the final sample is at rest
        k = table.parameter_at(speed * t)
        along = np.full(n, float(speed))
    else:
        at, v_g = _profile(ground_speed)
        speeds = np.interp(table.s, at, v_g)
        # t(s) = int ds / V_g (trapezoid rule on the table)
        times = np.concatenate([[0.0], np.cumsum(0.5 * (1.0 / speeds[1:] + 1.0 / speeds[:-1])
                                                 * np.diff(table.s))])
        travel = float(times[-1])
        n = check_sample_count(travel + hold, sample_time, "ground_speed")
        t = np.arange(n, dtype=float) * sample_time
        moving = t < travel * (1.0 - 1e-12)
        k = np.interp(t, times, table.k)
        along = np.interp(np.interp(t, times, table.s), at, v_g)
    d1 = curve.derivative(k, 1)
    d2 = curve.derivative(k, 2)
    norm = np.linalg.norm(d1, axis=1)
    dk_dt = np.where(moving, along / np.maximum(norm, 1e-300), 0.0)  # eq. 70

    position = curve.position(k)  # eq. 69
    velocity = d1 * dk_dt[:, None]
    horizontal = d1[:, 0] ** 2 + d1[:, 1] ** 2
    # eq. 69 is undefined where the curve is (nearly) vertical: hold the last heading there
    # instead of asking for the huge yaw rates atan2 gives near its singularity
    heading = horizontal >= (VERTICAL_SINE * norm) ** 2
    yaw = _held(np.arctan2(d1[:, 1], d1[:, 0]), heading)  # eq. 69
    yaw = np.unwrap(yaw)  # made continuous
    yaw_rate = np.where(
        heading,
        (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.maximum(horizontal, 1e-300) * dk_dt,
        0.0,
    )
    if np.any(np.abs(yaw_rate) > max_yaw_rate):
        yaw, yaw_rate = rate_limited(yaw, yaw_rate, max_yaw_rate, sample_time)
    zeros = np.zeros(n)
    return Reference(
        t=t,
        position=position,
        attitude=np.column_stack([zeros, zeros, yaw]),
        velocity=velocity,
        attitude_rate=np.column_stack([zeros, zeros, yaw_rate]),
    )


def planned_ground_speed(plan: Any) -> tuple[FloatArray, FloatArray] | None:
    """The ground-speed profile a plan was made for (``travel.ground_speed_profile`` of a
    :class:`uuvkit.planning.PlanResult` planned with a speed through the water), or None."""
    travel = getattr(plan, "travel", None)
    profile = None if travel is None else travel.ground_speed_profile
    if profile is None or np.size(profile.arc_length_m) == 0:
        return None
    return _profile((profile.arc_length_m, profile.ground_speed_m_s))
