"""The seabed a survey follows: h(x, y) of the scene's ``[terrain]``."""

from __future__ import annotations

from typing import Any

from uuvkit.errors import ParameterError
from uuvkit.scene import Scene


def terrain_height(scene: Scene) -> Any:
    """The seabed's ``h(x, y)`` (m, local points, numpy) of ``scene``; a scene without a
    seabed is an error (field ``scene``)."""
    from uuvkit.scene.terrain.field import TerrainField

    terrain = next((s for s in scene.solids if isinstance(s, TerrainField)), None)
    if terrain is None:
        raise ParameterError("has no [terrain] seabed: a survey follows the seabed",
                             field="scene")
    return terrain.height
