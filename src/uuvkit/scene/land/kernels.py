"""Compiled (numba) land of a current grid: the distance to the land boxes near a point.

The plain numpy definition is :meth:`uuvkit.scene.land.field.LandField.signed_distance` (every box);
here only the columns within the reach are visited. The tests compare both.
Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit
from uuvkit.scene.terrain.kernels import local_to_geodetic


@njit(cache=True)
def cell_of(edges: FloatArray, value: float) -> int:
    """The cell i with ``edges[i] <= value < edges[i + 1]`` (edges from -inf to +inf)."""
    lo = 0
    hi = edges.shape[0] - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if edges[mid] <= value:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def land_value(x: float, y: float, z: float, u_edges: FloatArray, v_edges: FloatArray,
               column_start: NDArray[np.int64], run_top: FloatArray, run_bottom: FloatArray,
               geographic: bool, rotation: FloatArray, ecef0: FloatArray, scale: FloatArray,
               inv_stretch: float, reach: float) -> float:
    """``min(min over boxes sd(phi(p)), R M) / M`` (m): the boxes of the columns within R M."""
    if geographic:
        lon, lat = local_to_geodetic(x, y, rotation, ecef0)
        if lon < scale[4]:
            lon += 360.0  # grids in [0, 360)
        pu = (lon - scale[0]) * scale[2]
        pv = (lat - scale[1]) * scale[3]
    else:
        pu = x
        pv = y
    limit = reach / inv_stretch
    best = limit
    nu = u_edges.shape[0] - 1
    i0 = cell_of(u_edges, pu - limit)
    i1 = cell_of(u_edges, pu + limit)
    j0 = cell_of(v_edges, pv - limit)
    j1 = cell_of(v_edges, pv + limit)
    for j in range(j0, j1 + 1):
        gv = max(v_edges[j] - pv, pv - v_edges[j + 1])
        for i in range(i0, i1 + 1):
            column = j * nu + i
            first = column_start[column]
            last = column_start[column + 1]
            if first == last:
                continue
            gu = max(u_edges[i] - pu, pu - u_edges[i + 1])
            ou = max(gu, 0.0)
            ov = max(gv, 0.0)
            if ou * ou + ov * ov >= best * best:
                continue
            for r in range(first, last):
                gz = max(run_bottom[r] - z, z - run_top[r])
                oz = max(gz, 0.0)
                d = math.sqrt(ou * ou + ov * ov + oz * oz) + min(max(gu, max(gv, gz)), 0.0)
                if d < best:
                    best = d
    return best * inv_stretch


@njit(cache=True)
def land_min(x: FloatArray, y: FloatArray, z: FloatArray, u_edges: FloatArray,
             v_edges: FloatArray, column_start: NDArray[np.int64], run_top: FloatArray,
             run_bottom: FloatArray, geographic: bool, rotation: FloatArray, ecef0: FloatArray,
             scale: FloatArray, inv_stretch: float, reach: float, clearance: float,
             out: FloatArray) -> None:
    """``out[i] = min(out[i], land value - clearance)`` for every point."""
    for k in range(x.shape[0]):
        d = land_value(x[k], y[k], z[k], u_edges, v_edges, column_start, run_top, run_bottom,
                       geographic, rotation, ecef0, scale, inv_stretch, reach) - clearance
        if d < out[k] or d != d:  # a NaN stays: the wrapper refuses it
            out[k] = d


@njit(cache=True)
def land_mark(x: FloatArray, y: FloatArray, z: FloatArray, u_edges: FloatArray,
              v_edges: FloatArray, column_start: NDArray[np.int64], run_top: FloatArray,
              run_bottom: FloatArray, geographic: bool, rotation: FloatArray, ecef0: FloatArray,
              scale: FloatArray, inv_stretch: float, reach: float, clearance: float,
              hit: NDArray[np.bool_]) -> None:
    """``hit[i] |= land value < clearance`` (points already hit are skipped)."""
    for k in range(x.shape[0]):
        if hit[k]:
            continue
        hit[k] = land_value(x[k], y[k], z[k], u_edges, v_edges, column_start, run_top,
                            run_bottom, geographic, rotation, ecef0, scale, inv_stretch,
                            reach) < clearance
