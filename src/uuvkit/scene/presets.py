"""The paper's three environments (eq. 82-85) as preset scenes.

All three share the start and goal of eq. 85 and one search box::

    bounds.min = [0, -10, -20],  bounds.max = [11, 13, 0]   (m)

Why these bounds: x spans start (0.5) and goal (10) with 0.5-1 m to spare; z stops at the water
surface (z = 0, the paper's frame has z up) and goes 9.5 m below the start depth; y is wide
enough that a path can also go *around* the env-3 disk (centre y = 3, z = -8.5, radius 10): it
can pass at y < -7 (the box reaches -10) or below it at z < -18.5 (the box reaches -20), but not
above it (the disk reaches z = +1.5, above the surface) nor at y > 13 (the box ends there). So the
hole is the short way in env 3, not the only way, which is what makes env 3 hard for a 0/1
collision penalty (``docs/scenes.md``, Presets: detours are >= 17.3 m, the hole ~11.2 m).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from uuvkit.errors import SceneError
from uuvkit.scene.primitives.obstacles import Cylinder, Disk
from uuvkit.scene.scene import Scene

#: Start of every preset (m), eq. 85.
PAPER_START = (0.5, 0.5, -10.5)
#: Goal of every preset (m), eq. 85.
PAPER_GOAL = (10.0, 0.5, -10.5)
#: Lower corner of the presets' search box (m).
PAPER_BOUNDS_MIN = (0.0, -10.0, -20.0)
#: Upper corner of the presets' search box (m); z = 0 is the water surface.
PAPER_BOUNDS_MAX = (11.0, 13.0, 0.0)

#: Other names of the presets: the paper's environment numbers.
ALIASES = {"env1": "open-water", "env2": "two-cylinders", "env3": "holed-wall"}


def _paper_scene(name: str, description: str, obstacles: tuple = ()) -> Scene:
    return Scene(
        name=name,
        description=description,
        start=PAPER_START,
        goal=PAPER_GOAL,
        bounds_min=PAPER_BOUNDS_MIN,
        bounds_max=PAPER_BOUNDS_MAX,
        obstacles=obstacles,
    )


def presets() -> dict[str, Scene]:
    """The presets by name, in the paper's order (env 1, 2, 3)."""
    return dict(_build_presets())


@functools.cache
def _build_presets() -> tuple[tuple[str, Scene], ...]:
    scenes = {
        "open-water": _paper_scene(
            "open-water", "Paper env 1 (eq. 82): no obstacle; the shortest path is 9.5 m."
        ),
        "two-cylinders": _paper_scene(
            "two-cylinders",
            "Paper env 2 (eq. 83): two vertical cylinders, unbounded in z, radius 1.5 m, "
            "axes at (x, y) = (3, 1) and (7.5, -0.5).",
            (
                Cylinder(center=(3.0, 1.0, 0.0), radius=1.5),
                Cylinder(center=(7.5, -0.5, 0.0), radius=1.5),
            ),
        ),
        "holed-wall": _paper_scene(
            "holed-wall",
            "Paper env 3 (eq. 84): a wall 4 < x < 5.5, a disk of radius 10 m about the x axis "
            "through (y, z) = (3, -8.5), with a hole of radius 0.5 m.",
            (
                Disk(
                    center=(4.75, 3.0, -8.5),
                    axis=(1.0, 0.0, 0.0),
                    thickness=1.5,
                    radius=10.0,
                    hole_radius=0.5,
                ),
            ),
        ),
    }
    return tuple(scenes.items())


def preset_names() -> tuple[str, ...]:
    """Names of the presets (without aliases)."""
    return tuple(presets())


def preset(name: str) -> Scene:
    """The preset called ``name`` (or an alias ``env1``..``env3``; case-insensitive)."""
    key = name.strip().lower()
    key = ALIASES.get(key, key)
    table = presets()
    if key not in table:
        known = ", ".join([*table, *ALIASES])
        raise SceneError(f"unknown preset {name!r}; presets: {known}", field="scene")
    return table[key]


def resolve_scene(name_or_path: str | os.PathLike[str] | Scene) -> Scene:
    """A scene from a preset name, an alias, a TOML file path, or a :class:`Scene` (returned).

    A string that names a preset wins over a file of the same name in the working folder; a
    string ending in ``.toml`` or naming an existing file is read as a file.
    """
    if isinstance(name_or_path, Scene):
        return name_or_path
    text = os.fspath(name_or_path)
    key = text.strip().lower()
    if isinstance(name_or_path, str) and (key in presets() or key in ALIASES):
        return preset(key)
    from uuvkit.scene.examples import EXAMPLES, example_path

    path = Path(text)
    if isinstance(name_or_path, str) and key in EXAMPLES and not path.exists():
        path = example_path(key)
    if path.suffix.lower() == ".toml" or path.exists():
        from uuvkit.scene.serialize import load_scene

        return load_scene(path)
    known = ", ".join([*presets(), *ALIASES])
    raise SceneError(
        f"unknown scene {text!r}: not a preset ({known}) nor a .toml file", field="scene"
    )
