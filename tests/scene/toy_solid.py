"""A toy solid kind for the registry tests: a flat floor, solid below ``z = height``.

Everything a kind needs in one module: the compiled arrays (a NamedTuple ending in ``kind``),
its two kernels (numba, the signatures of :mod:`uuvkit.scene.solids`), its distance field
(guarantee, numpy definition, compiled call), its source in a scene (:class:`ToyFloor`, the
``[toy_floor]`` table: reader and writer) and its 3-D view. ``tests/scene/test_solid_registry.py``
and ``tests/scene/test_solid_scene_file.py`` add it with one
:func:`uuvkit.scene.solids.register_solid` line (and, optionally, its own view with one
:func:`uuvkit.report.solid_views.register_solid_view` line).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from uuvkit.scene.checks import as_float
from uuvkit.scene.field import Guarantee
from uuvkit.scene.tables import SceneTable, SolidSite, TableContext, check_table_keys

KIND = "toy-floor"
TABLE = "toy_floor"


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


@dataclass(frozen=True, kw_only=True)
class ToyFloor:
    """The floor as a scene holds it (the ``[toy_floor]`` table): its height, m."""

    height: float
    solid_kind = KIND

    def __post_init__(self) -> None:
        object.__setattr__(self, "height", as_float(self.height, f"{TABLE}.height"))

    @property
    def label(self) -> str:
        return "toy floor"

    def solid_field(self, site: SolidSite) -> FloorField:
        return FloorField(height=self.height)


def floor_from_table(table: Mapping[str, Any], context: TableContext) -> ToyFloor:
    check_table_keys(table, ("height",), (), context.field, f"[{TABLE}]")
    return ToyFloor(height=table["height"])


def floor_to_table(floor: ToyFloor, base: Path | None) -> dict[str, Any]:
    return {"height": floor.height}


def floor_traces(go: Any, source: ToyFloor, solid: FloorField, lower: Any, upper: Any
                 ) -> list[Any]:
    """The floor as a flat square over the bounds."""
    x, y = [lower[0], upper[0]], [lower[1], upper[1]]
    return [go.Surface(x=x, y=y, z=[[source.height] * 2] * 2, name=source.label,
                       showscale=False)]


#: The floor's table in a scene file.
FLOOR_TABLE = SceneTable(key=TABLE, read=floor_from_table, write=floor_to_table)
