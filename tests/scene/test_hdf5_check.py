"""The global-heap check that runs before the HDF5 library reads a netCDF-4 or BAG file."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from uuvkit.errors import SceneError
from uuvkit.scene.hdf5_check import check_hdf5_heaps, superblock

FUZZ = Path(__file__).resolve().parents[2] / "fuzz"
SEED = (FUZZ / "corpus" / "current-netcdf").read_bytes()[1:]  # a netCDF-4 file
HUNG = (FUZZ / "crashes" / "issue27-hdf5-heap-free-space-0").read_bytes()[1:]


def _objects(data: bytes) -> list[tuple[int, int, int]]:
    """(offset, index, size) of the objects of the file's first global heap."""
    start = data.find(b"GCOL")
    p, out = start + 16, []
    while True:
        index = int.from_bytes(data[p:p + 2], "little")
        size = int.from_bytes(data[p + 8:p + 16], "little")
        out.append((p, index, size))
        if index == 0:
            return out
        p += 16 + (size + 7) // 8 * 8


def test_the_file_that_hung_the_hdf5_library_is_refused_and_its_seed_passes(tmp_path):
    assert b"GCOL" in SEED and len(_objects(SEED)) > 2  # the check has heaps to walk
    good, hung = tmp_path / "good.nc", tmp_path / "hung.nc"
    good.write_bytes(SEED)
    hung.write_bytes(HUNG)
    check_hdf5_heaps(good, "current.file")
    with pytest.raises(SceneError, match=r"hung.nc is a corrupt HDF5 file: the global heap at "
                       r"byte \d+ cannot be read \(its free space at byte \d+ has size 0\)"):
        check_hdf5_heaps(hung, "current.file")


def test_an_object_reaching_past_its_heap_is_refused(tmp_path):
    data = bytearray(SEED)
    offset, _, _ = _objects(SEED)[-2]  # the last object before the free space
    data[offset + 8:offset + 16] = (10**6).to_bytes(8, "little")
    path = tmp_path / "long.nc"
    path.write_bytes(bytes(data))
    with pytest.raises(SceneError, match="reaches past the collection"):
        check_hdf5_heaps(path, "terrain.file")


def test_files_written_by_h5py_pass_and_others_are_not_hdf5(tmp_path):
    """Variable-length strings and references (global heaps), with a user block too."""
    for userblock in (0, 512, 4096):
        path = tmp_path / f"u{userblock}.h5"
        with h5py.File(path, "w", userblock_size=userblock) as handle:
            names = handle.create_dataset("names", data=np.array(["a", "bc" * 50], dtype=object),
                                          dtype=h5py.string_dtype())
            names.attrs["note"] = "x" * 1000
            handle.create_dataset("z", data=np.zeros((3, 4)))
        with open(path, "rb") as opened:
            assert superblock(opened) == userblock
        assert b"GCOL" in path.read_bytes()
        check_hdf5_heaps(path, "terrain.file")
    text = tmp_path / "grid.asc"
    text.write_text("GCOL is not a heap here\n")
    with open(text, "rb") as opened:
        assert superblock(opened) is None
    check_hdf5_heaps(text, "terrain.file")
