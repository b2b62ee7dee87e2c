"""Compiled (numba) current field: the water velocity at a point and time.

The plain numpy definition is :meth:`uuvkit.scene.current.field.CurrentField.velocity`; the tests
compare both (and scipy's ``RegularGridInterpolator``). Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

from typing import Any

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit
from uuvkit.scene.terrain.kernels import local_to_geodetic


@njit(cache=True)
def locate(axis: FloatArray, value: float) -> tuple[int, int, float]:
    """Lower and upper node of ``value`` on the increasing ``axis`` and the upper node's
    weight; clamped to the ends (one node: (0, 0, 0))."""
    n = axis.shape[0]
    if n == 1 or value <= axis[0]:
        return 0, 0, 0.0
    if value >= axis[n - 1]:
        return n - 1, n - 1, 0.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # bisection: axis[lo] <= value < axis[hi]
        mid = (lo + hi) // 2
        if axis[mid] <= value:
            lo = mid
        else:
            hi = mid
    return lo, hi, (value - axis[lo]) / (axis[hi] - axis[lo])


@njit(cache=True)
def current_at(pack: Any, x: float, y: float, z: float, t: float
               ) -> tuple[float, float, float]:
    """Water velocity (m/s, local frame) at the local point (x, y, z) (m) and time t (s).

    Quadrilinear over the 16 corners of (time, depth, v, u), clamped at the grid's edges
    (:mod:`uuvkit.scene.current.field`); ``pack`` is a
    :class:`~uuvkit.scene.current.field.CurrentPack`.
    """
    if pack.geographic:
        u, v = local_to_geodetic(x, y, pack.rotation, pack.ecef0)
        if u < pack.u[0]:
            u += 360.0  # grids in [0, 360)
    else:
        u, v = x, y
    t0, t1, wt = locate(pack.time, t)
    d0, d1, wd = locate(pack.depth, -z)
    v0, v1, wv = locate(pack.v, v)
    u0, u1, wu = locate(pack.u, u)
    values = pack.values
    cx = 0.0
    cy = 0.0
    cz = 0.0
    for a in range(2):
        ia = t1 if a else t0
        fa = wt if a else 1.0 - wt
        for b in range(2):
            ib = d1 if b else d0
            fb = fa * (wd if b else 1.0 - wd)
            for c in range(2):
                ic = v1 if c else v0
                fc = fb * (wv if c else 1.0 - wv)
                for d in range(2):
                    id_ = u1 if d else u0
                    f = fc * (wu if d else 1.0 - wu)
                    cx += f * values[ia, ib, ic, id_, 0]
                    cy += f * values[ia, ib, ic, id_, 1]
                    cz += f * values[ia, ib, ic, id_, 2]
    return cx, cy, cz


@njit(cache=True)
def current_many(pack: Any, xyz: FloatArray, t: FloatArray, out: FloatArray) -> None:
    """``out[k] = current_at(pack, *xyz[k], t[k])`` for points ``(n, 3)`` and times ``(n,)``."""
    for k in range(xyz.shape[0]):
        cx, cy, cz = current_at(pack, xyz[k, 0], xyz[k, 1], xyz[k, 2], t[k])
        out[k, 0] = cx
        out[k, 1] = cy
        out[k, 2] = cz
