"""RK4 integration, the compiled kernels against the plain definitions, divergence detection."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.errors import ParameterError, SimulationDiverged
from uuvkit.vehicle import kernels, preset, rk4_step, simulate_open_loop
from uuvkit.vehicle.integrate import time_grid

TUMBLE = np.array([1.0, -2.0, -5.0, 0.3, -0.2, 2.0, 0.4, -0.3, 0.2, 1.0, -0.5, 1.2])
THRUSTS = np.array([0.6, 0.2, 0.5, 0.2, 0.15, 0.05])


def _random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    states = np.concatenate([rng.uniform(-20, 20, (n, 3)), rng.uniform(-3, 3, (n, 1)),
                             rng.uniform(-1.4, 1.4, (n, 1)), rng.uniform(-3, 3, (n, 1)),
                             rng.uniform(-2, 2, (n, 6))], axis=1)
    return states, rng.uniform(-5, 5, (n, 6))


@pytest.mark.parametrize("center_of_mass", [(0.0, 0.0, 0.0), (0.004, -0.003, -0.012)])
def test_compiled_derivative_and_step_match_the_plain_ones(center_of_mass: tuple) -> None:
    import dataclasses

    from uuvkit.vehicle import VehicleModel

    model = VehicleModel(dataclasses.replace(preset().params, center_of_mass=center_of_mass))
    packed = model.packed()
    states, thrusts = _random_states(200, seed=3)
    for state, thrust in zip(states, thrusts, strict=True):
        plain = model.derivative(state, thrust)
        compiled = kernels.derivative(state, thrust, packed)
        np.testing.assert_allclose(compiled, plain, rtol=1e-12, atol=1e-12 * np.abs(plain).max())
        plain_step = rk4_step(model, state, thrust, 0.01)
        np.testing.assert_allclose(kernels.rk4_step(state, thrust, 0.01, packed), plain_step,
                                   rtol=1e-12, atol=1e-12)


def test_rk4_global_error_falls_as_dt_to_the_fourth() -> None:
    model = preset()
    duration = 2.0
    reference = simulate_open_loop(model, TUMBLE, THRUSTS, duration=duration,
                                   dt=0.0125 / 16).states[-1]
    steps = np.array([0.1, 0.05, 0.025, 0.0125])
    errors = [np.abs(simulate_open_loop(model, TUMBLE, THRUSTS, duration=duration,
                                        dt=dt).states[-1] - reference).max() for dt in steps]
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 3.8 < slope < 4.2, (slope, errors)


def test_open_loop_run_records_the_grid_and_leaves_inputs_alone() -> None:
    model = preset()
    state0 = TUMBLE.copy()
    result = simulate_open_loop(model, state0, THRUSTS, duration=1.005, dt=0.01)
    np.testing.assert_array_equal(state0, TUMBLE)
    assert result.t.shape == (102,) and result.states.shape == (102, 12)
    assert result.t[-1] == 1.005 and result.t[-2] == pytest.approx(1.0)
    np.testing.assert_array_equal(result.states[0], TUMBLE)
    # the first step is exactly one RK4 step, and the last (short) one of 0.005 s
    np.testing.assert_allclose(result.states[1], rk4_step(model, TUMBLE, THRUSTS, 0.01),
                               rtol=1e-12)
    np.testing.assert_allclose(result.states[-1],
                               rk4_step(model, result.states[-2], THRUSTS, 0.005), rtol=1e-12)
    # a second run starts from the same state: nothing is carried over
    again = simulate_open_loop(model, state0, THRUSTS, duration=1.005, dt=0.01)
    np.testing.assert_array_equal(again.states, result.states)


def test_a_thrust_schedule_is_held_over_each_step() -> None:
    model = preset()

    def schedule(t: float) -> np.ndarray:
        return THRUSTS * (1.0 if t < 0.5 else -1.0)

    result = simulate_open_loop(model, np.zeros(12), schedule, duration=1.0, dt=0.1)
    np.testing.assert_array_equal(result.thrusts[:5], np.tile(THRUSTS, (5, 1)))
    np.testing.assert_array_equal(result.thrusts[5:], np.tile(-THRUSTS, (6, 1)))
    state = np.zeros(12)
    for k in range(10):
        state = rk4_step(model, state, result.thrusts[k], 0.1)
    np.testing.assert_allclose(result.states[-1], state, rtol=1e-12, atol=1e-15)


def test_divergence_is_reported_with_time_and_state() -> None:
    model = preset()
    with pytest.raises(SimulationDiverged) as info:
        simulate_open_loop(model, np.zeros(12), [1e4, 1e4, 0, 0, 0, 0], duration=5.0)
    error = info.value
    assert 0.0 < error.time < 1.0  # type: ignore[attr-defined]
    assert np.linalg.norm(error.state[6:9]) > 100.0  # type: ignore[attr-defined]
    assert "speed" in str(error) and "t = " in str(error)
    bad = np.zeros(12)
    bad[7] = np.nan
    with pytest.raises(SimulationDiverged, match="t = 0 s: the state is not finite"):
        simulate_open_loop(model, bad, np.zeros(6), duration=1.0)


def test_bad_run_options_are_refused() -> None:
    model = preset()
    with pytest.raises(ParameterError, match="^dt: "):
        simulate_open_loop(model, np.zeros(12), np.zeros(6), duration=1.0, dt=0.0)
    with pytest.raises(ParameterError, match="^duration: "):
        simulate_open_loop(model, np.zeros(12), np.zeros(6), duration=np.inf)
    with pytest.raises(ParameterError, match="^thrusts: "):
        simulate_open_loop(model, np.zeros(12), np.zeros(5), duration=1.0)
    with pytest.raises(ParameterError, match="^thrusts: "):
        simulate_open_loop(model, np.zeros(12), lambda t: np.zeros(3), duration=1.0)
    with pytest.raises(ParameterError, match="^state0: "):
        simulate_open_loop(model, np.zeros(11), np.zeros(6), duration=1.0)
    assert time_grid(0.3, 0.1).shape == (4,)  # 0.3 / 0.1 is 2.9999999999999996


def test_importing_the_vehicle_package_is_cheap() -> None:
    """numba and scipy load only with the kernels, not with ``import uuvkit.vehicle``."""
    import subprocess
    import sys

    code = ("import sys, uuvkit.vehicle; m = uuvkit.vehicle.preset(); "
            "print('numba' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]
