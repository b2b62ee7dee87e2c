"""The paper's path cost (eq. 63-67), evaluated for a whole population per call.

A candidate is the flat vector of its n control points, **point-major**::

    x = [x_1, y_1, z_1, x_2, y_2, z_2, ..., x_n, y_n, z_n]       (m), length 3 n

so ``x.reshape(n, 3)`` are the points. Its path is the not-a-knot spline through start, the
points and goal (eq. 59-61, :mod:`uuvkit.planning.spline`), sampled at nop uniform parameters
(eq. 65). The cost is::

    LP   = sum_{j=2..nop} |f(o_j) - f(o_{j-1})|                         eq. 63-64
    CF_j = OF(f(o_j)) in {0, 1}                                         eq. 62, 66
    PF   = 0 if sum CF_j = 0 else 1e10 + sum CF_j^2                     eq. 66
    cost = LP + PF                                                      eq. 67

(eq. 66's "i = 1, 2, ..., 5" is a typo for the nop samples). OF counts a sample outside the
scene's bounds as a collision too (:meth:`uuvkit.scene.Scene.collides`).

Speed: the samples of a chunk of candidates are one BLAS product with the cached spline matrix;
one numba kernel (:func:`uuvkit.scene.kernels.polyline_length_and_collisions`) then sums the
lengths and counts the colliding samples over the packed scene. Both run in one compiled call
per chunk (:func:`uuvkit.planning.cost_kernels.paper_parts`). :meth:`PaperCost.reference`
is the plain per-candidate definition (scipy ``CubicSpline`` + numpy geometry), for tests and
benchmarks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.arrays import FloatArray
from uuvkit.errors import NumericalError, ParameterError
from uuvkit.planning.spline import (
    SplinePath,
    knot_planes,
    sample_matrix,
    sample_parameters,
)
from uuvkit.scene.scene import PackedScene, Scene

#: Collision penalty base of eq. 66.
COLLISION_PENALTY = 1e10
#: Candidates sampled per matrix product: keeps the (nop, chunk, 3) samples in cache.
CHUNK = 256


@dataclass(frozen=True, eq=False)
class PaperCost:
    """The cost of eq. 63-67 as a population objective ``X (pop, 3 n) -> (pop,)``.

    Parameters
    ----------
    scene
        Start, goal, bounds and obstacles.
    n_control_points
        Control points n per path (the paper's 5), >= 1.
    samples
        Samples nop per path (eq. 65; the paper's default 100), >= 2.
    """

    scene: Scene
    n_control_points: int = 5
    samples: int = 100
    _packed: PackedScene = field(init=False, repr=False)
    _matrix: FloatArray = field(init=False, repr=False)
    _start: FloatArray = field(init=False, repr=False)
    _goal: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.scene, Scene):
            raise ParameterError(f"must be a Scene, got {type(self.scene).__name__}", field="scene")
        n = self.n_control_points
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ParameterError(f"must be an integer >= 1, got {n!r}", field="n_control_points")
        sample_parameters(self.samples)  # validates samples
        object.__setattr__(self, "n_control_points", int(n))
        object.__setattr__(self, "samples", int(self.samples))
        object.__setattr__(self, "_packed", self.scene.packed())
        # made once here (the scene checked its ends), so that a call goes straight to the
        # product of knot_planes
        object.__setattr__(self, "_matrix", sample_matrix(int(n) + 2, self.samples))
        object.__setattr__(self, "_start", np.array(self.scene.start, dtype=np.float64))
        object.__setattr__(self, "_goal", np.array(self.scene.goal, dtype=np.float64))

    @property
    def dimension(self) -> int:
        """Number of variables, 3 n."""
        return 3 * self.n_control_points

    @property
    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper), each ``(3 n,)``: the scene's bounds repeated per control point (m)."""
        n = self.n_control_points
        lower = np.tile(np.asarray(self.scene.bounds_min, dtype=np.float64), n)
        upper = np.tile(np.asarray(self.scene.bounds_max, dtype=np.float64), n)
        return lower, upper

    def knots(self, x: ArrayLike) -> FloatArray:
        """Knots ``(n + 2, 3)`` (m) of one candidate ``x (3 n,)``: start, its points, goal."""
        if np.ndim(x) != 1:
            raise ParameterError(f"must be one candidate (3 n,), got {np.shape(x)}", field="x")
        points = self._population(x)[0].reshape(self.n_control_points, 3)
        return np.vstack([self.scene.start, points, self.scene.goal])

    def decode(self, x: ArrayLike) -> SplinePath:
        """The spline path of one candidate ``x (3 n,)``."""
        return SplinePath(self.knots(x))

    def _population(self, X: ArrayLike) -> FloatArray:
        array = np.asarray(X, dtype=np.float64)
        population = array.reshape(1, -1) if array.ndim == 1 else array
        if population.ndim != 2 or population.shape[1] != self.dimension:
            raise ParameterError(
                f"must have shape (pop, {self.dimension}) for {self.n_control_points} control "
                f"points, got {array.shape}",
                field="X",
            )
        if not np.all(np.isfinite(population)):
            rows = np.flatnonzero(~np.all(np.isfinite(population), axis=1))
            raise NumericalError(
                f"candidates must be finite; rows {rows[:5].tolist()} are not", field="X"
            )
        return population

    def parts(self, X: ArrayLike) -> tuple[FloatArray, NDArray[np.int64]]:
        """Sample-polyline length LP (m) and number of colliding samples of each candidate.

        ``X (pop, 3 n)`` (or one candidate ``(3 n,)``) -> ``(lengths (pop,), counts (pop,))``.
        """
        population = self._population(X)
        pop = population.shape[0]
        points = population.reshape(pop, self.n_control_points, 3)
        # chunks of CHUNK candidates (an empty population is one empty chunk)
        chunks = [self._chunk_parts(points[begin:begin + CHUNK])
                  for begin in range(0, max(pop, 1), CHUNK)]
        if len(chunks) == 1:
            return chunks[0]
        return (np.concatenate([lengths for lengths, _ in chunks]),
                np.concatenate([counts for _, counts in chunks]))

    def _chunk_parts(self, points: FloatArray) -> tuple[FloatArray, NDArray[np.int64]]:
        packed = self._packed
        if packed.solids:  # seabed, meshes: one kernel per kind over the whole chunk
            from uuvkit.scene.kernels import planes_hits, polyline_lengths

            vertices = knot_planes(self._matrix, points, self._start, self._goal)
            counts: NDArray[np.int64] = planes_hits(packed, vertices).sum(axis=0)
            return polyline_lengths(vertices), counts
        from uuvkit.planning.cost_kernels import paper_parts

        lengths, counts = paper_parts(
            np.ascontiguousarray(points), self._matrix, self._start, self._goal, packed.codes,
            packed.params, packed.clearance, packed.lower, packed.upper,
        )
        return lengths, counts

    def __call__(self, X: ArrayLike) -> Any:
        """Cost (eq. 67) of each candidate: ``(pop, 3 n) -> (pop,)``, or ``(3 n,) -> float``."""
        lengths, counts = self.parts(X)
        cost = lengths + np.where(counts > 0, COLLISION_PENALTY + counts, 0.0)  # eq. 66-67
        return float(cost[0]) if np.ndim(X) == 1 else cost

    def reference(self, X: ArrayLike) -> Any:
        """The same cost, candidate by candidate, straight from eq. 59-67 (slow; for tests).

        A scipy ``CubicSpline(bc_type="not-a-knot")`` per candidate (what MATLAB's ``spline``
        is) and the numpy geometry of :meth:`Scene.collides`.
        """
        from scipy.interpolate import CubicSpline

        population = self._population(X)
        knots_at = np.linspace(0.0, 1.0, self.n_control_points + 2)  # eq. 61
        o = sample_parameters(self.samples)  # eq. 65
        start, goal = np.asarray(self.scene.start), np.asarray(self.scene.goal)
        out = np.empty(population.shape[0])
        for row, x in enumerate(population):
            knots = np.vstack([start, x.reshape(-1, 3), goal])
            f = CubicSpline(knots_at, knots, bc_type="not-a-knot")(o)  # eq. 60
            lp = np.sum(np.linalg.norm(np.diff(f, axis=0), axis=1))  # eq. 63-64
            cf = self.scene.collides(f).astype(np.float64)  # eq. 62, 66
            pf = 0.0 if cf.sum() == 0 else COLLISION_PENALTY + np.sum(cf**2)  # eq. 66
            out[row] = lp + pf  # eq. 67
        return float(out[0]) if np.ndim(X) == 1 else out
