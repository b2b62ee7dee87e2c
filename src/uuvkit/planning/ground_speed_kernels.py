"""Compiled (numba) ground speed and slowness; see :mod:`uuvkit.planning.ground_speed`.

The plain numpy definitions are :func:`uuvkit.planning.ground_speed.ground_speed` and
:func:`~uuvkit.planning.ground_speed.slowness`; the tests compare both. Importing this module
imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit


@njit(cache=True)
def ground_speed_one(tx: float, ty: float, tz: float, cx: float, cy: float, cz: float,
                     speed: float) -> tuple[float, float]:
    """V_g (m/s, 0 where infeasible) and excess (m/s) for one unit tangent and current."""
    along = cx * tx + cy * ty + cz * tz
    ex, ey, ez = cx - along * tx, cy - along * ty, cz - along * tz
    cross2 = ex * ex + ey * ey + ez * ez
    disc = speed * speed - cross2
    v_g = along + math.sqrt(max(disc, 0.0))
    ray = math.sqrt(cross2) if along > 0.0 else math.sqrt(cx * cx + cy * cy + cz * cz)
    if disc >= 0.0 and v_g > 0.0:
        return v_g, ray - speed
    return 0.0, ray - speed


@njit(cache=True)
def chord_slowness(points: FloatArray, currents: FloatArray, speed: float, floor: float,
                   weight: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Per-chord figures of polylines ``points (pop, m, 3)`` in ``currents (pop, m - 1, 3)``.

    Each chord's tangent is its direction; ``currents`` are the water velocities at the chords
    (their midpoints). Returns, each ``(pop, m - 1)``: the chord lengths (m), the optimiser's
    slowness sigma, V_g (m/s, 0 where infeasible) and the excess (m/s).
    """
    pop, m = points.shape[0], points.shape[1]
    lengths = np.zeros((pop, m - 1))
    sigma = np.zeros((pop, m - 1))
    v_out = np.zeros((pop, m - 1))
    e_out = np.zeros((pop, m - 1))
    for i in range(pop):
        for j in range(m - 1):
            dx = points[i, j + 1, 0] - points[i, j, 0]
            dy = points[i, j + 1, 1] - points[i, j, 1]
            dz = points[i, j + 1, 2] - points[i, j, 2]
            s = math.sqrt(dx * dx + dy * dy + dz * dz)
            lengths[i, j] = s
            if s == 0.0:  # a repeated point: no length, no time
                sigma[i, j] = 1.0
                v_out[i, j] = speed
                e_out[i, j] = -speed
                continue
            v_g, excess = ground_speed_one(dx / s, dy / s, dz / s, currents[i, j, 0],
                                           currents[i, j, 1], currents[i, j, 2], speed)
            v_out[i, j] = v_g
            e_out[i, j] = excess
            if v_g > 0.0:
                sigma[i, j] = speed / max(v_g, floor * speed)
            else:
                sigma[i, j] = (1.0 + weight * max(excess, 0.0) / speed) / floor
    return lengths, sigma, v_out, e_out
