"""Constrained allocation: limits never exceeded, tau achieved whenever it is reachable, the
compiled active-set kernel equal to scipy's lsq_linear (the definition) and to a brute-force
enumeration of active sets; authority (rank, off axes) of layouts derived by hand."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from uuvkit import vehicle
from uuvkit.errors import ParameterError
from uuvkit.vehicle import Thruster
from uuvkit.vehicle.allocation import (
    CONSTRAINED_CODE,
    ConstrainedAllocator,
    authority,
    wrench_scale,
)
from uuvkit.vehicle.allocation_kernels import allocate_into, allocate_unclipped_into

PRESETS = ["mUUV-WJ-1", "BlueROV2-Heavy", "BlueROV2"]


def compiled(allocator: ConstrainedAllocator, tau: np.ndarray) -> np.ndarray:
    c = allocator.compiled()
    assert c.kind == CONSTRAINED_CODE
    out = np.empty(c.matrix.shape[0])
    allocate_into(c.kind, c.matrix, c.lower, c.upper, np.asarray(tau, dtype=float), out)
    return out


def commands(model: vehicle.VehicleModel, rng: np.random.Generator, count: int) -> np.ndarray:
    """Random tau from well inside the reachable set to 20 times beyond it (N, N m)."""
    scale = wrench_scale(model.params.thrusters)
    reach = float(np.min(np.abs(np.concatenate(model.thrust_bounds()))))
    size = reach * rng.choice([0.05, 0.5, 2.0, 20.0], size=(count, 1))
    return rng.standard_normal((count, 6)) * scale * size


def feasible_commands(model, allocator, rng, count):
    """tau = B f for f drawn inside the limits: reachable by construction."""
    lower, upper = allocator.lower, allocator.upper
    f = rng.uniform(0.0, 1.0, size=(count, lower.size)) * (upper - lower) + lower
    return f @ model.configuration_matrix().T


@pytest.mark.parametrize("name", PRESETS)
def test_compiled_equals_lsq_linear_on_feasible_and_infeasible_commands(name: str) -> None:
    model = vehicle.preset(name)
    allocator = model.allocator(saturation="constrained")
    assert isinstance(allocator, ConstrainedAllocator)
    rng = np.random.default_rng(14)
    taus = np.vstack([commands(model, rng, 150), feasible_commands(model, allocator, rng, 50)])
    scale = float(np.max(np.abs(np.concatenate(model.thrust_bounds()))))
    for tau in taus:
        reference = allocator.allocate(tau)
        ours = compiled(allocator, tau)
        np.testing.assert_allclose(ours, reference, rtol=0.0, atol=1e-9 * scale)


@pytest.mark.parametrize("saturation", ["constrained", "scale"])
@pytest.mark.parametrize("name", PRESETS)
def test_limits_are_never_exceeded_before_the_guard_clip(name: str, saturation: str) -> None:
    """The allocation itself keeps the limits (to rounding): the final clip of allocate_into,
    which would hide a solver that leaves them, has nothing left to do."""
    model = vehicle.preset(name)
    lower, upper = model.thrust_bounds()
    assert np.all(lower < 0) and np.all(upper > 0)
    c = model.allocator(saturation=saturation).compiled()
    rounding = 1e-9 * float(np.max(np.abs(np.concatenate([lower, upper]))))
    rng = np.random.default_rng(3)
    beyond = 0
    for tau in commands(model, rng, 400):
        raw = np.empty(lower.size)
        allocate_unclipped_into(c.kind, c.matrix, c.lower, c.upper, tau, raw)
        assert np.all(raw >= lower - rounding) and np.all(raw <= upper + rounding), tau
        unlimited = np.empty(lower.size)  # the same command with the limits out of the way
        allocate_unclipped_into(c.kind, c.matrix, c.lower * 1e9, c.upper * 1e9, tau, unlimited)
        beyond += bool(np.any((unlimited < lower) | (unlimited > upper)))
        clipped = np.empty(lower.size)
        allocate_into(c.kind, c.matrix, c.lower, c.upper, tau, clipped)
        assert np.max(np.abs(clipped - raw)) <= rounding
    assert beyond > 100  # most commands need the limits: the check is not vacuous


def test_asymmetric_limits_are_respected_on_each_side() -> None:
    model = vehicle.preset("BlueROV2-Heavy")
    allocator = model.allocator(saturation="constrained")
    down = compiled(allocator, np.array([0, 0, -1e4, 0, 0, 0]))  # far beyond: all verticals
    up = compiled(allocator, np.array([0, 0, 1e4, 0, 0, 0]))
    np.testing.assert_allclose(down[4:], -4.1 * 9.80665, rtol=1e-12)  # reverse limit
    np.testing.assert_allclose(up[4:], 5.25 * 9.80665, rtol=1e-12)  # forward limit
    np.testing.assert_allclose(down[:4], 0.0, atol=1e-6)  # 200 times out of reach
    np.testing.assert_allclose(up[:4], 0.0, atol=1e-6)


@pytest.mark.parametrize("name", PRESETS)
def test_reachable_tau_is_achieved(name: str) -> None:
    model = vehicle.preset(name)
    allocator = model.allocator(saturation="constrained")
    on = np.array(model.authority.controllable)
    B = model.configuration_matrix()
    rng = np.random.default_rng(5)
    for tau in feasible_commands(model, allocator, rng, 200):
        f = compiled(allocator, tau)
        error = np.abs(B @ f - tau)[on] / wrench_scale(model.params.thrusters)[on]
        assert np.max(error) <= 2e-4 * max(1.0, float(np.max(np.abs(f)))), tau


@pytest.mark.parametrize("name", PRESETS)
def test_within_limits_it_is_the_minimum_norm_allocation_exactly(name: str) -> None:
    model = vehicle.preset(name)
    allocator = model.allocator(saturation="constrained")
    pinv = model.allocate(np.eye(6), method="pinv").T  # (n, 6), masked on the off axes
    rng = np.random.default_rng(7)
    on = np.array(model.authority.controllable)
    for tau in commands(model, rng, 200):
        free = pinv @ tau
        if np.all(free >= allocator.lower) and np.all(free <= allocator.upper):
            np.testing.assert_allclose(compiled(allocator, tau), free, atol=1e-12)
            np.testing.assert_allclose((model.configuration_matrix() @ free)[on], tau[on],
                                       atol=1e-10)


def brute_force(allocator: ConstrainedAllocator, tau: np.ndarray) -> np.ndarray:
    """Every assignment of each thruster to lower / free / upper; the best feasible one."""
    A, b = allocator.problem(tau)
    lower, upper = allocator.lower, allocator.upper
    best, best_x = np.inf, None
    for states in itertools.product((-1, 0, 1), repeat=lower.size):
        s = np.array(states)
        x = np.where(s < 0, lower, np.where(s > 0, upper, 0.0))
        if not np.all(np.isfinite(x)):
            continue
        free = s == 0
        if np.any(free):
            x[free] = np.linalg.lstsq(A[:, free], b - A[:, ~free] @ x[~free], rcond=None)[0]
        if np.any(x < lower - 1e-12) or np.any(x > upper + 1e-12):
            continue
        cost = float(np.sum((A @ x - b) ** 2))
        if cost < best:
            best, best_x = cost, x
    assert best_x is not None
    return best_x


@pytest.mark.parametrize("name", ["mUUV-WJ-1", "BlueROV2"])
def test_compiled_equals_a_brute_force_enumeration(name: str) -> None:
    model = vehicle.preset(name)
    allocator = model.allocator(saturation="constrained")
    rng = np.random.default_rng(11)
    for tau in commands(model, rng, 25):
        np.testing.assert_allclose(compiled(allocator, tau), brute_force(allocator, tau),
                                   atol=1e-8)


def test_out_of_reach_it_minimises_the_weighted_wrench_error() -> None:
    model = vehicle.preset("BlueROV2-Heavy")
    allocator = model.allocator(saturation="constrained")
    rng = np.random.default_rng(2)
    lower, upper = allocator.lower, allocator.upper
    for tau in commands(model, rng, 40) * 5:
        best = allocator.cost(tau, compiled(allocator, tau))
        trials = rng.uniform(0, 1, size=(300, lower.size)) * (upper - lower) + lower
        assert all(allocator.cost(tau, f) >= best * (1 - 1e-12) for f in trials)


def test_an_off_axis_is_ignored() -> None:
    model = vehicle.preset("BlueROV2")
    allocator = model.allocator(saturation="constrained")
    tau = np.array([5.0, -3.0, 4.0, 0.2, 0.0, -0.4])
    with_pitch = tau + np.array([0, 0, 0, 0, 7.0, 0])
    np.testing.assert_array_equal(compiled(allocator, tau), compiled(allocator, with_pitch))
    assert allocator.weights[4] == 0.0


def test_authority_of_layouts_derived_by_hand() -> None:
    def jet(name, position, direction):
        return Thruster(name=name, position=position, direction=direction)

    # two surge jets side by side: X and N only; sway, heave, roll, pitch off
    pair = [jet("a", (0, 0.1, 0), (1, 0, 0)), jet("b", (0, -0.1, 0), (1, 0, 0))]
    a = authority(pair)
    assert a.rank == 2 and a.controllable == (True, False, False, False, False, True)
    assert a.off_axes == ("sway", "heave", "roll", "pitch")
    assert np.allclose(a.null_directions @ vehicle.allocation.configuration_matrix(pair), 0)
    # one jet: one direction
    single = authority([jet("a", (0, 0, 0), (0, 0, 1))])
    assert single.rank == 1 and single.controllable == (False, False, True, False, False, False)
    # mUUV-WJ-1: full
    assert vehicle.preset().authority.rank == 6


def test_bad_allocator_inputs_are_refused() -> None:
    B = np.eye(6)
    ok = dict(configuration=B, lower=-np.ones(6), upper=np.ones(6), weights=np.ones(6))
    ConstrainedAllocator(**ok)
    for change, field in (({"lower": np.ones(6)}, "thrust_limits"),
                          ({"weights": np.zeros(6)}, "weights"),
                          ({"configuration": np.ones((5, 6))}, "configuration"),
                          ({"regularization": 0.0}, "regularization")):
        with pytest.raises(ParameterError, match=field):
            ConstrainedAllocator(**{**ok, **change})


def test_the_closed_loop_runs_the_vehicles_own_allocator() -> None:
    """saturation="auto": mUUV-WJ-1 scales (its shipped results unchanged), the BlueROV2s
    solve the bounded least-squares problem."""
    assert vehicle.preset().allocator().compiled().kind == 0
    for name in ("BlueROV2-Heavy", "BlueROV2"):
        assert vehicle.preset(name).allocator().compiled().kind == CONSTRAINED_CODE
    p = vehicle.preset_params("BlueROV2")
    scaled = vehicle.VehicleModel(dataclasses.replace(p, allocator="scale"))
    assert scaled.allocator().compiled().kind == 0


def test_axis_limits_are_the_closed_forms_of_the_thruster_layouts() -> None:
    """Each axis alone: mUUV-WJ-1's two 3 N surge jets give +-6 N and its one sway jet +-3 N;
    BlueROV2-Heavy's four vertical T200s all push up, 4 x 51.48 N up and 4 x 40.21 N down, and
    its 45-degree horizontals give cos 45 (2 x 51.48 + 2 x 40.21) N of surge either way;
    BlueROV2's pitch is off; ideal thrusters leave every axis unbounded."""
    import dataclasses

    from uuvkit import vehicle

    forward, reverse = 5.25 * 9.80665, 4.1 * 9.80665  # T200 at 16 V, kgf -> N
    small = vehicle.preset("mUUV-WJ-1").axis_limits()
    np.testing.assert_allclose(small[0], [-6.0, 6.0], rtol=1e-9)
    np.testing.assert_allclose(small[1], [-3.0, 3.0], rtol=1e-9)
    heavy = vehicle.preset("BlueROV2-Heavy").axis_limits()
    np.testing.assert_allclose(heavy[2], [-4 * reverse, 4 * forward], rtol=1e-3)
    surge = np.sqrt(0.5) * (2 * forward + 2 * reverse)
    np.testing.assert_allclose(heavy[0], [-surge, surge], rtol=1e-3)
    light = vehicle.preset("BlueROV2")
    assert light.axis_limits()[4].tolist() == [0.0, 0.0] and not light.authority.controllable[4]
    assert np.all(light.axis_limits()[[0, 1, 2, 3, 5]] != 0.0)
    base = vehicle.preset_params()
    ideal = dataclasses.replace(base, thrusters=tuple(
        dataclasses.replace(t, max_forward_thrust=np.inf, max_reverse_thrust=np.inf)
        for t in base.thrusters))
    limits = vehicle.VehicleModel(ideal).axis_limits()
    assert np.all(limits[:, 0] == -np.inf) and np.all(limits[:, 1] == np.inf)
