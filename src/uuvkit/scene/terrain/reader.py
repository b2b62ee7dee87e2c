"""Readers of seabed grids (CF NetCDF, GeoTIFF, ESRI ASCII, XYZ).

Every problem raises one :class:`~uuvkit.errors.SceneError` line naming the file (the scene
loader puts the scene file and the field in front). Files larger than
:data:`uuvkit.scene.files.MAX_FILE_BYTES` are refused before they are read. The heavy libraries
(xarray, rioxarray) are imported on first use.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.scene.files import (
    check_declared_size,
    check_file,
    check_grid_size,
    one_line,
    open_netcdf,
)
from uuvkit.scene.terrain.field import MAX_GRID_NODES, TerrainGrid

#: File name endings of each terrain format.
TERRAIN_FORMATS = {".nc": "netcdf", ".nc4": "netcdf", ".cdf": "netcdf", ".tif": "geotiff",
                   ".tiff": "geotiff", ".asc": "esri-ascii", ".xyz": "xyz"}

def _ascending(u: np.ndarray, v: np.ndarray, values: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axes in increasing order (rows of ``values`` follow v, columns follow u)."""
    if u.size > 1 and u[1] < u[0]:
        u, values = u[::-1], values[:, ::-1]
    if v.size > 1 and v[1] < v[0]:
        v, values = v[::-1], values[::-1]
    return u, v, values


def read_terrain(path: str | os.PathLike[str], variable: str | None = None,
                 field: str = "terrain.file") -> TerrainGrid:
    """Read an elevation grid; the format follows the file name's ending."""
    path = Path(path)
    check_file(path, field)
    kind = TERRAIN_FORMATS.get(path.suffix.lower())
    if kind is None:
        known = ", ".join(TERRAIN_FORMATS)
        raise SceneError(f"unknown terrain format {path.suffix!r}; known: {known}", field=field)
    if variable is not None and kind != "netcdf":
        raise SceneError("only NetCDF grids take a variable", field="terrain.variable")
    try:
        reader = {"netcdf": _read_netcdf, "geotiff": _read_geotiff,
                  "esri-ascii": _read_ascii, "xyz": _read_xyz}[kind]
        u, v, values, geographic = reader(path, variable)
        u, v, values = _ascending(np.asarray(u, dtype=np.float64),
                                  np.asarray(v, dtype=np.float64),
                                  np.asarray(values, dtype=np.float64))
        return TerrainGrid(u=u, v=v, elevation=values, geographic=geographic, name=path.name)
    except SceneError as exc:
        if exc.field in (path.name, None):
            exc.field = field
        if path.name not in exc.problem:  # the scene names its own file: say the grid's too
            exc.problem = f"{path.name}: {exc.problem}"
        exc.args = (exc.message,)
        raise
    except (OSError, ValueError, KeyError, IndexError, TypeError, RuntimeError) as exc:
        raise SceneError(f"cannot read {path.name!r} as {kind}: {one_line(exc)}",
                         field=field) from None


def _read_netcdf(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool]:
    check_declared_size(path, MAX_GRID_NODES, "grid nodes")
    with open_netcdf(path) as data:
        names = [n for n, a in data.data_vars.items() if a.ndim == 2]
        if variable is None:
            if len(names) != 1:
                raise SceneError(f"{len(names)} 2-D variables ({', '.join(map(str, names))}); "
                                 "name one with variable =", field="terrain.variable")
            variable = str(names[0])
        if variable not in data.data_vars:
            raise SceneError(f"no variable {variable!r} in {path.name}; 2-D variables: "
                             f"{', '.join(map(str, names))}", field="terrain.variable")
        array = data[variable]
        check_grid_size(tuple(array.shape), path.name, MAX_GRID_NODES)
        dims = [str(d) for d in array.dims]
        lat = next((d for d in dims if d.lower() in ("lat", "latitude")), None)
        lon = next((d for d in dims if d.lower() in ("lon", "longitude")), None)
        if lat and lon:
            array = array.transpose(lat, lon)
            return (array[lon].values, array[lat].values, array.values, True)
        if "x" in dims and "y" in dims:
            array = array.transpose("y", "x")
            return array["x"].values, array["y"].values, array.values, False
        raise SceneError(f"variable {variable!r} has dimensions {dims}; need lat/lon "
                         "(latitude/longitude) or x/y", field="terrain.variable")


def _read_geotiff(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool]:
    import rioxarray

    array: Any = rioxarray.open_rasterio(path, masked=True)
    try:
        crs = array.rio.crs
        geographic = bool(crs is not None and crs.is_geographic)
        if crs is not None and not geographic and crs.is_projected:
            raise SceneError(f"projected CRS {crs.to_string()} is not supported: give the grid "
                             "in lat/lon (EPSG:4326) or in local metres (no CRS)",
                             field="terrain.file")
        band = array.isel(band=0)
        check_grid_size(tuple(band.shape), path.name, MAX_GRID_NODES)
        return band["x"].values, band["y"].values, band.values, geographic
    finally:
        array.close()


def _read_ascii(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool]:
    header: dict[str, float] = {}
    with open(path, encoding="ascii", errors="strict") as handle:
        lines = 0
        while lines < 7:
            position = handle.tell()
            line = handle.readline()
            parts = line.split()
            if len(parts) != 2 or not parts[0][0].isalpha():
                handle.seek(position)
                break
            header[parts[0].lower()] = float(parts[1])
            lines += 1
        ncols, nrows, cell = _ascii_header(header, path.name)
        rest = np.loadtxt(handle, dtype=np.float64, ndmin=2)
    if rest.shape != (nrows, ncols):
        raise SceneError(f"ESRI ASCII data is {rest.shape[0]} x {rest.shape[1]}, the header "
                         f"says {nrows} x {ncols}", field="terrain.file")
    if "xllcorner" in header and "yllcorner" in header:
        # values at cell centres; the first data row is the northern edge (as GDAL reads it)
        x = header["xllcorner"] + (np.arange(ncols) + 0.5) * cell
        y = header["yllcorner"] + (nrows - np.arange(nrows) - 0.5) * cell
    elif "xllcenter" in header and "yllcenter" in header:
        x = header["xllcenter"] + np.arange(ncols) * cell
        y = header["yllcenter"] + (nrows - 1 - np.arange(nrows)) * cell
    else:
        raise SceneError("ESRI ASCII header needs xllcorner/yllcorner or xllcenter/yllcenter",
                         field="terrain.file")
    if "nodata_value" in header:
        rest[rest == header["nodata_value"]] = np.nan
    return x, y, rest, False


def _ascii_header(header: dict[str, float], name: str) -> tuple[int, int, float]:
    """ncols, nrows, cellsize of an ESRI ASCII header, checked before the data is read."""
    for key in ("ncols", "nrows", "cellsize"):
        if key not in header:
            raise SceneError(f"ESRI ASCII header has no {key}", field="terrain.file")
    for key in ("ncols", "nrows"):
        value = header[key]
        if not (np.isfinite(value) and value == int(value) and value >= 2):
            raise SceneError(f"ESRI ASCII header: {key} must be an integer >= 2, got {value}",
                             field="terrain.file")
    ncols, nrows, cell = int(header["ncols"]), int(header["nrows"]), header["cellsize"]
    check_grid_size((nrows, ncols), name, MAX_GRID_NODES)
    if not (np.isfinite(cell) and cell > 0.0 and np.isfinite(cell * max(ncols, nrows))):
        raise SceneError(f"ESRI ASCII header: cellsize must be a finite number > 0 whose grid "
                         f"extent is finite, got {cell}", field="terrain.file")
    for key in ("xllcorner", "yllcorner", "xllcenter", "yllcenter", "nodata_value"):
        if key in header and not np.isfinite(header[key]):
            raise SceneError(f"ESRI ASCII header: {key} must be finite, got {header[key]}",
                             field="terrain.file")
    return ncols, nrows, cell


def _count_rows(path: Path, limit: int) -> None:
    """Refuse a text file of more than ``limit`` lines before parsing it (counted in chunks:
    no more than 1 MiB held)."""
    lines = 0
    with open(path, "rb") as handle:
        while chunk := handle.read(1 << 20):
            lines += chunk.count(b"\n")
            if lines > limit:
                raise SceneError(f"{path.name} has more than {limit} lines (one grid node "
                                 "each): cut the grid to the scene's region",
                                 field="terrain.file")


def _read_xyz(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool]:
    _count_rows(path, MAX_GRID_NODES + 1000)  # comment lines besides the nodes
    rows = np.loadtxt(path, dtype=np.float64, ndmin=2, comments="#")
    if rows.shape[1] != 3:
        raise SceneError(f"XYZ rows must hold 3 numbers, got {rows.shape[1]}",
                         field="terrain.file")
    x, ix = np.unique(rows[:, 0], return_inverse=True)
    y, iy = np.unique(rows[:, 1], return_inverse=True)
    if x.size * y.size != rows.shape[0]:
        raise SceneError(f"XYZ points do not form a full regular grid ({rows.shape[0]} points "
                         f"for {x.size} x {y.size} distinct x and y)", field="terrain.file")
    values = np.full((y.size, x.size), np.nan)
    values[iy, ix] = rows[:, 2]
    return x, y, values, False
