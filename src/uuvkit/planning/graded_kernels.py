"""Compiled (numba) planning field and graded penalty; see :mod:`uuvkit.planning.graded`.

The plain numpy definition is :meth:`GradedCost.reference_parts`; the tests compare both. The
field itself is :func:`uuvkit.scene.kernels.field_planes`. Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit
from uuvkit.scene.kernels import field_planes


@njit(cache=True, ahead_of_time=True)
def length_and_penetration(
    vertices: FloatArray,
    codes: NDArray[np.int64],
    params: FloatArray,
    clearance: float,
    lower: FloatArray,
    upper: FloatArray,
    margin: float,
) -> tuple[FloatArray, FloatArray]:
    """Length (m) and graded penalty P (m^2) of ``pop`` sampled paths, ``(nop, 3, pop)`` planes.

    P sums ``max(0, margin - d)`` at each vertex times half the lengths of its two edges.
    """
    nop, pop = vertices.shape[0], vertices.shape[2]
    lengths = np.zeros(pop)
    penalties = np.zeros(pop)
    depth = np.empty((nop, pop))
    # step[j] = |v_j - v_{j-1}|; rows 0 and nop stay zero (no edge before the first vertex or
    # after the last)
    step = np.zeros((nop + 1, pop))
    d = np.empty(pop)
    for j in range(nop):
        x, y, z = vertices[j, 0], vertices[j, 1], vertices[j, 2]
        field_planes(x, y, z, codes, params, clearance, lower, upper, True, d)
        for c in range(pop):
            depth[j, c] = max(0.0, margin - d[c])
        if j > 0:
            px, py, pz = vertices[j - 1, 0], vertices[j - 1, 1], vertices[j - 1, 2]
            for c in range(pop):
                dx = x[c] - px[c]
                dy = y[c] - py[c]
                dz = z[c] - pz[c]
                s = math.sqrt(dx * dx + dy * dy + dz * dz)
                step[j, c] = s
                lengths[c] += s
    for j in range(nop):
        for c in range(pop):
            penalties[c] += depth[j, c] * 0.5 * (step[j, c] + step[j + 1, c])
    return lengths, penalties


@njit(cache=True)
def penetration_given(vertices: FloatArray, d: FloatArray, margin: float
                      ) -> tuple[FloatArray, FloatArray]:
    """Length (m) and graded penalty P (m^2) of ``(nop, 3, pop)`` sampled paths whose field
    values ``d (nop, pop)`` are already known (scenes with a seabed or meshes)."""
    nop, pop = vertices.shape[0], vertices.shape[2]
    lengths = np.zeros(pop)
    penalties = np.zeros(pop)
    step = np.zeros((nop + 1, pop))
    for j in range(1, nop):
        for c in range(pop):
            dx = vertices[j, 0, c] - vertices[j - 1, 0, c]
            dy = vertices[j, 1, c] - vertices[j - 1, 1, c]
            dz = vertices[j, 2, c] - vertices[j - 1, 2, c]
            s = math.sqrt(dx * dx + dy * dy + dz * dz)
            step[j, c] = s
            lengths[c] += s
    for j in range(nop):
        for c in range(pop):
            penalties[c] += max(0.0, margin - d[j, c]) * 0.5 * (step[j, c] + step[j + 1, c])
    return lengths, penalties
