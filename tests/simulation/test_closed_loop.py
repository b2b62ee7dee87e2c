"""The compiled closed loop against independent definitions."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.linalg import expm

from uuvkit import control, vehicle
from uuvkit.errors import ParameterError, SimulationDiverged
from uuvkit.guidance import Reference, TuningReferenceSpec, tuning_reference
from uuvkit.simulation import CostWeights, SimulationOptions, simulate
from uuvkit.simulation.tracking import track_path
from uuvkit.vehicle.integrate import rk4_step

KNOTS = np.array([[0.5, 0.5, -10.5], [2.5, 2.0, -10.3], [5.0, 2.5, -10.0],
                  [7.5, 1.5, -10.2], [10.0, 0.5, -10.5]])


def step_reference(z_target: float, duration: float, dt: float = 0.01) -> Reference:
    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    position = np.zeros((n, 3))
    position[:, 2] = z_target
    zeros = np.zeros((n, 3))
    return Reference(t=t, position=position, attitude=zeros, velocity=zeros,
                     attitude_rate=zeros)


def neutral_linear_vehicle() -> vehicle.VehicleModel:
    """The preset with buoyancy equal to weight and no quadratic damping: heave is linear."""
    p = vehicle.preset_params()
    volume = p.mass / p.water_density
    return vehicle.VehicleModel(dataclasses.replace(p, volume=volume,
                                                    quadratic_damping=(0.0,) * 6))


def test_pid_heave_matches_the_exact_sampled_data_solution():
    model = neutral_linear_vehicle()
    p = model.params
    gains = dict(kp=3.0, ki=0.8, kd=2.0)
    tiny = control.PIDGains(kp=1e-9, ki=1e-9, kd=1e-9)  # other channels see zero error anyway
    pid = control.PIDParams(surge=tiny, sway=tiny, heave=control.PIDGains(**gains), roll=tiny,
                            pitch=tiny, yaw=tiny)
    dt, z_target = 0.01, 0.5
    ref = step_reference(z_target, 8.0, dt)
    run = simulate(model, pid, ref, initial_state=np.zeros(12))

    # Independent derivation: heave mass M, linear damping D, force per unit command from the
    # jets' z components; the PID holds its command over each sample (zero-order hold).
    heave_thrusts = model.allocate(np.array([0, 0, 1.0, 0, 0, 0]))
    force_per_command = sum(heave_thrusts[i] * np.asarray(th.direction)[2]
                            for i, th in enumerate(p.thrusters))
    M = p.mass + p.added_mass[2]
    D = p.linear_damping[2]
    A = np.array([[0.0, 1.0], [0.0, -D / M]])
    B = np.array([[0.0], [force_per_command / M]])
    aug = expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
    Phi, Gamma = aug[:2, :2], aug[:2, 2]
    s = np.zeros(2)
    integral = 0.0
    expected = []
    # derivative on the measurement -w, through the first-order filter T_f = kd / (10 kp)
    smoothing = 1.0 - np.exp(-dt / (gains["kd"] / (10.0 * gains["kp"])))
    derivative = 0.0
    for k in range(ref.t.size):
        expected.append(s[0])
        e = z_target - s[0]
        integral += e * dt
        derivative = -s[1] if k == 0 else derivative + smoothing * (-s[1] - derivative)
        tau = gains["kp"] * e + gains["ki"] * integral + gains["kd"] * derivative
        s = Phi @ s + Gamma * tau
    np.testing.assert_allclose(run.states[:, 2], expected, atol=1e-7)
    np.testing.assert_allclose(run.states[:, [0, 1, 3, 4, 5]], 0.0, atol=1e-9)
    assert run.states[-1, 2] > 0.5 * z_target  # the step response is under way



@pytest.mark.parametrize("weight", [0.0, 0.5, 1.0])
def test_pid_derivative_weight_matches_the_sampled_data_solution_of_a_ramp(weight):
    """Heave follows z_d = v t. Derivative d = c v - w (setpoint weighting, filtered): the same
    exact sampled-data recursion as above, and the steady lag of PD on M s^2 + D s is the
    closed form (D + (1 - c) kd) v / kp."""
    model = neutral_linear_vehicle()
    p = model.params
    gains = dict(kp=3.0, ki=1e-9, kd=2.0)
    tiny = control.PIDGains(kp=1e-9, ki=1e-9, kd=1e-9)
    pid = control.PIDParams(surge=tiny, sway=tiny, heave=control.PIDGains(**gains), roll=tiny,
                            pitch=tiny, yaw=tiny, derivative_weight=weight)
    dt, v, duration = 0.01, 0.02, 40.0
    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    position, velocity, zeros = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    position[:, 2], velocity[:, 2] = v * t, v
    ref = Reference(t=t, position=position, attitude=zeros, velocity=velocity,
                    attitude_rate=zeros)
    run = simulate(model, pid, ref, initial_state=np.zeros(12))

    M, D = p.mass + p.added_mass[2], p.linear_damping[2]
    A = np.array([[0.0, 1.0], [0.0, -D / M]])
    aug = expm(np.block([[A, np.array([[0.0], [1.0 / M]])], [np.zeros((1, 3))]]) * dt)
    Phi, Gamma = aug[:2, :2], aug[:2, 2]
    smoothing = 1.0 - np.exp(-dt / (gains["kd"] / (10.0 * gains["kp"])))
    s, integral, derivative, expected = np.zeros(2), 0.0, 0.0, []
    for k in range(n):
        expected.append(s[0])
        e = position[k, 2] - s[0]
        integral += e * dt
        raw = weight * v - s[1]
        derivative = raw if k == 0 else derivative + smoothing * (raw - derivative)
        s = Phi @ s + Gamma * (gains["kp"] * e + gains["ki"] * integral
                               + gains["kd"] * derivative)
    np.testing.assert_allclose(run.states[:, 2], expected, atol=1e-7)
    lag = position[-1, 2] - run.states[-1, 2]
    assert lag == pytest.approx((D + (1.0 - weight) * gains["kd"]) * v / gains["kp"], rel=1e-3)


class PlainDerivative:
    """The PID's rate input, written out: the error rate with the reference held still, through
    a first-order filter of time constant kd / (10 kp); the fuzzy controllers use the error
    rate itself."""

    def __init__(self, params, dt):
        self.pid = isinstance(params, control.PIDParams)
        if self.pid:
            kp, _, kd = params.gains().T
            self.smoothing = 1.0 - np.exp(-dt / (kd / (10.0 * kp)))
        self.value = None

    def __call__(self, state, reference_row, rate):
        if not self.pid:
            return rate
        still = np.concatenate([reference_row[:6], np.zeros(6)])
        _, measured = control.tracking_error(state, still)
        self.value = measured if self.value is None else (
            self.value + self.smoothing * (measured - self.value))
        return self.value


@pytest.mark.parametrize("family", ["pid", "t1", "it2"])
def test_compiled_loop_equals_a_plain_python_loop(family):
    model = vehicle.preset()
    params = control.controller_kind(family).params_type().hand_tuned()
    ref = tuning_reference(TuningReferenceSpec(duration=1.5, seed=11))
    weights = CostWeights(position=2.0, attitude=0.5, thrust=0.01)
    run = simulate(model, params, ref, weights=weights)

    alloc = np.column_stack([model.allocate(np.eye(6)[c]) for c in range(6)])
    stacked = ref.stacked()
    state = run.states[0].copy()
    integral = np.zeros(6)
    total = 0.0
    derivative = PlainDerivative(params, ref.dt)
    for k in range(ref.t.size):
        np.testing.assert_allclose(run.states[k], state, rtol=1e-9, atol=1e-11)
        error, rate = control.tracking_error(state, stacked[k])
        integral = integral + error * ref.dt
        rate = derivative(state, stacked[k], rate)
        thrusts = alloc @ control.controller_output(params, error, rate, integral)
        np.testing.assert_allclose(run.thrusts[k], thrusts, rtol=1e-9, atol=1e-11)
        e = stacked[k, :6] - state[:6]
        e[3:] = (e[3:] + np.pi) % (2 * np.pi) - np.pi
        total += (weights.p_diagonal() @ e**2 + weights.thrust * thrusts @ thrusts) * ref.dt
        assert run.cost[k] == pytest.approx(total, rel=1e-9)
        state = rk4_step(model, state, thrusts, ref.dt)


def test_halving_the_step_changes_J_by_less_than_half_a_percent():
    it2 = control.IT2Params.hand_tuned()
    coarse = track_path(KNOTS, it2, options=SimulationOptions(substeps=1))
    fine = track_path(KNOTS, it2, options=SimulationOptions(substeps=2))
    assert abs(fine.J - coarse.J) / fine.J < 0.005


def test_a_diverging_loop_raises_and_says_when():
    huge = control.PIDGains(kp=1e7, ki=1e5, kd=1e6)
    pid = control.PIDParams(surge=huge, sway=huge, heave=huge, roll=huge, pitch=huge, yaw=huge)
    ref = step_reference(0.5, 5.0)
    p = vehicle.preset_params()
    ideal_jets = vehicle.VehicleModel(dataclasses.replace(p, thrusters=tuple(
        dataclasses.replace(t, max_forward_thrust=np.inf, max_reverse_thrust=np.inf)
        for t in p.thrusters)))
    with pytest.raises(SimulationDiverged, match=r"diverged at t = \d") as caught:
        simulate(ideal_jets, pid, ref, initial_state=np.zeros(12))
    assert 0.0 < caught.value.time < 5.0 and caught.value.state.shape == (12,)


def test_thrust_limits_hold_and_infinite_limits_change_nothing():
    pid = control.PIDParams.hand_tuned()
    nominal = track_path(KNOTS, pid)
    unlimited = track_path(KNOTS, pid, options=SimulationOptions(thrust_limit=np.inf,
                                                                 thrust_lag=0.0))
    np.testing.assert_array_equal(nominal.states, unlimited.states)
    limit = 0.6 * float(np.max(np.abs(nominal.thrusts)))
    limited = track_path(KNOTS, pid, options=SimulationOptions(thrust_limit=limit))
    assert np.max(np.abs(limited.thrusts)) <= limit
    assert np.max(np.abs(limited.thrusts)) == pytest.approx(limit)
    assert not np.array_equal(limited.states, nominal.states)


def test_a_thruster_lag_is_first_order():
    model = vehicle.preset()
    pid = control.PIDParams.hand_tuned()
    ref = step_reference(-9.5, 0.5)
    state0 = np.zeros(12)
    state0[2] = -10.0
    lagged = simulate(model, pid, ref, initial_state=state0,
                      options=SimulationOptions(thrust_lag=0.2))
    ideal = simulate(model, pid, ref, initial_state=state0)
    # first sample: the applied thrust has moved (1 - exp(-dt / T)) of the way to the command
    np.testing.assert_allclose(lagged.thrusts[0], (1 - np.exp(-0.01 / 0.2)) * ideal.thrusts[0],
                               rtol=1e-12)


def test_bad_options_are_refused():
    with pytest.raises(ParameterError, match="substeps"):
        SimulationOptions(substeps=0)
    with pytest.raises(ParameterError, match="thrust_lag"):
        SimulationOptions(thrust_lag=-1.0)
    with pytest.raises(ParameterError, match="initial_state"):
        simulate(vehicle.preset(), control.PIDParams.hand_tuned(), step_reference(0, 1),
                 initial_state=np.full(12, np.nan))


def test_summary_reports_the_thrust_used_saturation_and_the_start_transient():
    pid = control.PIDParams.hand_tuned()
    limit = 0.25
    run = track_path(KNOTS, pid, options=SimulationOptions(thrust_limit=limit))
    summary = run.summary()
    assert summary["max_abs_thrust_N"] == pytest.approx(np.max(np.abs(run.thrusts)))
    assert summary["max_abs_thrust_N"] <= limit
    # brute force: a sample is saturated when some jet sits at +-limit
    at_limit = np.any(np.abs(np.abs(run.thrusts) - limit) < 1e-9, axis=1)
    assert 0.0 < summary["saturated_fraction"] == pytest.approx(at_limit.mean())
    # J of the first second: the running cost's value at the last sample before t = 1 s,
    # summed by hand from the per-sample increments
    increments = np.diff(np.concatenate([[0.0], run.cost]))
    assert summary["J_first_second"] == pytest.approx(increments[run.t < 1.0].sum(), rel=1e-12)
    assert summary["J_first_second_share"] == pytest.approx(summary["J_first_second"] / run.J)
    assert summary["peak_yaw_rate_demand_rad_s"] == pytest.approx(
        np.max(np.abs(run.reference.attitude_rate[:, 2])))
    free = track_path(KNOTS, pid)
    assert free.summary()["saturated_fraction"] == 0.0  # 3 N jets are not reached here
