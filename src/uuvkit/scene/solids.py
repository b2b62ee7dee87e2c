"""The seabed and mesh obstacles of a scene as they appear in its file, and their fields.

:class:`Terrain` (the ``[terrain]`` table) and :class:`MeshObstacle` (an ``[[obstacles]]``
entry of ``type = "mesh"``) hold what the file says (a path, already resolved against the
scene file's folder, and the options) and the data read from it. Equality compares what the
file says, not the arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.scene.checks import Vector3, as_vector3, non_negative, positive
from uuvkit.scene.mesh import Mesh, MeshField, check_closed, transform
from uuvkit.scene.terrain import TerrainGrid


def _path(value: Any, field_name: str) -> str:
    if isinstance(value, Path):
        return str(value)
    if not isinstance(value, str) or not value.strip() or "\n" in value:
        raise SceneError("must be a file path (a non-empty string)", field=field_name)
    return value


@dataclass(frozen=True, kw_only=True)
class Terrain:
    """The seabed: an elevation grid file (everything below its surface is solid).

    Parameters
    ----------
    file
        Path of a CF NetCDF, GeoTIFF, BAG, ESRI ASCII (.asc) or XYZ grid.
    variable
        NetCDF only: the variable (default: the only 2-D one).
    uncertainty
        K >= 0: plan and certify against the seabed raised by K times each node's vertical
        uncertainty (a BAG's uncertainty layer; NaN uncertainty inside the bounds is refused).
    positive
        ``"up"`` (elevations) or ``"down"`` (depths), for files that do not say (CF
        ``positive``); default up.
    crs
        The grid's CRS (``"EPSG:32632"``, WKT) for files that carry none; a projected one is
        resampled onto the local frame.
    origin
        The scene's local frame (places a projected grid).
    grid
        The grid (read from ``file`` when not given; raised by the uncertainty).
    """

    file: str
    variable: str | None = None
    uncertainty: float = 0.0
    positive: str | None = None
    crs: str | None = None
    origin: Any = field(default=None, compare=False, repr=False)
    grid: TerrainGrid | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "file", _path(self.file, "terrain.file"))
        for key in ("variable", "positive", "crs"):
            if getattr(self, key) is not None and not isinstance(getattr(self, key), str):
                raise SceneError("must be a string", field=f"terrain.{key}")
        object.__setattr__(self, "uncertainty", non_negative(self.uncertainty,
                                                             "terrain.uncertainty"))
        if self.grid is None:
            from uuvkit.scene.readers import read_terrain

            grid = read_terrain(self.file, self.variable, frame=self.origin,
                                positive=self.positive, crs=self.crs)
            object.__setattr__(self, "grid", grid.raised(self.uncertainty))

    @property
    def data(self) -> TerrainGrid:
        """The grid (always set after construction)."""
        assert self.grid is not None
        return self.grid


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

    def __post_init__(self) -> None:
        object.__setattr__(self, "file", _path(self.file, "file"))
        object.__setattr__(self, "translate", as_vector3(self.translate, "translate"))
        object.__setattr__(self, "rotate_deg", as_vector3(self.rotate_deg, "rotate_deg"))
        object.__setattr__(self, "scale", positive(self.scale, "scale"))
        if self.mesh is None:
            from uuvkit.scene.readers import read_mesh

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


def terrain_summary(grid: TerrainGrid, frame: Any, lower: Any, upper: Any) -> str:
    """Extent, depth range and resolution of a grid (one line)."""
    from uuvkit.scene.terrain import TerrainField

    f = TerrainField(grid=grid, frame=frame, lower=lower, upper=upper)
    dx, dy = f.resolution()
    finite = grid.elevation[np.isfinite(grid.elevation)]
    unit = "deg" if grid.geographic else "m"
    name = ("lon", "lat") if grid.geographic else ("x", "y")
    return (f"{grid.u.size} x {grid.v.size} nodes, {name[0]} {grid.u[0]:.8g}..{grid.u[-1]:.8g} "
            f"{unit}, {name[1]} {grid.v[0]:.8g}..{grid.v[-1]:.8g} {unit}, elevation "
            f"{finite.min():.4g}..{finite.max():.4g} m, resolution {dx:.4g} x {dy:.4g} m, "
            f"slope bound {f.slope:.3g}" + ("" if math.isfinite(f.slope) else ""))
