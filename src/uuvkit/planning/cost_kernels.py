"""Compiled (numba) paper cost of a chunk of candidates; see :mod:`uuvkit.planning.cost`.

One call per chunk: the knots of every candidate, their spline samples (the BLAS product of
:func:`uuvkit.planning.spline.knot_planes`) and the length and collision count of each sampled
path (:func:`uuvkit.scene.kernels.polyline_length_and_collisions`), without Python between
them. numba's ``np.dot`` calls the same dgemm as numpy's ``@`` (scipy's and numpy's wheels ship
the same OpenBLAS), so the samples are the same numbers; the tests compare both.
Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit
from uuvkit.scene.kernels import polyline_length_and_collisions


@njit(cache=True, ahead_of_time=True)
def paper_parts(
    points: FloatArray,
    matrix: FloatArray,
    start: FloatArray,
    goal: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Sample-polyline length LP (m) and colliding-sample count of each candidate.

    Parameters
    ----------
    points
        ``(pop, n, 3)`` C-contiguous control points (m) of the candidates.
    matrix
        ``(nop, n + 2)`` spline sample matrix (:func:`uuvkit.planning.spline.sample_matrix`).
    start, goal
        ``(3,)`` common end points (m).
    codes, params, clearance, lower, upper
        The packed scene (:meth:`uuvkit.scene.Scene.packed`), without solids.

    Returns
    -------
    ``(lengths (pop,), counts (pop,))``, as :meth:`uuvkit.planning.cost.PaperCost.parts`.
    """
    pop, n = points.shape[0], points.shape[1]
    by_knot = np.empty((n + 2, 3 * pop))  # knot k, coordinate c, candidate q at [k, c pop + q]
    for c in range(3):
        for q in range(pop):
            by_knot[0, c * pop + q] = start[c]
            by_knot[n + 1, c * pop + q] = goal[c]
    for k in range(n):
        for c in range(3):
            for q in range(pop):
                by_knot[k + 1, c * pop + q] = points[q, k, c]
    planes = np.dot(matrix, by_knot).reshape(matrix.shape[0], 3, pop)  # eq. 60 at eq. 65's o
    return polyline_length_and_collisions(planes, codes, params, clearance, lower, upper)
