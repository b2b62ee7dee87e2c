"""A mesh obstacle of a scene as it appears in its file (an ``[[obstacles]]`` entry of
``type = "mesh"``), and its field.

:class:`MeshObstacle` holds what the file says (a path, already resolved against the scene
file's folder, and the placement) and the mesh read from it. Equality compares what the file
says, not the arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from uuvkit.errors import SceneError
from uuvkit.scene.checks import Vector3, as_path, as_vector3, positive
from uuvkit.scene.mesh.field import Mesh, MeshField, check_closed, transform


@dataclass(frozen=True, kw_only=True)
class MeshObstacle:
    """Closed bodies from a mesh file, placed by ``translate + R(rotate_deg) (scale v)``.

    Parameters
    ----------
    file
        STL (ASCII or binary), OBJ or PLY, local frame, metres.
    translate
        m, default 0.
    rotate_deg
        ``[roll, pitch, yaw]`` degrees, applied Z-Y-X (R = Rz(yaw) Ry(pitch) Rx(roll)).
    scale
        > 0, default 1.
    mesh
        The placed, checked mesh (read from ``file`` when not given).
    """

    file: str
    translate: Vector3 = (0.0, 0.0, 0.0)
    rotate_deg: Vector3 = (0.0, 0.0, 0.0)
    scale: float = 1.0
    mesh: Mesh | None = field(default=None, compare=False, repr=False)

    kind = "mesh"

    def __post_init__(self) -> None:
        object.__setattr__(self, "file", as_path(self.file, "file"))
        object.__setattr__(self, "translate", as_vector3(self.translate, "translate"))
        object.__setattr__(self, "rotate_deg", as_vector3(self.rotate_deg, "rotate_deg"))
        object.__setattr__(self, "scale", positive(self.scale, "scale"))
        if self.mesh is None:
            from uuvkit.scene.mesh.reader import read_mesh

            raw = read_mesh(self.file)
            placed = Mesh(vertices=transform(raw.vertices, translate=self.translate,
                                             rotate_deg=self.rotate_deg, scale=self.scale),
                          triangles=raw.triangles, name=raw.name)
            try:
                object.__setattr__(self, "mesh", check_closed(placed))
            except SceneError as exc:
                raise SceneError(f"{exc.problem}", field="file") from None

    @property
    def data(self) -> Mesh:
        """The placed mesh (always set after construction)."""
        assert self.mesh is not None
        return self.mesh

    @cached_property
    def distance_field(self) -> MeshField:
        """The exact distance field of the bodies (BVH built once)."""
        return MeshField(mesh=self.data)

    def summary(self) -> str:
        """Triangle count and bounding box, one line."""
        lo, hi = self.data.bounding_box
        fmt = ", ".join
        return (f"{self.data.triangles.shape[0]} triangles, {len(self.data.bodies())} body(ies), "
                f"box [{fmt(f'{v:.6g}' for v in lo)}] .. [{fmt(f'{v:.6g}' for v in hi)}] m")
