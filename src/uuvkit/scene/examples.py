"""Example scenes of real waters, generated (never downloaded): ``python scripts/make_examples.py``.

* ``harbour``: a 200 m harbour basin at 54.33 N 10.15 E on a seabed sloping from 5 m deep at
  the northern quay to 20 m at the southern entrance, given as a lat/lon CF NetCDF grid; a pier
  of 2 x 10 pilings (0.6 m thick, one STL) and a moored hull (an OBJ). The route crosses the
  pier between its pilings and passes the hull.
* ``tidal-channel`` and ``double-gyre``: current fields (issue 16), see
  :mod:`uuvkit.scene.current.examples`.
* ``ridge-crossing``: a 200 m x 120 m ESRI ASCII grid (cell centres, ``xllcorner``) with a
  ridge rising from 30 m to 9 m deep across the route.

The files live in ``src/uuvkit/data/scenes/``; :func:`example_names` and :func:`example_path`
find them. Generating imports xarray (NetCDF) and trimesh (STL/OBJ).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.io import atomic_write_bytes, atomic_write_netcdf, atomic_write_text

#: Folder of the shipped example scenes.
EXAMPLES_DIR = Path(__file__).resolve().parent.parent / "data" / "scenes"
#: Example name -> (scene file, one-line description).
EXAMPLES = {
    "harbour": ("harbour.toml", "a 200 m harbour: sloping lat/lon NetCDF seabed, 20 pier "
                                "pilings (STL) and a moored hull (OBJ)"),
    "ridge-crossing": ("ridge.toml", "a ridge across the route on an ESRI ASCII grid"),
    "tidal-channel": ("tidal-channel.toml", "a 0.9 m/s tidal jet along a 200 m channel: lat/lon "
                                            "CMEMS-layout NetCDF current (issue 16)"),
    "double-gyre": ("double-gyre.toml", "a steady double gyre, 400 m x 200 m, peak 0.45 m/s: "
                                        "local-metre NetCDF current (issue 16)"),
}

ORIGIN = (54.33, 10.15)


def example_names() -> tuple[str, ...]:
    """Names of the example scenes."""
    return tuple(EXAMPLES)


def example_path(name: str) -> Path:
    """The scene file of an example."""
    if name not in EXAMPLES:
        raise SceneError(f"unknown example {name!r}; examples: {', '.join(EXAMPLES)}",
                         field="scene")
    return EXAMPLES_DIR / EXAMPLES[name][0]


def _cylinder(x: float, y: float, radius: float, z0: float, z1: float, segments: int = 16):
    import trimesh

    mesh = trimesh.creation.cylinder(radius=radius, height=z1 - z0, sections=segments)
    mesh.apply_translation([x, y, 0.5 * (z0 + z1)])
    return mesh


def harbour_seabed(y: np.ndarray) -> np.ndarray:
    """Elevation (m) of the harbour seabed at local y (m): -5 at y = 100, -20 at y = -100."""
    return -12.5 + 7.5 * y / 100.0


def write_harbour(folder: Path) -> Path:
    """Write harbour.toml, harbour-seabed.nc, pier.stl, hull.obj into ``folder``."""
    import trimesh
    import xarray as xr

    from uuvkit.scene.geodesy.frame import LocalFrame

    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    # a lat/lon grid covering +-130 m around the origin, about 2.5 m spacing
    lat_c, lon_c, _ = frame.to_geodetic(0.0, 0.0, 0.0)
    dlat = 2.5 / 111_300.0
    dlon = 2.5 / (111_300.0 * math.cos(math.radians(ORIGIN[0])))
    lat = float(lat_c) + dlat * np.arange(-52, 53)
    lon = float(lon_c) + dlon * np.arange(-52, 53)
    lon_g, lat_g = np.meshgrid(lon, lat)
    _, y, _ = frame.from_geodetic(lat_g, lon_g, 0.0)
    elevation = harbour_seabed(np.asarray(y))
    data = xr.Dataset({"elevation": (("lat", "lon"), elevation.astype(np.float64),
                                     {"units": "m", "positive": "up"})},
                      coords={"lat": ("lat", lat, {"units": "degrees_north"}),
                              "lon": ("lon", lon, {"units": "degrees_east"})},
                      attrs={"Conventions": "CF-1.8",
                             "title": "uuvkit example harbour seabed (generated)"})
    atomic_write_netcdf(folder / "harbour-seabed.nc", data)
    pilings = [_cylinder(x, y_, 0.3, -25.0, 1.0) for x in (-3.0, 3.0)
               for y_ in np.arange(24.0, 100.0, 8.0)]
    pier: Any = trimesh.util.concatenate(pilings)
    stl: Any = pier.export(file_type="stl")
    atomic_write_bytes(folder / "pier.stl", stl)
    hull = trimesh.creation.capsule(height=24.0, radius=3.0, count=[16, 16])  # along z
    obj: Any = hull.export(file_type="obj")
    atomic_write_text(folder / "hull.obj", obj)
    text = f'''name = "harbour"
description = "Generated harbour: seabed 5 m (north) to 20 m (south) deep; 20 pilings; a hull."
start = [-60.0, 50.0, -4.0]
goal = [60.0, 45.0, -4.0]
clearance = 0.5

[bounds]
min = [-100.0, -100.0, -25.0]
max = [100.0, 100.0, 0.0]

[origin]
latitude = {ORIGIN[0]}
longitude = {ORIGIN[1]}

[terrain]
file = "harbour-seabed.nc"
variable = "elevation"

[[obstacles]]
type = "mesh"
file = "pier.stl"

[[obstacles]]
type = "mesh"
file = "hull.obj"
translate = [30.0, 30.0, -1.0]
rotate_deg = [0.0, 90.0, 90.0]
scale = 1.0
'''
    path = folder / "harbour.toml"
    atomic_write_text(path, text)
    return path


def ridge_elevation(x: np.ndarray) -> np.ndarray:
    """Elevation (m) of the ridge example at local x (m): -30 far off, -9 on the crest."""
    return -30.0 + 21.0 * np.exp(-(x / 25.0) ** 2)


def write_ridge(folder: Path) -> Path:
    """Write ridge.toml and ridge.asc (ESRI ASCII, xllcorner: values at cell centres)."""
    cell = 2.0
    ncols, nrows = 110, 70
    xll, yll = -110.0, -70.0
    x = xll + (np.arange(ncols) + 0.5) * cell
    y = yll + (nrows - np.arange(nrows) - 0.5) * cell  # first row: the northern edge
    elevation = ridge_elevation(x)[None, :] + 0.5 * np.sin(y / 15.0)[:, None]
    lines = [f"ncols {ncols}", f"nrows {nrows}", f"xllcorner {xll}", f"yllcorner {yll}",
             f"cellsize {cell}", "NODATA_value -9999"]
    lines += [" ".join(f"{v:.3f}" for v in row) for row in elevation]
    atomic_write_text(folder / "ridge.asc", "\n".join(lines) + "\n")
    text = '''name = "ridge-crossing"
description = "Generated ridge crossing: a ridge from 30 m up to 9 m deep, 2 m cells."
start = [-80.0, 0.0, -25.0]
goal = [80.0, 10.0, -25.0]
clearance = 1.0

[bounds]
min = [-100.0, -60.0, -32.0]
max = [100.0, 60.0, 0.0]

[terrain]
file = "ridge.asc"
'''
    path = folder / "ridge.toml"
    atomic_write_text(path, text)
    return path


def write_examples(folder: str | os.PathLike[str] = EXAMPLES_DIR) -> list[Path]:
    """Generate every example scene into ``folder``; returns the scene files."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    from uuvkit.scene.current.examples import write_channel, write_gyre

    return [write_harbour(out), write_ridge(out), write_channel(out), write_gyre(out)]
