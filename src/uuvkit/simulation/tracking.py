"""Path tracking: a planned spline followed at constant speed by a closed loop (Table 7)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from uuvkit.guidance import path_reference
from uuvkit.guidance.path import DEFAULT_SAMPLE_TIME, DEFAULT_SPEED
from uuvkit.simulation.closed_loop import ClosedLoopResult, SimulationOptions, simulate
from uuvkit.simulation.weights import CostWeights

FloatArray = NDArray[np.float64]

#: Time the reference holds at the goal after the curve ends, s (the vehicle settles there).
DEFAULT_HOLD = 5.0


def track_path(
    knots: FloatArray,
    controller: Any,
    *,
    model: Any = None,
    speed: float = DEFAULT_SPEED,
    sample_time: float = DEFAULT_SAMPLE_TIME,
    hold: float = DEFAULT_HOLD,
    weights: CostWeights | None = None,
    options: SimulationOptions | None = None,
) -> ClosedLoopResult:
    """Follow the spline through ``knots`` (n + 2, 3) with ``controller`` (eq. 68-70 reference).

    The vehicle starts at rest at the path's start, heading along the path (yaw_d(0)).
    """
    from uuvkit import vehicle
    from uuvkit.planning.spline import SplinePath

    model = model or vehicle.preset()
    reference = path_reference(SplinePath(np.asarray(knots, dtype=float)), speed=speed,
                               sample_time=sample_time, hold=hold)
    return simulate(model, controller, reference, weights=weights, options=options)
