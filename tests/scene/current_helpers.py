"""Small CF NetCDF current files in both layouts, written by the tests themselves."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def write_current_netcdf(path: Path, *, u: np.ndarray, v: np.ndarray, depth: np.ndarray | None,
                         uo: np.ndarray, vo: np.ndarray, wo: np.ndarray | None = None,
                         times: np.ndarray | None = None, geographic: bool,
                         fill: float | None = None, units: str = "m s-1",
                         names: tuple[str, str, str] = ("uo", "vo", "wo"),
                         depth_attrs: dict[str, Any] | None = None,
                         descending_v: bool = False) -> Path:
    """A CMEMS-like file: components ``(time?, depth?, v, u)``; NaN where land. ``fill``
    writes land as that ``_FillValue`` (as CMEMS does) instead of NaN."""
    import xarray as xr

    horizontal = ("latitude", "longitude") if geographic else ("y", "x")
    dims: list[str] = []
    coords: dict[str, Any] = {}
    if times is not None:
        dims.append("time")
        coords["time"] = ("time", times)
    if depth is not None:
        dims.append("depth")
        coords["depth"] = ("depth", depth, depth_attrs or {"units": "m", "positive": "down"})
    dims += list(horizontal)
    vv = v[::-1] if descending_v else v
    coords[horizontal[0]] = (horizontal[0], vv, {"units": "degrees_north" if geographic else "m"})
    coords[horizontal[1]] = (horizontal[1], u, {"units": "degrees_east" if geographic else "m"})
    data = {}
    encoding = {}
    for name, comp in zip(names, (uo, vo, wo), strict=True):
        if comp is None:
            continue
        array = np.flip(comp, axis=-2) if descending_v else comp
        data[name] = (dims, array, {"units": units})
        if fill is not None:
            encoding[name] = {"_FillValue": fill, "dtype": "float32"}
    xr.Dataset(data, coords=coords).to_netcdf(path, engine="netcdf4", encoding=encoding)
    return path
