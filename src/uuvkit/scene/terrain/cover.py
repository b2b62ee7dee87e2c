"""The tight seabed distance, plain numpy: the distance to a cover of the bilinear cells.

This is the readable definition that :mod:`uuvkit.scene.terrain.cover_kernels` compiles (see its
docstring for the cover: one prism per cell, or per sub-cell of a twisted cell). Here every
cell within the radius is taken, with no pruning, and the distance to each prism is the least
of candidate points that all lie in the prism and include its nearest point: the point itself
when inside; on each vertical side the point level with p (or the top edge above it); the foot
of the perpendicular on the top face; the nearest point of each top edge.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray, IntArray
from uuvkit.scene.geodesy.frame import LocalFrame

#: Largest distance (m) the cover is searched to: the field is ``max(slope bound, min(D_S,
#: COVER_CAP))``, tight within 10 m of the seabed and bounded work above.
COVER_CAP = 12.0
#: Most cells (per axis, each side) the cover is searched over: the cap shrinks to this many
#: cells on a grid finer than 12 m / 256 = 4.7 cm, so a query's work stays bounded on any grid
#: (a 1e-6 m grid asked for 1e13 cells); the slope bound still holds beyond it.
COVER_CELLS = 256
#: Largest height (m) of a cell's cover above the bilinear seabed once subdivided.
TWIST_TOLERANCE = 0.005
#: Most sub-cells per axis of one cell (a 5 m twist is then covered within 1 cm).
MAX_SUBDIVISIONS = 16
#: Rounding allowance (m) added to each prism's top: far above the rounding of the planes.
TOP_TOLERANCE = 1e-9
#: Cells per axis of a block of :func:`cover_tops` (the kernels' pruning pyramid).
COVER_BLOCK = 4
#: Safety factor on the sampled error of the affine cell placement of a lat/lon grid.
BEND_MARGIN = 4.0


def jacobian(frame: LocalFrame | None, x: FloatArray, y: FloatArray
             ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Grid coordinates ``u, v (...)`` of local points and the forward-difference Jacobian
    ``(..., 2, 2)`` d(u, v)/d(x, y) over 1 m (identity without a frame), as the kernels take it."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    if frame is None:
        return x, y, np.broadcast_to(np.eye(2), x.shape + (2, 2))
    lat, lon, _ = frame.to_geodetic(x, y, 0.0)
    lat_x, lon_x, _ = frame.to_geodetic(x + 1.0, y, 0.0)
    lat_y, lon_y, _ = frame.to_geodetic(x, y + 1.0, 0.0)
    jac = np.stack([np.stack([lon_x - lon, lon_y - lon], -1),
                    np.stack([lat_x - lat, lat_y - lat], -1)], -2)
    return lon, lat, jac


def placement_bend(frame: LocalFrame | None, lower: FloatArray, upper: FloatArray,
                   radius: float) -> float:
    """Largest error (m) of placing grid points within ``radius`` of a point p of the bounds by
    the Jacobian at p (0 for a local grid), sampled over the bounds and 16 directions, times
    :data:`BEND_MARGIN`. The error is second order (about r^2 tan(latitude) / 6.4e6 m)."""
    if frame is None:
        return 0.0
    xs = np.linspace(lower[0], upper[0], 5)
    ys = np.linspace(lower[1], upper[1], 5)
    px, py = (a.ravel() for a in np.meshgrid(xs, ys))
    u, v, jac = jacobian(frame, px, py)
    inverse = np.linalg.inv(jac)  # (n, 2, 2): (u, v) -> (x, y)
    worst = 0.0
    for angle in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False):
        dx, dy = radius * math.cos(angle), radius * math.sin(angle)
        lat, lon, _ = frame.to_geodetic(px + dx, py + dy, 0.0)
        offset = np.stack([lon - u, lat - v], -1)
        placed = np.einsum("nij,nj->ni", inverse, offset)
        worst = max(worst, float(np.max(np.hypot(placed[:, 0] - dx, placed[:, 1] - dy))))
    return BEND_MARGIN * worst + 1e-9


def cover_tops(elevation: FloatArray, block: int = COVER_BLOCK) -> FloatArray:
    """The highest point (m) of the cover over each block of ``block x block`` cells,
    ``(ceil((nv - 1) / block), ceil((nu - 1) / block))``: a cell's highest node plus half its
    twist (``l + |w| / 4`` is at most ``|w| / 2`` above the bilinear, at a corner); +inf where a
    node is NaN (such a block is never skipped)."""
    e = elevation
    twist = np.abs(e[:-1, :-1] + e[1:, 1:] - e[:-1, 1:] - e[1:, :-1])
    top = np.maximum(np.maximum(e[:-1, :-1], e[:-1, 1:]), np.maximum(e[1:, :-1], e[1:, 1:]))
    top = np.where(np.isnan(top + twist), np.inf, top + 0.5 * twist + TOP_TOLERANCE)
    nv, nu = top.shape
    rows, cols = -(-nv // block), -(-nu // block)
    padded = np.full((rows * block, cols * block), -np.inf)
    padded[:nv, :nu] = top
    return np.ascontiguousarray(padded.reshape(rows, block, cols, block).max(axis=(1, 3)))


def cover_pyramid(elevation: FloatArray, block: int = COVER_BLOCK) -> tuple[FloatArray, IntArray]:
    """The min/max pyramid the kernels prune with: level 0 is :func:`cover_tops` (blocks of
    ``block x block`` cells), level l the highest of the 2 x 2 nodes of level l - 1 under it
    (blocks of ``block 2^l`` cells; a node past the edge is -inf), up to one node.

    Returns ``pyramid``, the levels' nodes row by row one after the other (m), and ``levels
    (n, 3)``: each level's offset into it, rows and columns."""
    top = cover_tops(elevation, block)
    parts, levels, offset = [], [], 0
    while True:
        parts.append(top.ravel())
        levels.append((offset, top.shape[0], top.shape[1]))
        offset += top.size
        if top.shape == (1, 1):
            break
        rows, cols = -(-top.shape[0] // 2), -(-top.shape[1] // 2)
        padded = np.full((2 * rows, 2 * cols), -np.inf)
        padded[:top.shape[0], :top.shape[1]] = top
        top = padded.reshape(rows, 2, cols, 2).max(axis=(1, 3))
    return np.ascontiguousarray(np.concatenate(parts)), np.array(levels, dtype=np.int64)


def _segments(p: FloatArray, start: FloatArray, step: FloatArray) -> FloatArray:
    """Nearest points ``(n, 3)`` of segments ``start + r step`` (r in [0, 1]) to p ``(3,)``."""
    length2 = np.maximum(np.sum(step * step, axis=1), 1e-300)
    r = np.clip(np.sum((p - start) * step, axis=1) / length2, 0.0, 1.0)
    return start + r[:, None] * step


def prism_distances(p: FloatArray, origin: FloatArray, a: FloatArray, b: FloatArray,
                    top: FloatArray) -> FloatArray:
    """Distances ``(n,)`` from p ``(3,)`` to prisms: (x, y) in ``origin + s a + t b`` (s, t in
    [0, 1]; ``origin, a, b (n, 2)``), z at most ``top (n, 3)``: ``(z0, zs, zt)``, the plane
    ``z0 + s zs + t zt``."""
    o3 = np.column_stack([origin, top[:, 0]])
    a3 = np.column_stack([a, top[:, 1]])
    b3 = np.column_stack([b, top[:, 2]])
    corners = (o3, o3 + a3, o3, o3 + b3)
    steps = (a3, b3, b3, a3)
    candidates = []
    for start, step in zip(corners, steps, strict=True):
        edge = _segments(p, start, step)  # top edge
        candidates.append(edge)
        flat = _segments(np.array([p[0], p[1], 0.0]), start * [1, 1, 0], step * [1, 1, 0])
        level = np.column_stack([flat[:, :2], np.minimum(p[2], _top_at(flat, o3, a3, b3))])
        candidates.append(level)  # on the vertical side, level with p where the side reaches
    gram = np.stack([np.stack([np.sum(a3 * a3, 1), np.sum(a3 * b3, 1)], -1),
                     np.stack([np.sum(a3 * b3, 1), np.sum(b3 * b3, 1)], -1)], -2)
    rhs = np.stack([np.sum((p - o3) * a3, 1), np.sum((p - o3) * b3, 1)], -1)
    st = np.linalg.solve(gram, rhs[..., None])[..., 0]
    foot = o3 + st[:, :1] * a3 + st[:, 1:] * b3
    inside_face = np.all((st >= 0.0) & (st <= 1.0), axis=1)
    distances = np.min([np.linalg.norm(c - p, axis=1) for c in candidates], axis=0)
    distances = np.where(inside_face, np.minimum(distances, np.linalg.norm(foot - p, axis=1)),
                         distances)
    st_p = np.linalg.solve(np.stack([a, b], -1), (p[:2] - origin)[..., None])[..., 0]
    inside = np.all((st_p >= 0.0) & (st_p <= 1.0), axis=1) & \
        (p[2] <= top[:, 0] + st_p[:, 0] * top[:, 1] + st_p[:, 1] * top[:, 2])
    return np.where(inside, 0.0, distances)


def _top_at(points: FloatArray, o3: FloatArray, a3: FloatArray, b3: FloatArray) -> FloatArray:
    """The top plane's height ``(n,)`` at the (x, y) of ``points (n, 3)``."""
    st = np.linalg.solve(np.stack([a3[:, :2], b3[:, :2]], -1),
                         (points[:, :2] - o3[:, :2])[..., None])[..., 0]
    return o3[:, 2] + st[:, 0] * a3[:, 2] + st[:, 1] * b3[:, 2]


def cell_prisms(e00: FloatArray, e10: FloatArray, e01: FloatArray, e11: FloatArray,
                k: FloatArray) -> tuple[IntArray, FloatArray, FloatArray]:
    """Sub-cells of cells with corners ``e.. (n,)`` split ``k (n,)`` ways per axis: the cell
    index ``(m,)``, fractions ``(s0, t0, step) (m, 3)`` and tops ``(z0, zs, zt) (m, 3)`` (the
    plane ``l + |w| / 4`` over the sub-cell, in its own fractions)."""
    index = np.repeat(np.arange(e00.size), (k * k).astype(np.int64))
    kk = k[index]
    rank = np.arange(index.size) - np.repeat(np.cumsum(k * k) - k * k, (k * k).astype(np.int64))
    s0, t0 = (rank // kk) / kk, (rank % kk) / kk
    step = 1.0 / kk

    def at(s: FloatArray, t: FloatArray) -> FloatArray:
        return ((1 - t) * ((1 - s) * e00[index] + s * e10[index])
                + t * ((1 - s) * e01[index] + s * e11[index]))

    c00, c10, c01, c11 = at(s0, t0), at(s0 + step, t0), at(s0, t0 + step), at(s0 + step,
                                                                            t0 + step)
    w = c00 + c11 - c10 - c01
    z0 = c00 - 0.25 * w + 0.25 * np.abs(w) + TOP_TOLERANCE
    return index, np.column_stack([s0, t0, step]), \
        np.column_stack([z0, c10 - c00 + 0.5 * w, c01 - c00 + 0.5 * w])


def cover_distance_reference(elevation: FloatArray, u0: float, du: float, v0: float,
                             dv: float, frame: LocalFrame | None, point: FloatArray,
                             cap: float, bend: float) -> float:
    """``min(D_S(p), cap)`` (m) at one point ``(3,)``: every cell within ``cap + bend`` (and one
    more cell), no pruning. Cells off the grid repeat its edge nodes (the clamped bilinear)."""
    u, v, jac = jacobian(frame, point[0], point[1])
    m = np.linalg.inv(jac)
    radius = cap + bend
    fu, fv = (float(u) - u0) / du, (float(v) - v0) / dv
    reach_u = radius * math.hypot(jac[0, 0], jac[0, 1]) / du + 1.0
    reach_v = radius * math.hypot(jac[1, 0], jac[1, 1]) / dv + 1.0
    ii = np.arange(math.floor(fu - reach_u), math.floor(fu + reach_u) + 1)
    jj = np.arange(math.floor(fv - reach_v), math.floor(fv + reach_v) + 1)
    gi, gj = (a.ravel() for a in np.meshgrid(ii, jj))
    nv, nu = elevation.shape
    ia, ib = np.clip(gi, 0, nu - 1), np.clip(gi + 1, 0, nu - 1)
    ja, jb = np.clip(gj, 0, nv - 1), np.clip(gj + 1, 0, nv - 1)
    e00, e10, e01, e11 = elevation[ja, ia], elevation[ja, ib], elevation[jb, ia], \
        elevation[jb, ib]
    # only cells whose cover's box comes within the radius (a fixed filter, not a search)
    corner = np.column_stack([(gi - fu) * du, (gj - fv) * dv]) @ m.T
    a_cell, b_cell = m[:, 0] * du, m[:, 1] * dv
    box = np.stack([corner, corner + a_cell, corner + b_cell, corner + a_cell + b_cell])
    flat = np.hypot(np.maximum(np.maximum(box[..., 0].min(0), -box[..., 0].max(0)), 0.0),
                    np.maximum(np.maximum(box[..., 1].min(0), -box[..., 1].max(0)), 0.0))
    twist = np.abs(e00 + e11 - e10 - e01)
    high = np.maximum(np.maximum(e00, e10), np.maximum(e01, e11)) + 0.5 * twist + TOP_TOLERANCE
    near = np.hypot(flat, np.maximum(point[2] - high, 0.0)) < radius
    gi, gj, e00, e10, e01, e11, twist = (a[near] for a in (gi, gj, e00, e10, e01, e11, twist))
    if gi.size == 0:
        return cap
    k = np.clip(np.ceil(np.sqrt(twist / (2 * TWIST_TOLERANCE))), 1, MAX_SUBDIVISIONS)
    index, frac, top = cell_prisms(e00, e10, e01, e11, k)
    grid_offset = np.column_stack([(gi[index] + frac[:, 0] - fu) * du,
                                   (gj[index] + frac[:, 1] - fv) * dv])
    origin = grid_offset @ m.T
    a = np.outer(frac[:, 2] * du, m[:, 0])
    b = np.outer(frac[:, 2] * dv, m[:, 1])
    p = np.array([0.0, 0.0, point[2]])
    distance = float(np.min(prism_distances(p, origin, a, b, top)))
    return min(distance - bend, cap)


def surface_distance(height: Any, point: FloatArray, samples: int = 201) -> float:
    """Brute-force distance (m) from a point above the seabed to the surface ``z = height(x,
    y)`` (a vectorised callable, m): every node of a ``samples x samples`` lattice over the
    square the vertical gap bounds (the point straight below is that far), then Nelder-Mead
    from the best node. It measures distances to surface points, so it is never below the true
    distance: the oracle of the tests and of the tightness bench. Imports scipy."""
    from scipy.optimize import minimize

    x, y, z = (float(c) for c in point)
    gap = z - float(height(x, y))
    offsets = np.linspace(-gap, gap, samples)
    gx, gy = np.meshgrid(x + offsets, y + offsets)
    d2 = (gx - x) ** 2 + (gy - y) ** 2 + (height(gx, gy) - z) ** 2
    k = int(np.argmin(d2))

    def distance(q: FloatArray) -> float:
        return math.sqrt((q[0] - x) ** 2 + (q[1] - y) ** 2 + (float(height(q[0], q[1])) - z) ** 2)

    best = minimize(distance, np.array([gx.flat[k], gy.flat[k]]), method="Nelder-Mead",
                    options={"xatol": 1e-8, "fatol": 1e-10, "maxiter": 2000})
    return min(math.sqrt(float(d2.flat[k])), float(best.fun))
