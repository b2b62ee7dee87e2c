"""Open-loop simulation with fixed-step classical Runge-Kutta 4.

Step size: the default ``dt = 0.01`` s. The fastest mode of mUUV-WJ-1 is heave damping with time
constant (m + m_aFZ) / D_FZ = 0.59 s, so 0.01 s is 1/59 of it: far inside RK4's stability limit
(about 2.8 time constants) and accurate to about 1e-9 in every state entry (m, rad, m/s, rad/s;
measured against dt / 16 over a 10 s tumbling manoeuvre under thrust; the global error falls as
dt^4). It is also the 100 Hz sample time of
the closed-loop controllers, so open- and closed-loop runs share one grid.

Thrusts are held constant over each step (zero-order hold), as a controller sampled at dt holds
them; a callable thrust schedule is sampled at the start of each step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError, SimulationDiverged
from uuvkit.vehicle.model import VehicleModel

ThrustSchedule = FloatArray | Callable[[float], FloatArray]

#: Default fixed step, s (module docstring).
DEFAULT_DT = 0.01
#: Most RK4 steps one run takes (duration / dt): the states alone take 96 bytes a step, so a
#: larger request is refused with a clear error instead of exhausting memory.
MAX_STEPS = 2_000_000


@dataclass(frozen=True, kw_only=True)
class Envelope:
    """Limits beyond which a simulation is taken to have diverged.

    Parameters
    ----------
    max_speed
        |(u, v, w)|, m/s (a 30 cm vehicle with 1 N jets moves at tenths of a m/s).
    max_rate
        |(p, q, r)|, rad/s.
    max_distance
        |(x, y, z)| from the world origin, m.
    max_pitch
        |pitch|, rad: the Euler-angle kinematics is singular at pi/2.
    """

    max_speed: float = 100.0
    max_rate: float = 100.0
    max_distance: float = 1.0e6
    max_pitch: float = 0.5 * math.pi - 1.0e-6

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_rate", "max_distance", "max_pitch"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise ParameterError(f"must be a finite number > 0, got {value!r}", field=name)

    def violation(self, state: FloatArray) -> str | None:
        """Why ``state`` (12,) is outside the envelope, or None."""
        if not np.all(np.isfinite(state)):
            return "the state is not finite"
        checks = (
            ("speed", float(np.linalg.norm(state[6:9])), self.max_speed, "m/s"),
            ("angular rate", float(np.linalg.norm(state[9:12])), self.max_rate, "rad/s"),
            ("distance from the origin", float(np.linalg.norm(state[:3])), self.max_distance,
             "m"),
            ("|pitch|", abs(float(state[4])), self.max_pitch, "rad"),
        )
        for what, value, limit, unit in checks:
            if value > limit:
                return f"{what} {value:.6g} {unit} exceeds {limit:.6g} {unit}"
        return None


class OpenLoopResult(NamedTuple):
    """An open-loop run.

    Attributes
    ----------
    t
        (m + 1,) times, s, from 0 to the duration.
    states
        (m + 1, 12) states at ``t``.
    thrusts
        (m + 1, n) thrusts, N: row k is applied from t[k] to t[k + 1]; the last row is the
        schedule at the final time (not applied).
    """

    t: FloatArray
    states: FloatArray
    thrusts: FloatArray


def rk4_step(model: VehicleModel, state: FloatArray, thrusts: FloatArray, dt: float) -> FloatArray:
    """One classical RK4 step (plain numpy, the definition the compiled kernel is tested against).

    Parameters
    ----------
    state
        (12,) state; not modified.
    thrusts
        (n,) thrusts, N, held over the step.
    dt
        Step, s.

    Returns
    -------
    ndarray
        ``(12,)`` the state after ``dt``.
    """
    s = np.asarray(state, dtype=float)
    k1 = model.derivative(s, thrusts)
    k2 = model.derivative(s + 0.5 * dt * k1, thrusts)
    k3 = model.derivative(s + 0.5 * dt * k2, thrusts)
    k4 = model.derivative(s + dt * k3, thrusts)
    return s + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def time_grid(duration: float, dt: float) -> FloatArray:
    """Times 0, dt, 2 dt, ..., ending exactly at ``duration`` (the last step may be shorter)."""
    for name, value in (("duration", duration), ("dt", dt)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
            raise ParameterError(f"must be a finite number > 0 s, got {value!r}", field=name)
    if duration > MAX_STEPS * dt:
        raise ParameterError(f"duration / dt = {duration / dt:.3g} steps, more than the "
                             f"{MAX_STEPS} a run takes; use a larger dt or a shorter run",
                             field="duration")
    steps = max(1, math.ceil(duration / dt - 1e-9))
    t = np.asarray(np.arange(steps + 1) * float(dt), dtype=np.float64)
    t[-1] = float(duration)
    return t


def _thrust_table(model: VehicleModel, thrusts: ThrustSchedule, t: FloatArray) -> FloatArray:
    n = model.n_thrusters
    if callable(thrusts):
        table = np.empty((t.size, n))
        for k, tk in enumerate(t):
            row = np.asarray(thrusts(float(tk)), dtype=float)
            if row.shape != (n,):
                raise ParameterError(f"the schedule returned shape {row.shape} at t = {tk} s, "
                                     f"expected ({n},)", field="thrusts")
            table[k] = row
    else:
        row = np.asarray(thrusts, dtype=float)
        if row.shape != (n,):
            raise ParameterError(f"must have shape ({n},), got {row.shape}", field="thrusts")
        table = np.repeat(row[None, :], t.size, axis=0)
    if not np.all(np.isfinite(table)):
        raise ParameterError("thrusts must be finite", field="thrusts")
    return table


def simulate_open_loop(
    model: VehicleModel,
    state0: FloatArray,
    thrusts: ThrustSchedule,
    *,
    duration: float,
    dt: float = DEFAULT_DT,
    envelope: Envelope | None = None,
) -> OpenLoopResult:
    """Integrate the vehicle from ``state0`` under given thrusts with fixed-step RK4.

    Parameters
    ----------
    model
        The vehicle.
    state0
        (12,) initial state (m, rad, m/s, rad/s); not modified.
    thrusts
        (n,) constant thrusts, N, or a callable t (s) -> (n,) sampled at each step start.
    duration
        Simulated time, s.
    dt
        Fixed step, s (default 0.01 s, module docstring).
    envelope
        Divergence limits (default :class:`Envelope()`).

    Returns
    -------
    OpenLoopResult
        Times ``(m + 1,)`` s, states ``(m + 1, 12)`` and thrusts ``(m + 1, n)`` N.

    Raises
    ------
    SimulationDiverged
        When the state becomes NaN/inf or leaves the envelope; the message gives the time and
        the state, also kept as the attributes ``time`` (s) and ``state`` (12,).
    """
    from uuvkit.vehicle import kernels

    env = envelope if envelope is not None else Envelope()
    x0 = np.array(state0, dtype=float)
    if x0.shape != (12,):
        raise ParameterError(f"must have shape (12,), got {x0.shape}", field="state0")
    t = time_grid(duration, dt)
    table = _thrust_table(model, thrusts, t)
    states = np.empty((t.size, 12))
    failed = kernels.integrate(x0, t, table, model.packed(), states, env.max_speed,
                               env.max_rate, env.max_distance, env.max_pitch)
    if failed >= 0:
        bad = states[failed]
        reason = env.violation(bad) or "the state left the envelope"
        error = SimulationDiverged(
            f"open-loop run diverged at t = {t[failed]:.6g} s: {reason}; "
            f"state = {np.array2string(bad, precision=6, separator=', ', max_line_width=10**6)}",
            time=float(t[failed]), state=np.array(bad))
        raise error
    return OpenLoopResult(t=t, states=states, thrusts=table)
