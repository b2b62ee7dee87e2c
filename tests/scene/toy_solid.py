"""A toy solid kind for the registry test: a flat floor, solid below ``z = height``.

Everything a kind needs in one module: the compiled arrays (a NamedTuple ending in ``kind``),
its two kernels (numba, the signatures of :mod:`uuvkit.scene.solids`) and its distance field
(guarantee, numpy definition, compiled call). ``tests/scene/test_solid_registry.py`` adds it
with one :func:`uuvkit.scene.solids.register_solid` line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from uuvkit.scene.field import Guarantee

KIND = "toy-floor"


class CompiledFloor(NamedTuple):
    height: float
    kind: str = KIND


@njit(cache=False)
def floor_min(x, y, z, height, clearance, out):  # noqa: ANN001 - numba kernel
    for i in range(x.shape[0]):
        d = z[i] - height - clearance
        if d < out[i]:
            out[i] = d


@njit(cache=False)
def floor_mark(x, y, z, height, clearance, hit):  # noqa: ANN001 - numba kernel
    for i in range(x.shape[0]):
        if not hit[i]:
            hit[i] = z[i] - height < clearance


@dataclass(frozen=True, kw_only=True)
class FloorField:
    """Signed distance to the half-space below ``z = height``: exact (1-Lipschitz)."""

    height: float

    @property
    def guarantee(self) -> Guarantee:
        return Guarantee.exact()

    def signed_distance(self, points: ArrayLike) -> np.ndarray:
        return np.asarray(points, dtype=np.float64)[..., 2] - self.height

    def __call__(self, points: ArrayLike) -> np.ndarray:
        array = np.asarray(points, dtype=np.float64)
        rows = np.ascontiguousarray(array.reshape(-1, 3).T)
        out = np.full(rows.shape[1], np.inf)
        floor_min(rows[0], rows[1], rows[2], self.height, 0.0, out)
        return out.reshape(array.shape[:-1])

    def compiled(self) -> CompiledFloor:
        return CompiledFloor(height=float(self.height))
