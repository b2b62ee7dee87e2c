"""Grids in a projected CRS (UTM or any other) resampled onto the scene's local ENU frame.

A projected raster's nodes are not aligned with the scene's east/north axes (grid convergence,
scale factor), so the grid is resampled: a regular local grid with the raster's node spacing
(in metres) over the raster's footprint, each node's value the bilinear interpolation of the
raster at the node's projected position (local -> WGS 84 through the scene's
:class:`~uuvkit.scene.geodesy.LocalFrame`, then WGS 84 -> the CRS with pyproj). Nodes outside
the raster are NaN (refused if they fall inside the bounds). The field then certifies
distances to the bilinear surface of the resampled grid (docs/scenes.md). pyproj is imported
on first use.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError
from uuvkit.scene.geodesy.frame import LocalFrame


def parse_crs(text: str, field: str) -> Any:
    """A ``pyproj.CRS`` from WKT, ``EPSG:n``, a PROJ string or CF attributes (one-line error)."""
    import pyproj

    try:
        return pyproj.CRS.from_user_input(text)
    except pyproj.exceptions.CRSError as exc:
        raise SceneError(f"unknown CRS {text[:60]!r}: {' '.join(str(exc).split())[:120]}",
                         field=field) from None


def sample_bilinear(x: FloatArray, y: FloatArray, layer: FloatArray, px: FloatArray,
                    py: FloatArray) -> FloatArray:
    """Bilinear values of ``layer (ny, nx)`` on increasing, equally spaced nodes ``x, y`` at
    points ``(px, py)``; NaN outside the nodes."""
    fx = (px - x[0]) / (x[1] - x[0])
    fy = (py - y[0]) / (y[1] - y[0])
    inside = (fx >= 0) & (fx <= x.size - 1) & (fy >= 0) & (fy <= y.size - 1)
    fx, fy = np.where(inside, fx, 0.0), np.where(inside, fy, 0.0)
    i = np.minimum(fx.astype(np.int64), x.size - 2)
    j = np.minimum(fy.astype(np.int64), y.size - 2)
    s, t = fx - i, fy - j
    value = ((1 - t) * ((1 - s) * layer[j, i] + s * layer[j, i + 1])
             + t * ((1 - s) * layer[j + 1, i] + s * layer[j + 1, i + 1]))
    return np.where(inside, value, np.nan)


def to_local(x: FloatArray, y: FloatArray, layers: list[FloatArray], crs: Any,
             frame: LocalFrame, max_nodes: int, name: str
             ) -> tuple[FloatArray, FloatArray, list[FloatArray]]:
    """Resample ``layers`` (each ``(ny, nx)`` on projected nodes ``x, y``, CRS units) onto a
    local grid: returns its node coordinates ``(nu,)``, ``(nv,)`` (m east/north of ``frame``'s
    origin) and the layers ``(nv, nu)``."""
    import pyproj

    unit = float(crs.axis_info[0].unit_conversion_factor) if crs.axis_info else 1.0
    to_crs = pyproj.Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    edge_x = np.concatenate([x, x, np.full(y.size, x[0]), np.full(y.size, x[-1])])
    edge_y = np.concatenate([np.full(x.size, y[0]), np.full(x.size, y[-1]), y, y])
    lon, lat = to_crs.transform(edge_x, edge_y, direction="INVERSE")
    ex, ey, _ = frame.from_geodetic(np.asarray(lat), np.asarray(lon), 0.0)
    if not (np.all(np.isfinite(ex)) and np.all(np.isfinite(ey))):
        raise SceneError(f"{name}: the grid's corners do not map to WGS 84 from {crs.name}",
                         field="terrain.crs")
    step = min(abs(float(x[1] - x[0])), abs(float(y[1] - y[0]))) * unit
    nu = int(math.floor((ex.max() - ex.min()) / step)) + 1
    nv = int(math.floor((ey.max() - ey.min()) / step)) + 1
    if nu * nv > max_nodes:
        raise SceneError(f"{name}: resampled onto the local frame it has {nu} x {nv} nodes, "
                         f"over the limit of {max_nodes}", field="terrain.file")
    u = float(ex.min()) + step * np.arange(nu)
    v = float(ey.min()) + step * np.arange(nv)
    gx, gy = np.meshgrid(u, v)
    lat_g, lon_g, _ = frame.to_geodetic(gx, gy, 0.0)
    px, py = to_crs.transform(np.asarray(lon_g), np.asarray(lat_g))
    px, py = np.asarray(px), np.asarray(py)
    return u, v, [sample_bilinear(x, y, layer, px, py) for layer in layers]
