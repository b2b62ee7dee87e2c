"""Closed-loop simulation: controller at a fixed sample time, zero-order hold, RK4 vehicle.

:func:`simulate` runs one closed loop (compiled with numba) and returns a
:class:`ClosedLoopResult` with time, state, reference, thrusts and the running J of eq. 48.
"""

from uuvkit.simulation.closed_loop import (
    ClosedLoopResult,
    SensorNoise,
    SimulationOptions,
    simulate,
    tracking_cost,
)
from uuvkit.simulation.weights import CostWeights

__all__ = [
    "ClosedLoopResult", "CostWeights", "SensorNoise", "SimulationOptions", "simulate",
    "tracking_cost",
]
