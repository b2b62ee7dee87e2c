"""Example scenes of real waters, generated (never downloaded): ``python scripts/make_examples.py``.

* ``harbour``: a 200 m harbour basin at 54.33 N 10.15 E on a seabed sloping from 5 m deep at
  the northern quay to 20 m at the southern entrance, given as a lat/lon CF NetCDF grid; a pier
  of 2 x 10 pilings (0.6 m thick, one STL) and a moored hull (an OBJ). The route crosses the
  pier between its pilings and passes the hull.
* ``tidal-channel`` and ``double-gyre``: current fields (issue 16), see
  :mod:`uuvkit.scene.current.examples`.
* ``quay``: a harbour basin with a 5 m quay wall (one 1 m cell wide), a 1:2 berth slope and a
  rock outcrop, on a lat/lon CF NetCDF grid of about 1 m cells (issue 23); the start is 1.3 m
  above the seabed, 1.5 m from the foot of the wall.
* ``bag-survey``: a hydrographic survey as a BAG (UTM zone 32N, 1 m nodes, elevation and
  vertical uncertainty layers) of a dredged berth pocket; the scene plans against the seabed
  raised by 2 x the uncertainty (``[terrain] uncertainty = 2.0``, issue 23).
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
    "quay": ("quay.toml", "a 5 m quay wall, a 1:2 berth slope and a rock outcrop: lat/lon "
                          "NetCDF seabed, 1 m cells (issue 23)"),
    "bag-survey": ("bag-survey.toml", "a BAG survey (UTM, elevation + uncertainty) planned "
                                      "against the seabed raised by 2 x uncertainty (issue 23)"),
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


def quay_elevation(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Elevation (m) of the quay example at local (x, y) (m): a basin floor at -10 m (1:200 to
    the south), a 5 m quay wall rising over y = 20..21 m, a 1:2 slope up to the west of x = -30
    and a 3 m rock outcrop (radius 4 m) at (10, -15)."""
    floor = -10.0 - 0.005 * np.minimum(y, 20.0)
    wall = 5.0 * np.clip(y - 20.0, 0.0, 1.0)
    berth = 0.5 * np.clip(-30.0 - x, 0.0, 12.0)
    rock = 3.0 * np.clip(1.0 - np.hypot(x - 10.0, y + 15.0) / 4.0, 0.0, 1.0)
    return floor + np.maximum(np.maximum(wall, berth), rock)


def quay_grid(frame: Any, half: float = 60.0, cell: float = 1.0
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Longitudes, latitudes (degrees) and elevations ``(nlat, nlon)`` (m) of the quay seabed
    on a lat/lon grid of about ``cell`` m covering +-``half`` m around ``frame``'s origin."""
    dlat = cell / 111_300.0
    dlon = cell / (111_300.0 * math.cos(math.radians(frame.latitude)))
    n = int(math.ceil(half / cell))
    lat = frame.latitude + dlat * np.arange(-n, n + 1)
    lon = frame.longitude + dlon * np.arange(-n, n + 1)
    lon_g, lat_g = np.meshgrid(lon, lat)
    x, y, _ = frame.from_geodetic(lat_g, lon_g, 0.0)
    return lon, lat, quay_elevation(np.asarray(x), np.asarray(y))


def write_quay(folder: Path) -> Path:
    """Write quay.toml and quay-seabed.nc (lat/lon CF NetCDF) into ``folder``."""
    import xarray as xr

    from uuvkit.scene.geodesy.frame import LocalFrame

    frame = LocalFrame(latitude=ORIGIN[0], longitude=ORIGIN[1])
    lon, lat, elevation = quay_grid(frame)
    data = xr.Dataset({"elevation": (("lat", "lon"), elevation.astype(np.float64),
                                     {"units": "m", "positive": "up"})},
                      coords={"lat": ("lat", lat, {"units": "degrees_north"}),
                              "lon": ("lon", lon, {"units": "degrees_east"})},
                      attrs={"Conventions": "CF-1.8",
                             "title": "uuvkit example quay-wall seabed (generated)"})
    atomic_write_netcdf(folder / "quay-seabed.nc", data)
    text = f'''name = "quay"
description = "Generated quay: a 5 m wall, a 1:2 berth slope, a rock; start 1.3 m above the seabed."
start = [0.0, 18.5, -8.79]
goal = [40.0, -30.0, -6.0]
clearance = 0.5

[bounds]
min = [-50.0, -50.0, -14.0]
max = [50.0, 30.0, 0.0]

[origin]
latitude = {ORIGIN[0]}
longitude = {ORIGIN[1]}

[terrain]
file = "quay-seabed.nc"
'''
    path = folder / "quay.toml"
    atomic_write_text(path, text)
    return path


def write_survey(folder: Path) -> Path:
    """Write bag-survey.toml and survey.bag (UTM 32N nodes every 1 m, +-90 m around the
    origin): a 14 m deep berth pocket with 1:3 sides in an 8 m deep basin; the uncertainty
    grows from 0.15 m to 0.45 m with depth (a survey's usual depth-dependent term)."""
    import pyproj

    from uuvkit.scene.terrain.bag import bag_bytes

    utm = pyproj.CRS.from_epsg(32632)
    east, north = pyproj.Transformer.from_crs("EPSG:4326", utm, always_xy=True).transform(
        ORIGIN[1], ORIGIN[0])
    x = round(east) - 90.0 + np.arange(181.0)
    y = round(north) - 90.0 + np.arange(181.0)
    gx, gy = np.meshgrid(x - east, y - north)
    pocket = np.clip((25.0 - np.abs(gy)) / 3.0, 0.0, 6.0) * (np.abs(gx) < 60.0)
    elevation = -8.0 - pocket - 0.01 * gx
    uncertainty = 0.15 + 0.3 * (-elevation - 8.0) / 6.0
    atomic_write_bytes(folder / "survey.bag", bag_bytes(x, y, elevation, uncertainty,
                                                        utm.to_wkt()))
    text = f'''name = "bag-survey"
description = "Generated BAG survey (UTM 32N), a berth pocket: seabed + 2 x uncertainty."
start = [-50.0, 0.0, -10.5]
goal = [50.0, 10.0, -6.0]
clearance = 0.5

[bounds]
min = [-60.0, -40.0, -16.0]
max = [60.0, 40.0, 0.0]

[origin]
latitude = {ORIGIN[0]}
longitude = {ORIGIN[1]}

[terrain]
file = "survey.bag"
uncertainty = 2.0
'''
    path = folder / "bag-survey.toml"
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

    return [write_harbour(out), write_quay(out), write_survey(out), write_ridge(out),
            write_channel(out), write_gyre(out)]
