"""The seabed of a scene as it appears in its file (the ``[terrain]`` table), and a summary.

:class:`Terrain` holds what the file says (a path, already resolved against the scene file's
folder, and the options) and the grid read from it. Equality compares what the file says, not
the arrays. It is the terrain kind's :class:`~uuvkit.scene.tables.SolidSource`;
:func:`terrain_from_table` and :func:`terrain_to_table` are its table's reader and writer
(registered in :mod:`uuvkit.scene.solids`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.scene.checks import as_path, non_negative
from uuvkit.scene.tables import (
    SolidSite,
    TableContext,
    check_table_keys,
    resolve_path,
    written_path,
)
from uuvkit.scene.terrain.field import TerrainField, TerrainGrid

#: Optional keys of ``[terrain]`` (see :class:`Terrain`).
TERRAIN_OPTIONAL = ("variable", "uncertainty", "positive", "crs")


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
        object.__setattr__(self, "file", as_path(self.file, "terrain.file"))
        for key in ("variable", "positive", "crs"):
            if getattr(self, key) is not None and not isinstance(getattr(self, key), str):
                raise SceneError("must be a string", field=f"terrain.{key}")
        object.__setattr__(self, "uncertainty", non_negative(self.uncertainty,
                                                             "terrain.uncertainty"))
        if self.grid is None:
            from uuvkit.scene.terrain.reader import read_terrain

            grid = read_terrain(self.file, self.variable, frame=self.origin,
                                positive=self.positive, crs=self.crs)
            object.__setattr__(self, "grid", grid.raised(self.uncertainty))

    @property
    def data(self) -> TerrainGrid:
        """The grid (always set after construction)."""
        assert self.grid is not None
        return self.grid

    #: Its kind in :data:`uuvkit.scene.solids.SOLIDS`.
    solid_kind = "terrain"

    @property
    def label(self) -> str:
        """How messages name it."""
        return "seabed"

    def solid_field(self, site: SolidSite) -> TerrainField:
        """The seabed's field in the scene's frame, clipped to its bounds."""
        return TerrainField(grid=self.data, frame=site.origin, lower=site.lower,
                            upper=site.upper)


def terrain_from_table(table: Mapping[str, Any], context: TableContext) -> Terrain:
    """The ``[terrain]`` table: ``file`` (relative to the scene's folder) and the options of
    :data:`TERRAIN_OPTIONAL`; a lat/lon grid needs the scene's ``[origin]``."""
    check_table_keys(table, ("file",), TERRAIN_OPTIONAL, context.field, "[terrain]")
    terrain = Terrain(file=resolve_path(table["file"], context.base, "terrain.file"),
                      variable=table.get("variable"), uncertainty=table.get("uncertainty", 0.0),
                      positive=table.get("positive"), crs=table.get("crs"),
                      origin=context.origin)
    if terrain.data.geographic and context.origin is None:
        raise SceneError("a lat/lon grid needs an [origin] table (latitude, longitude)",
                         field="terrain.file")
    return terrain


def terrain_to_table(terrain: Terrain, base: Path | None) -> dict[str, Any]:
    """The ``[terrain]`` table of :func:`terrain_from_table` (defaults left out)."""
    out: dict[str, Any] = {"file": written_path(terrain.file, base)}
    for key in TERRAIN_OPTIONAL:
        value = getattr(terrain, key)
        if value is not None and (key != "uncertainty" or value != 0.0):
            out[key] = value
    return out


def terrain_summary(grid: TerrainGrid, frame: Any, lower: Any, upper: Any) -> str:
    """Extent, depth range and resolution of a grid (one line)."""
    f = TerrainField(grid=grid, frame=frame, lower=lower, upper=upper)
    dx, dy = f.resolution()
    finite = grid.elevation[np.isfinite(grid.elevation)]
    unit = "deg" if grid.geographic else "m"
    name = ("lon", "lat") if grid.geographic else ("x", "y")
    return (f"{grid.u.size} x {grid.v.size} nodes, {name[0]} {grid.u[0]:.8g}..{grid.u[-1]:.8g} "
            f"{unit}, {name[1]} {grid.v[0]:.8g}..{grid.v[-1]:.8g} {unit}, elevation "
            f"{finite.min():.4g}..{finite.max():.4g} m, resolution {dx:.4g} x {dy:.4g} m, "
            f"slope bound {f.slope:.3g}")
