"""The seabed of a scene as it appears in its file (the ``[terrain]`` table), and a summary.

:class:`Terrain` holds what the file says (a path, already resolved against the scene file's
folder, and the options) and the grid read from it. Equality compares what the file says, not
the arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.scene.checks import as_path, non_negative
from uuvkit.scene.terrain.field import TerrainField, TerrainGrid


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
            f"slope bound {f.slope:.3g}" + ("" if math.isfinite(f.slope) else ""))
