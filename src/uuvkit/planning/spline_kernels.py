"""Compiled moments of a long not-a-knot spline (a survey path's 10^4-10^5 knots).

The moment equations of :mod:`uuvkit.planning.spline` (uniform knots, h = 1 / (N - 1))::

    M_0 - 2 M_1 + M_2 = 0,                       M_{N-3} - 2 M_{N-2} + M_{N-1} = 0
    M_{i-1} + 4 M_i + M_{i+1} = r_i,  r_i = 6 (y_{i-1} - 2 y_i + y_{i+1}) / h^2,  i = 1 .. N-2

Subtracting the first equation from the one of i = 1 leaves 6 M_1 = r_1 (and 6 M_{N-2} =
r_{N-2} at the other end); the rows i = 2 .. N-3 are then a (1, 4, 1) tridiagonal system with
those two moments known, solved by the Thomas algorithm (stable: strictly diagonally
dominant), and M_0 = 2 M_1 - M_2, M_{N-1} = 2 M_{N-2} - M_{N-3}. O(N), and without importing
scipy (0.2 s, more than a 10^5-knot solve takes here).

Imported on first use (numba).
"""

from __future__ import annotations

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit


@njit(cache=True, ahead_of_time=True)
def not_a_knot_moments(knots: FloatArray) -> FloatArray:
    """Moments ``(N, 3)`` of the not-a-knot spline through ``knots (N, 3)``, N >= 6."""
    n = knots.shape[0]
    scale = 6.0 * (n - 1) ** 2  # 6 / h^2
    rhs = np.empty((n, 3))
    for i in range(1, n - 1):
        for d in range(3):
            rhs[i, d] = scale * (knots[i - 1, d] - 2.0 * knots[i, d] + knots[i + 1, d])
    moments = np.empty((n, 3))
    for d in range(3):
        moments[1, d] = rhs[1, d] / 6.0
        moments[n - 2, d] = rhs[n - 2, d] / 6.0
    # Thomas on rows 2 .. n-3: sub- and super-diagonal 1, diagonal 4
    upper = np.empty(n)
    value = np.empty((n, 3))
    for i in range(2, n - 2):
        pivot = 4.0 - (upper[i - 1] if i > 2 else 0.0)
        upper[i] = 1.0 / pivot
        for d in range(3):
            known = rhs[i, d]
            if i == 2:
                known -= moments[1, d]
            else:
                known -= value[i - 1, d]
            if i == n - 3:
                known -= moments[n - 2, d]
            value[i, d] = known / pivot
    for d in range(3):
        moments[n - 3, d] = value[n - 3, d]
    for i in range(n - 4, 1, -1):
        for d in range(3):
            moments[i, d] = value[i, d] - upper[i] * moments[i + 1, d]
    for d in range(3):
        moments[0, d] = 2.0 * moments[1, d] - moments[2, d]
        moments[n - 1, d] = 2.0 * moments[n - 2, d] - moments[n - 3, d]
    return moments
