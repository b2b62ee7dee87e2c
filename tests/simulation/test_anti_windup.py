"""Anti-windup of the PID's integral (conditional integration) on a step into the limits."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from uuvkit.control.params import PIDGains
from uuvkit.guidance.reference import Reference
from uuvkit.simulation.closed_loop import SimulationOptions, simulate
from uuvkit.simulation.tuning import shipped_params
from uuvkit.vehicle import preset


def _step(distance: float, duration: float = 60.0, dt: float = 0.01) -> Reference:
    """A step of ``distance`` m in x (surge) at t = 0, held: the position reference jumps."""
    n = int(duration / dt) + 1
    position = np.zeros((n, 3))
    position[:, 0] = distance
    zeros = np.zeros((n, 3))
    return Reference(t=np.arange(n) * dt, position=position, attitude=zeros, velocity=zeros,
                     attitude_rate=zeros)


def _run(reference: Reference, limit: float, anti_windup: bool, ki: float = 20.0):
    """mUUV-WJ-1's shipped PID with a surge integral gain ``ki`` (the tuned one is 0.015,
    too small to wind up visibly)."""
    model = preset("mUUV-WJ-1")
    shipped = shipped_params("pid", model)
    params = replace(shipped, surge=PIDGains(kp=shipped.surge.kp, ki=ki, kd=shipped.surge.kd))
    options = SimulationOptions(thrust_limit=limit, anti_windup=anti_windup)
    return simulate(model, params, reference, options=options, initial_state=np.zeros(12))


def _settle_time(run, target: float, band: float = 0.02) -> float:
    outside = np.flatnonzero(np.abs(run.states[:, 0] - target) > band)
    return float(run.t[outside[-1] + 1]) if outside.size else 0.0


def test_a_step_into_the_limits_overshoots_less_with_conditional_integration():
    reference = _step(2.0)
    plain = _run(reference, 5.0, anti_windup=False)
    held = _run(reference, 5.0, anti_windup=True)
    without_integral = _run(reference, 5.0, anti_windup=False, ki=1e-9)
    assert np.mean(plain.saturated()[:300]) > 0.9  # the first 3 s run at the limits
    overshoot = {name: float(np.max(run.states[:, 0]) - 2.0) for name, run in (
        ("plain", plain), ("held", held), ("none", without_integral))}
    # the plain integral winds up over the saturated rise and overshoots 4x more; held, the
    # integral does not grow while the jets sit at their limits, so the rise is that of the
    # loop without an integral
    assert overshoot["plain"] > 4 * overshoot["held"] > 0
    assert overshoot["held"] == pytest.approx(overshoot["none"], abs=0.01)
    assert _settle_time(held, 2.0) < 0.2 * _settle_time(plain, 2.0)


def test_conditional_integration_changes_nothing_until_a_limit_is_reached():
    reference = _step(0.02, duration=10.0)
    plain = _run(reference, np.inf, anti_windup=False)
    held = _run(reference, np.inf, anti_windup=True)
    assert not np.any(plain.saturated())
    np.testing.assert_array_equal(plain.states, held.states)
    np.testing.assert_array_equal(plain.thrusts, held.thrusts)


def test_the_option_is_checked():
    from uuvkit.errors import ParameterError

    with pytest.raises(ParameterError, match="anti_windup"):
        SimulationOptions(anti_windup="yes")  # type: ignore[arg-type]


@pytest.mark.parametrize("family", ["t1", "it2"])
def test_the_fuzzy_controllers_have_no_integral_to_hold(family):
    # eq. 40-46: their rule bases read the error and its rate only, so an integral (wound up
    # or held) cannot change their command; only the PID needs the anti-windup
    from uuvkit.control.kernels import channel_outputs

    params = shipped_params(family, preset("mUUV-WJ-1"))
    rng = np.random.default_rng(5)
    errors, rates = rng.normal(0.0, 0.5, 200), rng.normal(0.0, 0.5, 200)
    for channel in range(6):
        none = channel_outputs(params.kind_code, params.packed(), channel, errors, rates,
                               np.zeros(200))
        wound = channel_outputs(params.kind_code, params.packed(), channel, errors, rates,
                                rng.normal(0.0, 1e3, 200))
        np.testing.assert_array_equal(none, wound)
        assert np.ptp(none) > 0  # the commands do depend on the error and its rate
