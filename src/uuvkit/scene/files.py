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
    """A reader's exception as one line of at most 300 characters."""
    text = " ".join(str(exc).split())
    return text[:300] or type(exc).__name__


def open_netcdf(path: Path) -> Any:
    """The file as an ``xarray.Dataset`` (netCDF4, else h5netcdf); use it as a context."""
    import xarray as xr

    try:
        return xr.open_dataset(path, engine="netcdf4")
    except Exception:  # noqa: BLE001 - no netCDF4 library: HDF5-based files through h5netcdf
        return xr.open_dataset(path, engine="h5netcdf")
