"""Current fields (issue 16): reading a CMEMS-sized file, the compiled look-up, the closed loop.

Rows: reading and preparing a 24 x 20 x 100 x 100 lat/lon CF NetCDF current with a coast
(land cells included, <= 5 s); the compiled velocity at a point on it (<= 2 us); a 60 s,
100 Hz IT2 closed loop in that field against the same loop with a constant table current (the
peer; the field may cost at most 25 % more). The file is generated into a temporary folder.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.harness import Row, best_time

SECTION = "current-field"


def _file(folder: Path) -> Path:
    import xarray as xr

    lon = np.linspace(4.9, 5.1, 100)
    lat = np.linspace(59.95, 60.05, 100)
    depth = np.cumsum(np.linspace(0.5, 10.0, 20))
    times = np.datetime64("2026-03-01T00:00") + np.arange(24) * np.timedelta64(1, "h")
    T, D, LA, LO = np.meshgrid(np.arange(24.0), depth, lat, lon, indexing="ij")
    east = 0.4 * np.cos(2 * np.pi * T / 12.42) * np.exp(-D / 50.0) + 0.05 * (LA - 60.0) * 100
    north = 0.1 * np.sin((LO - 5.0) * 60.0)
    land = (LO > 5.06) & (D > 20.0 + 800.0 * (5.1 - LO))  # a coast shoaling to the east
    east[:, land[0]] = np.nan
    north[:, land[0]] = np.nan
    dims = ("time", "depth", "latitude", "longitude")
    data = xr.Dataset({"uo": (dims, east.astype(np.float32), {"units": "m s-1"}),
                       "vo": (dims, north.astype(np.float32), {"units": "m s-1"})},
                      coords={"time": times, "depth": ("depth", depth, {"positive": "down"}),
                              "latitude": lat, "longitude": lon})
    path = folder / "cmems.nc"
    encoding = {n: {"_FillValue": np.float32(-32767.0)} for n in ("uo", "vo")}
    data.to_netcdf(path, engine="netcdf4", encoding=encoding)
    return path


def run() -> list[Row]:
    from uuvkit import vehicle
    from uuvkit.guidance import Reference
    from uuvkit.scene import load_scene
    from uuvkit.simulation import simulate
    from uuvkit.simulation.tuning import shipped_params

    rows: list[Row] = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        _file(folder)
        scene_file = folder / "scene.toml"
        scene_file.write_text('name = "cmems"\nstart = [-500.0, 0.0, -10.0]\n'
                              'goal = [500.0, 0.0, -10.0]\n[bounds]\nmin = [-2000.0, -2000.0, '
                              '-60.0]\nmax = [2000.0, 2000.0, 0.0]\n[origin]\nlatitude = 60.0\n'
                              'longitude = 5.0\n[current]\nfile = "cmems.nc"\n')
        load_scene(scene_file).field()  # warm: imports and compiled kernels
        tick = time.perf_counter()
        scene = load_scene(scene_file)
        scene.field()
        elapsed = time.perf_counter() - tick
        rows.append(Row(section=SECTION, name="read + prepare a 4.8M-node lat/lon current",
                        value=elapsed, unit="s", target="<= 5 s", met=elapsed <= 5.0,
                        higher_is_better=False))
        field = scene.current
        assert field is not None
        rng = np.random.default_rng(0)
        points = rng.uniform([-2000, -2000, -60], [2000, 2000, 0], size=(200_000, 3))
        t = rng.uniform(0.0, field.duration, size=points.shape[0])
        per_point = best_time(lambda: field.compiled_velocity(points, t), repeat=3)
        per_point /= points.shape[0]
        rows.append(Row(section=SECTION, name="current_at on it, per point",
                        value=per_point * 1e6, unit="us", target="<= 2 us",
                        met=per_point <= 2e-6, higher_is_better=False))
    model = vehicle.preset()
    params = shipped_params("it2", model)
    n = 6001
    times = np.arange(n) * 0.01
    zeros = np.zeros((n, 3))
    reference = Reference(t=times, position=np.column_stack([0.3 * times, zeros[:, 0],
                                                             np.full(n, -10.0)]),
                          attitude=zeros, velocity=np.tile([0.3, 0.0, 0.0], (n, 1)),
                          attitude_rate=zeros)
    table = np.array([0.1, 0.0, 0.0])
    simulate(model, params, reference, current=table)
    simulate(model, params, reference, current_field=field)
    plain = min(simulate(model, params, reference, current=table).wall_time_s
                for _ in range(7))
    in_field = min(simulate(model, params, reference, current_field=field).wall_time_s
                   for _ in range(7))
    rows.append(Row(section=SECTION, name="closed loop 60 s at 100 Hz in the field (IT2)",
                    value=in_field * 1e3, unit="ms", peer="same loop, table current",
                    peer_value=plain * 1e3, target="<= 1.25 x the table loop",
                    met=in_field <= 1.25 * plain, higher_is_better=False))
    return rows
