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
from uuvkit.scene.checks import as_path
from uuvkit.scene.terrain.field import TerrainField, TerrainGrid


@dataclass(frozen=True, kw_only=True)
class Terrain:
    """The seabed: an elevation grid file (everything below its surface is solid).

    Parameters
    ----------
    file
        Path of a CF NetCDF, GeoTIFF, ESRI ASCII (.asc) or XYZ grid.
    variable
        NetCDF only: the variable (default: the only 2-D one).
    grid
        The grid (read from ``file`` when not given).
    """

    file: str
    variable: str | None = None
    grid: TerrainGrid | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "file", as_path(self.file, "terrain.file"))
        if self.variable is not None and not isinstance(self.variable, str):
            raise SceneError("must be a string", field="terrain.variable")
        if self.grid is None:
            from uuvkit.scene.terrain.reader import read_terrain

            object.__setattr__(self, "grid", read_terrain(self.file, self.variable))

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
