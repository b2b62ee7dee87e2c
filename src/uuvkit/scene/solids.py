"""The registry of solid kinds: what the compiled field does with each kind of solid.

A solid (a seabed grid, a mesh, the land of a current grid, the indexed primitives of a large
scene) is a distance field whose :meth:`compiled` form is a ``NamedTuple`` of arrays ending in
its ``kind``. The compiled field (:mod:`uuvkit.scene.kernels`) looks the kind up here for its
two kernels and the order of the collision pass; an unknown kind raises
:class:`~uuvkit.errors.UnknownKindError` (it is never taken for another kind). A new kind is
its own folder (definition, reader, compiled arrays, kernels; its 3-D view is looked up by kind
in :mod:`uuvkit.report.solid_views`) plus one :func:`register_solid` line below or in its
user's code (docs/DEVELOPING.md, "Adding a solid kind"). A kind a scene file names also gives
its :class:`~uuvkit.scene.tables.SceneTable` (key, reader, writer): the scene file's reader and
writer find it here (:func:`scene_tables`).

Kernel signatures (numba, over contiguous coordinate rows of one batch of points)::

    distance(x, y, z, *arrays, clearance, out)   # out[i] = min(out[i], value(p_i) - clearance)
    collision(x, y, z, *arrays, clearance, hit)  # hit[i] |= value(p_i) < clearance (skip hits)

where ``arrays`` are the compiled tuple's fields without ``kind``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from uuvkit.errors import UnknownKindError
from uuvkit.registry import Registry, load
from uuvkit.scene.field import CompiledSolid
from uuvkit.scene.tables import SceneTable

Kernel = Callable[..., None]


@dataclass(frozen=True, kw_only=True)
class SolidKind:
    """One kind of solid for the compiled field.

    Attributes
    ----------
    compiled
        Its compiled ``NamedTuple`` class (last field ``kind``), or ``"module:Class"`` naming
        it (imported on first use: the registry itself imports nothing).
    distance, collision
        Its distance and collision kernels (module docstring), or ``"module:function"``
        strings naming them.
    order
        Its place in the collision pass, cheapest first (points already hit skip the later
        kinds); ties keep the scene's order.
    table
        How a scene file holds it (None: no scene file names it, as the land of a current
        grid, which ``[current]`` brings).
    """

    compiled: str | type
    distance: str | Kernel
    collision: str | Kernel
    order: int
    table: SceneTable | None = None

    def compiled_type(self) -> type:
        """The compiled ``NamedTuple`` class (imported on first use)."""
        return _resolve(self.compiled)  # type: ignore[no-any-return]

    def kernels(self) -> tuple[Kernel, Kernel]:
        """The (distance, collision) kernels (imported, and so compiled, on first use)."""
        return _resolve(self.distance), _resolve(self.collision)


def _resolve(entry: Any) -> Any:
    return load(entry) if isinstance(entry, str) else entry


#: The solid kinds by name (``compiled.kind``).
SOLIDS: Registry[SolidKind] = Registry("solid kind")


def register_solid(name: str, kind: SolidKind, *, replace: bool = False) -> SolidKind:
    """Add a solid kind under ``name`` (the ``kind`` its compiled tuple and its sources carry);
    its table's key must be free (``UnknownKindError`` otherwise)."""
    if kind.table is not None:
        _check_table(name, kind.table)
    return SOLIDS.register(name, kind, replace=replace)


def _check_table(name: str, table: SceneTable) -> None:
    taken = {(t.key, t.in_obstacles): other for other, t in _tables() if other != name}
    owner = taken.get((table.key, table.in_obstacles))
    if owner is not None or (not table.in_obstacles and table.key in RESERVED_KEYS):
        raise UnknownKindError(f"solid kind {name!r}: table key {table.key!r} is taken by "
                               f"{owner or 'the scene itself'}", field="table")


#: The keys of a scene file that are not solid tables (``docs/scenes.md``).
RESERVED_KEYS = ("name", "description", "start", "goal", "clearance", "bounds", "origin",
                 "current", "obstacles")


def _tables() -> list[tuple[str, SceneTable]]:
    """(kind name, table) of the kinds with a table, in registration order."""
    kinds = [(name, SOLIDS.get(name).table) for name in SOLIDS]
    return [(name, table) for name, table in kinds if table is not None]


def scene_tables() -> tuple[SceneTable, ...]:
    """The tables of the kinds a scene file can name, in registration order."""
    return tuple(table for _, table in _tables())


def obstacle_table(kind: object) -> SceneTable | None:
    """The table of the solid kind whose ``[[obstacles]]`` entries have ``type = kind``, or
    None (a primitive type, or unknown: the primitives' reader says which)."""
    return next((t for t in scene_tables() if t.in_obstacles and t.key == kind), None)


def is_solid_entry(obstacle: object) -> bool:
    """True for an ``[[obstacles]]`` entry of a solid kind (a mesh), not a primitive."""
    return isinstance(obstacle, Mapping) and obstacle_table(obstacle.get("type")) is not None


register_solid("terrain", SolidKind(
    compiled="uuvkit.scene.terrain.field:CompiledTerrain",
    distance="uuvkit.scene.terrain.kernels:terrain_min",
    collision="uuvkit.scene.terrain.kernels:terrain_mark", order=0,
    table=SceneTable(key="terrain", read="uuvkit.scene.terrain.solid:terrain_from_table",
                     write="uuvkit.scene.terrain.solid:terrain_to_table", slot="terrain")))
register_solid("land", SolidKind(
    compiled="uuvkit.scene.land.field:CompiledLand",
    distance="uuvkit.scene.land.kernels:land_min",
    collision="uuvkit.scene.land.kernels:land_mark", order=1))
register_solid("primitives", SolidKind(
    compiled="uuvkit.scene.primitives.index:CompiledPrimitives",
    distance="uuvkit.scene.primitives.kernels:primitives_min",
    collision="uuvkit.scene.primitives.kernels:primitives_mark", order=2))
register_solid("mesh", SolidKind(
    compiled="uuvkit.scene.mesh.field:CompiledMesh",
    distance="uuvkit.scene.mesh.kernels:mesh_min",
    collision="uuvkit.scene.mesh.kernels:mesh_mark", order=3,
    table=SceneTable(key="mesh", read="uuvkit.scene.mesh.solid:mesh_from_table",
                     write="uuvkit.scene.mesh.solid:mesh_to_table", many=True,
                     in_obstacles=True, slot="meshes")))


def solid_kind(solid: CompiledSolid) -> SolidKind:
    """The registered kind of a compiled solid; an ``UnknownKindError`` for an unknown kind or
    for arrays of another kind's type."""
    kind = SOLIDS.get(solid.kind)
    if not isinstance(solid, kind.compiled_type()):
        raise UnknownKindError(f"a compiled solid of kind {solid.kind!r} must be a "
                               f"{kind.compiled_type().__name__}, got "
                               f"{type(solid).__name__}", field="kind")
    return kind


def kernel_arguments(solid: CompiledSolid) -> tuple[Any, ...]:
    """The arrays a kind's kernels take: the compiled tuple without its ``kind``."""
    return tuple(solid)[:-1]
