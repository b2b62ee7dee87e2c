"""The field of a scene: ``min(union of primitives - clearance, inside-box gap)`` with the
scene's further solids (seabed, meshes, land), each a :class:`~uuvkit.scene.field.DistanceField`.

Its numpy :meth:`SceneField.signed_distance` is the readable definition; calling the field runs
the compiled kernels of :mod:`uuvkit.scene.kernels` on its :class:`CompiledField` (same values).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError, SceneError
from uuvkit.scene.field import CompiledField, Guarantee, SolidField, box_gap, no_nan
from uuvkit.scene.primitives.index import INDEX_MIN, compile_primitives, split_indexable
from uuvkit.scene.primitives.obstacles import PARAM_WIDTH, Obstacle, as_points


def _pack(obstacles: Sequence[Obstacle]) -> tuple[NDArray[np.int64], FloatArray]:
    codes = np.array([o.packed()[0] for o in obstacles], dtype=np.int64)
    params = np.array([o.packed()[1] for o in obstacles], dtype=np.float64)
    params = params.reshape(len(obstacles), PARAM_WIDTH)
    # every derived number must be finite (an infinite cylinder's half length is the one inf):
    # a NaN parameter makes every comparison false, and the obstacle drops out of the field
    bad = np.isnan(params) | (np.isinf(params) & (np.arange(PARAM_WIDTH) != PARAM_WIDTH - 1))
    if bad.any():
        index = int(np.flatnonzero(bad.any(axis=1))[0])
        raise SceneError(f"a {obstacles[index].kind} whose packed parameters are not finite "
                         f"({params[index].tolist()})", field=f"obstacles[{index}]")
    return codes, params


@dataclass(frozen=True, kw_only=True, eq=False)
class SceneField:
    """``min(union of primitives - clearance, inside-box gap)``: the field of a scene.

    Parameters
    ----------
    obstacles
        Exact primitives (spheres, cylinders, disks, boxes).
    clearance
        Margin subtracted from the obstacles' distance, m (>= 0).
    lower, upper
        Corners of the operating box, m.
    box
        Whether the box is part of the field (default True). Without it the field is the
        obstacles' distance alone (``+inf`` with no obstacle).
    solids
        Further distance fields (a seabed :class:`~uuvkit.scene.terrain.field.TerrainField`, a
        :class:`~uuvkit.scene.mesh.field.MeshField`), each with its own guarantee and compiled
        form; the clearance is subtracted from them too.
    """

    obstacles: tuple[Obstacle, ...]
    clearance: float
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    box: bool = True
    solids: tuple[SolidField, ...] = ()
    _compiled: CompiledField = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if math.isnan(self.clearance) or self.clearance < 0.0:
            raise ParameterError(f"must be >= 0, got {self.clearance}", field="clearance")
        codes, params = _pack(self.obstacles)
        solids = tuple(solid.compiled() for solid in self.solids)
        if codes.size >= INDEX_MIN:
            # many primitives: those of finite extent go into a BVH (a solid of kind
            # "primitives"), the rest (infinite cylinders) stay in the loop
            finite, low, high = split_indexable(codes, params)
            if np.count_nonzero(finite) >= INDEX_MIN:
                solids = (compile_primitives(codes[finite], params[finite], low[finite],
                                             high[finite]), *solids)
                codes, params = codes[~finite], params[~finite]
        object.__setattr__(self, "_compiled", CompiledField(
            codes=codes, params=params, clearance=float(self.clearance),
            lower=np.asarray(self.lower, dtype=np.float64),
            upper=np.asarray(self.upper, dtype=np.float64), box=bool(self.box),
            solids=solids))

    @property
    def guarantee(self) -> Guarantee:
        """Exact for primitives and the box (every primitive's distance is exact, and so is
        the inside-box gap); with solids, the union of their guarantees."""
        guarantee = Guarantee.exact()
        for solid in self.solids:
            guarantee = guarantee.union(solid.guarantee)
        return guarantee

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """The field (m) at points ``(..., 3)`` -> ``(...)`` (numpy; the readable definition)."""
        array = as_points(points)
        distance = np.full(array.shape[:-1], math.inf)
        for obstacle in self.obstacles:
            distance = np.minimum(distance, obstacle.signed_distance(array))
        for solid in self.solids:
            distance = np.minimum(distance, solid.signed_distance(array))
        distance = distance - self.clearance
        if self.box:
            distance = np.minimum(distance, box_gap(array, self.lower, self.upper))
        return no_nan(distance, array)

    def __call__(self, points: ArrayLike) -> FloatArray:
        """The field at points ``(..., 3)`` through the compiled kernel (same values)."""
        from uuvkit.scene.kernels import field_distance

        return no_nan(field_distance(self._compiled, points), points)

    def compiled(self) -> CompiledField:
        """The arrays of :class:`CompiledField` (shared, read them only)."""
        return self._compiled

    def with_clearance(self, extra: float) -> SceneField:
        """The same field with ``extra`` (m, >= 0) more margin around every obstacle."""
        return SceneField(obstacles=self.obstacles, clearance=self.clearance + float(extra),
                          lower=self.lower, upper=self.upper, box=self.box, solids=self.solids)
