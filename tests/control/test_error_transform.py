"""Error transforms (eq. 32-36): exact zeros, analytic cases, o_R near pi, rates vs differences."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.control import tracking_error
from uuvkit.control.error_transform import body_rates_from_euler_rates
from uuvkit.errors import ParameterError
from uuvkit.frames import (
    euler_from_rotation,
    euler_rate_matrix,
    rotation_from_axis_angle,
    rotation_matrix,
)


def pose_state(position, attitude, nu=(0, 0, 0), omega=(0, 0, 0)):
    return np.concatenate((position, attitude, nu, omega)).astype(float)


def reference(position, attitude, velocity=(0, 0, 0), attitude_rate=(0, 0, 0)):
    return np.concatenate((position, attitude, velocity, attitude_rate)).astype(float)


def test_errors_vanish_exactly_when_the_state_equals_the_reference():
    rng = np.random.default_rng(36)
    for _ in range(500):
        position = rng.uniform(-20, 20, 3)
        attitude = rng.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi])
        error, rate = tracking_error(pose_state(position, attitude),
                                     reference(position, attitude))
        assert np.all(error == 0.0)
        assert np.all(rate == 0.0)


def test_rates_vanish_when_the_velocities_match():
    rng = np.random.default_rng(37)
    for _ in range(200):
        position, nu, omega = rng.normal(size=(3, 3))
        attitude = rng.uniform(-1, 1, 3)
        velocity = rotation_matrix(*attitude) @ nu
        attitude_rate = euler_rate_matrix(attitude[0], attitude[1]) @ omega
        error, rate = tracking_error(pose_state(position, attitude, nu, omega),
                                     reference(position, attitude, velocity, attitude_rate))
        assert np.all(error == 0.0)
        np.testing.assert_allclose(rate, 0.0, atol=1e-14)


def test_position_error_is_expressed_in_the_body_frame():
    # Yawed by +90 deg: body x points along world +y, body y along world -x.
    state = pose_state([1.0, 2.0, -10.0], [0.0, 0.0, np.pi / 2])
    error, _ = tracking_error(state, reference([2.0, 2.0, -9.5], [0.0, 0.0, np.pi / 2]))
    np.testing.assert_allclose(error[:3], [0.0, -1.0, 0.5], atol=1e-15)


def test_attitude_error_is_the_axis_angle_of_the_relative_rotation():
    error, _ = tracking_error(pose_state([0, 0, 0], [0.0, 0.0, 0.2]),
                              reference([0, 0, 0], [0.0, 0.0, 0.5]))
    np.testing.assert_allclose(error[3:], [0.0, 0.0, 0.3], atol=1e-15)
    rng = np.random.default_rng(35)
    for _ in range(100):
        attitude, attitude_d = rng.uniform(-1.2, 1.2, (2, 3))
        error, _ = tracking_error(pose_state([0, 0, 0], attitude),
                                  reference([0, 0, 0], attitude_d))
        assert np.linalg.norm(error[3:]) <= np.pi
        relative = rotation_matrix(*attitude).T @ rotation_matrix(*attitude_d)
        np.testing.assert_allclose(rotation_from_axis_angle(error[3:]), relative, atol=1e-14)


@pytest.mark.parametrize("gap", [1e-2, 1e-5, 1e-8, 1e-11])
def test_attitude_error_is_exact_near_pi(gap):
    rng = np.random.default_rng(int(-np.log10(gap)))
    for _ in range(50):
        axis = rng.normal(size=3)
        vector = (np.pi - gap) * axis / np.linalg.norm(axis)
        attitude = rng.uniform(-1, 1, 3)
        attitude_d = euler_from_rotation(rotation_matrix(*attitude)
                                         @ rotation_from_axis_angle(vector))
        error, _ = tracking_error(pose_state([0, 0, 0], attitude),
                                  reference([0, 0, 0], attitude_d))
        np.testing.assert_allclose(error[3:], vector, atol=1e-12)


def test_body_rates_invert_the_euler_rate_matrix():
    rng = np.random.default_rng(38)
    for _ in range(100):
        roll, pitch = rng.uniform(-1.4, 1.4, 2)
        omega = rng.normal(size=3)
        euler_rates = euler_rate_matrix(roll, pitch) @ omega
        np.testing.assert_allclose(body_rates_from_euler_rates(roll, pitch, euler_rates), omega,
                                   atol=1e-12)


class Trajectories:
    """A smooth vehicle motion and a smooth reference, with their exact derivatives."""

    def __init__(self, scale):
        self.s = scale

    def vehicle(self, t):
        position = np.array([np.sin(t), np.cos(2 * t), 0.3 * t])
        velocity = np.array([np.cos(t), -2 * np.sin(2 * t), 0.3])
        attitude = np.array([0.3 * np.sin(t), 0.2 * np.cos(1.3 * t), 0.5 * t])
        attitude_rate = np.array([0.3 * np.cos(t), -0.26 * np.sin(1.3 * t), 0.5])
        R = rotation_matrix(*attitude)
        omega = np.linalg.solve(euler_rate_matrix(attitude[0], attitude[1]), attitude_rate)
        return pose_state(position, attitude, R.T @ velocity, omega)

    def reference(self, t):
        s = self.s
        position = np.array([1 + 0.5 * np.sin(0.7 * t), t, -np.cos(t)])
        velocity = np.array([0.35 * np.cos(0.7 * t), 1.0, np.sin(t)])
        attitude = np.array([s * 0.4 * np.sin(2 * t), -s * 0.3 * t, 0.5 * t + s * 2.4 * np.sin(t)])
        attitude_rate = np.array([s * 0.8 * np.cos(2 * t), -s * 0.3, 0.5 + s * 2.4 * np.cos(t)])
        return reference(position, attitude, velocity, attitude_rate)

    def error(self, t):
        return tracking_error(self.vehicle(t), self.reference(t))


@pytest.mark.parametrize("scale", [1e-3, 0.1, 1.0])
def test_rates_are_the_time_derivatives_of_the_errors(scale):
    # scale 1e-3 keeps the attitude error in the series branch, 1.0 takes it beyond 2.3 rad.
    motion = Trajectories(scale)
    h = 1e-5
    largest_angle = 0.0
    for t in np.linspace(0.1, 1.4, 27):
        error, rate = motion.error(t)
        largest_angle = max(largest_angle, np.linalg.norm(error[3:]))
        difference = (motion.error(t + h)[0] - motion.error(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(rate, difference, atol=1e-7)
    if scale == 1.0:
        assert largest_angle > 2.3


@pytest.mark.parametrize(("state", "ref", "field"), [
    (np.zeros(11), np.zeros(12), "state"),
    (np.zeros(12), np.full(12, np.nan), "reference"),
])
def test_invalid_inputs_name_the_argument(state, ref, field):
    with pytest.raises(ParameterError) as caught:
        tracking_error(state, ref)
    assert caught.value.field == field
