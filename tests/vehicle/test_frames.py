"""Frames: eq. 2 rotation, Euler-rate kinematics, axis-angle (eq. 35), the paper's order."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from uuvkit.frames import (
    axis_angle_from_rotation,
    euler_from_rotation,
    euler_rate_matrix,
    from_paper_q,
    rotation_from_axis_angle,
    rotation_matrix,
    to_paper_q,
)

angle = st.floats(-math.pi, math.pi)
pitch_angle = st.floats(-1.5, 1.5)


def _elementary(axis: int, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = -s, s
    return R


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _unit(rng: np.random.Generator) -> np.ndarray:
    k = rng.normal(size=3)
    return k / np.linalg.norm(k)


@settings(max_examples=200, deadline=None)
@given(roll=angle, pitch=angle, yaw=angle)
def test_rotation_is_z_y_x_product_and_orthonormal(roll: float, pitch: float, yaw: float) -> None:
    R = rotation_matrix(roll, pitch, yaw)
    expected = _elementary(2, yaw) @ _elementary(1, pitch) @ _elementary(0, roll)  # eq. 2
    np.testing.assert_allclose(R, expected, atol=1e-15)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)


@settings(max_examples=200, deadline=None)
@given(roll=angle, pitch=pitch_angle, yaw=angle)
def test_euler_from_rotation_inverts_rotation(roll: float, pitch: float, yaw: float) -> None:
    np.testing.assert_allclose(euler_from_rotation(rotation_matrix(roll, pitch, yaw)),
                               [roll, pitch, yaw], atol=1e-9)


def test_euler_rates_match_finite_differences_of_rotation() -> None:
    """R' = R S(omega) when the Euler angles move at euler_rate_matrix @ omega."""
    rng = np.random.default_rng(1)
    h = 1e-5
    for _ in range(200):
        angles = np.array([rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)])
        omega = rng.uniform(-2, 2, 3)
        rates = euler_rate_matrix(angles[0], angles[1]) @ omega
        dR = (rotation_matrix(*(angles + h * rates)) - rotation_matrix(*(angles - h * rates)))
        expected = rotation_matrix(*angles) @ _skew(omega)
        np.testing.assert_allclose(dR / (2 * h), expected, atol=1e-8 * (1 + np.abs(rates).max()))


def test_rotation_from_axis_angle_matches_scipy() -> None:
    rng = np.random.default_rng(2)
    for beta in [0.0, 1e-12, 1e-7, 1e-3, 0.5, 2.0, math.pi - 1e-6, math.pi]:
        for _ in range(20):
            v = beta * _unit(rng)
            np.testing.assert_allclose(rotation_from_axis_angle(v),
                                       Rotation.from_rotvec(v).as_matrix(), atol=2e-16 * 8)


@pytest.mark.parametrize("beta", [1e-14, 1e-10, 1e-7, 1e-6, 2e-6, 1e-4, 0.3, 1.0, 2.5])
def test_axis_angle_round_trip_is_exact_away_from_pi(beta: float) -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        v = beta * _unit(rng)
        back = axis_angle_from_rotation(rotation_from_axis_angle(v))
        np.testing.assert_allclose(back, v, rtol=0, atol=1e-15 * max(beta, 1.0) + 1e-15 * beta)
        assert np.linalg.norm(back) == pytest.approx(beta, rel=1e-12)


@pytest.mark.parametrize("delta", [1e-12, 1e-9, 1e-6, 1e-4, 1e-3, 1e-2])
def test_axis_angle_round_trip_is_exact_near_pi(delta: float) -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        v = (math.pi - delta) * _unit(rng)
        np.testing.assert_allclose(axis_angle_from_rotation(rotation_from_axis_angle(v)), v,
                                   atol=1e-12)


def test_axis_angle_at_pi_gives_one_of_the_two_vectors() -> None:
    rng = np.random.default_rng(5)
    for _ in range(50):
        v = math.pi * _unit(rng)
        back = axis_angle_from_rotation(rotation_from_axis_angle(v))
        assert min(np.abs(back - v).max(), np.abs(back + v).max()) < 1e-12


def test_axis_angle_of_the_identity_is_zero() -> None:
    np.testing.assert_array_equal(axis_angle_from_rotation(np.eye(3)), np.zeros(3))


def test_paper_adapter_orders_yaw_pitch_roll() -> None:
    pose = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])  # x y z roll pitch yaw
    q = to_paper_q(pose)
    np.testing.assert_array_equal(q, [1.0, 2.0, 3.0, 0.3, 0.2, 0.1])  # x y z theta phi psi
    np.testing.assert_array_equal(from_paper_q(q), pose)
    # theta is the angle about z in eq. 2: R = Rz(theta) Ry(phi) Rx(psi)
    theta, phi, psi = q[3:]
    expected = _elementary(2, theta) @ _elementary(1, phi) @ _elementary(0, psi)
    np.testing.assert_allclose(rotation_matrix(*from_paper_q(q)[3:]), expected, atol=1e-15)
    # the input is not modified, and the state's velocities are ignored
    state = np.arange(12.0)
    np.testing.assert_array_equal(to_paper_q(state), [0, 1, 2, 5, 4, 3])
    np.testing.assert_array_equal(state, np.arange(12.0))
