"""Reader of mesh files (STL, OBJ, PLY) through trimesh (imported on first use).

Every problem raises one :class:`~uuvkit.errors.SceneError` line naming the file.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import SceneError
from uuvkit.scene.files import check_file, one_line
from uuvkit.scene.mesh.field import Mesh

#: File name endings of mesh formats (read by trimesh).
MESH_FORMATS = (".stl", ".obj", ".ply")


def _check_stl(path: Path, field: str) -> None:
    """Refuse a binary STL whose size is not what its header declares (84 bytes + 50 per
    triangle) before trimesh reads it: trimesh then tries it as ASCII text, through a library
    (charset_normalizer) that may not be installed. An ASCII STL starts with ``solid`` and is
    valid UTF-8; anything else is binary."""
    with open(path, "rb") as handle:
        head = handle.read(84)
        ascii_like = head.lstrip().startswith(b"solid")
        if ascii_like:
            try:
                (head + handle.read(1 << 16)).decode("utf-8")
                return
            except UnicodeDecodeError as exc:
                if exc.start < len(head) + (1 << 16) - 4:  # not a character cut at the end
                    ascii_like = False
    if ascii_like:
        return
    size = path.stat().st_size
    if size < 84:
        raise SceneError(f"{path.name!r} is a binary STL of {size} bytes, shorter than its "
                         "84-byte header", field=field)
    (count,) = np.frombuffer(head[80:84], dtype="<u4")
    expected = 84 + 50 * int(count)
    if size != expected:
        raise SceneError(f"{path.name!r}: binary STL header declares {int(count)} triangles "
                         f"({expected} bytes), the file has {size} bytes (truncated?)",
                         field=field)


def read_mesh(path: str | os.PathLike[str], field: str = "file") -> Mesh:
    """Read the triangles of an STL (ASCII or binary), OBJ or PLY file (vertices merged)."""
    path = Path(path)
    check_file(path, field)
    if path.suffix.lower() not in MESH_FORMATS:
        raise SceneError(f"unknown mesh format {path.suffix!r}; known: "
                         f"{', '.join(MESH_FORMATS)}", field=field)
    if path.suffix.lower() == ".stl":
        _check_stl(path, field)
    try:
        import trimesh

        loaded: Any = trimesh.load(str(path), force="mesh", process=True)
        vertices = np.asarray(loaded.vertices, dtype=np.float64)
        faces = np.asarray(loaded.faces, dtype=np.int64)
    except Exception as exc:  # noqa: BLE001 - trimesh raises many kinds on a malformed file
        raise SceneError(f"cannot read {path.name!r} as a mesh: {one_line(exc)}",
                         field=field) from None
    if faces.size == 0:
        raise SceneError(f"{path.name!r} holds no triangles", field=field)
    return Mesh(vertices=vertices, triangles=faces, name=path.name)
