"""Write the seeds of the data-file readers and the issue-27 regression cases.

Run ``python fuzz/make_corpus.py`` from the repository root; the files are committed, so this
is needed only to change them. Each file is one fuzz input: its first byte picks the reader
(``fuzz/fuzz_loaders.py``), the rest is the file.

* ``fuzz/corpus/<target>-*``: small valid files (the fuzzer starts from deep coverage);
* ``fuzz/crashes/issue27-*``: the inputs of issue 27 that once broke the promise (an
  allocation bomb, an internal error, a NaN accepted, a hang);
  ``tests/hardening/test_fuzz_crashes.py`` replays them through the oracle and
  ``tests/hardening/test_issue27_cases.py`` through the CLI.
"""

from __future__ import annotations

import json
import struct
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
U = np.linspace(-10.0, 10.0, 5)
V = np.linspace(-10.0, 10.0, 4)
Z = -8.0 + 0.1 * np.add.outer(V, U)
LAT, LON = 54.33, 10.15


def _file(write: Callable[[Path], object], suffix: str) -> bytes:
    """The bytes of a file that ``write(path)`` makes (NetCDF and GeoTIFF need a path)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"f{suffix}"
        write(path)
        return path.read_bytes()


def netcdf_grid(shape: tuple[int, int] | None = None) -> bytes:
    """A terrain NetCDF: the small grid, or a (ny, nx) one declared but never written."""
    def write(path: Path) -> None:
        import netCDF4

        ny, nx = shape if shape else Z.shape
        with netCDF4.Dataset(path, "w") as data:
            data.createDimension("y", ny)
            data.createDimension("x", nx)
            y, x = data.createVariable("y", "f8", ("y",)), data.createVariable("x", "f8", ("x",))
            z = data.createVariable("elevation", "f4", ("y", "x"), zlib=True,
                                    chunksizes=(min(ny, 1000), min(nx, 1000)))
            if shape is None:
                y[:], x[:], z[:] = V, U, Z
    return _file(write, ".nc")


def geotiff_grid(size: tuple[int, int] | None = None) -> bytes:
    """A GeoTIFF: the small grid, or a sparse (height, width) one (no tile written)."""
    def write(path: Path) -> None:
        import rasterio
        from rasterio.transform import from_origin

        height, width = size if size else Z.shape
        options = {"tiled": True, "blockxsize": 1024, "blockysize": 1024, "compress": "deflate",
                   "sparse_ok": True} if size else {}
        with rasterio.open(path, "w", driver="GTiff", height=height, width=width, count=1,
                           dtype="float32", transform=from_origin(-12.5, 11.7, 5.0, 6.7),
                           **options) as dst:
            if size is None:
                dst.write(Z[::-1].astype(np.float32), 1)
    return _file(write, ".tif")


def asc_grid(**header: str) -> bytes:
    fields = {"ncols": str(U.size), "nrows": str(V.size), "xllcorner": "-12.5",
              "yllcorner": "-12.5", "cellsize": "5.0", **header}
    lines = [f"{k} {v}" for k, v in fields.items()]
    lines += [" ".join(repr(float(v)) for v in row) for row in Z[::-1]]
    return ("\n".join(lines) + "\n").encode()


def xyz_grid() -> bytes:
    gx, gy = np.meshgrid(U, V)
    return "".join(f"{float(a)!r} {float(b)!r} {float(c)!r}\n" for a, b, c in
                   zip(gx.ravel(), gy.ravel(), Z.ravel(), strict=True)).encode()


def current(times: int | None = None, speed: float = 0.3) -> bytes:
    """A current NetCDF on lat/lon: 2 times x 2 depths x 3 x 3, or ``times`` declared (unwritten,
    compressed: a few KB)."""
    def write(path: Path) -> None:
        import netCDF4

        nt = times or 2
        with netCDF4.Dataset(path, "w") as data:
            for name, size in (("time", nt), ("depth", 2), ("latitude", 3), ("longitude", 3)):
                data.createDimension(name, size)
            t = data.createVariable("time", "f8", ("time",), zlib=True,
                                    chunksizes=(min(nt, 100000),))
            t.units = "seconds since 2024-01-01"
            d = data.createVariable("depth", "f8", ("depth",))
            d.units, d.positive = "m", "down"
            la = data.createVariable("latitude", "f8", ("latitude",))
            lo = data.createVariable("longitude", "f8", ("longitude",))
            la.units, lo.units = "degrees_north", "degrees_east"
            d[:], la[:], lo[:] = [0.0, 50.0], LAT + np.array([-0.01, 0, 0.01]), \
                LON + np.array([-0.01, 0, 0.01])
            for name in ("uo", "vo"):
                comp = data.createVariable(name, "f8", ("time", "depth", "latitude",
                                                        "longitude"), zlib=True,
                                           chunksizes=(1, 2, 3, 3))
                comp.units = "m s-1"
                if times is None:
                    comp[:] = np.full((nt, 2, 3, 3), speed)
            if times is None:
                t[:] = [0.0, 3600.0]
    return _file(write, ".nc")


CUBE = [[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)]
FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def stl_binary(triangles: int | None = None) -> bytes:
    """A binary STL of the cube; ``triangles`` declares another count (a truncated file)."""
    body = b"".join(struct.pack("<12fH", 0.0, 0.0, 0.0, *np.array(CUBE)[f].ravel(), 0)
                    for f in FACES)
    count = len(FACES) if triangles is None else triangles
    return b"uuvkit cube".ljust(80, b" ") + struct.pack("<I", count) + body


def obj_text() -> bytes:
    lines = [f"v {a!r} {b!r} {c!r}" for a, b, c in CUBE]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in FACES]
    return ("\n".join(lines) + "\n").encode()


def ply_text() -> bytes:
    lines = ["ply", "format ascii 1.0", f"element vertex {len(CUBE)}", "property float x",
             "property float y", "property float z", f"element face {len(FACES)}",
             "property list uchar int vertex_indices", "end_header"]
    lines += [f"{a!r} {b!r} {c!r}" for a, b, c in CUBE]
    lines += [f"3 {a} {b} {c}" for a, b, c in FACES]
    return ("\n".join(lines) + "\n").encode()


def _item(lat: float, lon: float, alt: object, frame: object = 3) -> dict[str, object]:
    return {"type": "SimpleItem", "command": 16, "frame": frame, "autoContinue": True,
            "params": [0, 0, 0, 0, lat, lon, alt]}


def plan(items: list[dict[str, object]] | None = None) -> bytes:
    items = items if items is not None else [_item(LAT, LON, -5.0), _item(LAT, LON + 1e-4, -5.0)]
    return json.dumps({"fileType": "Plan", "version": 1, "groundStation": "uuvkit",
                       "mission": {"version": 2, "items": items}}).encode()


def wpl(altitude: str = "-5", trailing: str = "") -> bytes:
    rows = ["QGC WPL 110", f"0\t1\t0\t16\t0\t0\t0\t0\t{LAT}\t{LON}\t0\t1",
            f"1\t0\t3\t16\t0\t0\t0\t0\t{LAT}\t{LON}\t-5\t1",
            f"2\t0\t3\t16\t0\t0\t0\t0\t{LAT}\t{LON + 1e-4}\t{altitude}\t1"]
    return ("\n".join(rows) + "\n" + trailing).encode()


def geojson(features: object = None) -> bytes:
    if features is None:
        features = [{"type": "Feature", "geometry": {"type": "Point",
                                                     "coordinates": [LON + k * 1e-4, LAT, -5.0]},
                     "properties": {"index": k}} for k in range(2)]
    return json.dumps({"type": "FeatureCollection", "features": features}).encode()


def point(coordinates: object) -> dict[str, object]:
    return {"type": "Feature", "geometry": {"type": "Point", "coordinates": coordinates}}


def heap_free_space_of_size_0(data: bytes) -> bytes:
    """A netCDF-4 file with the fuzzer's one-byte change: the last object of its first HDF5
    global heap made 249 bytes long, so the heap's walk lands on zeros (free space of size 0)
    and the HDF5 library never returns (found by fuzz/run.sh; uuvkit.scene.hdf5_check)."""
    out = bytearray(data)
    start = out.find(b"GCOL")
    p, last = start + 16, None
    while int.from_bytes(out[p:p + 2], "little") > 0:  # objects until the free space
        last = p
        p += 16 + (int.from_bytes(out[p + 8:p + 16], "little") + 7) // 8 * 8
    assert last is not None
    out[last + 8] = 249
    return bytes(out)


SEEDS: dict[str, Callable[[], bytes]] = {
    "terrain-netcdf": lambda: b"n" + netcdf_grid(),
    "terrain-geotiff": lambda: b"g" + geotiff_grid(),
    "terrain-asc": lambda: b"a" + asc_grid(),
    "terrain-xyz": lambda: b"x" + xyz_grid(),
    "mesh-stl": lambda: b"m" + stl_binary(),
    "mesh-obj": lambda: b"o" + obj_text(),
    "mesh-ply": lambda: b"y" + ply_text(),
    "current-netcdf": lambda: b"u" + current(),
    "mission-plan": lambda: b"q" + plan(),
    "mission-waypoints": lambda: b"w" + wpl(),
    "mission-geojson": lambda: b"j" + geojson(),
}

#: The issue's cases: name -> input (first byte: the reader).
CASES: dict[str, Callable[[], bytes]] = {
    "issue27-netcdf-100000x100000": lambda: b"n" + netcdf_grid((100_000, 100_000)),
    "issue27-netcdf-20000x20000": lambda: b"n" + netcdf_grid((20_000, 20_000)),
    "issue27-geotiff-100000x100000": lambda: b"g" + geotiff_grid((100_000, 100_000)),
    "issue27-asc-ncols-inf": lambda: b"a" + asc_grid(ncols="inf"),
    "issue27-asc-100000x100000": lambda: b"a" + asc_grid(ncols="100000", nrows="100000"),
    "issue27-asc-cellsize-1e308": lambda: b"a" + asc_grid(cellsize="1e308"),
    "issue27-current-1e9-times": lambda: b"u" + current(times=10**9),
    "issue27-current-1e300": lambda: b"u" + current(speed=1e300),
    "issue27-stl-truncated": lambda: b"m" + stl_binary(triangles=1000)[:300],
    "issue27-plan-frame-three": lambda: b"q" + plan([_item(LAT, LON, -5.0, "three"),
                                                     _item(LAT, LON + 1e-4, -5.0, "three")]),
    "issue27-plan-frame-null": lambda: b"q" + plan([_item(LAT, LON, -5.0, None),
                                                    _item(LAT, LON + 1e-4, -5.0, None)]),
    "issue27-plan-frame-3.9": lambda: b"q" + plan([_item(LAT, LON, -5.0, 3.9),
                                                   _item(LAT, LON + 1e-4, -5.0, 3.9)]),
    "issue27-plan-altitude-1e308": lambda: b"q" + plan([_item(LAT, LON, -5.0),
                                                        _item(LAT, LON + 1e-4, 1e308)]),
    "issue27-waypoints-nan-altitude": lambda: b"w" + wpl(altitude="nan"),
    "issue27-geojson-coordinates-5": lambda: b"j" + geojson([point(5), point(5)]),
    "issue27-geojson-geometry-null": lambda: b"j" + geojson(
        [{"type": "Feature", "geometry": None}] * 2),
    "issue27-geojson-altitude-null": lambda: b"j" + geojson(
        [point([LON, LAT, None]), point([LON + 1e-4, LAT, None])]),
    "issue27-geojson-features-7": lambda: b"j" + geojson(7),
    "issue27-hdf5-heap-free-space-0": lambda: b"u" + heap_free_space_of_size_0(current()),
}


def main() -> None:
    for folder, table in (("corpus", SEEDS), ("crashes", CASES)):
        for name, make in table.items():
            (HERE / folder / name).write_bytes(make())
    print(f"wrote {len(SEEDS)} seeds and {len(CASES)} cases", file=sys.stderr)


if __name__ == "__main__":
    main()
