"""The compiled closed loop (numba). Imported on first simulation; compiles once, cached on disk.

One control step k at time t_k = k * T_c::

    error, rate = tracking error of the state against reference row k   (eq. 32-36)
    integral   += error * T_c                                            (PID only)
    tau         = controller(error, rate, integral)                      (six channels)
    command     = A @ tau                                                (eq. 37-38 allocation)
    thrusts     = saturate(first-order lag(command))                     (ideal by default)
    J          += (e^T P e + U^T Q U) * T_c,  e = q_d - q                (eq. 48, rectangle rule)
    state       = RK4 over T_c in `substeps` steps, thrusts held         (zero-order hold)
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uuvkit.control.kernels import controller_output, tracking_error
from uuvkit.vehicle.kernels import outside_envelope, rk4_step


@njit(cache=True)
def _wrap(angle):  # type: ignore[no-untyped-def]
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def closed_loop(state0, reference, sample_time, substeps, packed_model, kind, packed_control,
                allocation, p_diag, q_diag, thrust_limit, lag_factor,
                envelope, states, thrusts, cost):  # type: ignore[no-untyped-def]
    """Run the loop over every reference row; write states, thrusts and running J in place.

    Parameters
    ----------
    state0 : (12,) initial state.
    reference : (N, 12) rows [position, attitude, velocity, attitude_rate] (Reference.stacked).
    sample_time : controller sample time T_c, s.
    substeps : RK4 steps per control step.
    packed_model : vehicle constants (VehicleModel.packed()).
    kind, packed_control : controller family code and its packed parameters.
    allocation : (n_thrusters, 6) matrix from the six channel commands to thrusts.
    p_diag, q_diag : diagonals of P (6,) and Q (n_thrusters,) of eq. 48.
    thrust_limit : (n_thrusters,) largest |thrust| per jet, N (inf: no limit).
    lag_factor : 1 - exp(-T_c / T_lag) of a first-order thruster lag (1: no lag).
    envelope : (4,) max speed (m/s), max rate (rad/s), max distance (m), max |pitch| (rad).
    states : (N, 12) out; thrusts : (N, n_thrusters) out; cost : (N,) out, J up to row k.

    Returns
    -------
    -1 when the run completed, else the index of the first row whose state left the envelope.
    """
    n = reference.shape[0]
    n_thr = allocation.shape[0]
    state = state0.copy()
    integral = np.zeros(6)
    applied = np.zeros(n_thr)
    h = sample_time / substeps
    total = 0.0
    for k in range(n):
        states[k] = state
        if outside_envelope(state, envelope[0], envelope[1], envelope[2], envelope[3]):
            return k
        error, rate = tracking_error(state, reference[k])
        for c in range(6):
            integral[c] += error[c] * sample_time
        tau = controller_output(kind, packed_control, error, rate, integral)
        for i in range(n_thr):
            command = 0.0
            for c in range(6):
                command += allocation[i, c] * tau[c]
            applied[i] += lag_factor * (command - applied[i])
            limit = thrust_limit[i]
            if applied[i] > limit:
                applied[i] = limit
            elif applied[i] < -limit:
                applied[i] = -limit
            thrusts[k, i] = applied[i]
        step_cost = 0.0
        for c in range(3):
            e = reference[k, c] - state[c]
            step_cost += p_diag[c] * e * e
        for c in range(3, 6):
            e = _wrap(reference[k, c] - state[c])
            step_cost += p_diag[c] * e * e
        for i in range(n_thr):
            step_cost += q_diag[i] * applied[i] * applied[i]
        total += step_cost * sample_time
        cost[k] = total
        for _ in range(substeps):
            state = rk4_step(state, applied, h, packed_model)
    return -1
