"""The registry of allocators (issue 26): a new allocator is one factory plus one registry line,
runs in the compiled closed loop, and an unknown name raises naming the known ones."""

from __future__ import annotations

import numpy as np
import pytest
import toy_allocator

from uuvkit import control, vehicle
from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.guidance import TuningReferenceSpec, tuning_reference
from uuvkit.simulation import SimulationOptions, simulate
from uuvkit.vehicle.allocators import ALLOCATORS, register_allocator, saturations


@pytest.fixture
def toy():
    register_allocator(toy_allocator.NAME, toy_allocator.half_range)  # the one line
    yield
    ALLOCATORS.unregister(toy_allocator.NAME)


def test_the_shipped_allocators_are_registered() -> None:
    assert ALLOCATORS.names() == ("scale", "clip", "constrained")
    assert saturations() == ("auto", "scale", "clip", "constrained")
    kinds = {name: type(vehicle.preset().allocator(saturation=name)).__name__
             for name in ALLOCATORS}
    assert kinds == {"scale": "SaturatingAllocator", "clip": "SaturatingAllocator",
                     "constrained": "ConstrainedAllocator"}


def test_a_toy_allocator_runs_in_the_closed_loop(toy) -> None:
    model = vehicle.preset()  # mUUV-WJ-1: symmetric jets, its own allocator scales
    lower, upper = model.thrust_bounds()
    assert np.array_equal(lower, -upper)
    allocator = model.allocator(saturation=toy_allocator.NAME)
    np.testing.assert_array_equal(allocator.upper, 0.5 * upper)
    params = control.IT2Params.hand_tuned()
    reference = tuning_reference(TuningReferenceSpec(duration=3.0, seed=8))
    toy_run = simulate(model, params, reference,
                       options=SimulationOptions(saturation=toy_allocator.NAME))
    # the same loop as scaling within a thrust limit of half the range (the loop's own clip
    # at the full range then never bites): bit for bit
    limited = simulate(model, params, reference,
                       options=SimulationOptions(saturation="scale",
                                                 thrust_limit=0.5 * float(upper.max())))
    assert np.max(np.abs(toy_run.thrusts)) == pytest.approx(0.5 * upper.max())  # it bites
    np.testing.assert_array_equal(toy_run.thrusts, limited.thrusts)
    np.testing.assert_array_equal(toy_run.states, limited.states)


def test_an_unknown_allocator_raises_naming_the_known_ones() -> None:
    with pytest.raises(InvalidInputError, match=r"saturation: unknown allocator 'toy-half'; "
                                                r"known: scale, clip, constrained"):
        vehicle.preset().allocator(saturation="toy-half")
    with pytest.raises(ParameterError, match="saturation"):
        SimulationOptions(saturation="toy-half")
    with pytest.raises(InvalidInputError, match="reserved"):
        register_allocator("auto", toy_allocator.half_range)
