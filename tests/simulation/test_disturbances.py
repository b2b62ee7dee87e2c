"""Disturbances in the compiled closed loop: current, sensor noise, delay, jet limits and lag."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_closed_loop import PlainDerivative  # same folder, on sys.path (rootdir import mode)

from uuvkit import control, vehicle
from uuvkit.errors import ParameterError
from uuvkit.guidance import Reference, TuningReferenceSpec, tuning_reference
from uuvkit.simulation import CostWeights, SimulationOptions, simulate
from uuvkit.simulation.closed_loop import SensorNoise, thrust_limits
from uuvkit.vehicle.allocation import CLIP_CODE, SCALE_CODE, SaturatingAllocator
from uuvkit.vehicle.allocation_kernels import allocate_into
from uuvkit.vehicle.current import CurrentModel
from uuvkit.vehicle.uncertainty import perturbed_params


def hold_reference(point: tuple[float, float, float], duration: float,
                   dt: float = 0.01) -> Reference:
    n = int(round(duration / dt)) + 1
    zeros = np.zeros((n, 3))
    return Reference(t=np.arange(n) * dt, position=np.tile(point, (n, 1)), attitude=zeros,
                     velocity=zeros, attitude_rate=zeros)


def limited_model(limits: list[float]) -> vehicle.VehicleModel:
    p = vehicle.preset_params()
    jets = tuple(dataclasses.replace(t, max_forward_thrust=m, max_reverse_thrust=m)
                 for t, m in zip(p.thrusters, limits, strict=True))
    return vehicle.VehicleModel(dataclasses.replace(p, thrusters=jets))


# --------------------------------------------------------------------------- plain definitions


def plain_saturate(command: np.ndarray, limit: np.ndarray, scale: bool) -> np.ndarray:
    out = np.array(command, dtype=float)
    if scale:
        over = np.abs(out) > limit
        if np.any(over):
            out = out * np.min(limit[over] / np.abs(out[over]))
    return np.clip(out, -limit, limit)


def plain_loop(model, nominal, params, reference, current, noise, options, weights):
    """The loop of uuvkit.simulation.kernels written out in numpy with the plain model."""
    alloc = np.column_stack([nominal.allocate(np.eye(6)[c]) for c in range(6)])
    limit = np.minimum(np.array(model.params.thrust_upper), options.thrust_limit)
    dt = reference.dt
    lag = 1.0 if options.thrust_lag == 0 else 1.0 - np.exp(-dt / options.thrust_lag)
    stacked = reference.stacked()
    state = np.zeros(12)
    state[:6] = stacked[0, :6]
    states, thrusts, costs = [], [], []
    integral = np.zeros(6)
    applied = np.zeros(6)
    total = 0.0
    derivative = PlainDerivative(params, dt)
    saturated, last_tau = False, np.zeros(6)  # conditional integration (anti-windup)
    for k in range(reference.t.size):
        states.append(state)
        seen = max(k - options.measurement_delay, 0)
        measured = states[seen].copy()
        measured[:6] += noise[seen]
        error, rate = control.tracking_error(measured, stacked[k])
        hold = options.anti_windup and saturated and (error * last_tau > 0)
        integral = integral + np.where(hold, 0.0, error * dt)
        rate = derivative(measured, stacked[k], rate)
        last_tau = control.controller_output(params, error, rate, integral)
        command = plain_saturate(alloc @ last_tau, limit, options.saturation == "scale")
        saturated = bool(np.any(np.abs(command) >= limit * (1 - 1e-9)))
        applied = np.clip(applied + lag * (command - applied), -limit, limit)
        thrusts.append(applied)
        e = stacked[k, :6] - state[:6]
        e[3:] = (e[3:] + np.pi) % (2 * np.pi) - np.pi
        total += (weights.p_diagonal() @ e**2 + weights.thrust * applied @ applied) * dt
        costs.append(total)
        state = plain_rk4(model, state, applied, current[k], dt)
    return np.array(states), np.array(thrusts), np.array(costs)


def plain_rk4(model, state, thrusts, current, dt):
    k1 = model.derivative(state, thrusts, current)
    k2 = model.derivative(state + 0.5 * dt * k1, thrusts, current)
    k3 = model.derivative(state + 0.5 * dt * k2, thrusts, current)
    k4 = model.derivative(state + dt * k3, thrusts, current)
    return state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


# --------------------------------------------------------------------------- tests


@pytest.mark.parametrize(("family", "saturation"), [("pid", "scale"), ("it2", "clip")])
def test_the_disturbed_compiled_loop_equals_a_plain_loop(family, saturation):
    # the controller side knows the real jets' limits; the model error is in the hydrodynamics
    nominal = limited_model([0.9, 0.9, 0.5, 0.8, 0.6, 0.6])
    model = vehicle.VehicleModel(perturbed_params(nominal.params, 0.2, np.random.default_rng(1)))
    params = control.controller_kind(family).params_type().hand_tuned()
    reference = tuning_reference(TuningReferenceSpec(duration=1.5, seed=4))
    rng = np.random.default_rng(2)
    current = CurrentModel.horizontal(0.15, 0.7, variation=0.3, time_constant=2.0).sample(
        reference.t, rng)
    noise = SensorNoise(position=0.01, attitude=0.02).sample(reference.t.size, rng)
    options = SimulationOptions(thrust_limit=0.7, thrust_lag=0.05, saturation=saturation,
                                measurement_delay=3)
    weights = CostWeights(position=2.0, attitude=0.5, thrust=0.01)
    run = simulate(model, params, reference, options=options, weights=weights, current=current,
                   measurement_noise=noise, nominal_vehicle=nominal)
    states, thrusts, costs = plain_loop(model, nominal, params, reference, current, noise,
                                        options, weights)
    assert np.max(np.abs(thrusts)) == pytest.approx(0.7, rel=1e-4)  # the limits are active
    np.testing.assert_allclose(run.states, states, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(run.thrusts, thrusts, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(run.cost, costs, rtol=1e-9)


def test_no_disturbance_is_the_nominal_loop_bit_for_bit():
    model = vehicle.preset()
    params = control.IT2Params.hand_tuned()
    reference = tuning_reference(TuningReferenceSpec(duration=3.0, seed=8))
    # with limits that bite, so the saturation path is part of what must agree
    nominal = simulate(model, params, reference, options=SimulationOptions(thrust_limit=0.5))
    assert nominal.saturated().mean() > 0.02
    n = reference.t.size
    explicit = simulate(limited_model([3.0] * 6), params, reference,
                        options=SimulationOptions(thrust_limit=0.5, thrust_lag=0.0,
                                                  measurement_delay=0),
                        current=np.zeros((n, 3)), measurement_noise=np.zeros((n, 6)),
                        nominal_vehicle=model)
    np.testing.assert_array_equal(explicit.states, nominal.states)
    np.testing.assert_array_equal(explicit.thrusts, nominal.thrusts)
    assert explicit.J == nominal.J


def test_clip_and_scale_differ_once_the_limits_bite():
    model = vehicle.preset()
    params = control.IT2Params.hand_tuned()
    reference = tuning_reference(TuningReferenceSpec(duration=3.0, seed=8))
    tight = 0.3  # N: well below what the steps of the tuning reference ask for
    scaled = simulate(model, params, reference, options=SimulationOptions(thrust_limit=tight))
    clipped = simulate(model, params, reference,
                       options=SimulationOptions(thrust_limit=tight, saturation="clip"))
    saturated = np.isclose(np.max(np.abs(scaled.thrusts), axis=1), tight)
    assert saturated.mean() > 0.05  # the limits are really active
    assert np.max(np.abs(clipped.thrusts)) <= tight and np.max(np.abs(scaled.thrusts)) <= tight
    assert not np.allclose(clipped.states, scaled.states, atol=1e-6)
    # before the first saturated sample the two runs are the same run
    first = int(np.argmax(saturated))
    np.testing.assert_array_equal(clipped.states[:first + 1], scaled.states[:first + 1])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-50, 50, allow_nan=False), min_size=6, max_size=6),
       st.lists(st.floats(0.1, 5.0), min_size=6, max_size=6), st.booleans())
def test_saturation_respects_every_limit_and_scaling_keeps_the_direction(command, limit, scale):
    command, limit = np.array(command), np.array(limit)
    out = np.empty(6)
    allocate_into(SCALE_CODE if scale else CLIP_CODE, np.eye(6), -limit, limit, command, out)
    assert np.all(np.abs(out) <= limit)
    np.testing.assert_allclose(out, plain_saturate(command, limit, scale), rtol=1e-15,
                               atol=1e-300)
    if scale and np.any(np.abs(command) > limit):
        factor = np.min(limit[np.abs(command) > limit] / np.abs(command[np.abs(command) > limit]))
        np.testing.assert_allclose(out, factor * command, rtol=1e-15, atol=1e-300)
        assert np.max(np.abs(out) / limit) == pytest.approx(1.0)
    elif not np.any(np.abs(command) > limit):
        np.testing.assert_array_equal(out, command)


@pytest.mark.parametrize("saturation", ["scale", "clip"])
def test_the_vehicles_jet_limits_are_never_exceeded_and_the_option_only_tightens(saturation):
    reference = tuning_reference(TuningReferenceSpec(duration=4.0, seed=3))
    limits = [0.8, 0.6, 0.5, 0.7, 0.4, 0.4]
    model = limited_model(limits)
    params = control.PIDParams.hand_tuned()
    run = simulate(model, params, reference,
                   options=SimulationOptions(saturation=saturation, thrust_lag=0.03),
                   current=np.array([0.2, 0.1, 0.0]))
    assert np.all(np.abs(run.thrusts) <= np.array(limits))
    assert np.any(np.isclose(np.abs(run.thrusts), limits))  # they were reached
    capped = simulate(model, params, reference,
                      options=SimulationOptions(saturation=saturation, thrust_limit=0.45))
    assert np.all(np.abs(capped.thrusts) <= np.minimum(limits, 0.45))
    lower, upper = thrust_limits(model, SimulationOptions(thrust_limit=0.45))
    np.testing.assert_array_equal(upper, [0.45, 0.45, 0.45, 0.45, 0.4, 0.4])
    np.testing.assert_array_equal(lower, -upper)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-20, 20, allow_nan=False), min_size=6, max_size=6),
       st.lists(st.floats(0.1, 5.0), min_size=6, max_size=6),
       st.lists(st.floats(0.1, 5.0), min_size=6, max_size=6), st.sampled_from(["scale", "clip"]))
def test_the_compiled_allocator_equals_its_definition_with_asymmetric_limits(tau, low, high,
                                                                            saturation):
    model = vehicle.preset()
    allocator = SaturatingAllocator(allocation=model.allocation, lower=-np.array(low),
                                    upper=np.array(high), saturation=saturation)
    expected = allocator.allocate(tau)
    compiled = allocator.compiled()
    out = np.empty(6)
    allocate_into(compiled.kind, compiled.matrix, compiled.lower, compiled.upper,
                  np.array(tau), out)
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-300)
    assert np.all(out <= np.array(high)) and np.all(out >= -np.array(low))
    raw = model.allocate(np.array(tau))
    if np.all(raw <= np.array(high)) and np.all(raw >= -np.array(low)):
        # feasible: the wrench is tau itself (unit channel gains)
        np.testing.assert_allclose(model.configuration_matrix() @ out, tau, atol=1e-11)
    elif saturation == "scale":
        # infeasible: the wrench keeps tau's direction, shorter
        wrench = model.configuration_matrix() @ out
        factor = wrench @ np.array(tau) / (np.array(tau) @ np.array(tau))
        assert 0.0 <= factor < 1.0
        np.testing.assert_allclose(wrench, factor * np.array(tau), atol=1e-10)


def pole_placed_pid(model: vehicle.VehicleModel) -> control.PIDParams:
    """PID gains putting each channel's linearised closed loop M s^3 + (D + kd) s^2 + kp s + ki
    (the controller's output is the wrench itself, N or N m) at a triple pole -1.5
    (translation) or -2 rad/s (rotation)."""
    mass = np.diag(model.mass_matrix)
    damping = np.array(model.params.linear_damping)
    gains = []
    for c in range(6):
        a, g = (1.5 if c < 3 else 2.0), 1.0
        gains.append(control.PIDGains(kp=3 * a * a * mass[c] / g, ki=a**3 * mass[c] / g,
                                      kd=(3 * a * mass[c] - damping[c]) / g))
    return control.PIDParams(surge=gains[0], sway=gains[1], heave=gains[2], roll=gains[3],
                             pitch=gains[4], yaw=gains[5])


@pytest.mark.parametrize("axis", [0, 1])
def test_a_pid_holding_station_in_a_current_pushes_back_the_drag(axis):
    # Integral action drives the position error to zero, so in the end the jets' wrench is the
    # drag of the current, D u_c + Dq u_c |u_c|, upstream, plus the net weight in heave.
    model = vehicle.preset()
    p = model.params
    u_c = 0.1
    current = np.zeros(3)
    current[axis] = u_c
    reference = hold_reference((0.0, 0.0, -5.0), 30.0)
    run = simulate(model, pole_placed_pid(model), reference, current=current)
    wrench = run.thrusts[-100:] @ model.configuration_matrix().T
    drag = p.linear_damping[axis] * u_c + p.quadratic_damping[axis] * u_c * abs(u_c)
    np.testing.assert_allclose(wrench[:, axis], -drag, rtol=1e-6)
    np.testing.assert_allclose(wrench[:, 2], p.weight - p.buoyancy, rtol=1e-6)
    np.testing.assert_allclose(wrench[:, [1 - axis, 3, 4, 5]], 0.0, atol=1e-8)
    assert run.position_error()[-1] < 1e-7


def test_sensor_noise_is_gaussian_with_the_stated_units():
    noise = SensorNoise(position=0.02, attitude=0.005).sample(40000, np.random.default_rng(0))
    np.testing.assert_allclose(noise.std(axis=0), [0.02] * 3 + [0.005] * 3, rtol=0.02)
    np.testing.assert_allclose(noise.mean(axis=0), 0.0, atol=5 * 0.02 / 200)
    np.testing.assert_array_equal(noise, SensorNoise(position=0.02, attitude=0.005).sample(
        40000, np.random.default_rng(0)))


def test_a_measurement_delay_lags_the_first_command():
    # A step in the reference: with a delay of d samples the controller keeps seeing the initial
    # pose for the first d + 1 samples. The first command is the undelayed one; the next differ
    # (the exact sequence is checked against the plain loop above, with a delay of 3).
    model = vehicle.preset()
    pid = control.PIDParams.hand_tuned()
    reference = hold_reference((0.3, 0.0, -5.0), 1.0)
    start = np.zeros(12)
    start[2] = -5.0
    ideal = simulate(model, pid, reference, initial_state=start)
    late = simulate(model, pid, reference, initial_state=start,
                    options=SimulationOptions(measurement_delay=5))
    np.testing.assert_array_equal(late.thrusts[0], ideal.thrusts[0])
    assert not np.array_equal(late.thrusts[1:6], ideal.thrusts[1:6])
    assert np.max(np.abs(late.states[-1, :3] - ideal.states[-1, :3])) > 1e-4


def test_bad_disturbances_are_refused():
    model = vehicle.preset()
    pid = control.PIDParams.hand_tuned()
    reference = hold_reference((0.0, 0.0, -5.0), 0.5)
    with pytest.raises(ParameterError, match="current"):
        simulate(model, pid, reference, current=np.zeros((3, 3)))
    with pytest.raises(ParameterError, match="measurement_noise"):
        simulate(model, pid, reference, measurement_noise=np.full((51, 6), np.nan))
    with pytest.raises(ParameterError, match="measurement_delay"):
        SimulationOptions(measurement_delay=-1)
    with pytest.raises(ParameterError, match="saturation"):
        SimulationOptions(saturation="squash")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="attitude"):
        SensorNoise(position=0.1, attitude=-1.0)
