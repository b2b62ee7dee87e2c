"""File checks shared by the scene's readers (terrain, mesh, current): size and access limits,
the one-line wording of a reader's exception, and opening a NetCDF file.

Every problem raises one :class:`~uuvkit.errors.SceneError` line naming the file.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from uuvkit.errors import SceneError

#: Largest terrain or mesh file read, bytes (512 MiB).
MAX_FILE_BYTES = 512 * 1024 * 1024


def check_file(path: Path, field: str) -> None:
    """A ``SceneError`` naming ``field`` unless ``path`` is a readable file within the limit."""
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise SceneError(f"cannot read {str(path)!r}: {exc.strerror or exc}", field=field) \
            from None
    if not path.is_file():
        raise SceneError(f"{str(path)!r} is not a file", field=field)
    if size > MAX_FILE_BYTES:
        raise SceneError(f"{str(path)!r} is {size} bytes, over the limit of {MAX_FILE_BYTES}",
                         field=field)
    if not os.access(path, os.R_OK):
        raise SceneError(f"cannot read {str(path)!r}: permission denied", field=field)


def one_line(exc: BaseException) -> str:
    """A reader's exception as one line of at most 300 characters (with the cause that
    rasterio's "Read failed. See previous exception for details." points to)."""
    text = " ".join(str(exc).split())
    if "previous exception" in text and exc.__cause__ is not None:
        text = f"{text.split('See previous exception')[0].strip()} {one_line(exc.__cause__)}"
    return text[:300] or type(exc).__name__


def open_netcdf(path: Path) -> Any:
    """The file as an ``xarray.Dataset`` (netCDF4, else h5netcdf); use it as a context."""
    import xarray as xr

    try:
        return xr.open_dataset(path, engine="netcdf4")
    except Exception:  # noqa: BLE001 - no netCDF4 library: HDF5-based files through h5netcdf
        return xr.open_dataset(path, engine="h5netcdf")


def netcdf_dimensions(path: Path, field: str = "terrain.file") -> dict[str, int]:
    """The dimensions a NetCDF file declares (name -> length), read from its header only,
    after :func:`uuvkit.scene.hdf5_check.check_hdf5_heaps` (a corrupt heap of a netCDF-4 file
    hangs the HDF5 library)."""
    from uuvkit.scene.hdf5_check import check_hdf5_heaps

    check_hdf5_heaps(path, field)
    try:
        import netCDF4

        with netCDF4.Dataset(path, "r") as data:
            return {str(name): len(dim) for name, dim in data.dimensions.items()}
    except Exception:  # noqa: BLE001 - no netCDF4 library, or an HDF5 file it cannot read
        import h5netcdf

        with h5netcdf.File(path, "r") as data:
            return {str(name): int(dim.size) for name, dim in data.dimensions.items()}


def check_declared_size(path: Path, limit: int, what: str, field: str = "terrain.file") -> None:
    """Refuse a NetCDF file declaring a dimension longer than ``limit`` before xarray reads
    anything: it loads every dimension's coordinate into memory on opening (a 9.8 KB file
    declaring 1e9 times took 15 GB). ``field`` is the scene key that names the file."""
    for name, size in netcdf_dimensions(path, field).items():
        if size > limit:
            raise SceneError(f"{path.name} declares dimension {name!r} of {size} entries, over "
                             f"the limit of {limit} {what}", field=field)


def check_grid_size(shape: tuple[int, ...], name: str, limit: int,
                    field: str = "terrain.file") -> None:
    """Refuse a grid whose declared shape has more than ``limit`` nodes, before its values are
    read (a 1.6 MB NetCDF declaring 100000 x 100000 asked for 37 GiB)."""
    nodes = 1
    for n in shape:
        nodes *= int(n)
    if nodes > limit:
        raise SceneError(f"{name} declares {' x '.join(map(str, shape))} = {nodes} grid nodes, "
                         f"at most {limit}: cut the grid to the scene's region", field=field)
