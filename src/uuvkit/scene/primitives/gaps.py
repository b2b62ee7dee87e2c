"""The primitives' geometry as "gaps", compiled (numba): one definition for the loop kernels
of :mod:`uuvkit.scene.kernels` and the indexed ones of :mod:`uuvkit.scene.primitives.kernels`.

Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

from uuvkit.jit import njit
from uuvkit.scene.primitives.obstacles import BOX_CODE, SPHERE_CODE

# Every primitive is written once, as its "gaps": signed distances to the slabs whose
# intersection it is (at most three; unused ones are -inf). The signed distance and the
# collision test are then two readings of the same gaps:
#     sd = |max(g, 0)| + min(max(g), 0)                         (exact for such intersections)
#     sd < c  <=>  max(g) < 0  or  |max(g, 0)|^2 < c^2            (c >= 0; one sqrt fewer)


@njit(cache=True)
def sphere_gaps(
    x: float, y: float, z: float, cx: float, cy: float, cz: float, r: float
) -> tuple[float, float, float]:
    """Gaps of a ball of centre (cx, cy, cz) and radius r: (|p - c| - r, -inf, -inf)."""
    dx = x - cx
    dy = y - cy
    dz = z - cz
    return math.sqrt(dx * dx + dy * dy + dz * dz) - r, -math.inf, -math.inf


@njit(cache=True)
def box_gaps(
    x: float, y: float, z: float, cx: float, cy: float, cz: float, hx: float, hy: float, hz: float
) -> tuple[float, float, float]:
    """Gaps of an axis-aligned box of centre (cx, cy, cz) and half sizes (hx, hy, hz)."""
    return abs(x - cx) - hx, abs(y - cy) - hy, abs(z - cz) - hz


@njit(cache=True)
def axisymmetric_gaps(
    x: float,
    y: float,
    z: float,
    cx: float,
    cy: float,
    cz: float,
    ux: float,
    uy: float,
    uz: float,
    inner: float,
    outer: float,
    half: float,
) -> tuple[float, float, float]:
    """Gaps of ``inner <= radial <= outer, |axial| <= half`` about the line through (cx, cy, cz)
    along the unit vector (ux, uy, uz): (radial gap, axial gap, -inf). inner = 0: no hole (the
    axis is inside); half = inf: infinite. In the meridian half-plane this is a rectangle."""
    dx = x - cx
    dy = y - cy
    dz = z - cz
    axial = dx * ux + dy * uy + dz * uz
    rx = dx - axial * ux
    ry = dy - axial * uy
    rz = dz - axial * uz
    radial = math.sqrt(rx * rx + ry * ry + rz * rz)
    radial_gap = max(inner - radial, radial - outer) if inner > 0.0 else radial - outer
    return radial_gap, abs(axial) - half, -math.inf


@njit(cache=True)
def gaps_signed_distance(g1: float, g2: float, g3: float) -> float:
    """Signed distance (m) from the gaps: outside part plus inside part."""
    o1 = max(g1, 0.0)
    o2 = max(g2, 0.0)
    o3 = max(g3, 0.0)
    return math.sqrt(o1 * o1 + o2 * o2 + o3 * o3) + min(max(g1, max(g2, g3)), 0.0)


@njit(cache=True)
def gaps_within(g1: float, g2: float, g3: float, clearance: float) -> bool:
    """``gaps_signed_distance(g) < clearance`` for clearance >= 0, without its square root."""
    o1 = max(g1, 0.0)
    o2 = max(g2, 0.0)
    o3 = max(g3, 0.0)
    inside = max(g1, max(g2, g3)) < 0.0
    return inside | (o1 * o1 + o2 * o2 + o3 * o3 < clearance * clearance)


@njit(cache=True)
def packed_gaps(code: int, c0: float, c1: float, c2: float, c3: float, c4: float, c5: float,
                c6: float, c7: float, c8: float, x: float, y: float, z: float
                ) -> tuple[float, float, float]:
    """Gaps of one packed obstacle given as scalars (the parameters of
    :meth:`~uuvkit.scene.primitives.obstacles.Obstacle.packed`): the one switch on the
    primitive type codes, read by the loop kernels and the indexed ones alike."""
    if code == SPHERE_CODE:
        return sphere_gaps(x, y, z, c0, c1, c2, c3)
    if code == BOX_CODE:
        return box_gaps(x, y, z, c0, c1, c2, c3, c4, c5)
    return axisymmetric_gaps(x, y, z, c0, c1, c2, c3, c4, c5, c6, c7, c8)
