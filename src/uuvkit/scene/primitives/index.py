"""A spatial index over many primitives: a BVH of their bounding boxes (issue 15, scale).

Without it every field value and collision test loops over every obstacle (30 us a point among
10,000 spheres). :class:`CompiledPrimitives` is the primitives of a scene in the leaf order of a
median-split BVH (:func:`uuvkit.scene.mesh.kernels.build_bvh`, the meshes' own builder) over
their axis-aligned bounding boxes; :mod:`uuvkit.scene.primitives.kernels` answers a point by a
nearest-first descent that skips every node whose signed box distance cannot beat the best
value so far. The values and the collision decisions are the loop's (tested against it), so a
scene keeps ``Guarantee.exact()``.

Why a BVH and not a uniform grid (measured on the 10,000 spheres of ``make bench``): see
``docs/scenes.md``. Scenes with fewer than :data:`INDEX_MIN` indexable primitives keep the
loop, whose numbers (and so the paper environments' results) stay bit for bit as they were.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.scene.primitives.obstacles import AXISYMMETRIC_CODE, BOX_CODE, SPHERE_CODE

#: Fewest primitives with a finite bounding box for which a scene is indexed (below, the loop
#: is as fast: see docs/scenes.md).
INDEX_MIN = 128
#: Most primitives in a leaf of the tree.
LEAF_SIZE = 4


class CompiledPrimitives(NamedTuple):
    """Indexed primitives as arguments of :func:`uuvkit.scene.primitives.kernels.primitives_min`.

    Attributes
    ----------
    codes, params
        ``(m,)`` type codes and ``(m, PARAM_WIDTH)`` parameters in leaf order.
    lo, hi
        ``(N, 3)`` node boxes, m.
    left, right, start, sizes
        ``(N,)`` node links (``left < 0``: a leaf of primitives ``start .. start + sizes``).
    """

    codes: NDArray[np.int64]
    params: FloatArray
    lo: FloatArray
    hi: FloatArray
    left: NDArray[np.int64]
    right: NDArray[np.int64]
    start: NDArray[np.int64]
    sizes: NDArray[np.int64]
    kind: str = "primitives"


def _sphere_half(params: FloatArray) -> FloatArray:
    return params[:, 3:4]  # the radius along every axis


def _box_half(params: FloatArray) -> FloatArray:
    return params[:, 3:6]


def _axisymmetric_half(params: FloatArray) -> FloatArray:
    # outer radius R, half length H, unit axis u: |u_a| H + R sqrt(1 - u_a^2) along axis a
    axis = params[:, 3:6]
    radius, length = params[:, 7:8], params[:, 8:9]
    with np.errstate(invalid="ignore"):  # 0 * inf: an infinite cylinder along a grid axis
        along = np.where(axis == 0.0, 0.0, np.abs(axis) * length)
    return along + radius * np.sqrt(np.maximum(0.0, 1.0 - axis * axis))  # type: ignore[no-any-return]


#: Half extents ``(k, 3)`` (or ``(k, 1)``, the same along every axis) of ``k`` packed
#: primitives of one type code, from their ``(k, PARAM_WIDTH)`` parameters (m).
HALF_EXTENTS: dict[int, Callable[[FloatArray], FloatArray]] = {
    SPHERE_CODE: _sphere_half, BOX_CODE: _box_half, AXISYMMETRIC_CODE: _axisymmetric_half}


def bounding_boxes(codes: NDArray[np.int64], params: FloatArray
                   ) -> tuple[FloatArray, FloatArray]:
    """Axis-aligned boxes ``(m, 3)`` lower and upper (m) holding each packed primitive
    (``inf`` extents for an infinite cylinder), widened by a relative 1e-12 against rounding.

    A solid of revolution of outer radius R and half length H about the unit axis u reaches
    ``|u_a| H + R sqrt(1 - u_a^2)`` from its centre along axis a (the extreme of
    ``e_a . (t u + R w)`` over |t| <= H and unit w normal to u).
    """
    centre = params[:, :3]
    half = np.zeros_like(centre)
    for code, half_extent in HALF_EXTENTS.items():
        chosen = codes == code
        half[chosen] = half_extent(params[chosen])
    half = half * (1.0 + 1e-12) + 1e-12 * (1.0 + np.abs(centre))
    return centre - half, centre + half


def split_indexable(codes: NDArray[np.int64], params: FloatArray
                    ) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """Which primitives have a finite bounding box (and the boxes)."""
    lower, upper = bounding_boxes(codes, params)
    finite = np.all(np.isfinite(lower) & np.isfinite(upper), axis=1)
    return finite, lower, upper


def compile_primitives(codes: NDArray[np.int64], params: FloatArray, lower: FloatArray,
                       upper: FloatArray) -> CompiledPrimitives:
    """The BVH over the boxes ``lower, upper (m, 3)`` of the primitives ``codes, params``."""
    from uuvkit.scene.mesh.kernels import build_bvh

    build: Any = build_bvh  # a numba dispatcher: mypy cannot see its signature
    order, lo, hi, left, right, start, count = build(
        np.ascontiguousarray(lower), np.ascontiguousarray(upper), LEAF_SIZE)
    return CompiledPrimitives(codes=np.ascontiguousarray(codes[order]),
                              params=np.ascontiguousarray(params[order]), lo=lo, hi=hi,
                              left=left, right=right, start=start, sizes=count)
