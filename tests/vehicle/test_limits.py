"""Requests too large to run are refused with a clear error, before any allocation."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit import vehicle
from uuvkit.errors import ParameterError, VehicleError
from uuvkit.vehicle.integrate import MAX_STEPS, time_grid
from uuvkit.vehicle.params import MAX_THRUSTERS


def test_too_many_steps_are_refused():
    assert time_grid(MAX_STEPS * 0.01, 0.01).size == MAX_STEPS + 1
    with pytest.raises(ParameterError, match="duration"):
        vehicle.simulate_open_loop(vehicle.preset(), np.zeros(12), np.zeros(6),
                                   duration=1e9, dt=1e-6)


def test_too_many_thrusters_are_refused():
    p = vehicle.preset_params()
    mapping = p.to_mapping()
    one = mapping["thrusters"][0]
    mapping["thrusters"] = [{**one, "name": f"T{i}"} for i in range(MAX_THRUSTERS + 1)]
    with pytest.raises(VehicleError, match="thrusters"):
        vehicle.VehicleParams.from_mapping(mapping)
