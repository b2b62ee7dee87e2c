"""Reading current fields from CF NetCDF files as CMEMS and HYCOM publish them.

The velocity components are found by name (``uo``, ``vo``, optional ``wo``; HYCOM's
``water_u`` / ``water_v`` / ``water_w``) or else by CF ``standard_name``
(``eastward_sea_water_velocity``, ``northward_sea_water_velocity``,
``upward_sea_water_velocity``). Their dimensions are, in any order:

* ``time`` (optional): decoded by xarray to dates; the field's times are seconds since the
  first one, which becomes :attr:`~uuvkit.scene.current.field.CurrentField.time_origin`;
* ``depth`` (optional, also ``deptht``, ``lev``): metres, positive down (``positive = "up"``
  files are turned over);
* ``latitude, longitude`` (``lat, lon``), degrees, which need the scene's ``[origin]``; or
  ``y, x`` in local metres.

Missing time or depth axes mean steady or depth-uniform. Values marked by ``_FillValue`` /
``missing_value`` (decoded to NaN by xarray) or NaN are land. Units must be m/s (``m s-1``,
``m/s``, ...) or cm/s (scaled). Every problem raises one :class:`~uuvkit.errors.SceneError`
line naming the file and the variable; xarray (netCDF4 or h5netcdf) is imported on first use.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.scene.current.field import MAX_CURRENT_NODES, CurrentField, horizontal_basis
from uuvkit.scene.files import check_declared_size, check_file, one_line, open_netcdf
from uuvkit.scene.geodesy.frame import LocalFrame

#: Names of each component (first match wins), then its CF standard name.
COMPONENTS = {
    "uo": (("uo", "water_u", "u"), "eastward_sea_water_velocity"),
    "vo": (("vo", "water_v", "v"), "northward_sea_water_velocity"),
    "wo": (("wo", "water_w", "w"), "upward_sea_water_velocity"),
}
#: Dimension names of each axis (lower case).
AXIS_NAMES = {
    "time": ("time", "t", "time_counter"),
    "depth": ("depth", "deptht", "depthu", "depthv", "lev"),
    "latitude": ("latitude", "lat"),
    "longitude": ("longitude", "lon"),
    "y": ("y",),
    "x": ("x",),
}
#: Velocity units accepted, and their factor to m/s.
VELOCITY_UNITS = {"m s-1": 1.0, "m/s": 1.0, "m s**-1": 1.0, "m.s-1": 1.0, "m s^-1": 1.0,
                  "meter second-1": 1.0, "meters/second": 1.0, "metre/second": 1.0,
                  "meters per second": 1.0, "cm s-1": 0.01, "cm/s": 0.01, "cm.s-1": 0.01}
#: Length units accepted for depth and x/y, and their factor to m.
LENGTH_UNITS = {"m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0,
                "km": 1000.0}


def _find(data: Any, key: str) -> Any:
    names, standard = COMPONENTS[key]
    for name in names:
        if name in data.data_vars:
            return data[name]
    for array in data.data_vars.values():
        if array.attrs.get("standard_name") == standard:
            return array
    return None


def _axis_of(dim: str) -> str | None:
    lower = dim.lower()
    return next((axis for axis, names in AXIS_NAMES.items() if lower in names), None)


def _length_scale(array: Any, what: str) -> float:
    units = str(array.attrs.get("units", "m")).strip().lower()
    if units not in LENGTH_UNITS:
        raise SceneError(f"{what} has units {units!r}; expected metres (m)",
                         field="current.file")
    return LENGTH_UNITS[units]


def _seconds(values: Any, coordinate: Any) -> tuple[np.ndarray, np.datetime64 | None]:
    if np.issubdtype(values.dtype, np.datetime64):
        start = values[0]
        return (values - start) / np.timedelta64(1, "s"), np.datetime64(start, "s")
    if np.issubdtype(values.dtype, np.number):
        units = str(coordinate.attrs.get("units", "s")).strip().lower()
        if units not in ("s", "second", "seconds"):
            raise SceneError(f"time has units {units!r} that are not dates; expected "
                             "'<unit> since <date>' or seconds", field="current.file")
        array = np.asarray(values, dtype=np.float64)
        return array - array[0], None
    raise SceneError(f"cannot read the time axis (type {values.dtype}); use a standard "
                     "calendar", field="current.file")


def read_current(path: str | os.PathLike[str], *, frame: LocalFrame | None = None,
                 field: str = "current.file") -> CurrentField:
    """Read a current field (module docstring); a lat/lon grid needs ``frame``."""
    path = Path(path)
    check_file(path, field)
    try:
        check_declared_size(path, MAX_CURRENT_NODES, "current nodes", field)
        with open_netcdf(path) as data:
            return _read(data, path, frame)
    except SceneError as exc:
        problem = exc.problem if exc.problem.startswith(path.name) else \
            f"{path.name}: {exc.problem}"
        raise SceneError(problem, field=field) from None
    except (OSError, ValueError, KeyError, IndexError, TypeError, RuntimeError) as exc:
        raise SceneError(f"cannot read {path.name!r} as NetCDF: {one_line(exc)}",
                         field=field) from None


def _read(data: Any, path: Path, frame: LocalFrame | None) -> CurrentField:
    found = {key: _find(data, key) for key in COMPONENTS}
    for key in ("uo", "vo"):
        if found[key] is None:
            names, standard = COMPONENTS[key]
            listed = ", ".join(map(str, data.data_vars)) or "none"
            raise SceneError(f"no {key} (nor {'/'.join(names[1:])}, nor a "
                             f"variable of standard_name {standard}); variables: {listed}",
                             field="current.file")
    east = found["uo"]
    dims = [str(d) for d in east.dims]
    axes: dict[str, str] = {}
    for dim in dims:
        axis = _axis_of(dim)
        if axis is None:
            if east.sizes[dim] == 1:
                continue
            raise SceneError(f"{east.name} has dimension {dim!r}, which is none of "
                             "time, depth, latitude/longitude, y/x", field="current.file")
        if axis in axes:
            raise SceneError(f"{east.name} has two {axis} dimensions",
                             field="current.file")
        axes[axis] = dim
    geographic = "latitude" in axes or "longitude" in axes
    if not geographic:  # NEMO's native grid: index dimensions y, x with 2-D nav_lat, nav_lon
        curvilinear = [str(n) for n, v in data.variables.items() if v.ndim == 2
                       and str(n).lower() in ("lat", "latitude", "nav_lat", "lon", "longitude",
                                              "nav_lon")]
        if curvilinear:
            raise SceneError(f"a curvilinear grid ({', '.join(curvilinear)} are 2-D) is not "
                             "supported: regrid to a regular latitude/longitude grid",
                             field="current.file")
    horizontal = ("latitude", "longitude") if geographic else ("y", "x")
    for axis in horizontal:
        if axis not in axes:
            raise SceneError(f"{east.name} has dimensions {dims}; need "
                             f"(time?, depth?, latitude, longitude) or (time?, depth?, y, x)",
                             field="current.file")
    if geographic and frame is None:
        raise SceneError("a lat/lon grid needs an [origin] table "
                         "(latitude, longitude)", field="current.file")
    order = [axes[a] for a in ("time", "depth", *horizontal) if a in axes]
    nodes = int(np.prod([east.sizes[d] for d in dims]))
    if nodes > MAX_CURRENT_NODES:
        raise SceneError(f"{east.name} has {nodes} nodes, over the limit of "
                         f"{MAX_CURRENT_NODES}: cut the file to the scene's region",
                         field="current.file")
    components: dict[str, np.ndarray | None] = {}
    for key, array in found.items():
        if array is None:
            components[key] = None
            continue
        if sorted(map(str, array.dims)) != sorted(dims):
            raise SceneError(f"{array.name} has dimensions {list(map(str, array.dims))},"
                             f" {east.name} has {dims}", field="current.file")
        units = str(array.attrs.get("units", "m s-1")).strip().lower()
        if units not in VELOCITY_UNITS:
            raise SceneError(f"{array.name} has units {units!r}; expected m s-1 "
                             "(or cm s-1)", field="current.file")
        squeezed = array.transpose(*order, *[d for d in dims if d not in order])
        values = np.asarray(squeezed.values, dtype=np.float64) * VELOCITY_UNITS[units]
        values = values.reshape(values.shape[:len(order)])
        if "time" not in axes:  # absent axes: one node
            values = values[None]
        if "depth" not in axes:
            values = values[:, None]
        components[key] = values
    coords: dict[str, np.ndarray] = {}
    time_origin = None
    for axis in ("time", "depth", *horizontal):
        if axis not in axes:
            coords[axis] = np.zeros(1)
            continue
        dim = axes[axis]
        if dim not in data.coords and dim not in data.variables:
            raise SceneError(f"dimension {dim!r} of {east.name} has no coordinate "
                             "variable", field="current.file")
        coordinate = data[dim]
        raw = coordinate.values
        if axis == "time":
            values, time_origin = _seconds(raw, coordinate)
        else:
            values = np.asarray(raw, dtype=np.float64)
            if axis in ("depth", "y", "x"):
                values = values * _length_scale(coordinate, dim)
            if axis == "depth" and str(coordinate.attrs.get("positive", "down")).lower() == "up":
                values = -values
        coords[axis] = values
    # axes in increasing order (latitude is often stored north to south)
    for position, axis in enumerate(("time", "depth", *horizontal)):
        values = coords[axis]
        if values.size > 1 and values[1] < values[0]:
            coords[axis] = values[::-1]
            for key, comp in components.items():
                if comp is not None:
                    components[key] = np.flip(comp, axis=position)
    if np.any(coords["depth"] < 0.0):
        raise SceneError(f"depth has negative values ({coords['depth'].min():.6g} m):"
                         " depth is positive down (say positive = \"up\" for heights)",
                         field="current.file")
    east_values, north_values = components["uo"], components["vo"]
    assert east_values is not None and north_values is not None
    return CurrentField.from_grid(
        east=east_values, north=north_values, up=components["wo"],
        time=coords["time"], depth=coords["depth"], v=coords[horizontal[0]],
        u=coords[horizontal[1]], geographic=geographic, frame=frame if geographic else None,
        time_origin=time_origin, file=str(path))


def write_current(field: CurrentField, path: str | os.PathLike[str]) -> CurrentField:
    """Write ``field`` as a CMEMS-layout CF NetCDF file (atomically); returns the field read
    back from it (its ``file`` set, so a scene holding it can be saved).

    ``uo, vo, wo`` in m s-1 on ``(time, depth, latitude, longitude)`` or ``(time, depth, y,
    x)``, NaN on land; a lat/lon field's local x, y are turned back into each node's east and
    north. Times are dates when the field has a ``time_origin``, else seconds.
    """
    import xarray as xr

    from uuvkit.io import atomic_write_netcdf

    values = np.array(field.values)
    if field.geographic:
        assert field.frame is not None
        basis = horizontal_basis(field.frame, field.v, field.u)  # rows: east, north in x, y
        inverse = np.linalg.inv(np.swapaxes(basis, -1, -2))  # x, y -> east, north
        east_north = np.einsum("...ij,...j->...i", inverse, values[..., :2])
        values = np.concatenate([east_north, values[..., 2:3]], axis=-1)
    values[:, field.land] = np.nan
    horizontal = ("latitude", "longitude") if field.geographic else ("y", "x")
    units = ("degrees_north", "degrees_east") if field.geographic else ("m", "m")
    if field.time_origin is not None:
        times: Any = field.time_origin + (field.time * 1e3).astype("timedelta64[ms]")
        time_attrs: dict[str, str] = {}
    else:
        times, time_attrs = field.time, {"units": "s"}
    dims = ("time", "depth", *horizontal)
    data = xr.Dataset(
        {name: (dims, values[..., k], {"units": "m s-1", "standard_name": COMPONENTS[name][1]})
         for k, name in enumerate(("uo", "vo", "wo"))},
        coords={"time": ("time", times, time_attrs),
                "depth": ("depth", field.depth, {"units": "m", "positive": "down"}),
                horizontal[0]: (horizontal[0], field.v, {"units": units[0]}),
                horizontal[1]: (horizontal[1], field.u, {"units": units[1]})},
        attrs={"Conventions": "CF-1.8", "title": "uuvkit current field"})
    return read_current(atomic_write_netcdf(path, data), frame=field.frame)
