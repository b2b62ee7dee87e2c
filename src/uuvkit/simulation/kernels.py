"""The compiled closed loop (numba). Imported on first simulation; compiles once, cached on disk.

One control step k at time t_k = k * T_c::

    measured    = state at t_(k - delay) (t_0 before), its pose + noise row  (sensors)
    error, rate = tracking error of `measured` against reference row k       (eq. 32-36)
    integral   += error * T_c, unless anti-windup holds it (below)               (PID only)
    PID: rate   = low-pass(c rate + (1 - c) rate against row k held still) (c = 0: on y)
    tau         = controller(error, rate, integral), N and N m               (six channels)
    command     = allocator(tau): sat(A @ tau), tau in N and N m             (eq. 37-38 allocation)
    thrusts     = first-order lag(command)                                   (ideal by default)
    J          += (e^T P e + U^T Q U) * T_c,  e = q_d - q (true state)       (eq. 48, rectangle)
    water       = current[k] + field(position, t0 + t_k)                    (world, m/s)
    state       = RK4 over T_c in `substeps` steps, thrusts and water held   (zero-order hold)

Saturation keeps the direction of the allocated thrust vector: when a jet's command exceeds its
limit, the whole vector is scaled down by the largest factor that brings every jet within its
limit (:func:`uuvkit.vehicle.allocation_kernels.allocate_into`; or each jet is clipped). A
first-order lag of commands within the limits stays within them; a last clip only guards the
rounding of the lag update. With zero current, zero noise, no delay, limits never reached and no
lag every step computes exactly the numbers of the ideal loop.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from uuvkit.control import layout
from uuvkit.control.kernels import controller_output, tracking_error
from uuvkit.guidance import los as _los
from uuvkit.jit import njit
from uuvkit.scene.current.kernels import current_at
from uuvkit.vehicle.allocation_kernels import allocate_into
from uuvkit.vehicle.kernels import RK4_WORK_ROWS, outside_envelope, rk4_into

# the guidance step's helpers compile from the very same source
for _helper in (_los._leg_length, _los._switch_legs, _los._advance_target):
    register_jitable(_helper)
#: Compiled :func:`uuvkit.guidance.los.los_row` (the same source).
los_row = njit(cache=True)(_los.los_row)


@njit(cache=True)
def _wrap(angle):  # type: ignore[no-untyped-def]
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def closed_loop(state0, reference, sample_time, substeps, packed_model, kind, packed_control,
                alloc_kind, alloc_matrix, alloc_lower, alloc_upper, p_diag, q_diag,
                lower, upper, lag_factor, current, current_field, time0, noise, delay, envelope,
                states, thrusts, cost, route, route_speeds, guidance, memory,
                legs, anti_windup):  # type: ignore[no-untyped-def]
    """Run the loop over every reference row; write states, thrusts and running J in place.

    Parameters
    ----------
    state0 : (12,) initial state.
    reference : (N, 12) rows [position, attitude, velocity, attitude_rate] (Reference.stacked).
    sample_time : controller sample time T_c, s.
    substeps : RK4 steps per control step.
    packed_model : vehicle constants (VehicleModel.packed()) of the simulated vehicle.
    kind, packed_control : controller family code and its packed parameters.
    alloc_kind, alloc_matrix, alloc_lower, alloc_upper : the nominal vehicle's allocator
        (:class:`uuvkit.vehicle.allocation.CompiledAllocator`): tau (N, N m) -> thrusts (N).
    p_diag, q_diag : diagonals of P (6,) and Q (n_thrusters,) of eq. 48.
    lower, upper : (n_thrusters,) thrust range of the simulated vehicle's jets, N.
    lag_factor : (n_thrusters,) 1 - exp(-T_c / T_lag) of each thruster's lag (1: none).
    current : (N, 3) world current, m/s, held over sample k.
    current_field : a :class:`~uuvkit.scene.current.field.CurrentPack`, evaluated at the vehicle's
        position and time ``time0 + k T_c`` (s in the field's time) at each sample and added
        to ``current[k]`` (a still field packs as one zero node).
    noise : (N, 6) added to the pose [x, y, z, roll, pitch, yaw] measured at sample k, m, rad.
    delay : measurement delay, whole samples (>= 0).
    envelope : (4,) max speed (m/s), max rate (rad/s), max distance (m), max |pitch| (rad).
    states : (N, 12) out; thrusts : (N, n_thrusters) out; cost : (N,) out, J up to row k.
    route, route_speeds, guidance, memory, legs : waypoint guidance
        (:mod:`uuvkit.guidance.los`), off when ``route`` has fewer than two rows: else row k of
        ``reference`` is overwritten at step k by the LOS row for the measured position
        (waypoints ``route`` (m, 3), leg ground speeds ``route_speeds`` (m - 1,), ``guidance``
        = [lookahead, acceptance radius] m, the guidance ``memory`` in/out), ``legs[k]`` is the
        active leg, and the run stops after the step at which the last waypoint is reached
        (``memory[MEMORY_DONE]`` then holds that step + 1).
    anti_windup : True to hold the PID's integral by conditional integration (Astrom &
        Hagglund, *Advanced PID Control*, ISA 2006, sec. 3.5, "conditional integration"):
        channel c does not integrate at step k when the allocation of step k - 1 put some jet
        at its limit and ``error_c`` has the sign of that step's ``tau_c`` (integrating would
        drive the command further into saturation). Until a limit is reached it changes
        nothing.

    Returns
    -------
    -1 when the run completed, else the index of the first row whose state left the envelope.
    """
    n = reference.shape[0]
    n_thr = alloc_matrix.shape[0]
    state = state0.copy()
    integral = np.zeros(6)
    pid = kind == layout.KIND_PID
    filtered = np.zeros(6)  # the PID's filtered derivative of the measurement
    filter_factor = np.ones(6)
    still = np.zeros(12)
    weight = packed_control[layout.PID_C] if pid else 0.0
    if pid:
        for c in range(6):
            tf = packed_control[layout.PID_TF + c]
            filter_factor[c] = 1.0 - math.exp(-sample_time / tf) if tf > 0.0 else 1.0
    applied = np.zeros(n_thr)
    command = np.zeros(n_thr)
    measured = np.empty(12)
    following = np.empty(12)
    work = np.empty((RK4_WORK_ROWS, 15))  # reused by every RK4 step: no allocation inside
    water = np.empty(3)
    h = sample_time / substeps
    total = 0.0
    guided = route.shape[0] >= 2
    arrived = False
    saturated = False  # the allocation of the previous step put a jet at its limit
    last_tau = np.zeros(6)
    for k in range(n):
        states[k] = state
        if outside_envelope(state, envelope[0], envelope[1], envelope[2], envelope[3]):
            return k
        seen = k - delay if k >= delay else 0
        measured[:] = states[seen]
        for c in range(6):
            measured[c] += noise[seen, c]
        if guided:
            arrived = los_row(measured, route, route_speeds, guidance[0], guidance[1],
                              sample_time, memory, reference[k])
            legs[k] = int(memory[_los.MEMORY_LEG])
        error, rate = tracking_error(measured, reference[k])
        for c in range(6):
            if not (anti_windup and saturated and error[c] * last_tau[c] > 0.0):
                integral[c] += error[c] * sample_time
        if pid:
            still[:6] = reference[k, :6]
            _, measured_rate = tracking_error(measured, still)
            for c in range(6):
                # c r' - y' (setpoint weighting): measured_rate is -y', rate is r' - y'
                measured_rate[c] += weight * (rate[c] - measured_rate[c])
                if k == 0:
                    filtered[c] = measured_rate[c]
                else:
                    filtered[c] += filter_factor[c] * (measured_rate[c] - filtered[c])
                rate[c] = filtered[c]
        tau = controller_output(kind, packed_control, error, rate, integral)
        allocate_into(alloc_kind, alloc_matrix, alloc_lower, alloc_upper, tau, command)
        saturated = False
        for i in range(n_thr):
            span = 1e-9 * max(1.0, abs(alloc_upper[i]), abs(alloc_lower[i]))
            if command[i] >= alloc_upper[i] - span or command[i] <= alloc_lower[i] + span:
                saturated = True
        for c in range(6):
            last_tau[c] = tau[c]
        for i in range(n_thr):
            applied[i] += lag_factor[i] * (command[i] - applied[i])
            if applied[i] > upper[i]:
                applied[i] = upper[i]
            elif applied[i] < lower[i]:
                applied[i] = lower[i]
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
        cx, cy, cz = current_at(current_field, state[0], state[1], state[2],
                                time0 + k * sample_time)
        water[0] = current[k, 0] + cx
        water[1] = current[k, 1] + cy
        water[2] = current[k, 2] + cz
        for _ in range(substeps):
            rk4_into(state, applied, water, h, packed_model, work, following)
            state, following = following, state
        if arrived:
            memory[_los.MEMORY_DONE] = k + 1.0
            return -1
    return -1
