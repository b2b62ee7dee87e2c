"""A mesh obstacle of a scene as it appears in its file (an ``[[obstacles]]`` entry of
``type = "mesh"``), and its field.

:class:`MeshObstacle` holds what the file says (a path, already resolved against the scene
file's folder, and the placement) and the mesh read from it. Equality compares what the file
says, not the arrays. It is the mesh kind's :class:`~uuvkit.scene.tables.SolidSource`;
:func:`mesh_from_table` and :func:`mesh_to_table` read and write its ``[[obstacles]]`` entry
(registered in :mod:`uuvkit.scene.solids`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.scene.checks import Vector3, as_path, as_vector3, positive
from uuvkit.scene.mesh.field import Mesh, MeshField, check_closed, transform
from uuvkit.scene.tables import (
    SolidSite,
    TableContext,
    check_table_keys,
    resolve_path,
    written_path,
)

_MESH_REQUIRED = ("type", "file")
_MESH_OPTIONAL = ("translate", "rotate_deg", "scale")


@dataclass(frozen=True, kw_only=True)
class MeshObstacle:
    """Closed bodies from a mesh file, placed by ``translate + R(rotate_deg) (scale v)``.

    Parameters
    ----------
    file
        STL (ASCII or binary), OBJ or PLY, local frame, metres.
    translate
        m, default 0.
    rotate_deg
        ``[roll, pitch, yaw]`` degrees, applied Z-Y-X (R = Rz(yaw) Ry(pitch) Rx(roll)).
    scale
        > 0, default 1.
    mesh
        The placed, checked mesh (read from ``file`` when not given).
    """

    file: str
    translate: Vector3 = (0.0, 0.0, 0.0)
    rotate_deg: Vector3 = (0.0, 0.0, 0.0)
    scale: float = 1.0
    mesh: Mesh | None = field(default=None, compare=False, repr=False)

    kind = "mesh"
    #: Its kind in :data:`uuvkit.scene.solids.SOLIDS`.
    solid_kind = "mesh"

    def __post_init__(self) -> None:
        object.__setattr__(self, "file", as_path(self.file, "file"))
        object.__setattr__(self, "translate", as_vector3(self.translate, "translate"))
        object.__setattr__(self, "rotate_deg", as_vector3(self.rotate_deg, "rotate_deg"))
        object.__setattr__(self, "scale", positive(self.scale, "scale"))
        if self.mesh is None:
            from uuvkit.scene.mesh.reader import read_mesh

            raw = read_mesh(self.file)
            placed = Mesh(vertices=transform(raw.vertices, translate=self.translate,
                                             rotate_deg=self.rotate_deg, scale=self.scale),
                          triangles=raw.triangles, name=raw.name)
            try:
                object.__setattr__(self, "mesh", check_closed(placed))
            except SceneError as exc:
                raise SceneError(f"{exc.problem}", field="file") from None

    @property
    def data(self) -> Mesh:
        """The placed mesh (always set after construction)."""
        assert self.mesh is not None
        return self.mesh

    @cached_property
    def distance_field(self) -> MeshField:
        """The exact distance field of the bodies (BVH built once)."""
        return MeshField(mesh=self.data)

    @property
    def label(self) -> str:
        """How messages name it."""
        return f"mesh {self.file}"

    def solid_field(self, site: SolidSite) -> MeshField:
        """Its field (the mesh is placed already: the site does not enter)."""
        return self.distance_field

    def summary(self) -> str:
        """Triangle count and bounding box, one line."""
        lo, hi = self.data.bounding_box
        fmt = ", ".join
        return (f"{self.data.triangles.shape[0]} triangles, {len(self.data.bodies())} body(ies), "
                f"box [{fmt(f'{v:.6g}' for v in lo)}] .. [{fmt(f'{v:.6g}' for v in hi)}] m")


#: A mesh this many times larger than the bounds, that would fit them at 1/1000, is refused as
#: probably in millimetres.
MILLIMETRE_RATIO = 50.0


def check_mesh_units(mesh: MeshObstacle, lower: Any, upper: Any, field: str) -> None:
    """Refuse a mesh that looks like millimetres read as metres (far larger than the bounds,
    their size at 1/1000) and warn about one wholly outside the bounds, naming the key that
    fixes it. Bounds that are not three numbers each are left to the scene's own check."""
    import warnings

    try:
        lo_b, hi_b = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
    except (TypeError, ValueError):
        return
    if lo_b.shape != (3,) or hi_b.shape != (3,) or not np.all(np.isfinite(hi_b - lo_b)):
        return
    lo, hi = mesh.data.bounding_box
    size, room = float(np.max(hi - lo)), float(np.max(hi_b - lo_b))
    if room > 0 and size > MILLIMETRE_RATIO * room and size / 1000.0 <= 2.0 * room:
        suggest = mesh.scale / 1000.0
        raise SceneError(f"{Path(mesh.file).name} spans {size:.6g} m, {size / room:.0f} x the "
                         f"bounds: millimetres read as metres? set scale = {suggest:g}",
                         field=f"{field}.scale")
    if np.any(lo > hi_b) or np.any(hi < lo_b):
        fmt = ", ".join
        warnings.warn(f"{field}: {Path(mesh.file).name} lies wholly outside the bounds (box "
                      f"[{fmt(f'{v:.6g}' for v in lo)}] .. [{fmt(f'{v:.6g}' for v in hi)}] m): "
                      "check translate, and scale (units)", UserWarning, stacklevel=2)


def mesh_from_table(table: Mapping[str, Any], context: TableContext) -> MeshObstacle:
    """One ``type = "mesh"`` obstacle entry (file relative to the scene's folder), its units
    checked against the scene's bounds (:func:`check_mesh_units`)."""
    check_table_keys(table, _MESH_REQUIRED, _MESH_OPTIONAL, context.field, "a mesh")
    try:
        mesh = MeshObstacle(file=resolve_path(table["file"], context.base, "file"),
                            **{k: table[k] for k in _MESH_OPTIONAL if k in table})
    except SceneError as exc:
        raise exc.with_prefix(context.field) from None
    check_mesh_units(mesh, context.bounds_min, context.bounds_max, context.field)
    return mesh


def mesh_to_table(mesh: MeshObstacle, base: Path | None) -> dict[str, Any]:
    """The entry of :func:`mesh_from_table` without its ``type`` (defaults left out)."""
    entry: dict[str, Any] = {"file": written_path(mesh.file, base)}
    if mesh.translate != (0.0, 0.0, 0.0):
        entry["translate"] = list(mesh.translate)
    if mesh.rotate_deg != (0.0, 0.0, 0.0):
        entry["rotate_deg"] = list(mesh.rotate_deg)
    if mesh.scale != 1.0:
        entry["scale"] = mesh.scale
    return entry
