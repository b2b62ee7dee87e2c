"""Compiled (numba) signed distance and collision over a packed scene.

The same geometry as :mod:`uuvkit.scene.primitives.obstacles` and
:meth:`uuvkit.scene.Scene.collides`, written point by point over
:class:`uuvkit.scene.scene.PackedScene` arrays so that the batched path cost
(:mod:`uuvkit.planning.cost`) runs without Python in its loop. The tests compare every
function here with the numpy definition.

The geometry is written once per primitive over scalars (:func:`sphere_gaps`, :func:`box_gaps`,
:func:`axisymmetric_gaps`), read as a distance or as a collision test. Loops over points never
call a helper that takes arrays per point (such a compiled call pays reference counting each
time, measured at 10x the geometry), and :func:`mark_collisions` runs obstacle-outer,
point-inner over coordinate rows so that the point loop vectorises.

Importing this module imports numba (without an ahead-of-time build: :mod:`uuvkit.jit`);
:mod:`uuvkit.scene` itself does not.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit
from uuvkit.scene.field import CompiledField, CompiledSolid
from uuvkit.scene.primitives.gaps import (
    gaps_signed_distance,
    gaps_within,
    packed_gaps,
)
from uuvkit.scene.primitives.obstacles import AXISYMMETRIC_CODE, as_points
from uuvkit.scene.solids import kernel_arguments, solid_kind

# Every primitive is written once, as its "gaps" (:mod:`uuvkit.scene.primitives.gaps`); the signed
# distance and the collision test are two readings of the same gaps.


@njit(cache=True)
def obstacle_gaps(
    code: int, p: FloatArray, x: float, y: float, z: float
) -> tuple[float, float, float]:
    """Gaps of one packed obstacle (type code, params row ``p``) at (x, y, z)."""
    return packed_gaps(code, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], x, y, z)


@njit(cache=True)
def obstacle_signed_distance(code: int, p: FloatArray, x: float, y: float, z: float) -> float:
    """Signed distance (m) from (x, y, z) to one packed obstacle."""
    g1, g2, g3 = obstacle_gaps(code, p, x, y, z)
    return gaps_signed_distance(g1, g2, g3)


@njit(cache=True)
def mark_collisions(
    x: FloatArray,
    y: FloatArray,
    z: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
    hit: NDArray[np.bool_],
) -> None:
    """Set ``hit[i]`` to OF (eq. 62) of point (x[i], y[i], z[i]): out of the closed bounds, or
    strictly inside an obstacle grown by clearance (``d - clearance < 0``, i.e. ``d < clearance``).

    Obstacle-outer, point-inner loops over the coordinate rows, with each obstacle's parameters
    held in local scalars, so that the compiler vectorises the inner loop over points.
    """
    x0, y0, z0 = lower[0], lower[1], lower[2]
    x1, y1, z1 = upper[0], upper[1], upper[2]
    n = x.shape[0]
    for i in range(n):
        hit[i] = (x[i] < x0) | (x[i] > x1) | (y[i] < y0) | (y[i] > y1) | (z[i] < z0) | (z[i] > z1)
    for q in range(codes.shape[0]):
        p = params[q]
        c0, c1, c2, c3, c4, c5, c6, c7, c8 = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]
        code = codes[q]
        if code == AXISYMMETRIC_CODE and clearance == 0.0 and c3 == 0.0 and c4 == 0.0 \
                and c5 == 1.0:
            # a vertical axis (every preset's cylinders): the projection below reduces to
            # axial = dz and radial^2 = dx^2 + dy^2 exactly (its other terms are +-0), in half
            # the operations
            inner2, outer2 = c6 * c6, c7 * c7
            for i in range(n):
                dx, dy = x[i] - c0, y[i] - c1
                radial2 = dx * dx + dy * dy
                hit[i] |= ((radial2 < outer2) & ((c6 <= 0.0) | (radial2 > inner2))
                           & (abs(z[i] - c2) < c8))
        elif code == AXISYMMETRIC_CODE and clearance == 0.0:
            # strictly inside, without the square root: radial^2 against the radii squared
            inner2, outer2 = c6 * c6, c7 * c7
            for i in range(n):
                dx, dy, dz = x[i] - c0, y[i] - c1, z[i] - c2
                axial = dx * c3 + dy * c4 + dz * c5
                rx, ry, rz = dx - axial * c3, dy - axial * c4, dz - axial * c5
                radial2 = rx * rx + ry * ry + rz * rz
                hit[i] |= ((radial2 < outer2) & ((c6 <= 0.0) | (radial2 > inner2))
                           & (abs(axial) < c8))
        else:  # the one switch on the type codes is packed_gaps' (the code is loop-invariant)
            for i in range(n):
                g1, g2, g3 = packed_gaps(code, c0, c1, c2, c3, c4, c5, c6, c7, c8,
                                         x[i], y[i], z[i])
                hit[i] |= gaps_within(g1, g2, g3, clearance)


@njit(cache=True)
def box_gap(x: float, y: float, z: float, lower: FloatArray, upper: FloatArray) -> float:
    """Inside-box gap (m): the smallest distance to a face, negative outside."""
    low = min(x - lower[0], min(y - lower[1], z - lower[2]))
    high = min(upper[0] - x, min(upper[1] - y, upper[2] - z))
    return min(low, high)


@njit(cache=True)
def field_planes(
    x: FloatArray,
    y: FloatArray,
    z: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
    box: bool,
    out: FloatArray,
) -> None:
    """``out[i]`` = the field of :class:`uuvkit.scene.field.CompiledField` at (x[i], y[i], z[i]):
    ``min(min_q sd_q - clearance, box gap if box)`` (m). Obstacle-outer, point-inner loops."""
    for i in range(x.shape[0]):
        out[i] = box_gap(x[i], y[i], z[i], lower, upper) if box else math.inf
    for q in range(codes.shape[0]):
        p = params[q]
        code = codes[q]
        for i in range(x.shape[0]):
            d = obstacle_signed_distance(code, p, x[i], y[i], z[i]) - clearance
            if d < out[i] or d != d:  # a NaN stays: field_distance refuses it
                out[i] = d


@njit(cache=True, ahead_of_time=True)
def field_rows(
    points: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
    box: bool,
) -> FloatArray:
    """The field at points ``(m, 3)`` -> ``(m,)`` (m)."""
    xyz = np.ascontiguousarray(points.T)
    out = np.empty(points.shape[0])
    field_planes(xyz[0], xyz[1], xyz[2], codes, params, clearance, lower, upper, box, out)
    return out


@njit(cache=True)
def collides_rows(
    xyz: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
) -> NDArray[np.bool_]:
    """OF of points given as coordinate rows ``xyz (3, m)`` -> ``(m,)`` booleans."""
    hit = np.empty(xyz.shape[1], dtype=np.bool_)
    mark_collisions(xyz[0], xyz[1], xyz[2], codes, params, clearance, lower, upper, hit)
    return hit


@njit(cache=True)
def polyline_length_and_collisions(
    vertices: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Length and number of colliding vertices of ``pop`` polylines given as coordinate planes.

    Parameters
    ----------
    vertices
        ``(nop, 3, pop)`` C-contiguous: ``vertices[j, :, c]`` is vertex j of polyline c (m), so
        that each coordinate of vertex j of all polylines is one contiguous row
        (:func:`uuvkit.planning.spline.sample_planes` makes this layout).

    Returns
    -------
    lengths
        ``(pop,)`` sums of the distances between consecutive vertices (m), eq. 63-64.
    counts
        ``(pop,)`` numbers of vertices where OF = 1, i.e. the sum of CF^2 of eq. 66 (CF in {0, 1}).
    """
    nop, pop = vertices.shape[0], vertices.shape[2]
    lengths = np.zeros(pop)
    counts = np.zeros(pop, dtype=np.int64)
    hit = np.empty(pop, dtype=np.bool_)
    for j in range(nop):
        x, y, z = vertices[j, 0], vertices[j, 1], vertices[j, 2]
        mark_collisions(x, y, z, codes, params, clearance, lower, upper, hit)
        if j == 0:
            for c in range(pop):
                counts[c] += hit[c]
            continue
        px, py, pz = vertices[j - 1, 0], vertices[j - 1, 1], vertices[j - 1, 2]
        for c in range(pop):  # one pass over the row: the count and the segment ending here
            counts[c] += hit[c]
            dx = x[c] - px[c]
            dy = y[c] - py[c]
            dz = z[c] - pz[c]
            lengths[c] += math.sqrt(dx * dx + dy * dy + dz * dz)
    return lengths, counts


def solids_min(solids: tuple[CompiledSolid, ...], clearance: float, x: FloatArray,
               y: FloatArray, z: FloatArray, out: FloatArray) -> None:
    """``out = min(out, solid value - clearance)`` for each compiled solid (terrain, land,
    mesh, indexed primitives, or any kind of :mod:`uuvkit.scene.solids`): one kernel call per
    solid for the whole batch of points (contiguous rows x, y, z)."""
    for solid in solids:
        distance, _ = solid_kind(solid).kernels()
        distance(x, y, z, *kernel_arguments(solid), clearance, out)


def solids_mark(solids: tuple[CompiledSolid, ...], clearance: float, x: FloatArray,
                y: FloatArray, z: FloatArray, hit: NDArray[np.bool_]) -> None:
    """``hit |= solid value < clearance`` for each compiled solid, in the registered order of
    their kinds (points already hit are skipped: the cheap tests run first)."""
    kinds = [solid_kind(solid) for solid in solids]
    for k in sorted(range(len(solids)), key=lambda k: kinds[k].order):
        _, collision = kinds[k].kernels()
        collision(x, y, z, *kernel_arguments(solids[k]), clearance, hit)


def field_distance(field: CompiledField, points: ArrayLike) -> FloatArray:
    """Compiled value of a :class:`~uuvkit.scene.field.CompiledField`: ``(..., 3)`` -> ``(...)``."""
    array = as_points(points)
    rows = np.ascontiguousarray(array.reshape(-1, 3))
    if not field.solids:
        out = field_rows(rows, field.codes, field.params, field.clearance, field.lower,
                         field.upper, field.box)
        return out.reshape(array.shape[:-1])
    xyz = np.ascontiguousarray(rows.T)
    out = np.empty(rows.shape[0])
    field_planes(xyz[0], xyz[1], xyz[2], field.codes, field.params, field.clearance,
                 field.lower, field.upper, field.box, out)
    solids_min(field.solids, field.clearance, xyz[0], xyz[1], xyz[2], out)
    return out.reshape(array.shape[:-1])


def planes_field(field: CompiledField, vertices: FloatArray) -> FloatArray:
    """The field at the vertices of ``(nop, 3, pop)`` planes -> ``(nop, pop)``, m."""
    nop, _, pop = vertices.shape
    xyz = np.ascontiguousarray(vertices.transpose(1, 2, 0)).reshape(3, pop * nop)  # by path
    out = np.empty(nop * pop)
    field_planes(xyz[0], xyz[1], xyz[2], field.codes, field.params, field.clearance,
                 field.lower, field.upper, field.box, out)
    solids_min(field.solids, field.clearance, xyz[0], xyz[1], xyz[2], out)
    return np.ascontiguousarray(out.reshape(pop, nop).T)


def planes_hits(field: CompiledField, vertices: FloatArray) -> NDArray[np.bool_]:
    """OF (eq. 62) at the vertices of ``(nop, 3, pop)`` planes -> ``(nop, pop)`` booleans."""
    nop, _, pop = vertices.shape
    # path by path (the samples of one path are neighbours in space): the look-ups of the
    # solids' grids then hit the cache, where sample-major order jumps between paths
    xyz = np.ascontiguousarray(vertices.transpose(1, 2, 0)).reshape(3, pop * nop)
    hit = np.empty(nop * pop, dtype=np.bool_)
    mark_collisions(xyz[0], xyz[1], xyz[2], field.codes, field.params, field.clearance,
                    field.lower, field.upper, hit)
    solids_mark(field.solids, field.clearance, xyz[0], xyz[1], xyz[2], hit)
    return hit.reshape(pop, nop).T


@njit(cache=True)
def polyline_lengths(vertices: FloatArray) -> FloatArray:
    """``(pop,)`` lengths (m) of polylines given as ``(nop, 3, pop)`` planes (eq. 63-64)."""
    nop, pop = vertices.shape[0], vertices.shape[2]
    lengths = np.zeros(pop)
    for j in range(1, nop):
        for c in range(pop):
            dx = vertices[j, 0, c] - vertices[j - 1, 0, c]
            dy = vertices[j, 1, c] - vertices[j - 1, 1, c]
            dz = vertices[j, 2, c] - vertices[j - 1, 2, c]
            lengths[c] += math.sqrt(dx * dx + dy * dy + dz * dz)
    return lengths


class Packable(Protocol):
    """What has a compiled field: a :class:`uuvkit.scene.Scene` (named by its one method, not
    imported: the scene module calls these kernels)."""

    def packed(self) -> CompiledField:
        """The compiled field."""
        ...


def _compiled(scene: Packable | CompiledField) -> CompiledField:
    """A scene's compiled field, or the compiled field itself (it has no ``packed``)."""
    packed = getattr(scene, "packed", None)
    return packed() if packed is not None else scene  # type: ignore[return-value]


def signed_distance(scene: Packable | CompiledField, points: ArrayLike) -> FloatArray:
    """Compiled :meth:`Scene.signed_distance` (obstacles only): ``(..., 3)`` -> ``(...)``."""
    compiled = _compiled(scene)
    return field_distance(compiled._replace(box=False), points)


def collides(scene: Packable | CompiledField, points: ArrayLike) -> NDArray[np.bool_]:
    """Compiled :meth:`Scene.collides`: points ``(..., 3)`` -> ``(...)`` booleans."""
    packed = _compiled(scene)
    array = as_points(points)
    xyz = np.ascontiguousarray(array.reshape(-1, 3).T)
    out = collides_rows(
        xyz, packed.codes, packed.params, packed.clearance, packed.lower, packed.upper
    )
    if packed.solids:
        solids_mark(packed.solids, packed.clearance, xyz[0], xyz[1], xyz[2], out)
    return out.reshape(array.shape[:-1])
