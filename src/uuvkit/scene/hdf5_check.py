"""A check of an HDF5 file's global heaps before the HDF5 library reads it (netCDF-4, BAG).

The HDF5 library (the one h5py and netCDF-C use) decodes a global heap collection ("GCOL": the
variable-length data of attributes such as netCDF's ``DIMENSION_LIST``) by walking its
objects, each advancing the walk by its size (H5HGcache.c, ``H5HG__cache_heap_deserialize``).
An object of index 0 (free space) and size 0 advances it by nothing, and the library never
returns: a one-byte change in a valid netCDF-4 file did it (``fuzz/hangs/``, now a regression
case), in netCDF4 and h5py alike. So every collection is walked here first, as the library
would, and a walk that would not advance, or an object reaching past its collection (which no
valid file has), is refused in one line.

Collections are found by their signature anywhere in the file (read in blocks: a 512 MiB grid
is scanned without being held); a signature that is not a collection (not version 1) is left
to the library, which refuses it. Pure Python: no HDF5 code runs before the check.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from uuvkit.errors import SceneError

#: The HDF5 format signature; the superblock sits at byte 0, 512, 1024, 2048, ...
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
#: The signature of a global heap collection.
COLLECTION = b"GCOL"
#: Bytes read at once while looking for collections.
_BLOCK = 1 << 24


def superblock(handle: BinaryIO) -> int | None:
    """The byte offset of the HDF5 superblock, or None when the file is not HDF5."""
    size = handle.seek(0, 2)
    offset = 0
    while offset + len(HDF5_SIGNATURE) <= size:
        handle.seek(offset)
        if handle.read(len(HDF5_SIGNATURE)) == HDF5_SIGNATURE:
            return offset
        offset = 512 if offset == 0 else 2 * offset
    return None


def _length_size(handle: BinaryIO, base: int) -> int:
    """The superblock's "size of lengths" (bytes of a length field: 2, 4 or 8)."""
    handle.seek(base + 8)
    head = handle.read(7)
    if len(head) < 7:
        return 8
    # version 0 and 1: version, free-space, root-group, reserved, shared-header, offsets,
    # lengths; version 2 and 3: version, offsets, lengths
    size = head[6] if head[0] in (0, 1) else head[2]
    return size if size in (2, 4, 8) else 8


def _signatures(handle: BinaryIO) -> Iterator[int]:
    """Offsets of every :data:`COLLECTION` signature in the file."""
    start = 0
    while True:
        handle.seek(start)
        block = handle.read(_BLOCK + len(COLLECTION) - 1)
        found = block.find(COLLECTION)
        while found >= 0:
            yield start + found
            found = block.find(COLLECTION, found + 1)
        if len(block) <= _BLOCK:
            return
        start += _BLOCK


def _walk(collection: bytes, lengths: int) -> str | None:
    """What would stop the library's walk of one collection (its bytes), or None."""
    end = len(collection)
    header = 8 + lengths  # signature, version, 3 reserved, collection size
    p = header
    while p < end:
        if p + header > end:  # too little left for an object header: free space
            return None
        index = int.from_bytes(collection[p:p + 2], "little")
        size = int.from_bytes(collection[p + 8:p + 8 + lengths], "little")
        # an object's header and its data padded to 8 bytes; free space (index 0) as given
        need = header + (size + 7) // 8 * 8 if index > 0 else size
        if need == 0:
            return f"its free space at byte {p} has size 0"
        if p + need > end:
            return f"object {index} at byte {p} reaches past the collection's {end} bytes"
        p += need
    return None


def check_hdf5_heaps(path: Path, field: str) -> None:
    """Refuse an HDF5 file whose global heap collections the HDF5 library could not walk
    (module docstring); a file that is not HDF5 passes."""
    with open(path, "rb") as handle:
        base = superblock(handle)
        if base is None:
            return
        lengths = _length_size(handle, base)
        file_size = handle.seek(0, 2)
        for offset in _signatures(handle):
            handle.seek(offset)
            head = handle.read(8 + lengths)
            if len(head) < 8 + lengths or head[4] != 1:
                continue
            size = int.from_bytes(head[8:8 + lengths], "little")
            if size < len(head) or offset + size > file_size:
                continue  # not a collection the library can read: it refuses that itself
            handle.seek(offset)
            problem = _walk(handle.read(size), lengths)
            if problem is not None:
                raise SceneError(f"{path.name} is a corrupt HDF5 file: the global heap at byte "
                                 f"{offset} cannot be read ({problem})", field=field)
