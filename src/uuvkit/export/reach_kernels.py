"""Compiled search for the farthest dense sample a straight leg reaches within the tolerance.

:func:`tolerance_reach` is the tolerance half of the greedy step of
:func:`uuvkit.export.waypoints.certified_waypoints`: galloping (i + 1, i + 2, i + 4, ...) then
bisection over the samples, each probe
the largest distance of the samples ``i..j`` from the leg to sample j or to a push of it off
the curve (:data:`uuvkit.export.waypoints.PUSH_FRACTIONS`). In numpy each probe was a dozen
array calls: a 100 km survey of 10^5 samples spent about a second in call overhead. Here a
probe stops at the first sample beyond the tolerance. The leg it finds is checked again by the
exact numpy code (and certified) before it is used; this search only decides where to look.

Imported on first use (numba, unless the ahead-of-time build serves: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit


@njit(cache=True)
def _deviation_within(samples: FloatArray, i: int, j: int, a: FloatArray, b: FloatArray,
                      tolerance: float) -> bool:
    """Whether every sample ``i..j`` lies within ``tolerance`` of the segment ``a``-``b``."""
    dx, dy, dz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    length2 = dx * dx + dy * dy + dz * dz
    limit = tolerance * tolerance
    for k in range(i, j + 1):
        px, py, pz = samples[k, 0] - a[0], samples[k, 1] - a[1], samples[k, 2] - a[2]
        t = 0.0
        if length2 > 0.0:
            t = min(max((px * dx + py * dy + pz * dz) / length2, 0.0), 1.0)
        ex, ey, ez = px - t * dx, py - t * dy, pz - t * dz
        if ex * ex + ey * ey + ez * ez > limit:
            return False
    return True


@njit(cache=True)
def _tolerant(samples: FloatArray, normals: FloatArray, start: FloatArray, i: int, j: int,
              last: int, tolerance: float, pushes: FloatArray) -> bool:
    """Whether a leg from ``start`` to sample j, or to one of its pushes (not the goal's),
    keeps the samples ``i..j`` within ``tolerance``."""
    end = np.empty(3)
    count = 1 if j == last else pushes.size
    for p in range(count):
        for axis in range(3):
            end[axis] = samples[j, axis] + pushes[p] * normals[j, axis]
        if _deviation_within(samples, i, j, start, end, tolerance):
            return True
    return False


@njit(cache=True, ahead_of_time=True)
def tolerance_reach(samples: FloatArray, normals: FloatArray, start: FloatArray, i: int,
                    high: int, last: int, tolerance: float, pushes: FloatArray) -> int:
    """The largest j in (i, high] whose leg is tolerant (:func:`_tolerant`), assuming that
    holds up to some j and fails beyond it; -1 when not even sample i + 1 is.

    ``samples`` and ``normals`` ``(n, 3)`` (m; unit), ``start`` ``(3,)`` m, ``pushes`` the
    push distances (m, the first 0).
    """
    best = -1
    low, step, j = i + 1, 1, i + 1
    while True:  # galloping: i + 1, i + 2, i + 4, ...
        j = min(j, high)
        if not _tolerant(samples, normals, start, i, j, last, tolerance, pushes):
            break
        best = j
        if j == high:
            return best
        low, j, step = j + 1, j + step, 2 * step
    top = j - 1
    while low <= top:  # bisection between the last tolerant probe and the first that is not
        mid = (low + top) // 2
        if _tolerant(samples, normals, start, i, mid, last, tolerance, pushes):
            best, low = mid, mid + 1
        else:
            top = mid - 1
    return best


def reach(samples: FloatArray, normals: FloatArray, start: FloatArray, i: int, high: int,
          last: int, tolerance: float, pushes: tuple[float, ...]) -> int | None:
    """:func:`tolerance_reach` with ``pushes`` as fractions of the tolerance; None for -1."""
    found = tolerance_reach(np.ascontiguousarray(samples), np.ascontiguousarray(normals),
                            np.asarray(start, dtype=np.float64), int(i), int(high), int(last),
                            float(tolerance), np.asarray(pushes, dtype=np.float64) * tolerance)
    return None if found < 0 else int(found)
