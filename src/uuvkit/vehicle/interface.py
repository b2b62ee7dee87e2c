"""The one interface through which the closed loop sees a vehicle.

A vehicle is its dynamics (the compiled constants of :class:`uuvkit.vehicle.model.PackedModel`),
its thrusters (configuration matrix B, 6 x n, and each thruster's thrust range) and an allocator
from the generalised force tau (N, N m) that the controllers produce to thrusts (N). The loop
(:func:`uuvkit.simulation.simulate`) uses nothing else, so another vehicle is another parameter
file, and another way of allocating is another :class:`~uuvkit.vehicle.allocation.Allocator`.
:class:`uuvkit.vehicle.model.VehicleModel` is the implementation uuvkit ships.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

from uuvkit.arrays import FloatArray
from uuvkit.vehicle.allocation import Allocator, Saturation
from uuvkit.vehicle.model import PackedModel


@runtime_checkable
class Vehicle(Protocol):
    """Dynamics, thrusters and allocation: what a closed loop needs of a vehicle."""

    @property
    def n_thrusters(self) -> int:
        """Number of thrusters n."""
        ...

    def configuration_matrix(self) -> FloatArray:
        """(6, n) B: body wrench [X, Y, Z, K, M, N] = B @ thrusts."""
        ...

    def thrust_bounds(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper), each (n,), N: the range of each thruster."""
        ...

    def thrust_time_constants(self) -> FloatArray:
        """(n,) first-order time constant of each thruster, s (0: instantaneous)."""
        ...

    def allocator(self, *, saturation: Saturation | str = "auto",
                  limit: float = math.inf) -> Allocator:
        """tau -> thrusts within the thrusters' range (tightened to +-limit N); ``"auto"``:
        the vehicle's own choice."""
        ...

    def packed(self) -> PackedModel:
        """The dynamics' constants for the compiled integrator."""
        ...
