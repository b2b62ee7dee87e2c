"""Compiled (numba) signed distance and collision over a packed scene.

The same geometry as :mod:`uuvkit.scene.obstacles` and :meth:`uuvkit.scene.Scene.collides`,
written point by point over :class:`uuvkit.scene.scene.PackedScene` arrays so that the batched
path cost (:mod:`uuvkit.planning.cost`) runs without Python in its loop. The tests compare every
function here with the numpy definition.

Importing this module imports numba; :mod:`uuvkit.scene` itself does not.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from uuvkit.scene.obstacles import AXISYMMETRIC_CODE, BOX_CODE, SPHERE_CODE, as_points
from uuvkit.scene.scene import PackedScene, Scene

FloatArray = NDArray[np.float64]


@njit(cache=True)
def obstacle_signed_distance(code: int, p: FloatArray, x: float, y: float, z: float) -> float:
    """Signed distance (m) from (x, y, z) to one packed obstacle (code, params ``p``)."""
    dx = x - p[0]
    dy = y - p[1]
    dz = z - p[2]
    if code == SPHERE_CODE:
        return math.sqrt(dx * dx + dy * dy + dz * dz) - p[3]
    if code == BOX_CODE:
        gx = abs(dx) - p[3]
        gy = abs(dy) - p[4]
        gz = abs(dz) - p[5]
        ox = max(gx, 0.0)
        oy = max(gy, 0.0)
        oz = max(gz, 0.0)
        return math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(gx, max(gy, gz)), 0.0)
    # AXISYMMETRIC_CODE: rectangle inner <= radial <= outer, |axial| <= half in the meridian plane
    axial = dx * p[3] + dy * p[4] + dz * p[5]
    rx = dx - axial * p[3]
    ry = dy - axial * p[4]
    rz = dz - axial * p[5]
    radial = math.sqrt(rx * rx + ry * ry + rz * rz)
    inner = p[6]
    radial_gap = radial - p[7]
    if inner > 0.0:
        radial_gap = max(inner - radial, radial_gap)
    axial_gap = abs(axial) - p[8]
    orad = max(radial_gap, 0.0)
    oax = max(axial_gap, 0.0)
    return math.sqrt(orad * orad + oax * oax) + min(max(radial_gap, axial_gap), 0.0)


@njit(cache=True)
def point_signed_distance(
    x: float, y: float, z: float, codes: NDArray[np.int64], params: FloatArray
) -> float:
    """Minimum signed distance over all obstacles (``inf`` with none), clearance not included."""
    best = math.inf
    for j in range(codes.shape[0]):
        best = min(best, obstacle_signed_distance(codes[j], params[j], x, y, z))
    return best


@njit(cache=True)
def point_collides(
    x: float,
    y: float,
    z: float,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
) -> bool:
    """OF (eq. 62): out of the closed bounds, or strictly inside an obstacle grown by clearance."""
    if not (lower[0] <= x <= upper[0] and lower[1] <= y <= upper[1] and lower[2] <= z <= upper[2]):
        return True
    for j in range(codes.shape[0]):
        if obstacle_signed_distance(codes[j], params[j], x, y, z) < clearance:
            return True
    return False


@njit(cache=True)
def signed_distance_rows(
    points: FloatArray, codes: NDArray[np.int64], params: FloatArray, clearance: float
) -> FloatArray:
    """Scene signed distance (clearance included) of points ``(m, 3)`` -> ``(m,)``."""
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        out[i] = point_signed_distance(points[i, 0], points[i, 1], points[i, 2], codes, params)
        out[i] -= clearance
    return out


@njit(cache=True)
def collides_rows(
    points: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
) -> NDArray[np.bool_]:
    """OF of points ``(m, 3)`` -> ``(m,)`` booleans."""
    out = np.empty(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        out[i] = point_collides(
            points[i, 0], points[i, 1], points[i, 2], codes, params, clearance, lower, upper
        )
    return out


@njit(cache=True)
def polyline_length_and_collisions(
    samples: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Length and number of colliding vertices of each polyline in ``samples (pop, nop, 3)``.

    Returns ``lengths (pop,)`` = sum of the distances between consecutive vertices (eq. 63-64)
    and ``counts (pop,)`` = number of vertices where OF = 1 (eq. 66: sum of CF^2 with CF in {0, 1}).
    """
    pop, nop = samples.shape[0], samples.shape[1]
    lengths = np.zeros(pop)
    counts = np.zeros(pop, dtype=np.int64)
    for c in range(pop):
        length = 0.0
        count = 0
        for j in range(nop):
            x = samples[c, j, 0]
            y = samples[c, j, 1]
            z = samples[c, j, 2]
            if j > 0:
                dx = x - samples[c, j - 1, 0]
                dy = y - samples[c, j - 1, 1]
                dz = z - samples[c, j - 1, 2]
                length += math.sqrt(dx * dx + dy * dy + dz * dz)
            if point_collides(x, y, z, codes, params, clearance, lower, upper):
                count += 1
        lengths[c] = length
        counts[c] = count
    return lengths, counts


def _packed(scene: Scene | PackedScene) -> PackedScene:
    return scene.packed() if isinstance(scene, Scene) else scene


def signed_distance(scene: Scene | PackedScene, points: ArrayLike) -> FloatArray:
    """Compiled :meth:`Scene.signed_distance`: points ``(..., 3)`` -> ``(...)``."""
    packed = _packed(scene)
    array = as_points(points)
    rows = np.ascontiguousarray(array.reshape(-1, 3))
    out = signed_distance_rows(rows, packed.codes, packed.params, packed.clearance)
    return out.reshape(array.shape[:-1])


def collides(scene: Scene | PackedScene, points: ArrayLike) -> NDArray[np.bool_]:
    """Compiled :meth:`Scene.collides`: points ``(..., 3)`` -> ``(...)`` booleans."""
    packed = _packed(scene)
    array = as_points(points)
    rows = np.ascontiguousarray(array.reshape(-1, 3))
    out = collides_rows(
        rows, packed.codes, packed.params, packed.clearance, packed.lower, packed.upper
    )
    return out.reshape(array.shape[:-1])
