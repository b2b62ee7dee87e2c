"""Ground speed along a path in a current (issue 16): the plain numpy definition.

A vehicle moving at speed V through the water, in water moving at c (m/s, world frame), has the
ground velocity ``w + c`` with ``|w| = V``. To move along the unit tangent t of the path it
needs ``V_g t = w + c``, so ``|V_g t - c| = V``; the largest root is (issue 16)::

    V_g = c.t + sqrt(V^2 - |c - (c.t) t|^2)                                        (m/s)

and the path is **infeasible** there when the root is imaginary (the cross-track current exceeds
V) or ``V_g <= 0`` (a head current at least as fast as V). Both cases are one geometric fact: the
ray ``{s t : s > 0}`` misses the sphere of radius V around c. The distance of c from that ray is
``|c - (c.t) t|`` when ``c.t > 0``, else ``|c|``; the **excess**::

    e = dist(c, ray) - V                                                           (m/s)

is < 0 exactly where the path is feasible and measures by how much the current exceeds what the
vehicle can stem where it is not: the graded penalty of the time objective grows with it.

**Slowness of the optimiser.** The objective (:mod:`uuvkit.planning.travel`) integrates the
dimensionless slowness ``sigma = V / V_g`` (1 in still water, so ``V x time`` is the length)::

    sigma = V / max(V_g, floor V)                           where feasible
    sigma = (1 + weight max(e, 0) / V) / floor              where not

With ``floor = FLOOR`` both branches meet (``1 / floor``) where a head current reaches V, so the
cost is continuous there; crossing the cross-current limit (``V_g -> c.t > 0``) it jumps up. The
floor keeps the cost finite near ``V_g = 0``; the travel time *reported* is always the true one
(infinite when any stretch is infeasible).

:mod:`uuvkit.planning.ground_speed_kernels` compiles the same formulas (tested against these).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray

#: Ground speeds below FLOOR x V count as FLOOR x V in the optimiser's slowness: 1 m run there
#: costs as much as 50 m in still water.
FLOOR = 0.02
#: Weight of the relative excess e / V in the slowness of an infeasible stretch.
EXCESS_WEIGHT = 50.0


def ground_speed(tangent: ArrayLike, current: ArrayLike, speed: float
                 ) -> tuple[FloatArray, FloatArray]:
    """Ground speed V_g (m/s) and excess e (m/s) along unit tangents in a current.

    Parameters
    ----------
    tangent
        ``(..., 3)`` unit tangents of the path.
    current
        ``(..., 3)`` water velocity at the same points, m/s.
    speed
        V, the vehicle's speed through the water, m/s (> 0).

    Returns
    -------
    ground_speed
        ``(...)`` V_g, m/s, where feasible; 0 where infeasible.
    excess
        ``(...)`` ``dist(c, ray) - V`` (m/s): < 0 where feasible (module docstring).
    """
    t = np.asarray(tangent, dtype=np.float64)
    c = np.asarray(current, dtype=np.float64)
    along = np.sum(c * t, axis=-1)
    cross = c - along[..., None] * t
    cross2 = np.sum(cross * cross, axis=-1)
    disc = speed * speed - cross2
    v_g = along + np.sqrt(np.maximum(disc, 0.0))
    feasible = (disc >= 0.0) & (v_g > 0.0)
    ray = np.where(along > 0.0, np.sqrt(cross2), np.sqrt(np.sum(c * c, axis=-1)))
    return np.where(feasible, v_g, 0.0), ray - speed


def slowness(tangent: ArrayLike, current: ArrayLike, speed: float, *, floor: float = FLOOR,
             weight: float = EXCESS_WEIGHT) -> FloatArray:
    """The optimiser's dimensionless slowness ``sigma`` ``(...)`` (module docstring)."""
    v_g, excess = ground_speed(tangent, current, speed)
    feasible = v_g > 0.0
    inside = speed / np.maximum(v_g, floor * speed)
    outside = (1.0 + weight * np.maximum(excess, 0.0) / speed) / floor
    return np.where(feasible, inside, outside)
