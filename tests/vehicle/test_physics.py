"""Physics with analytic answers: terminal speeds, energy conservation, no restoring moment."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from uuvkit.vehicle import VehicleModel, VehicleParams, preset, preset_params, simulate_open_loop


def _terminal_speed(linear: float, quadratic: float, force: float) -> float:
    """Positive root of linear * s + quadratic * s^2 = force (force > 0)."""
    return (-linear + math.sqrt(linear * linear + 4.0 * quadratic * force)) / (2.0 * quadratic)


def _neutral(params: VehicleParams, **changes: object) -> VehicleParams:
    """The same vehicle with buoyancy equal to weight (volume = m / rho)."""
    return dataclasses.replace(params, volume=params.mass / params.water_density, **changes)


def _energy(p: VehicleParams, state: np.ndarray) -> float:
    """Kinetic (rigid body about P_G + added mass) plus potential energy, from the parameters."""
    roll, pitch = state[3], state[4]
    up = np.array([-math.sin(pitch), math.cos(pitch) * math.sin(roll),
                   math.cos(pitch) * math.cos(roll)])  # world z in body axes
    v, omega = state[6:9], state[9:12]
    v_g = v + np.cross(omega, np.array(p.center_of_mass))
    kinetic = (0.5 * p.mass * v_g @ v_g + 0.5 * omega @ np.array(p.inertia) @ omega
               + 0.5 * np.sum(np.array(p.added_mass) * state[6:12] ** 2))
    z_g = state[2] + up @ np.array(p.center_of_mass)
    return float(kinetic + p.weight * z_g - p.buoyancy * state[2])


def test_at_rest_the_vehicle_sinks_to_its_terminal_speed() -> None:
    model = preset()
    p = model.params
    result = simulate_open_loop(model, np.zeros(12), np.zeros(6), duration=15.0)
    final = result.states[-1]
    expected = -_terminal_speed(p.linear_damping[2], p.quadratic_damping[2],
                                p.weight - p.buoyancy)
    assert expected == pytest.approx(-0.0400, abs=2e-4)  # 0.294 N heavy, D_FZ = 7.35 N s/m
    assert final[8] == pytest.approx(expected, rel=1e-9)
    assert model.derivative(final, np.zeros(6))[2] == pytest.approx(expected, rel=1e-9)
    np.testing.assert_array_equal(final[[0, 1, 3, 4, 5, 6, 7, 9, 10, 11]], 0.0)


@pytest.mark.parametrize("force", [0.5, 2.0, 6.0])
def test_constant_surge_thrust_gives_the_terminal_speed(force: float) -> None:
    model = VehicleModel(_neutral(preset_params("mUUV-WJ-1")))
    p = model.params
    thrusts = np.array([force / 2, force / 2, 0.0, 0.0, 0.0, 0.0])  # XR + XL
    final = simulate_open_loop(model, np.zeros(12), thrusts, duration=25.0).states[-1]
    expected = _terminal_speed(p.linear_damping[0], p.quadratic_damping[0], force)
    assert final[6] == pytest.approx(expected, rel=1e-9)
    np.testing.assert_allclose(final[[1, 2, 3, 4, 5, 7, 8, 9, 10, 11]], 0.0, atol=1e-15)


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (0.003, -0.002, -0.01)])
def test_energy_is_conserved_without_damping(offset: tuple[float, float, float]) -> None:
    """No damping, B = W, no thrust: kinetic (+ potential, with P_G != 0) energy is constant."""
    params = _neutral(preset_params("mUUV-WJ-1"), linear_damping=(0.0,) * 6,
                      quadratic_damping=(0.0,) * 6, center_of_mass=offset)
    model = VehicleModel(params)
    state0 = np.array([0, 0, -5, 0.1, -0.2, 0.3, 0.3, -0.2, 0.1, 1.5, -1.0, 2.0])
    result = simulate_open_loop(model, state0, np.zeros(6), duration=10.0, dt=0.005)
    energies = np.array([_energy(params, s) for s in result.states])
    assert np.ptp(result.states[:, 9:12], axis=0).min() > 0.5  # it really tumbles
    assert np.max(np.abs(energies - energies[0])) < 1e-9 * energies[0]
    if offset == (0.0, 0.0, 0.0):
        kinetic = np.array([model.kinetic_energy(s) for s in result.states])
        np.testing.assert_allclose(kinetic, energies, rtol=1e-12)


def test_damping_only_removes_energy() -> None:
    params = _neutral(preset_params("mUUV-WJ-1"))
    model = VehicleModel(params)
    state0 = np.array([0, 0, -5, 0.1, -0.2, 0.3, 0.3, -0.2, 0.1, 1.5, -1.0, 2.0])
    result = simulate_open_loop(model, state0, np.zeros(6), duration=5.0)
    energies = np.array([_energy(params, s) for s in result.states])
    assert np.all(np.diff(energies) < 0.0)


def test_without_a_restoring_moment_an_initial_roll_stays_put() -> None:
    model = VehicleModel(_neutral(preset_params("mUUV-WJ-1")))
    state0 = np.zeros(12)
    state0[3:6] = [0.4, 0.25, -1.0]
    final = simulate_open_loop(model, state0, np.zeros(6), duration=20.0).states[-1]
    np.testing.assert_allclose(final, state0, atol=1e-14)
    # the heavy preset at rest: no angular acceleration at any attitude (P_G = 0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        state = np.zeros(12)
        state[3:6] = rng.uniform(-1.4, 1.4, 3)
        np.testing.assert_allclose(preset().derivative(state, np.zeros(6))[9:], 0.0, atol=1e-15)


def test_a_low_centre_of_mass_rights_the_vehicle() -> None:
    """The contrast case: with P_G below the centre of volume the roll decays."""
    model = VehicleModel(_neutral(preset_params("mUUV-WJ-1"), center_of_mass=(0, 0, -0.01)))
    state0 = np.zeros(12)
    state0[3] = 0.4
    assert model.derivative(state0, np.zeros(6))[9] < 0.0
    rolls = simulate_open_loop(model, state0, np.zeros(6), duration=30.0).states[:, 3]
    assert abs(rolls[-1]) < 0.05 * 0.4


def test_derivative_does_not_modify_its_inputs_and_batches() -> None:
    model = preset()
    rng = np.random.default_rng(1)
    states = rng.normal(size=(5, 12))
    thrusts = rng.normal(size=(5, 6))
    s0, f0 = states.copy(), thrusts.copy()
    batch = model.derivative(states, thrusts)
    np.testing.assert_array_equal(states, s0)
    np.testing.assert_array_equal(thrusts, f0)
    for k in range(5):
        np.testing.assert_array_equal(batch[k], model.derivative(states[k], thrusts[k]))
    np.testing.assert_array_equal(model.derivative(states, thrusts[0])[3],
                                  model.derivative(states[3], thrusts[0]))
