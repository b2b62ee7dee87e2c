"""Compiled (numba) versions of the vehicle equations for closed-loop simulation.

These kernels compute exactly what :meth:`uuvkit.vehicle.model.VehicleModel.derivative` and
:func:`uuvkit.vehicle.integrate.rk4_step` compute (the tests compare them to 1e-12), from the
model's constants packed into plain arrays by :meth:`VehicleModel.packed`. They can be called
from other ``@njit`` code::

    packed = model.packed()
    state = rk4_step(state, thrusts, dt, packed)

Importing this module imports numba (without an ahead-of-time build: :mod:`uuvkit.jit`);
the first call compiles (cached on disk, cache=True).
Called from Python, each call pays about 10-40 us of argument typing (the PackedModel tuple);
inside an ``@njit`` loop an RK4 step of mUUV-WJ-1 costs a few microseconds.
"""

from __future__ import annotations

import numpy as np

from uuvkit.frames import euler_rate_matrix as _euler_rate_matrix
from uuvkit.frames import rotation_matrix as _rotation_matrix
from uuvkit.jit import njit
from uuvkit.vehicle.model import PackedModel

# The very same scalar-style code as the plain frames functions, compiled.
rotation_matrix = njit(cache=True)(_rotation_matrix)
euler_rate_matrix = njit(cache=True)(_euler_rate_matrix)


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):  # type: ignore[no-untyped-def]
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def derivative_into(state, thrusts, current, packed, scratch, out):  # type: ignore[no-untyped-def]
    """Write d(state)/dt (12,) into ``out`` for a world current ``current`` (3,), m/s.

    ``scratch`` is a work array of at least 15 floats; nothing is allocated but R and T, so
    the closed loop's inner step stays cheap (see the model docstring for the physics).

    Fossen's relative-velocity form, coded through one momentum: with nu_c = [R^T v_c; 0] and
    p = M nu - M_A nu_c (= M_RB nu + M_A nu_r), C_RB(nu) nu + C_A(nu_r) nu_r equals
    [w x p1; w x p2 + v x p1 - v_c x (M_A nu_r)_1] (M_A diagonal; current irrotational).
    """
    R = rotation_matrix(state[3], state[4], state[5])
    T = euler_rate_matrix(state[3], state[4])
    u, v, w, p, q, r = state[6], state[7], state[8], state[9], state[10], state[11]
    for i in range(3):
        out[i] = R[i, 0] * u + R[i, 1] * v + R[i, 2] * w  # eq. 2
        out[3 + i] = T[i, 0] * p + T[i, 1] * q + T[i, 2] * r

    added = packed.added_mass
    force = scratch[0:6]
    h = scratch[6:12]
    vc = scratch[12:15]
    # the current in body axes, R^T v_c; the water-relative velocity is nu_r = nu - nu_c
    for i in range(3):
        vc[i] = R[0, i] * current[0] + R[1, i] * current[1] + R[2, i] * current[2]
    configuration = packed.configuration
    for i in range(6):  # B u
        acc = 0.0
        for j in range(configuration.shape[1]):
            acc += configuration[i, j] * thrusts[j]
        force[i] = acc

    # C_RB(nu) nu + C_A(nu_r) nu_r from the momentum [p1; p2] = M nu - M_A nu_c (Kirchhoff)
    mass = packed.mass_matrix
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += mass[i, j] * state[6 + j]
        h[i] = acc
    for i in range(3):
        h[i] -= added[i] * vc[i]
    ur, vr, wr = u - vc[0], v - vc[1], w - vc[2]
    c0, c1, c2 = _cross(p, q, r, h[0], h[1], h[2])
    c3, c4, c5 = _cross(p, q, r, h[3], h[4], h[5])
    d3, d4, d5 = _cross(u, v, w, h[0], h[1], h[2])
    e3, e4, e5 = _cross(vc[0], vc[1], vc[2], added[0] * ur, added[1] * vr, added[2] * wr)
    force[0] -= c0
    force[1] -= c1
    force[2] -= c2
    force[3] -= c3 + d3 - e3
    force[4] -= c4 + d4 - e4
    force[5] -= c5 + d5 - e5

    # D(nu_r) nu_r (eq. 24-25)
    for i in range(6):
        nu_r = state[6 + i] - vc[i] if i < 3 else state[6 + i]
        force[i] -= ((packed.linear_damping[i] + packed.quadratic_damping[i] * abs(nu_r))
                     * nu_r)

    # M_A nu_c': the body-axes current turns with the vehicle, d/dt R^T v_c = -w x R^T v_c
    f0, f1, f2 = _cross(p, q, r, vc[0], vc[1], vc[2])
    force[0] += added[0] * -f0
    force[1] += added[1] * -f1
    force[2] += added[2] * -f2

    # weight at P_G and buoyancy at the origin, in body axes (eq. 27-28): world z is R[2, :]
    net = packed.buoyancy[0] - packed.weight[0]
    fw0 = -packed.weight[0] * R[2, 0]
    fw1 = -packed.weight[0] * R[2, 1]
    fw2 = -packed.weight[0] * R[2, 2]
    force[0] += net * R[2, 0]
    force[1] += net * R[2, 1]
    force[2] += net * R[2, 2]
    g = packed.center_of_mass
    m0, m1, m2 = _cross(g[0], g[1], g[2], fw0, fw1, fw2)
    force[3] += m0
    force[4] += m1
    force[5] += m2

    inverse = packed.inverse_mass_matrix
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += inverse[i, j] * force[j]
        out[6 + i] = acc


#: Size of the work array of :func:`rk4_into`: k1..k4, the stage state, and the scratch.
RK4_WORK_ROWS = 6


@njit(cache=True)
def rk4_into(state, thrusts, current, dt, packed, work, out):  # type: ignore[no-untyped-def]
    """One classical RK4 step of length dt (s) into ``out``, thrusts and current held.

    ``work`` is a (RK4_WORK_ROWS, 15) array reused from step to step (no allocation).
    ``out`` may not be ``state``.
    """
    k1, k2, k3, k4, stage, scratch = work[0], work[1], work[2], work[3], work[4], work[5]
    derivative_into(state, thrusts, current, packed, scratch, k1)
    for i in range(12):
        stage[i] = state[i] + 0.5 * dt * k1[i]
    derivative_into(stage, thrusts, current, packed, scratch, k2)
    for i in range(12):
        stage[i] = state[i] + 0.5 * dt * k2[i]
    derivative_into(stage, thrusts, current, packed, scratch, k3)
    for i in range(12):
        stage[i] = state[i] + dt * k3[i]
    derivative_into(stage, thrusts, current, packed, scratch, k4)
    for i in range(12):
        out[i] = state[i] + (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def derivative_in_current(state, thrusts, current, packed):  # type: ignore[no-untyped-def]
    """d(state)/dt, (12,), in a world current ``current`` (3,), m/s."""
    out = np.empty(12)
    derivative_into(state, thrusts, current, packed, np.empty(15), out)
    return out


#: No current: the still-water kernels are the current kernels with v_c = 0 (bit for bit the
#: same numbers: every current term is then an exact zero).
_STILL_WATER = np.zeros(3)


@njit(cache=True)
def derivative(state, thrusts, packed):  # type: ignore[no-untyped-def]
    """d(state)/dt, (12,), for state (12,) and thrusts (n,) in N, in still water."""
    return derivative_in_current(state, thrusts, _STILL_WATER, packed)


@njit(cache=True)
def rk4_step_in_current(state, thrusts, current, dt, packed):  # type: ignore[no-untyped-def]
    """One classical RK4 step of length dt (s), thrusts (N) and world current (m/s) held."""
    out = np.empty(12)
    rk4_into(state, thrusts, current, dt, packed, np.empty((RK4_WORK_ROWS, 15)), out)
    return out


@njit(cache=True)
def rk4_step(state, thrusts, dt, packed):  # type: ignore[no-untyped-def]
    """One classical Runge-Kutta 4 step of length dt (s), thrusts (N) held over the step."""
    return rk4_step_in_current(state, thrusts, _STILL_WATER, dt, packed)


@njit(cache=True)
def outside_envelope(state, max_speed, max_rate, max_distance, max_pitch):  # type: ignore[no-untyped-def]
    """True when a state is non-finite or outside the sane envelope (see integrate.Envelope)."""
    for i in range(12):
        if not np.isfinite(state[i]):
            return True
    speed = np.sqrt(state[6] ** 2 + state[7] ** 2 + state[8] ** 2)
    rate = np.sqrt(state[9] ** 2 + state[10] ** 2 + state[11] ** 2)
    distance = np.sqrt(state[0] ** 2 + state[1] ** 2 + state[2] ** 2)
    return (speed > max_speed or rate > max_rate or distance > max_distance
            or abs(state[4]) > max_pitch)


@njit(cache=True)
def integrate(state0, times, thrust_table, packed, out,  # type: ignore[no-untyped-def]
              max_speed, max_rate, max_distance, max_pitch):
    """RK4 over ``times`` (m + 1,), thrusts ``thrust_table[k]`` held on step k, into ``out``.

    ``out`` (m + 1, 12) receives the states. Returns -1, or the index of the first state outside
    the envelope (that state is stored; later rows are left untouched).
    """
    out[0] = state0
    if outside_envelope(state0, max_speed, max_rate, max_distance, max_pitch):
        return 0
    for k in range(times.shape[0] - 1):
        out[k + 1] = rk4_step(out[k], thrust_table[k], times[k + 1] - times[k], packed)
        if outside_envelope(out[k + 1], max_speed, max_rate, max_distance, max_pitch):
            return k + 1
    return -1


__all__ = ["RK4_WORK_ROWS", "PackedModel", "derivative", "derivative_in_current",
           "derivative_into", "integrate", "outside_envelope", "rk4_into", "rk4_step",
           "rk4_step_in_current"]
