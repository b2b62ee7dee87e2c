"""The paper's form M q'' + C + G = H U (eq. 30) against the body-frame derivative."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from uuvkit.frames import from_paper_q
from uuvkit.vehicle import VehicleModel, preset, preset_params, simulate_open_loop
from uuvkit.vehicle.paper import jacobian_rate_term, paper_velocity, velocity_jacobian


def _offset_model() -> VehicleModel:
    return VehicleModel(dataclasses.replace(preset_params("mUUV-WJ-1"),
                                            center_of_mass=(0.004, -0.003, -0.012)))


def _states(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.concatenate([rng.uniform(-10, 10, (n, 3)), rng.uniform(-3, 3, (n, 1)),
                           rng.uniform(-1.3, 1.3, (n, 1)), rng.uniform(-3, 3, (n, 1)),
                           rng.uniform(-1, 1, (n, 6))], axis=1)


def test_paper_form_reproduces_the_derivative() -> None:
    model = _offset_model()
    rng = np.random.default_rng(1)
    for state in _states(100, seed=2):
        thrusts = rng.uniform(-3, 3, 6)
        M, C, G, H = model.paper_form(state)
        qdd = np.linalg.solve(M, H @ thrusts - C - G)
        nu_dot = velocity_jacobian(state) @ qdd + jacobian_rate_term(state)
        np.testing.assert_allclose(nu_dot, model.derivative(state, thrusts)[6:], rtol=1e-10,
                                   atol=1e-10)
        assert np.allclose(M, M.T, rtol=0, atol=1e-15)
        assert np.linalg.eigvalsh(M)[0] > 0.0


def test_paper_form_accelerations_match_finite_differences_along_a_trajectory() -> None:
    """q'' from eq. 30 equals the numerical derivative of q' along an integrated run."""
    model = _offset_model()
    thrusts = np.array([0.5, 0.3, 0.2, 0.4, -0.1, 0.3])
    state0 = np.array([0, 0, -3, 0.2, -0.1, 0.5, 0.3, 0.1, -0.1, 0.4, 0.2, -0.3])
    dt = 1e-3
    states = simulate_open_loop(model, state0, thrusts, duration=1.0, dt=dt).states
    rates = np.array([paper_velocity(s)[1] for s in states])
    for k in range(100, 1000, 100):
        M, C, G, H = model.paper_form(states[k])
        qdd = np.linalg.solve(M, H @ thrusts - C - G)
        numeric = (rates[k + 1] - rates[k - 1]) / (2 * dt)
        np.testing.assert_allclose(qdd, numeric, atol=1e-5)


def test_gravity_term_is_the_gradient_of_the_potential_energy() -> None:
    model = _offset_model()
    p = model.params

    def potential(q: np.ndarray) -> float:
        pitch, roll = q[4], q[5]
        # height of the centre of mass: z + third row of R (eq. 2) @ P_G
        up = np.array([-math.sin(pitch), math.cos(pitch) * math.sin(roll),
                       math.cos(pitch) * math.cos(roll)])
        return p.weight * (q[2] + up @ np.array(p.center_of_mass)) - p.buoyancy * q[2]

    h = 1e-4
    for state in _states(50, seed=3):
        q, _ = paper_velocity(state)
        _, _, G, _ = model.paper_form(state)
        grad = np.array([(potential(q + h * e) - potential(q - h * e)) / (2 * h)
                         for e in np.eye(6)])
        np.testing.assert_allclose(G, grad, atol=1e-8)
        np.testing.assert_array_equal(from_paper_q(q), state[:6])


def test_paper_form_does_not_modify_the_state() -> None:
    model = preset()
    state = _states(1, seed=4)[0]
    copy = state.copy()
    model.paper_form(state)
    np.testing.assert_array_equal(state, copy)
