"""Compiled kernels equal the plain definition; the PID closes a loop as the analytic one does."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from uuvkit.control import (
    IT2Params,
    PIDGains,
    PIDParams,
    T1Params,
    controller_output,
    kernels,
    layout,
    tracking_error,
)
from uuvkit.errors import ParameterError


def random_params(rng, cls):
    return cls.from_vector(rng.uniform(-3, 3, cls.size))


def random_inputs(rng):
    # Errors and rates well inside and well beyond saturation.
    scale = rng.choice([0.05, 0.5, 5.0])
    return rng.normal(scale=scale, size=(3, 6))


@pytest.mark.parametrize("cls", [PIDParams, T1Params, IT2Params])
def test_controller_output_kernel_equals_the_plain_definition(cls):
    rng = np.random.default_rng(cls.size)
    for _ in range(300):
        params = random_params(rng, cls)
        error, rate, integral = random_inputs(rng)
        plain = controller_output(params, error, rate, integral)
        compiled = kernels.controller_output(params.kind_code, params.packed(), error, rate,
                                             integral)
        # Fuzzy commands are output_gain * u with |u| <= 1 (+ alpha): compare u to 1e-12.
        magnitude = np.abs(plain) if cls is PIDParams else params.packed()[layout.OUTPUT_GAINS:]
        assert np.all(np.abs(compiled - plain) <= 1e-12 * np.maximum(1.0, magnitude))


@pytest.mark.parametrize("cls", [T1Params, IT2Params])
def test_single_channel_and_batch_kernels_agree(cls):
    rng = np.random.default_rng(5)
    params = random_params(rng, cls)
    packed = params.packed()
    single = kernels.it2_channel if cls is IT2Params else kernels.t1_channel
    errors, rates = rng.normal(size=(2, 50))
    for channel in range(6):
        batch = kernels.channel_outputs(params.kind_code, packed, channel, errors, rates,
                                        np.zeros(50))
        one_by_one = [single(packed, channel, e, r) for e, r in zip(errors, rates, strict=True)]
        np.testing.assert_array_equal(batch, one_by_one)


def test_zero_firing_kernels_match_the_plain_answer():
    base = T1Params.hand_tuned()
    wide = {"width_0": 1e6, "width_1": 1e6, "width_2": 1e6, "slope": 1e6}
    t1 = T1Params(**(base.__dict__ | wide))
    it2 = IT2Params(type1=t1, bg=2.0, alpha=0.1)
    gain = t1.surge.input_gain
    error = np.full(6, 0.5 * (t1.centre_1 + t1.centre_2) / gain)
    rate = error * gain / np.array([s.rate_gain for s in (t1.surge, t1.sway, t1.heave, t1.roll,
                                                          t1.pitch, t1.yaw)])
    for params in (t1, it2):
        tau = kernels.controller_output(params.kind_code, params.packed(), error, rate,
                                        np.zeros(6))
        assert np.all(np.isfinite(tau))
        np.testing.assert_allclose(tau, controller_output(params, error, rate, np.zeros(6)),
                                   atol=1e-14)
        np.testing.assert_allclose(tau, 0.0, atol=1e-14)


def test_nan_inputs_reach_the_caller():
    # The compiled loop detects divergence from NaN commands: a kernel must never mask one.
    for params in (PIDParams.hand_tuned(), T1Params.hand_tuned(), IT2Params.hand_tuned()):
        error = np.array([np.nan, 0.1, 0.1, 0.1, 0.1, 0.1])
        tau = kernels.controller_output(params.kind_code, params.packed(), error, np.zeros(6),
                                        np.zeros(6))
        assert np.isnan(tau[0]) and np.all(np.isfinite(tau[1:]))
        with pytest.raises(ParameterError) as caught:
            controller_output(params, error, np.zeros(6), np.zeros(6))
        assert caught.value.field == "error"


def test_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="unknown controller kind"):
        kernels.controller_output(7, np.zeros(layout.FUZZY_SIZE), np.zeros(6), np.zeros(6),
                                  np.zeros(6))


def test_tracking_error_kernel_equals_the_plain_definition():
    rng = np.random.default_rng(33)
    for _ in range(300):
        state = rng.normal(size=12)
        ref = rng.normal(size=12)
        state[3:6] = rng.uniform(-3, 3, 3)
        ref[3:6] = rng.uniform(-3, 3, 3)
        plain_error, plain_rate = tracking_error(state, ref)
        error, rate = kernels.tracking_error(state, ref)
        np.testing.assert_allclose(error, plain_error, rtol=0, atol=1e-13)
        np.testing.assert_allclose(rate, plain_rate, rtol=0, atol=1e-12)
    same = rng.normal(size=12)
    same[6:] = 0.0
    error, rate = kernels.tracking_error(same, np.concatenate((same[:6], np.zeros(6))))
    assert np.all(error == 0.0) and np.all(rate == 0.0)


def test_pid_channel_closes_the_analytic_loop_of_a_mass_damper():
    """M x'' + D x' = kp e + ki int(e) + kd e', e = r - x, a unit step r: a linear ODE in
    z = [int(e), x, x'] whose exact solution is z(t) = expm(A t) z0 + A^-1 (expm(A t) - I) b."""
    mass, damping = 3.85, 5.67  # surge: rigid + added mass (kg), linear damping (N s/m)
    gains = PIDGains(kp=8.0, ki=1.0, kd=6.0)
    pid = PIDParams(surge=gains, **{c: PIDGains(kp=1.0, ki=1.0, kd=1.0)
                                    for c in ("sway", "heave", "roll", "pitch", "yaw")})
    packed = pid.packed()
    A = np.array([
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [gains.ki / mass, -gains.kp / mass, -(damping + gains.kd) / mass],
    ])
    b = np.array([1.0, 0.0, gains.kp / mass])

    def derivative(z):
        e, e_rate = 1.0 - z[1], -z[2]
        tau = kernels.pid_channel(packed, 0, e, e_rate, z[0])
        return np.array([e, z[2], (tau - damping * z[2]) / mass])

    z, dt = np.zeros(3), 1e-3
    for _ in range(3000):  # RK4 to t = 3 s
        k1 = derivative(z)
        k2 = derivative(z + 0.5 * dt * k1)
        k3 = derivative(z + 0.5 * dt * k2)
        k4 = derivative(z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    exact = np.linalg.solve(A, (expm(3.0 * A) - np.eye(3)) @ b)
    np.testing.assert_allclose(z, exact, atol=1e-10)
    # Only the surge gains act on channel 0.
    assert kernels.pid_channel(packed, 0, 2.0, 3.0, 5.0) == 8.0 * 2.0 + 1.0 * 5.0 + 6.0 * 3.0


def test_kernels_can_be_called_from_another_compiled_function():
    from numba import njit

    @njit
    def one_step(kind, packed, state, ref, integral):
        error, rate = kernels.tracking_error(state, ref)
        return kernels.controller_output(kind, packed, error, rate, integral)

    rng = np.random.default_rng(8)
    state, ref = rng.normal(scale=0.2, size=(2, 12))
    integral = rng.normal(size=6)
    for params in (PIDParams.hand_tuned(), T1Params.hand_tuned(), IT2Params.hand_tuned()):
        error, rate = tracking_error(state, ref)
        expected = controller_output(params, error, rate, integral)
        got = one_step(params.kind_code, params.packed(), state, ref, integral)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-14)
