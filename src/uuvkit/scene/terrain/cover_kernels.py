"""Compiled (numba) tight seabed distance: the distance to a cover of the bilinear seabed.

The solid under one bilinear cell (or sub-cell) lies inside a *prism*: the cell's parallelogram
in (x, y), everything below the plane ``l + |w| / 4`` with ``w = e00 + e11 - e10 - e01`` the
cell's twist and ``l`` the plane ``e00 + s (e10 - e00) + t (e01 - e00) + w ((s + t) / 2 - 1/4)``
(``h - l = w (s - 1/2)(t - 1/2)`` and ``|(s - 1/2)(t - 1/2)| <= 1/4``). A cell whose twist is
large is split into ``k x k`` sub-cells (``k`` from the twist alone, :func:`subdivisions`),
each bilinear again with twist ``w / k^2``, so the cover is never more than
``|w| / (2 k^2) <= TWIST_TOLERANCE`` above the seabed (for ``k <= MAX_SUBDIVISIONS``). The
union S of the prisms is a fixed set containing the solid, so the Euclidean distance D_S to S is
a lower bound of the distance to the seabed and 1-Lipschitz; :func:`cover_distance` computes
``min(D_S, cap)`` exactly (within rounding) by visiting the cells within ``cap`` of the point.

The plain numpy definition is :func:`uuvkit.scene.terrain.cover.cover_distance_reference` (every
cell within the radius, no pruning); the tests compare both, and both against a dense search
over the bilinear surface itself. Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

from uuvkit.arrays import FloatArray, IntArray
from uuvkit.jit import njit
from uuvkit.scene.terrain.cover import MAX_SUBDIVISIONS, TOP_TOLERANCE, TWIST_TOLERANCE


@njit(cache=True)
def subdivisions(twist: float) -> int:
    """Sub-cells per axis of a cell of twist ``twist`` (m): ``|w| / (2 k^2) <= tolerance``."""
    k = int(math.ceil(math.sqrt(abs(twist) / (2.0 * TWIST_TOLERANCE))))
    return min(max(k, 1), MAX_SUBDIVISIONS)


@njit(cache=True)
def segment_distance2(px: float, py: float, pz: float, ax: float, ay: float, az: float,
                      dx: float, dy: float, dz: float) -> float:
    """Squared distance from p to the segment ``a + r d``, r in [0, 1] (3-D; 2-D with zeros)."""
    length2 = dx * dx + dy * dy + dz * dz
    r = 0.0
    if length2 > 0.0:
        r = min(max(((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / length2, 0.0), 1.0)
    ex, ey, ez = px - ax - r * dx, py - ay - r * dy, pz - az - r * dz
    return ex * ex + ey * ey + ez * ez


@njit(cache=True)
def face_distance(pz: float, ox: float, oy: float, oz: float, ax: float, ay: float, az: float,
                  bx: float, by: float, bz: float) -> float:
    """Distance from (0, 0, pz) to the planar parallelogram ``o + s a + t b``, s, t in [0, 1]:
    the foot of the perpendicular if it falls inside, else the nearest of the four edges."""
    qx, qy, qz = -ox, -oy, pz - oz
    aa = ax * ax + ay * ay + az * az
    bb = bx * bx + by * by + bz * bz
    ab = ax * bx + ay * by + az * bz
    qa = qx * ax + qy * ay + qz * az
    qb = qx * bx + qy * by + qz * bz
    det = aa * bb - ab * ab
    s = (qa * bb - qb * ab) / det
    t = (qb * aa - qa * ab) / det
    if 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0:
        ex, ey, ez = qx - s * ax - t * bx, qy - s * ay - t * by, qz - s * az - t * bz
        return math.sqrt(ex * ex + ey * ey + ez * ez)
    d2 = segment_distance2(0.0, 0.0, pz, ox, oy, oz, ax, ay, az)
    d2 = min(d2, segment_distance2(0.0, 0.0, pz, ox, oy, oz, bx, by, bz))
    d2 = min(d2, segment_distance2(0.0, 0.0, pz, ox + ax, oy + ay, oz + az, bx, by, bz))
    d2 = min(d2, segment_distance2(0.0, 0.0, pz, ox + bx, oy + by, oz + bz, ax, ay, az))
    return math.sqrt(d2)


@njit(cache=True)
def prism_distance(pz: float, ox: float, oy: float, ax: float, ay: float, bx: float,
                   by: float, z0: float, zs: float, zt: float) -> float:
    """Distance from (0, 0, pz) to the prism over the parallelogram ``o + s a + t b`` (x, y)
    below the plane ``z0 + s zs + t zt``.

    Horizontally inside and below the top: 0. Else, with q the horizontally nearest point of the
    parallelogram: below the top at q, the horizontal distance (no point of the prism is
    horizontally nearer); above it, the nearest point is on the top face.
    """
    det = ax * by - ay * bx
    s = (-ox * by + oy * bx) / det
    t = (-oy * ax + ox * ay) / det
    if 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0:
        if pz <= z0 + s * zs + t * zt:
            return 0.0
    else:
        best, top = math.inf, 0.0
        for edge in range(4):  # the four edges in 2-D, with the top plane's height at the foot
            ex, ey = ox + (ax if edge == 2 else 0.0) + (bx if edge == 3 else 0.0), \
                oy + (ay if edge == 2 else 0.0) + (by if edge == 3 else 0.0)
            dx, dy = (ax, ay) if edge in (0, 3) else (bx, by)
            length2 = dx * dx + dy * dy
            r = min(max((-ex * dx - ey * dy) / length2, 0.0), 1.0)
            fx, fy = ex + r * dx, ey + r * dy
            d2 = fx * fx + fy * fy
            if d2 < best:
                best = d2
                fs = (fx - ox) * by - (fy - oy) * bx
                ft = (fy - oy) * ax - (fx - ox) * ay
                top = z0 + (fs * zs + ft * zt) / det
        if pz <= top:
            return math.sqrt(best)
    return face_distance(pz, ox, oy, z0, ax, ay, zs, bx, by, zt)


@njit(cache=True)
def cell_distance(pz: float, ox: float, oy: float, ax: float, ay: float, bx: float,
                  by: float, e00: float, e10: float, e01: float, e11: float, best: float
                  ) -> float:
    """``min(best, distance from (0, 0, pz) to the cover of one cell)``: corners ``e00`` at
    ``o``, ``e10`` at ``o + a``, ``e01`` at ``o + b``, ``e11`` at ``o + a + b`` (m)."""
    k = subdivisions(e00 + e11 - e10 - e01)
    step = 1.0 / k
    sax, say, sbx, sby = ax * step, ay * step, bx * step, by * step
    for m in range(k):
        for n in range(k):
            s0, t0 = m * step, n * step
            c00 = blend(s0, t0, e00, e10, e01, e11)
            c10 = blend(s0 + step, t0, e00, e10, e01, e11)
            c01 = blend(s0, t0 + step, e00, e10, e01, e11)
            c11 = blend(s0 + step, t0 + step, e00, e10, e01, e11)
            w = c00 + c11 - c10 - c01
            if pz - cover_top(c00, c10, c01, c11) >= best:
                continue
            z0 = c00 - 0.25 * w + 0.25 * abs(w) + TOP_TOLERANCE
            d = prism_distance(pz, ox + s0 * ax + t0 * bx, oy + s0 * ay + t0 * by, sax, say,
                               sbx, sby, z0, c10 - c00 + 0.5 * w, c01 - c00 + 0.5 * w)
            best = min(best, d)
    return best


@njit(cache=True)
def blend(s: float, t: float, e00: float, e01: float, e10: float, e11: float) -> float:
    """The bilinear blend of the four nodes of a cell at fractions (s, t) (rows e0., e1.: the
    second index follows s)."""
    return (1.0 - t) * ((1.0 - s) * e00 + s * e01) + t * ((1.0 - s) * e10 + s * e11)


@njit(cache=True)
def cover_distance(u: float, v: float, j00: float, j01: float, j10: float, j11: float,
                   z: float, cap: float, u0: float, du: float, v0: float, dv: float,
                   elevation: FloatArray, pyramid: FloatArray, levels: IntArray, block: int,
                   bend: float, stack: IntArray) -> float:
    """``min(D_S(p), cap)`` (m) for p at grid coordinates (u, v) and height z.

    The cell under p is visited first (its distance bounds the search); then the nodes of the
    min/max pyramid (``pyramid``, ``levels``: :func:`~uuvkit.scene.terrain.cover.cover_pyramid`,
    the highest cover point of blocks of ``block 2^l`` cells) that cover the cells within the
    best distance so far, depth first from the coarsest level whose nodes span that square in
    at most 2 x 2: a node is skipped when the box of its cover is no nearer than the best
    distance so far, and so is a cell (``stack (3 * levels + 4, 3)``: scratch). Cells off the
    grid repeat its edge nodes (the clamped interpolation; their node is the nearest real one,
    whose top bounds theirs). The cells are placed around p by the Jacobian ``d(u, v)/d(x, y)``
    at p (exact for a local grid, the identity); for a lat/lon grid ``bend`` (m, the largest
    error of that affine placement within ``cap``) is subtracted."""
    det = j00 * j11 - j01 * j10
    m00, m01, m10, m11 = j11 / det, -j01 / det, -j10 / det, j00 / det  # (u, v) -> (x, y), m/unit
    ax, ay, bx, by = m00 * du, m10 * du, m01 * dv, m11 * dv
    fu, fv = (u - u0) / du, (v - v0) / dv
    ic, jc = int(math.floor(fu)), int(math.floor(fv))
    best = visit_cell(ic, jc, fu, fv, z, cap + bend, m00, m01, m10, m11, ax, ay, bx, by, du,
                      dv, elevation)
    reach_u = best * math.hypot(j00, j01) / du + 1.0
    reach_v = best * math.hypot(j10, j11) / dv + 1.0
    i_lo, i_hi = int(math.floor(fu - reach_u)), int(math.floor(fu + reach_u))
    j_lo, j_hi = int(math.floor(fv - reach_v)), int(math.floor(fv + reach_v))
    level, size = 0, block
    while level < levels.shape[0] - 1 and (i_hi // size - i_lo // size > 1
                                           or j_hi // size - j_lo // size > 1):
        level, size = level + 1, 2 * size
    for bj in range(j_lo // size, j_hi // size + 1):
        for bi in range(i_lo // size, i_hi // size + 1):
            stack[0, 0], stack[0, 1], stack[0, 2] = level, bi, bj
            best = search_nodes(stack, ic, jc, fu, fv, z, best, m00, m01, m10, m11, ax, ay,
                                bx, by, du, dv, elevation, pyramid, levels, block)
    return min(best - bend, cap)


@njit(cache=True)
def search_nodes(stack: IntArray, ic: int, jc: int, fu: float, fv: float, z: float,
                 best: float, m00: float, m01: float, m10: float, m11: float, ax: float,
                 ay: float, bx: float, by: float, du: float, dv: float, elevation: FloatArray,
                 pyramid: FloatArray, levels: IntArray, block: int) -> float:
    """``min(best, distance to the cover of the cells under the pyramid node stack[0])``
    (level, column, row), depth first, the child nearest p first; cell (ic, jc) is skipped
    (visited already). See :func:`cover_distance`."""
    n = 1
    while n > 0:
        n -= 1
        level, bi, bj = stack[n, 0], stack[n, 1], stack[n, 2]
        size = block << level
        offset, rows, cols = levels[level, 0], levels[level, 1], levels[level, 2]
        top = pyramid[offset + min(max(bj, 0), rows - 1) * cols + min(max(bi, 0), cols - 1)]
        ox = m00 * (bi * size - fu) * du + m01 * (bj * size - fv) * dv
        oy = m10 * (bi * size - fu) * du + m11 * (bj * size - fv) * dv
        rise = max(z - top, 0.0)
        flat = cell_gap(ox, oy, size * ax, size * ay, size * bx, size * by)
        if flat * flat + rise * rise >= best * best:
            continue  # no point of the node's cover is nearer than best
        if level == 0:
            for j in range(bj * block, bj * block + block):
                for i in range(bi * block, bi * block + block):
                    if i != ic or j != jc:
                        best = visit_cell(i, j, fu, fv, z, best, m00, m01, m10, m11, ax, ay,
                                          bx, by, du, dv, elevation)
            continue
        half = size // 2  # the children, pushed farthest first so that the nearest pops first
        ci = 1 if fu >= bi * size + half else 0
        cj = 1 if fv >= bj * size + half else 0
        for k in range(4):
            stack[n, 0] = level - 1
            stack[n, 1] = 2 * bi + (ci ^ (1 - (k & 1)))
            stack[n, 2] = 2 * bj + (cj ^ (1 - (k >> 1)))
            n += 1
    return best


@njit(cache=True)
def visit_cell(i: int, j: int, fu: float, fv: float, z: float, best: float, m00: float,
               m01: float, m10: float, m11: float, ax: float, ay: float, bx: float, by: float,
               du: float, dv: float, elevation: FloatArray) -> float:
    """``min(best, distance to the cover of cell (i, j))``, skipping the cell when the box of
    its cover is no nearer than ``best`` (p at fractional grid index (fu, fv), height z)."""
    nv, nu = elevation.shape
    ox = m00 * (i - fu) * du + m01 * (j - fv) * dv
    oy = m10 * (i - fu) * du + m11 * (j - fv) * dv
    ia, ib = min(max(i, 0), nu - 1), min(max(i + 1, 0), nu - 1)
    ja, jb = min(max(j, 0), nv - 1), min(max(j + 1, 0), nv - 1)
    e00, e10 = elevation[ja, ia], elevation[ja, ib]
    e01, e11 = elevation[jb, ia], elevation[jb, ib]
    rise = max(z - cover_top(e00, e10, e01, e11), 0.0)
    flat = cell_gap(ox, oy, ax, ay, bx, by)
    if flat * flat + rise * rise >= best * best:
        return best
    return cell_distance(z, ox, oy, ax, ay, bx, by, e00, e10, e01, e11, best)


@njit(cache=True)
def cover_top(e00: float, e10: float, e01: float, e11: float) -> float:
    """The highest point (m) of a cell's cover: its highest node plus half the twist (the
    plane ``l + |w| / 4`` is at most ``|w| / 2`` above the bilinear at the corners)."""
    return max(max(e00, e10), max(e01, e11)) + 0.5 * abs(e00 + e11 - e10 - e01) + TOP_TOLERANCE


@njit(cache=True)
def cell_gap(ox: float, oy: float, ax: float, ay: float, bx: float, by: float) -> float:
    """A lower bound (m) of the horizontal distance from (0, 0) to the parallelogram
    ``o + s a + t b``: the distance to its bounding box."""
    lo_x = min(min(ox, ox + ax), min(ox + bx, ox + ax + bx))
    hi_x = max(max(ox, ox + ax), max(ox + bx, ox + ax + bx))
    lo_y = min(min(oy, oy + ay), min(oy + by, oy + ay + by))
    hi_y = max(max(oy, oy + ay), max(oy + by, oy + ay + by))
    gx = max(max(lo_x, -hi_x), 0.0)
    gy = max(max(lo_y, -hi_y), 0.0)
    return math.hypot(gx, gy)
