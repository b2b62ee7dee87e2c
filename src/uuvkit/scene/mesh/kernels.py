"""Compiled (numba) bounding-volume hierarchy and exact signed distance to a closed triangle mesh.

The plain numpy definition is :func:`uuvkit.scene.mesh.field.brute_signed_distance` (every triangle,
sign by the generalised winding number); the tests compare both.

* **BVH.** A binary tree of axis-aligned boxes over the triangles, built by median splits of the
  triangle centroids along the longest axis (:func:`build_bvh`), leaves of at most
  ``LEAF_SIZE`` triangles, stored as flat arrays (``lo``, ``hi``, ``left``, ``right``,
  ``start``, ``count``; ``left < 0`` marks a leaf whose triangles are
  ``start .. start + count``).
* **Distance.** A depth-first descent, nearer child first, that prunes every box farther than
  the best triangle found so far (:func:`nearest`), with Ericson's closest point on a triangle
  (Real-Time Collision Detection, 5.1.5), which also says which feature (face, edge, vertex)
  holds the closest point.
* **Sign.** The angle-weighted pseudonormal of that feature (Baerentzen and Aanaes, 2005): for a
  closed, consistently oriented mesh, ``(p - c) . n >= 0`` exactly when p is outside, for the
  true closest point c; faces use their normal, edges the sum of their two faces' normals,
  vertices the incident face normals weighted by their angles there.

Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit

IntArray = NDArray[np.int64]

#: Most triangles in a BVH leaf.
LEAF_SIZE = 4
#: Voxels per edge of a brick, the coarse level of the voxel bounds (:func:`query_bound`).
BRICK = 4
#: Depth of the traversal stack (a median-split tree of 2^60 triangles stays below it).
STACK = 128


@njit(cache=True)
def build_bvh(
    lo_tri: FloatArray, hi_tri: FloatArray, leaf_size: int
) -> tuple[IntArray, FloatArray, FloatArray, IntArray, IntArray, IntArray, IntArray]:
    """Median-split BVH over triangle boxes ``lo_tri, hi_tri (T, 3)``.

    Returns ``order (T,)`` (the triangles in leaf order) and the node arrays ``lo, hi (N, 3)``,
    ``left, right, start, count (N,)``; node 0 is the root.
    """
    t = lo_tri.shape[0]
    centre = 0.5 * (lo_tri + hi_tri)
    order = np.arange(t)
    cap = max(1, 2 * t)
    lo = np.empty((cap, 3))
    hi = np.empty((cap, 3))
    left = np.full(cap, -1, dtype=np.int64)
    right = np.full(cap, -1, dtype=np.int64)
    start = np.zeros(cap, dtype=np.int64)
    count = np.zeros(cap, dtype=np.int64)
    stack = np.empty(cap, dtype=np.int64)
    nodes = 1
    start[0], count[0] = 0, t
    top = 1
    stack[0] = 0
    while top > 0:
        top -= 1
        node = stack[top]
        s, n = start[node], count[node]
        for a in range(3):
            lo[node, a] = math.inf
            hi[node, a] = -math.inf
        c_lo = np.full(3, math.inf)
        c_hi = np.full(3, -math.inf)
        for k in range(s, s + n):
            i = order[k]
            for a in range(3):
                lo[node, a] = min(lo[node, a], lo_tri[i, a])
                hi[node, a] = max(hi[node, a], hi_tri[i, a])
                c_lo[a] = min(c_lo[a], centre[i, a])
                c_hi[a] = max(c_hi[a], centre[i, a])
        if n <= leaf_size:
            continue
        axis = 0
        for a in range(1, 3):
            if c_hi[a] - c_lo[a] > c_hi[axis] - c_lo[axis]:
                axis = a
        part = order[s:s + n].copy()
        keys = np.empty(n)
        for k in range(n):
            keys[k] = centre[part[k], axis]
        part = part[np.argsort(keys, kind="mergesort")]
        for k in range(n):  # element by element: a slice assignment compiles numba's shape-
            order[s + k] = part[k]  # mismatch error formatting (3.6 s CPU on a first run)
        half = n // 2
        a_node, b_node = nodes, nodes + 1
        nodes += 2
        start[a_node], count[a_node] = s, half
        start[b_node], count[b_node] = s + half, n - half
        left[node], right[node] = a_node, b_node
        stack[top] = a_node
        stack[top + 1] = b_node
        top += 2
    return (order, lo[:nodes].copy(), hi[:nodes].copy(), left[:nodes].copy(),
            right[:nodes].copy(), start[:nodes].copy(), count[:nodes].copy())


@njit(cache=True)
def gap2(x: float, y: float, z: float, x0: float, y0: float, z0: float, x1: float, y1: float,
         z1: float) -> float:
    """Squared distance (m^2) from (x, y, z) to the box ``[x0, x1] x [y0, y1] x [z0, z1]``
    (0 inside)."""
    dx = max(max(x0 - x, x - x1), 0.0)
    dy = max(max(y0 - y, y - y1), 0.0)
    dz = max(max(z0 - z, z - z1), 0.0)
    return dx * dx + dy * dy + dz * dz


@njit(cache=True)
def box_distance2(x: float, y: float, z: float, lo: FloatArray, hi: FloatArray,
                  node: int) -> float:
    """Squared distance (m^2) from (x, y, z) to box ``node`` (0 inside)."""
    return gap2(x, y, z, lo[node, 0], lo[node, 1], lo[node, 2], hi[node, 0], hi[node, 1],
                hi[node, 2])


@njit(cache=True)
def closest_on_triangle(
    px: float, py: float, pz: float, tri: FloatArray, i: int
) -> tuple[float, float, float, int]:
    """Closest point of triangle ``tri[i] (3, 3)`` to p and its feature (:func:`closest_point`)."""
    return closest_point(px, py, pz, tri[i, 0, 0], tri[i, 0, 1], tri[i, 0, 2], tri[i, 1, 0],
                         tri[i, 1, 1], tri[i, 1, 2], tri[i, 2, 0], tri[i, 2, 1], tri[i, 2, 2])


@njit(cache=True)
def closest_point(
    px: float, py: float, pz: float, ax: float, ay: float, az: float, bx: float, by: float,
    bz: float, cx: float, cy: float, cz: float,
) -> tuple[float, float, float, int]:
    """Closest point of the triangle abc to p and its feature.

    Feature codes: 0 face, 1 / 2 / 3 vertex a / b / c, 4 / 5 / 6 edge ab / bc / ca
    (Ericson's regions, in the same order of tests).
    """
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az, 1
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz, 2
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz, 4
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz, 3
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz, 6
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz), 5
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return (ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w, 0)


@njit(cache=True)
def nearest(
    x: float, y: float, z: float, bound2: float, tri: FloatArray, lo: FloatArray,
    hi: FloatArray, left: IntArray, right: IntArray, start: IntArray, count: IntArray,
    stop: float = 0.0,
) -> tuple[float, int, int, float, float, float]:
    """Nearest triangle to (x, y, z) closer than ``sqrt(bound2)``: squared distance, triangle,
    feature and closest point (triangle -1 when none is that close). With ``stop > 0`` the
    first triangle found nearer than ``stop`` is returned at once (not the nearest).

    The stack keeps each pushed node's box distance, so every box is measured once. The loop
    reads the arrays itself and calls only helpers of scalars: a compiled call that takes
    arrays pays reference counting each time (measured: 4x the whole query).
    """
    best2 = bound2
    best_i, best_f = -1, 0
    bx = by = bz = 0.0
    stack = np.empty(STACK, dtype=np.int64)
    gaps = np.empty(STACK)
    top = 0
    root = gap2(x, y, z, lo[0, 0], lo[0, 1], lo[0, 2], hi[0, 0], hi[0, 1], hi[0, 2])
    if root < best2:
        stack[0] = 0
        gaps[0] = root
        top = 1
    while top > 0:
        top -= 1
        if gaps[top] >= best2:
            continue
        node = stack[top]
        a = left[node]
        if a < 0:
            for i in range(start[node], start[node] + count[node]):
                qx, qy, qz, feature = closest_point(
                    x, y, z, tri[i, 0, 0], tri[i, 0, 1], tri[i, 0, 2], tri[i, 1, 0],
                    tri[i, 1, 1], tri[i, 1, 2], tri[i, 2, 0], tri[i, 2, 1], tri[i, 2, 2])
                d2 = (x - qx) ** 2 + (y - qy) ** 2 + (z - qz) ** 2
                if d2 < best2:
                    best2, best_i, best_f = d2, i, feature
                    bx, by, bz = qx, qy, qz
                    if math.sqrt(d2) < stop:
                        return best2, best_i, best_f, bx, by, bz
            continue
        b = right[node]
        da = gap2(x, y, z, lo[a, 0], lo[a, 1], lo[a, 2], hi[a, 0], hi[a, 1], hi[a, 2])
        db = gap2(x, y, z, lo[b, 0], lo[b, 1], lo[b, 2], hi[b, 0], hi[b, 1], hi[b, 2])
        if da > db:
            a, b = b, a
            da, db = db, da
        # push the farther child first, so the nearer one is visited next
        if db < best2:
            stack[top] = b
            gaps[top] = db
            top += 1
        if da < best2:
            stack[top] = a
            gaps[top] = da
            top += 1
    return best2, best_i, best_f, bx, by, bz


@njit(cache=True)
def signed_within(
    x: float, y: float, z: float, bound: float, tri: FloatArray, normals: FloatArray,
    lo: FloatArray, hi: FloatArray, left: IntArray, right: IntArray, start: IntArray,
    count: IntArray,
) -> tuple[float, bool]:
    """Exact signed distance (m) from (x, y, z) when a triangle is nearer than ``bound``:
    (sd, True); else (inf, False). The sign is that of ``(p - c) . n`` with c the closest
    point and n the pseudonormal of its feature (``normals (T, 7, 3)`` in the order face,
    vertices a b c, edges ab bc ca)."""
    d2, i, feature, qx, qy, qz = nearest(x, y, z, bound * bound, tri, lo, hi, left, right,
                                         start, count)
    if i < 0:
        return math.inf, False
    side = ((x - qx) * normals[i, feature, 0] + (y - qy) * normals[i, feature, 1]
            + (z - qz) * normals[i, feature, 2])
    distance = math.sqrt(d2)
    return (-distance if side < 0.0 else distance), True


@njit(cache=True)
def signed_distance_point(
    x: float, y: float, z: float, tri: FloatArray, normals: FloatArray, lo: FloatArray,
    hi: FloatArray, left: IntArray, right: IntArray, start: IntArray, count: IntArray,
) -> float:
    """Exact signed distance (m) from (x, y, z) to the closed mesh: negative inside."""
    return signed_within(x, y, z, math.inf, tri, normals, lo, hi, left, right, start,
                         count)[0]


@njit(cache=True)
def cell_of(x: float, origin: float, size: float, n: int) -> int:
    """Index of the cell of edge ``size`` from ``origin`` holding x, or -1 past ``n`` cells."""
    i = int(math.floor((x - origin) / size))
    return i if 0 <= i < n else -1


@njit(cache=True)
def any_within(
    x: float, y: float, z: float, bound: float, tri: FloatArray, lo: FloatArray,
    hi: FloatArray, left: IntArray, right: IntArray, start: IntArray, count: IntArray,
) -> bool:
    """Whether some triangle is nearer than ``bound`` to (x, y, z) (``sqrt(d2) < bound``, as
    distances are compared elsewhere): :func:`nearest` stopping at the first such triangle."""
    d2, i, _, _, _, _ = nearest(x, y, z, bound * bound * (1.0 + 1e-12), tri, lo, hi, left,
                                right, start, count, bound)
    return i >= 0 and math.sqrt(d2) < bound


@njit(cache=True)
def mesh_min(
    x: FloatArray, y: FloatArray, z: FloatArray, tri: FloatArray, normals: FloatArray,
    lo: FloatArray, hi: FloatArray, left: IntArray, right: IntArray, start: IntArray,
    count: IntArray, origin: FloatArray, size: float, voxels: FloatArray, bricks: FloatArray,
    clearance: float, out: FloatArray,
) -> None:
    """``out[i] = min(out[i], sd(p_i) - clearance)``.

    ``voxels (nx, ny, nz, 2)`` (see :func:`uuvkit.scene.mesh.field.voxel_bounds`) holds, per voxel
    of edge ``size`` from ``origin``, a lower and an upper bound of sd over the voxel, and
    ``bricks`` the smallest lower bound over each brick of ``BRICK^3`` voxels (read first:
    most points stop there, without touching the big array). Outside the voxel grid (so
    outside the mesh's root box) the lower bound is the distance to the root box. A point whose
    lower bound cannot lower ``out[i]`` is skipped without a query; the others search the BVH
    only within the radius that can matter: ``max(-low, high)`` or the last queried point's
    ``|sd|`` plus its distance (the nearest triangle is certainly that close: batches of
    neighbouring points, such as the central differences of a gradient, prune most of the tree
    at once), or ``out[i] + clearance`` where sd is known to be positive (a triangle farther
    than that cannot lower ``out[i]``).

    The loop reads the arrays itself: a compiled helper taking arrays, called per point, pays
    reference counting at each call (measured: 40x the voxel look-up).
    """
    ox, oy, oz = origin[0], origin[1], origin[2]
    nx, ny, nz = voxels.shape[0], voxels.shape[1], voxels.shape[2]
    x0, y0, z0, x1, y1, z1 = lo[0, 0], lo[0, 1], lo[0, 2], hi[0, 0], hi[0, 1], hi[0, 2]
    last = -1  # the last point queried: |sd| <= its |sd| + the distance between them
    last_abs = math.inf
    for k in range(x.shape[0]):
        limit = out[k] + clearance
        g2 = gap2(x[k], y[k], z[k], x0, y0, z0, x1, y1, z1)
        if g2 > 0.0 and (limit <= 0.0 or g2 >= limit * limit * (1.0 + 1e-9)):
            continue  # outside the root box (so sd > 0) and farther than the limit: no voxel
        i = cell_of(x[k], ox, size, nx)
        j = cell_of(y[k], oy, size, ny)
        m = cell_of(z[k], oz, size, nz)
        bound = math.inf
        if i < 0 or j < 0 or m < 0:
            low = math.sqrt(g2)
        else:
            low = bricks[i // BRICK, j // BRICK, m // BRICK]
            if low < limit:
                low, high = voxels[i, j, m, 0], voxels[i, j, m, 1]
                if math.isfinite(low) and math.isfinite(high):
                    bound = max(-low, high)
        if low >= limit:
            continue
        if last >= 0:
            step = math.sqrt((x[k] - x[last]) ** 2 + (y[k] - y[last]) ** 2
                             + (z[k] - z[last]) ** 2)
            bound = min(bound, (last_abs + step) * (1.0 + 1e-9) + 1e-12)
        if low >= 0.0:  # outside: sd >= 0, only triangles nearer than the limit can matter
            if limit <= 0.0:
                continue
            bound = min(bound, limit)
        sd, found = signed_within(x[k], y[k], z[k], bound, tri, normals, lo, hi, left, right,
                                  start, count)
        if not found:
            if low >= 0.0:
                continue  # no triangle nearer than the limit: sd >= limit
            sd = signed_distance_point(x[k], y[k], z[k], tri, normals, lo, hi, left, right,
                                       start, count)
        last, last_abs = k, abs(sd)
        d = sd - clearance
        if d < out[k] or d != d:  # a NaN stays: the wrapper refuses it
            out[k] = d


@njit(cache=True)
def mesh_mark(
    x: FloatArray, y: FloatArray, z: FloatArray, tri: FloatArray, normals: FloatArray,
    lo: FloatArray, hi: FloatArray, left: IntArray, right: IntArray, start: IntArray,
    count: IntArray, origin: FloatArray, size: float, voxels: FloatArray, bricks: FloatArray,
    clearance: float, hit: NDArray[np.bool_],
) -> None:
    """``hit[i] |= sd(p_i) < clearance`` (points already hit are skipped). The bricks and
    voxels (as in :func:`mesh_min`) decide every point whose voxel lies wholly on one side of
    ``sd = clearance``. The exact test runs only in the voxels that the level set crosses:
    where sd is known to exceed ``-clearance``, whether any triangle is nearer than the
    clearance (:func:`any_within`, which stops at the first); elsewhere the nearest triangle
    within the radius the voxel bounds and its pseudonormal."""
    ox, oy, oz = origin[0], origin[1], origin[2]
    nx, ny, nz = voxels.shape[0], voxels.shape[1], voxels.shape[2]
    x0, y0, z0, x1, y1, z1 = lo[0, 0], lo[0, 1], lo[0, 2], hi[0, 0], hi[0, 1], hi[0, 2]
    far = clearance * clearance * (1.0 + 1e-9) + 1e-300  # squared root-box gap surely enough
    for k in range(x.shape[0]):
        if hit[k]:
            continue
        g2 = gap2(x[k], y[k], z[k], x0, y0, z0, x1, y1, z1)
        if g2 >= far:
            continue  # farther from the root box than the clearance (most points): no voxel
        i = cell_of(x[k], ox, size, nx)
        j = cell_of(y[k], oy, size, ny)
        m = cell_of(z[k], oz, size, nz)
        high = bound = math.inf
        if i < 0 or j < 0 or m < 0:
            low = math.sqrt(g2)
        else:
            low = bricks[i // BRICK, j // BRICK, m // BRICK]
            if low < clearance:
                low, high = voxels[i, j, m, 0], voxels[i, j, m, 1]
                if math.isfinite(low) and math.isfinite(high):
                    bound = max(-low, high)
        if low >= clearance:
            continue
        if high < clearance:
            hit[k] = True
            continue
        if low > -clearance:
            # sd > -clearance here, so sd < clearance exactly when |sd| < clearance: when some
            # triangle is nearer than the clearance (no sign needed)
            hit[k] = any_within(x[k], y[k], z[k], clearance, tri, lo, hi, left, right, start,
                                count)
            continue
        sd, found = signed_within(x[k], y[k], z[k], bound, tri, normals, lo, hi, left, right,
                                  start, count)
        if not found:
            sd = signed_distance_point(x[k], y[k], z[k], tri, normals, lo, hi, left, right,
                                       start, count)
        hit[k] = sd < clearance


@njit(cache=True)
def centre_bounds(tri: FloatArray, normals: FloatArray, lo: FloatArray, hi: FloatArray,
                  left: IntArray, right: IntArray, start: IntArray, count: IntArray,
                  origin: FloatArray, size: float, cells: IntArray, voxels: FloatArray) -> None:
    """Set ``voxels[c] = (sd(centre) - r, sd(centre) + r)`` for the voxels ``cells (m, 3)``,
    r the half diagonal (sd is 1-Lipschitz). Each query searches only within the previous
    centre's distance plus their separation (the nearest triangle is that close), so runs of
    neighbouring cells prune most of the tree at once."""
    r = 0.5 * math.sqrt(3.0) * size * (1.0 + 1e-9) + 1e-12
    px = py = pz = 0.0
    previous = math.inf
    for c in range(cells.shape[0]):
        x = origin[0] + (cells[c, 0] + 0.5) * size
        y = origin[1] + (cells[c, 1] + 0.5) * size
        z = origin[2] + (cells[c, 2] + 0.5) * size
        reach = previous + math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2)
        d, found = signed_within(x, y, z, reach * (1.0 + 1e-9) + 1e-12, tri, normals, lo, hi,
                                 left, right, start, count)
        if not found:
            d = signed_distance_point(x, y, z, tri, normals, lo, hi, left, right, start, count)
        voxels[cells[c, 0], cells[c, 1], cells[c, 2], 0] = d - r
        voxels[cells[c, 0], cells[c, 1], cells[c, 2], 1] = d + r
        px, py, pz, previous = x, y, z, abs(d)


@njit(cache=True)
def touch_voxels(tri: FloatArray, origin: FloatArray, size: float, near: NDArray[np.bool_]
                 ) -> None:
    """Mark every voxel that a triangle's bounding box overlaps (closed boxes)."""
    nx, ny, nz = near.shape
    for t in range(tri.shape[0]):
        i0 = j0 = k0 = 1 << 30
        i1 = j1 = k1 = -(1 << 30)
        for c in range(3):
            i = (tri[t, c, 0] - origin[0]) / size
            j = (tri[t, c, 1] - origin[1]) / size
            k = (tri[t, c, 2] - origin[2]) / size
            i0, i1 = min(i0, int(math.floor(i))), max(i1, int(math.floor(i)))
            j0, j1 = min(j0, int(math.floor(j))), max(j1, int(math.floor(j)))
            k0, k1 = min(k0, int(math.floor(k))), max(k1, int(math.floor(k)))
        # a corner on a voxel face touches the voxels on both sides
        for i in range(max(0, i0 - 1), min(nx, i1 + 2)):
            for j in range(max(0, j0 - 1), min(ny, j1 + 2)):
                for k in range(max(0, k0 - 1), min(nz, k1 + 2)):
                    near[i, j, k] = True
