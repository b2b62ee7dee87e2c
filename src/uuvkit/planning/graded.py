"""The planning distance field and the graded collision penalty of robust mode (issue 7).

**Field.** Robust mode plans against one 1-Lipschitz signed distance that folds in the safety
margin and the search box (the scene's :class:`~uuvkit.scene.field.DistanceField`)::

    d(p) = min( D_obstacles(p) - clearance,  D_box(p) )            (m; > 0 in free water)
    D_box(p) = min_axis min(p - bounds_min, bounds_max - p)

``D_obstacles`` is :meth:`uuvkit.scene.Scene.signed_distance` (it already subtracts the scene's
own ``clearance``), so ``clearance`` here is *added* to the scene's. The margin is kept off the
box: the bounds are the operating area, a hard limit, not an obstacle to keep away from (a start
0.5 m from a bound stays feasible at any clearance). Both parts are 1-Lipschitz, so ``d`` is
too, which is what :func:`uuvkit.planning.certify.certify_curve` needs.

**Graded penalty.** The paper's eq. 66 counts colliding samples: it is flat, so an optimiser
cannot tell a path that grazes the wall from one buried in it. Robust mode measures *how deep
and how long* a curve runs inside ``d < margin``::

    P = sum_j  max(0, margin - d(f(o_j))) * (|f(o_j) - f(o_j-1)| + |f(o_j+1) - f(o_j)|) / 2

over the nop samples of eq. 65 (trapezoidal rule of the depth along the arc length: m^2). It is
exactly zero when no sample is inside the margin, positive otherwise, and grows linearly with
the depth (linear, not squared, so that its pull does not vanish at the surface).
:class:`GradedCost` is the population objective ``LP + weight * P`` (LP of eq. 63-64); with a
:class:`~uuvkit.planning.travel.TravelModel` (the time objective, issue 16) LP is replaced by the
still-water-equivalent length ``V x T`` of the same samples (m), with its own graded penalty
where the current exceeds what the vehicle can stem.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import NumericalError, ParameterError
from uuvkit.planning.cost import CHUNK
from uuvkit.planning.spline import sample_planes
from uuvkit.scene.field import Guarantee, value_and_gradient
from uuvkit.scene.scene import PackedScene, Scene
from uuvkit.scene.scene_field import SceneField

if TYPE_CHECKING:
    from uuvkit.planning.travel import TravelModel

#: Weight of the graded penalty against the length (1/m: P is in m^2, the cost in m). A
#: shortcut through an obstacle saves at most about twice its depth per unit length, so any
#: weight above ~2 already makes shortcuts lose; 50 makes them lose clearly.
PENALTY_WEIGHT = 50.0


def _finite(value: Any, name: str, *, minimum: float = 0.0) -> float:
    return validation.real(value, name, ParameterError, low=minimum)


@dataclass(frozen=True, eq=False)
class PlanningField:
    """The signed distance robust mode plans against: obstacles grown by ``clearance``, and the box.

    A :class:`~uuvkit.scene.field.DistanceField` (exact, 1-Lipschitz): the scene's own field
    (:meth:`uuvkit.scene.Scene.field`) with the extra margin, plus a gradient for the polish.

    Parameters
    ----------
    scene
        The scene (its own ``clearance`` is already part of its obstacles' distance).
    clearance
        Extra safety margin around every obstacle, m (>= 0); not applied to the bounds.
    """

    scene: Scene
    clearance: float = 0.0
    _field: SceneField = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.scene, Scene):
            raise ParameterError(f"must be a Scene, got {type(self.scene).__name__}", field="scene")
        object.__setattr__(self, "clearance", _finite(self.clearance, "clearance"))
        object.__setattr__(self, "_field", self.scene.field(clearance=self.clearance))

    @property
    def guarantee(self) -> Guarantee:
        """What the value means: that of the scene's field (exact for primitives)."""
        return self._field.guarantee

    @property
    def packed(self) -> PackedScene:
        """The field's compiled arrays (the scene's clearance raised by :attr:`clearance`)."""
        return self._field.compiled()

    def compiled(self) -> PackedScene:
        """The field's compiled arrays (:class:`uuvkit.scene.field.CompiledField`)."""
        return self._field.compiled()

    def __call__(self, points: ArrayLike) -> FloatArray:
        """d (m) at points ``(..., 3)`` -> ``(...)`` (compiled)."""
        return self._field(points)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """The same field from the numpy geometry of :mod:`uuvkit.scene` (the definition)."""
        return self._field.signed_distance(points)

    def obstacle_distance(self, points: ArrayLike) -> FloatArray:
        """Distance (m) to the nearest obstacle (scene clearance included, this one not)."""
        return self.scene.field(bounds=False)(points)

    def value_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """d ``(m,)`` and its gradient ``(m, 3)`` (central differences) at points ``(m, 3)``."""
        return value_and_gradient(self, points)


@dataclass(frozen=True, eq=False)
class GradedCost:
    """Population objective ``X (pop, 3 n) -> (pop,)``: LP (eq. 63-64) + ``weight`` x P.

    Parameters
    ----------
    field
        The planning field (scene, clearance, bounds).
    n_control_points
        n control points per candidate (point-major, as :class:`uuvkit.planning.PaperCost`).
    samples
        nop samples per path (eq. 65).
    margin
        Depth is measured below ``d = margin`` (m, >= 0): the internal margin robust mode keeps
        so that its optimum, which touches the margin, certifies at 0.
    weight
        Penalty weight, 1/m.
    travel
        None: the objective's first part is the length LP. A travel model: it is ``V x T``
        of the same samples, m (:meth:`uuvkit.planning.travel.Chords.cost`).
    """

    field: PlanningField
    n_control_points: int = 5
    samples: int = 100
    margin: float = 0.0
    weight: float = PENALTY_WEIGHT
    travel: TravelModel | None = None

    def __post_init__(self) -> None:
        validation.integer(self.n_control_points, "n_control_points", ParameterError, low=1)
        validation.integer(self.samples, "samples", ParameterError, low=2)
        object.__setattr__(self, "margin", _finite(self.margin, "margin"))
        object.__setattr__(self, "weight", _finite(self.weight, "weight"))

    @property
    def scene(self) -> Scene:
        """The field's scene."""
        return self.field.scene

    @property
    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper), each ``(3 n,)``: the scene's box repeated per control point (m)."""
        n = self.n_control_points
        return (np.tile(np.asarray(self.scene.bounds_min, dtype=np.float64), n),
                np.tile(np.asarray(self.scene.bounds_max, dtype=np.float64), n))

    def _population(self, X: ArrayLike) -> FloatArray:
        array = np.asarray(X, dtype=np.float64)
        population = array.reshape(1, -1) if array.ndim == 1 else array
        if population.ndim != 2 or population.shape[1] != 3 * self.n_control_points:
            raise ParameterError(f"must have shape (pop, {3 * self.n_control_points}), got "
                                 f"{array.shape}", field="X")
        if not np.all(np.isfinite(population)):
            raise NumericalError("candidates must be finite", field="X")
        return population

    def parts(self, X: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Sample-polyline length LP (m; with ``travel``: ``V x T``, m) and graded penalty P
        (m^2) of each candidate."""
        from uuvkit.planning.graded_kernels import length_and_penetration, penetration_given
        from uuvkit.scene.kernels import planes_field

        population = self._population(X)
        pop = population.shape[0]
        points = population.reshape(pop, self.n_control_points, 3)
        lengths, penalties = np.empty(pop), np.empty(pop)
        packed = self.field.packed
        for begin in range(0, pop, CHUNK):
            end = min(begin + CHUNK, pop)
            planes = sample_planes(points[begin:end], self.scene.start, self.scene.goal,
                                   self.samples)
            travel = (self.travel.chords(planes.transpose(2, 0, 1)).cost()
                      if self.travel is not None else None)
            if packed.solids:  # seabed, meshes: the field of the whole chunk first
                lengths[begin:end], penalties[begin:end] = penetration_given(
                    planes, planes_field(packed, planes), self.margin)
            else:
                lengths[begin:end], penalties[begin:end] = length_and_penetration(
                    planes, packed.codes, packed.params, packed.clearance, packed.lower,
                    packed.upper, self.margin)
            if travel is not None:
                lengths[begin:end] = travel
        return lengths, penalties

    def __call__(self, X: ArrayLike) -> Any:
        """``LP + weight * P`` per candidate: ``(pop, 3 n) -> (pop,)``, or ``(3 n,) -> float``."""
        lengths, penalties = self.parts(X)
        cost = lengths + self.weight * penalties
        return float(cost[0]) if np.ndim(X) == 1 else cost

    def reference_parts(self, X: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """:meth:`parts` candidate by candidate from the numpy field (slow; for tests)."""
        from uuvkit.planning.spline import path_samples

        population = self._population(X)
        points = population.reshape(population.shape[0], self.n_control_points, 3)
        samples = path_samples(points, self.scene.start, self.scene.goal, self.samples)
        steps = np.linalg.norm(np.diff(samples, axis=1), axis=2)  # (pop, nop - 1)
        lengths = steps.sum(axis=1)
        depth = np.maximum(0.0, self.margin - self.field.signed_distance(samples))  # (pop, nop)
        share = np.zeros_like(depth)
        share[:, :-1] += 0.5 * steps
        share[:, 1:] += 0.5 * steps
        return lengths, np.sum(depth * share, axis=1)
