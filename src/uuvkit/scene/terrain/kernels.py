"""Compiled (numba) seabed: bilinear elevation, local -> geodetic, and the terrain field.

The plain numpy definition is :meth:`uuvkit.scene.terrain.field.TerrainField.signed_distance` (with
:class:`uuvkit.scene.geodesy.frame.LocalFrame` for lat/lon grids); the tests compare both.
Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray, IntArray
from uuvkit.jit import njit
from uuvkit.scene.geodesy.frame import ITERATIONS, WGS84_A, WGS84_E2
from uuvkit.scene.terrain.cover_kernels import blend, cover_distance


@njit(cache=True)
def geodetic_of(x: float, y: float, r00: float, r01: float, r02: float, r10: float,
                r11: float, r12: float, e0: float, e1: float, e2: float) -> tuple[float, float]:
    """Longitude, latitude (degrees) of the local point (x, y, 0) (ENU of WGS 84): the first
    two rows of the ENU -> ECEF rotation and the ECEF origin as scalars."""
    ex = e0 + x * r00 + y * r10
    ey = e1 + x * r01 + y * r11
    ez = e2 + x * r02 + y * r12
    p = math.hypot(ex, ey)
    lon = math.atan2(ey, ex)
    lat = math.atan2(ez, p * (1.0 - WGS84_E2))
    for _ in range(ITERATIONS):
        s = math.sin(lat)
        n = WGS84_A / math.sqrt(1.0 - WGS84_E2 * s * s)
        h = p / math.cos(lat) - n
        lat = math.atan2(ez, p * (1.0 - WGS84_E2 * n / (n + h)))
    return math.degrees(lon), math.degrees(lat)


@njit(cache=True)
def local_to_geodetic(x: float, y: float, rotation: FloatArray, ecef0: FloatArray
                      ) -> tuple[float, float]:
    """Longitude, latitude (degrees) of the local point (x, y, 0) (ENU of WGS 84)."""
    return geodetic_of(x, y, rotation[0, 0], rotation[0, 1], rotation[0, 2], rotation[1, 0],
                       rotation[1, 1], rotation[1, 2], ecef0[0], ecef0[1], ecef0[2])


@njit(cache=True)
def grid_position(u: float, u0: float, du: float, n: int) -> tuple[int, float]:
    """Cell index and fraction of coordinate u on n nodes from u0 spaced du, clamped to the
    grid's edge (the bilinear interpolation's lower node and weight)."""
    f = min(max((u - u0) / du, 0.0), n - 1.0)
    i = min(int(f), n - 2)
    return i, f - i


@njit(cache=True)
def cell_weights(x: float, y: float, geographic: bool, r00: float, r01: float, r02: float,
                 r10: float, r11: float, r12: float, e0: float, e1: float, e2: float,
                 u0: float, du: float, nu: int, v0: float, dv: float, nv: int
                 ) -> tuple[int, int, float, float]:
    """Grid cell (column i, row j) and bilinear fractions (s, t) of the local point (x, y):
    through the geodetic conversion for a lat/lon grid (scalars only, see :func:`terrain_rows`)."""
    if geographic:
        u, v = geodetic_of(x, y, r00, r01, r02, r10, r11, r12, e0, e1, e2)
    else:
        u, v = x, y
    i, s = grid_position(u, u0, du, nu)
    j, t = grid_position(v, v0, dv, nv)
    return i, j, s, t


@njit(cache=True)
def local_jacobian(x: float, y: float, geographic: bool, rotation: FloatArray,
                   ecef0: FloatArray) -> tuple[float, float, float, float, float, float]:
    """Grid coordinates (u, v) of the local point (x, y) and the forward-difference Jacobian
    ``d(u, v)/d(x, y)`` over 1 m (the identity for a local grid): u, v, j00, j01, j10, j11.
    The same formula places the cells in :func:`uuvkit.scene.terrain.placement_bend`."""
    if not geographic:
        return x, y, 1.0, 0.0, 0.0, 1.0
    u, v = local_to_geodetic(x, y, rotation, ecef0)
    ux, vx = local_to_geodetic(x + 1.0, y, rotation, ecef0)
    uy, vy = local_to_geodetic(x, y + 1.0, rotation, ecef0)
    return u, v, ux - u, uy - u, vx - v, vy - v


@njit(cache=True)
def tight_value(x: float, y: float, z: float, old: float, cap: float, u0: float, du: float,
                v0: float, dv: float, elevation: FloatArray, geographic: bool,
                rotation: FloatArray, ecef0: FloatArray, pyramid: FloatArray, levels: IntArray,
                block: int, bend: float, stack: IntArray) -> float:
    """``max(old, min(D_S(p), cap))`` (m) for p above the seabed with slope-bound value ``old``
    (:mod:`uuvkit.scene.terrain.cover_kernels`); called only where the search can raise ``old``."""
    u, v, j00, j01, j10, j11 = local_jacobian(x, y, geographic, rotation, ecef0)
    return max(old, cover_distance(u, v, j00, j01, j10, j11, z, cap, u0, du, v0, dv,
                                   elevation, pyramid, levels, block, bend, stack))


@njit(cache=True)
def terrain_rows(x: FloatArray, y: FloatArray, z: FloatArray, need: NDArray[np.bool_],
                 u0: float, du: float, v0: float, dv: float, elevation: FloatArray,
                 geographic: bool, rotation: FloatArray, ecef0: FloatArray, inv_scale: float,
                 reach: float, cover_cap: float, pyramid: FloatArray, levels: IntArray,
                 block: int, bend: float, value: FloatArray) -> None:
    """``value[k]`` = the field (m) where ``need[k]``: ``old = min((z - h(x, y)) / sqrt(1 + L^2),
    reach)`` (``inv_scale = 1 / sqrt(1 + L^2)``) below the seabed, ``max(old, min(D_S,
    cover_cap))`` above it (:func:`tight_value`): the exact value, which the kernels below
    compute where their blocks do not decide. The loops read the arrays themselves and call helpers
    of scalars only: a compiled helper taking arrays, called per point, pays reference
    counting at each call."""
    nv, nu = elevation.shape
    r00, r01, r02 = rotation[0, 0], rotation[0, 1], rotation[0, 2]
    r10, r11, r12 = rotation[1, 0], rotation[1, 1], rotation[1, 2]
    e0, e1, e2 = ecef0[0], ecef0[1], ecef0[2]
    stack = np.empty((3 * levels.shape[0] + 4, 3), dtype=np.int64)  # the cover search's
    for k in range(x.shape[0]):
        if not need[k]:
            continue
        i, j, s, t = cell_weights(x[k], y[k], geographic, r00, r01, r02, r10, r11, r12, e0,
                                  e1, e2, u0, du, nu, v0, dv, nv)
        h = blend(s, t, elevation[j, i], elevation[j, i + 1], elevation[j + 1, i],
                  elevation[j + 1, i + 1])
        old = min((z[k] - h) * inv_scale, reach)
        if z[k] > h and old < cover_cap and inv_scale < 1.0:
            old = tight_value(x[k], y[k], z[k], old, cover_cap, u0, du, v0, dv, elevation,
                              geographic, rotation, ecef0, pyramid, levels, block, bend,
                              stack)
        value[k] = old


@njit(cache=True)
def terrain_min(x: FloatArray, y: FloatArray, z: FloatArray, u0: float, du: float, v0: float,
                dv: float, elevation: FloatArray, geographic: bool, rotation: FloatArray,
                ecef0: FloatArray, inv_scale: float, reach: float, top: float, bx0: float,
                by0: float, bsize: float, blocks: FloatArray, cover_cap: float,
                pyramid: FloatArray, levels: IntArray, block: int, bend: float,
                clearance: float, out: FloatArray) -> None:
    """``out[i] = min(out[i], terrain value - clearance)``; a point whose value cannot be below
    ``out[i]`` (``(z - high) / sqrt(1 + L^2)`` already above it, ``high`` the highest elevation
    of its block, or of the grid) is skipped without a look-up, and the cover is searched only
    up to ``out[i] + clearance`` (a farther cover cannot lower ``out[i]``)."""
    nv, nu = elevation.shape
    r00, r01, r02 = rotation[0, 0], rotation[0, 1], rotation[0, 2]
    r10, r11, r12 = rotation[1, 0], rotation[1, 1], rotation[1, 2]
    e0, e1, e2 = ecef0[0], ecef0[1], ecef0[2]
    stack = np.empty((3 * levels.shape[0] + 4, 3), dtype=np.int64)  # the cover search's
    nby, nbx = blocks.shape[0], blocks.shape[1]
    for k in range(x.shape[0]):
        limit = out[k] + clearance
        if reach >= limit:
            high = top
            bi = int(math.floor((x[k] - bx0) / bsize))
            bj = int(math.floor((y[k] - by0) / bsize))
            if 0 <= bj < nby and 0 <= bi < nbx:
                high = blocks[bj, bi, 1]
            if (z[k] - high) * inv_scale >= limit:
                continue
        i, j, s, t = cell_weights(x[k], y[k], geographic, r00, r01, r02, r10, r11, r12, e0,
                                  e1, e2, u0, du, nu, v0, dv, nv)
        h = blend(s, t, elevation[j, i], elevation[j, i + 1], elevation[j + 1, i],
                  elevation[j + 1, i + 1])
        value = min((z[k] - h) * inv_scale, reach)
        cap = min(cover_cap, limit)
        if z[k] > h and value < cap and inv_scale < 1.0:
            value = tight_value(x[k], y[k], z[k], value, cap, u0, du, v0, dv, elevation,
                                geographic, rotation, ecef0, pyramid, levels, block, bend,
                                stack)
        d = value - clearance
        if d < out[k] or d != d:  # a NaN stays: the wrapper refuses it
            out[k] = d


@njit(cache=True)
def terrain_mark(x: FloatArray, y: FloatArray, z: FloatArray, u0: float, du: float, v0: float,
                 dv: float, elevation: FloatArray, geographic: bool, rotation: FloatArray,
                 ecef0: FloatArray, inv_scale: float, reach: float, top: float, bx0: float,
                 by0: float, bsize: float, blocks: FloatArray, cover_cap: float,
                 pyramid: FloatArray, levels: IntArray, block: int, bend: float,
                 clearance: float, hit: NDArray[np.bool_]) -> None:
    """``hit[i] |= terrain value < clearance``. Points already hit, or above their block's
    highest elevation plus the margin, are skipped; points below the block's lowest elevation
    are hit (the value is negative there); only the rest are looked up, and the cover is
    searched (within ``clearance``) only for points less than ``clearance sqrt(1 + L^2)`` but
    at least ``clearance`` above the seabed (the cover is never farther than the gap)."""
    nv, nu = elevation.shape
    r00, r01, r02 = rotation[0, 0], rotation[0, 1], rotation[0, 2]
    r10, r11, r12 = rotation[1, 0], rotation[1, 1], rotation[1, 2]
    e0, e1, e2 = ecef0[0], ecef0[1], ecef0[2]
    stack = np.empty((3 * levels.shape[0] + 4, 3), dtype=np.int64)  # the cover search's
    above = top + clearance / inv_scale
    nby, nbx = blocks.shape[0], blocks.shape[1]
    for k in range(x.shape[0]):
        if hit[k] or z[k] >= above:
            continue
        bi = int(math.floor((x[k] - bx0) / bsize))
        bj = int(math.floor((y[k] - by0) / bsize))
        if 0 <= bj < nby and 0 <= bi < nbx:
            if z[k] < blocks[bj, bi, 0]:
                hit[k] = True
                continue
            if (z[k] - blocks[bj, bi, 1]) * inv_scale >= clearance and reach >= clearance:
                continue
        i, j, s, t = cell_weights(x[k], y[k], geographic, r00, r01, r02, r10, r11, r12, e0,
                                  e1, e2, u0, du, nu, v0, dv, nv)
        h = blend(s, t, elevation[j, i], elevation[j, i + 1], elevation[j + 1, i],
                  elevation[j + 1, i + 1])
        value = min((z[k] - h) * inv_scale, reach)
        cap = min(cover_cap, clearance)
        if z[k] - h >= clearance and value < cap and inv_scale < 1.0:
            value = tight_value(x[k], y[k], z[k], value, cap, u0, du, v0, dv, elevation,
                                geographic, rotation, ecef0, pyramid, levels, block, bend,
                                stack)
        hit[k] = value < clearance


@njit(cache=True)
def node_ranges(elevation: FloatArray, j0: IntArray, j1: IntArray, i0: IntArray,
                i1: IntArray) -> FloatArray:
    """``(low, high)`` of ``elevation[j0:j1 + 1, i0:i1 + 1]`` for each block ``(nby, nbx)``
    of the index ranges (NaN nodes make the range unbounded)."""
    nby, nbx = j0.shape
    out = np.empty((nby, nbx, 2))
    for b in range(nby):
        for a in range(nbx):
            low, high = math.inf, -math.inf
            for j in range(j0[b, a], j1[b, a] + 1):
                for i in range(i0[b, a], i1[b, a] + 1):
                    e = elevation[j, i]
                    if math.isnan(e):
                        low, high = -math.inf, math.inf
                    else:
                        low = min(low, e)
                        high = max(high, e)
            out[b, a, 0] = low
            out[b, a, 1] = high
    return out
