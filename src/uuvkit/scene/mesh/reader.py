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


def read_mesh(path: str | os.PathLike[str], field: str = "file") -> Mesh:
    """Read the triangles of an STL (ASCII or binary), OBJ or PLY file (vertices merged)."""
    path = Path(path)
    check_file(path, field)
    if path.suffix.lower() not in MESH_FORMATS:
        raise SceneError(f"unknown mesh format {path.suffix!r}; known: "
                         f"{', '.join(MESH_FORMATS)}", field=field)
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
