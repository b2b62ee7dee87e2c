"""Readers of seabed grids (CF NetCDF, GeoTIFF, BAG, ESRI ASCII, XYZ).

A grid is read in its own coordinates; a projected CRS (from the file, or the ``[terrain] crs``
key for files without one) is resampled onto the scene's local frame
(:mod:`uuvkit.scene.terrain.reproject`), depths (CF ``positive = "down"`` or ``[terrain] positive =
"down"``) are negated into elevations, and a BAG's uncertainty layer comes along.

Every problem raises one :class:`~uuvkit.errors.SceneError` line naming the file (the scene
loader puts the scene file and the field in front). Files larger than
:data:`uuvkit.scene.files.MAX_FILE_BYTES` are refused before they are read. The heavy libraries
(xarray, rioxarray) are imported on first use.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError
from uuvkit.scene.files import (
    check_declared_size,
    check_file,
    check_grid_size,
    one_line,
    open_netcdf,
)
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.terrain.field import MAX_GRID_NODES, TerrainGrid

#: File name endings of each terrain format.
TERRAIN_FORMATS = {".nc": "netcdf", ".nc4": "netcdf", ".cdf": "netcdf", ".tif": "geotiff",
                   ".tiff": "geotiff", ".bag": "bag", ".asc": "esri-ascii", ".xyz": "xyz"}
#: Values of ``[terrain] positive`` (and of the CF attribute).
POSITIVE = ("up", "down")


class GridInfo(NamedTuple):
    """What a reader found beside the values: the CRS (WKT or ``EPSG:n``, None when the file
    has none), the CF ``positive`` attribute, and a BAG's uncertainty layer (m)."""

    crs: str | None = None
    positive: str | None = None
    uncertainty: FloatArray | None = None


def _ascending(u: np.ndarray, v: np.ndarray, values: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axes in increasing order (rows of ``values`` follow v, columns follow u)."""
    if u.size > 1 and u[1] < u[0]:
        u, values = u[::-1], values[:, ::-1]
    if v.size > 1 and v[1] < v[0]:
        v, values = v[::-1], values[::-1]
    return u, v, values


def read_terrain(path: str | os.PathLike[str], variable: str | None = None,
                 field: str = "terrain.file", *, frame: LocalFrame | None = None,
                 positive: str | None = None, crs: str | None = None) -> TerrainGrid:
    """Read an elevation grid; the format follows the file name's ending.

    ``frame`` places a projected grid (required for one); ``positive`` (``"up"`` or
    ``"down"``) and ``crs`` are the ``[terrain]`` keys of those names, for files that do not
    say (a file that says otherwise is refused).
    """
    path = Path(path)
    check_file(path, field)
    kind = TERRAIN_FORMATS.get(path.suffix.lower())
    if kind is None:
        known = ", ".join(TERRAIN_FORMATS)
        raise SceneError(f"unknown terrain format {path.suffix!r}; known: {known}", field=field)
    if variable is not None and kind != "netcdf":
        raise SceneError("only NetCDF grids take a variable", field="terrain.variable")
    if positive is not None and positive not in POSITIVE:
        raise SceneError(f"must be 'up' or 'down', got {positive!r}", field="terrain.positive")
    try:
        reader = {"netcdf": _read_netcdf, "geotiff": _read_geotiff, "bag": _read_bag,
                  "esri-ascii": _read_ascii, "xyz": _read_xyz}[kind]
        u, v, values, geographic, info = reader(path, variable)
        return _grid(path, u, v, values, geographic, info, frame, positive, crs)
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


def _grid(path: Path, u: Any, v: Any, values: Any, geographic: bool, info: GridInfo,
          frame: LocalFrame | None, positive: str | None, crs: str | None) -> TerrainGrid:
    """The grid from a reader's output and the ``[terrain]`` keys (see :func:`read_terrain`)."""
    if positive is not None and info.positive is not None and positive != info.positive:
        raise SceneError(f"{path.name} says positive = {info.positive!r}, the key says "
                         f"{positive!r}: drop the key", field="terrain.positive")
    if crs is not None and info.crs is not None:
        raise SceneError(f"{path.name} has its own CRS: drop the key", field="terrain.crs")
    layers = [np.asarray(values, dtype=np.float64)]
    if info.uncertainty is not None:
        layers.append(np.asarray(info.uncertainty, dtype=np.float64))
    if (positive or info.positive) == "down":
        layers[0] = -layers[0]
    u, v = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
    system = crs or info.crs
    if system is not None and not geographic:
        from uuvkit.scene.terrain.reproject import parse_crs, to_local

        parsed = parse_crs(system, "terrain.crs")
        if parsed.is_geographic:
            geographic = True
        elif parsed.is_projected:
            if frame is None:
                raise SceneError(f"{path.name} is in the projected CRS {parsed.name}: the scene "
                                 "needs an [origin] table (latitude, longitude)",
                                 field="terrain.file")
            u, v, layers = _ascending_layers(u, v, layers)
            u, v, layers = to_local(u, v, layers, parsed, frame, MAX_GRID_NODES, path.name)
    u, v, layers = _ascending_layers(u, v, layers)
    return TerrainGrid(u=u, v=v, elevation=layers[0], geographic=geographic, name=path.name,
                       uncertainty=layers[1] if len(layers) > 1 else None)


def _ascending_layers(u: np.ndarray, v: np.ndarray, layers: list[np.ndarray]
                      ) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """:func:`_ascending` for several layers on the same nodes."""
    out = [_ascending(u, v, layer) for layer in layers]
    return out[0][0], out[0][1], [o[2] for o in out]


def _read_netcdf(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool, GridInfo]:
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
        positive = array.attrs.get("positive")
        positive = str(positive).strip().lower() if positive is not None else None
        if positive is not None and positive not in POSITIVE:
            raise SceneError(f"variable {variable!r} has positive = {positive!r}; CF allows "
                             "'up' or 'down'", field="terrain.variable")
        lat = next((d for d in dims if d.lower() in ("lat", "latitude")), None)
        lon = next((d for d in dims if d.lower() in ("lon", "longitude")), None)
        if lat and lon:
            array = array.transpose(lat, lon)
            return (array[lon].values, array[lat].values, array.values, True,
                    GridInfo(positive=positive))
        if "x" in dims and "y" in dims:
            info = GridInfo(crs=_cf_crs(data, array), positive=positive)
            array = array.transpose("y", "x")
            return array["x"].values, array["y"].values, array.values, False, info
        raise SceneError(f"variable {variable!r} has dimensions {dims}; need lat/lon "
                         "(latitude/longitude) or x/y", field="terrain.variable")


def _cf_crs(data: Any, array: Any) -> str | None:
    """The CRS of a CF variable's ``grid_mapping`` variable (its ``crs_wkt`` / ``spatial_ref``
    text, else its CF projection attributes), None without one."""
    name = array.attrs.get("grid_mapping") or array.encoding.get("grid_mapping")
    if not name:
        return None
    if name not in data.variables:
        raise SceneError(f"grid_mapping {name!r} names no variable", field="terrain.variable")
    attrs = data[name].attrs
    for key in ("crs_wkt", "spatial_ref"):
        if key in attrs:
            return str(attrs[key])
    import pyproj

    try:
        return str(pyproj.CRS.from_cf(dict(attrs)).to_wkt())
    except pyproj.exceptions.CRSError as exc:
        raise SceneError(f"grid_mapping {name!r}: {one_line(exc)}",
                         field="terrain.variable") from None


def _read_bag(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool, GridInfo]:
    from uuvkit.scene.terrain.bag import read_bag

    bag = read_bag(path)
    return bag.x, bag.y, bag.elevation, False, GridInfo(crs=bag.crs, uncertainty=bag.uncertainty)


def _read_geotiff(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool, GridInfo]:
    import rasterio
    import rioxarray

    # in a rasterio environment GDAL's messages go to rasterio's handler (Python logging, not
    # shown) instead of GDAL's own, which printed "Warning 1: TIFFReadDirectory..." lines
    # besides the one-line error; what a failure says comes with the exception
    with rasterio.Env():
        array: Any = rioxarray.open_rasterio(path, masked=True)
        try:
            crs = array.rio.crs
            geographic = bool(crs is not None and crs.is_geographic)
            info = GridInfo(crs=crs.to_wkt() if crs is not None and not geographic else None)
            band = array.isel(band=0)
            check_grid_size(tuple(band.shape), path.name, MAX_GRID_NODES)
            return band["x"].values, band["y"].values, band.values, geographic, info
        finally:
            array.close()


def _read_ascii(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool, GridInfo]:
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
    return x, y, rest, False, GridInfo()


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


def _read_xyz(path: Path, variable: str | None) -> tuple[Any, Any, Any, bool, GridInfo]:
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
    return x, y, values, False, GridInfo()
