"""A toy allocator for the registry test: the scale allocator within half of every jet's range
(a reserve kept for, say, a manipulator). One factory; ``test_allocator_registry.py`` adds it
with one :func:`uuvkit.vehicle.allocators.register_allocator` line."""

from __future__ import annotations

from typing import Any

import numpy as np

from uuvkit.vehicle.allocation import SaturatingAllocator, scale_allocator

NAME = "toy-half"


def half_range(vehicle: Any, lower: Any, upper: Any) -> SaturatingAllocator:
    return scale_allocator(vehicle, 0.5 * np.asarray(lower), 0.5 * np.asarray(upper))
