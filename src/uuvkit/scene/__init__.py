"""Scenes: obstacles as exact signed-distance primitives, start, goal and bounds (issue 3).

Quick use::

    from uuvkit.scene import preset, load_scene
    scene = preset("holed-wall")          # or "env3", or load_scene("reef.toml")
    scene.collides(points)                # the paper's OF (eq. 62), points (..., 3)
    scene.signed_distance(points)         # m, negative inside, +inf with no obstacle

The compiled twins of ``collides`` / ``signed_distance`` live in :mod:`uuvkit.scene.kernels`
(imports numba; not loaded here). File schema: ``docs/scenes.md``; a scene as a mapping or as
TOML text: ``scene_to_mapping``, ``scene_from_mapping``, ``scene_to_toml`` (the geometry does not
know its file format).
"""

from __future__ import annotations

from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.field import DistanceField, Guarantee
from uuvkit.scene.presets import ALIASES, preset, preset_names, presets, resolve_scene
from uuvkit.scene.primitives.obstacles import Box, Cylinder, Disk, Obstacle, Sphere
from uuvkit.scene.scene import MAX_OBSTACLES, PackedScene, Scene
from uuvkit.scene.serialize import (
    load_scene,
    save_scene,
    scene_from_mapping,
    scene_to_mapping,
    scene_to_toml,
)

__all__ = [
    "ALIASES",
    "MAX_OBSTACLES",
    "Box",
    "CurrentField",
    "Cylinder",
    "Disk",
    "DistanceField",
    "Guarantee",
    "Obstacle",
    "PackedScene",
    "Scene",
    "Sphere",
    "load_scene",
    "preset",
    "preset_names",
    "presets",
    "resolve_scene",
    "save_scene",
    "scene_from_mapping",
    "scene_to_mapping",
    "scene_to_toml",
]
