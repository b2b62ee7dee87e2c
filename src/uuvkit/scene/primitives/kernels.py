"""Compiled (numba) queries of many primitives through a bounding-volume hierarchy.

The plain definition is the loop over every obstacle of :mod:`uuvkit.scene.kernels`
(:func:`~uuvkit.scene.kernels.field_planes`, :func:`~uuvkit.scene.kernels.mark_collisions`);
the tests compare both. The tree is :func:`uuvkit.scene.mesh.kernels.build_bvh` over the
primitives' bounding boxes (:mod:`uuvkit.scene.primitives.index`).

**Pruning bound.** For a primitive q inside a box B (and so inside every node box N above it),
the *signed box distance* ``b_N(p)`` (the distance to N outside it, minus the distance to its
boundary inside) never exceeds ``sd_q(p)``: outside N, ``sd_q(p) >= dist(p, q) >= dist(p, N)``;
inside N but outside q, ``sd_q > 0``; inside q, the segment from p to the nearest point of N's
boundary leaves q on the way, so ``-sd_q(p) = dist(p, boundary of q) <= dist(p, boundary of
N)``. A node whose bound cannot beat the best value so far (by a margin far above rounding) is
skipped, and the minimum over the primitives visited is the minimum over all of them: the same
numbers as the loop, not a bound (the exact guarantee of the field stands).

Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit
from uuvkit.scene.mesh.kernels import STACK
from uuvkit.scene.primitives.gaps import gaps_signed_distance, gaps_within, packed_gaps

IntArray = NDArray[np.int64]

#: Relative and absolute margins (m) by which a node's bound must exceed the best value so far
#: to be skipped: far above the rounding of a distance, so the skipped primitives could not
#: have changed the computed minimum.
SLACK_RELATIVE = 1e-9
SLACK_ABSOLUTE = 1e-12


@njit(cache=True)
def signed_box_distance(x: float, y: float, z: float, x0: float, y0: float, z0: float,
                        x1: float, y1: float, z1: float) -> float:
    """Distance (m) from (x, y, z) to the box outside it; minus the distance to its boundary
    inside (a lower bound of the signed distance to anything inside the box)."""
    dx = max(x0 - x, x - x1)
    dy = max(y0 - y, y - y1)
    dz = max(z0 - z, z - z1)
    inside = max(dx, max(dy, dz))
    if inside <= 0.0:
        return inside
    ox, oy, oz = max(dx, 0.0), max(dy, 0.0), max(dz, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz)


@njit(cache=True)
def indexed_query(x: float, y: float, z: float, best: float, clearance: float, any_hit: bool,
                  codes: IntArray, params: FloatArray, lo: FloatArray, hi: FloatArray,
                  left: IntArray, right: IntArray, start: IntArray, count: IntArray,
                  stack: IntArray, bounds: FloatArray) -> float:
    """One point against the indexed primitives, ``stack`` and ``bounds`` (``STACK``,) scratch.

    ``any_hit`` False: ``min(best, min_q sd_q - clearance)`` (m), exactly the loop's value.
    ``any_hit`` True: -1.0 when some primitive has ``sd_q < clearance`` (the loop's
    :func:`~uuvkit.scene.kernels.gaps_within` test, so the same decisions), else +1.0.
    """
    if any_hit:
        best = 0.0  # a node is skipped when its bound is at least the clearance (value 0)
    top = 0
    bound = signed_box_distance(x, y, z, lo[0, 0], lo[0, 1], lo[0, 2], hi[0, 0], hi[0, 1],
                                hi[0, 2])
    stack[0] = 0
    bounds[0] = bound
    top = 1
    while top > 0:
        top -= 1
        value = bounds[top] - clearance
        if value >= best + SLACK_RELATIVE * abs(best) + SLACK_ABSOLUTE:
            continue
        node = stack[top]
        a = left[node]
        if a < 0:
            for q in range(start[node], start[node] + count[node]):
                g1, g2, g3 = packed_gaps(codes[q], params[q, 0], params[q, 1], params[q, 2],
                                         params[q, 3], params[q, 4], params[q, 5],
                                         params[q, 6], params[q, 7], params[q, 8], x, y, z)
                if any_hit:
                    if gaps_within(g1, g2, g3, clearance):
                        return -1.0
                else:
                    d = gaps_signed_distance(g1, g2, g3) - clearance
                    if d < best:
                        best = d
            continue
        b = right[node]
        da = signed_box_distance(x, y, z, lo[a, 0], lo[a, 1], lo[a, 2], hi[a, 0], hi[a, 1],
                                 hi[a, 2])
        db = signed_box_distance(x, y, z, lo[b, 0], lo[b, 1], lo[b, 2], hi[b, 0], hi[b, 1],
                                 hi[b, 2])
        if da > db:
            a, b = b, a
            da, db = db, da
        # the farther child first, so that the nearer one is visited next
        stack[top] = b
        bounds[top] = db
        stack[top + 1] = a
        bounds[top + 1] = da
        top += 2
    return 1.0 if any_hit else best


@njit(cache=True)
def primitives_min(x: FloatArray, y: FloatArray, z: FloatArray, codes: IntArray,
                   params: FloatArray, lo: FloatArray, hi: FloatArray, left: IntArray,
                   right: IntArray, start: IntArray, count: IntArray, clearance: float,
                   out: FloatArray) -> None:
    """``out[i] = min(out[i], min_q sd_q(p_i) - clearance)`` (m) over the indexed primitives."""
    stack = np.empty(STACK, dtype=np.int64)
    bounds = np.empty(STACK)
    for k in range(x.shape[0]):
        out[k] = indexed_query(x[k], y[k], z[k], out[k], clearance, False, codes, params, lo,
                               hi, left, right, start, count, stack, bounds)


@njit(cache=True)
def primitives_mark(x: FloatArray, y: FloatArray, z: FloatArray, codes: IntArray,
                    params: FloatArray, lo: FloatArray, hi: FloatArray, left: IntArray,
                    right: IntArray, start: IntArray, count: IntArray, clearance: float,
                    hit: NDArray[np.bool_]) -> None:
    """``hit[i] |= some sd_q(p_i) < clearance`` (points already hit are skipped)."""
    stack = np.empty(STACK, dtype=np.int64)
    bounds = np.empty(STACK)
    for k in range(x.shape[0]):
        if hit[k]:
            continue
        hit[k] = indexed_query(x[k], y[k], z[k], 0.0, clearance, True, codes, params, lo, hi,
                               left, right, start, count, stack, bounds) < 0.0
