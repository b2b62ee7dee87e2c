"""Scenes to and from TOML (schema in ``docs/scenes.md``).

Loading checks every field and refuses any problem with one :class:`~uuvkit.errors.SceneError`
naming the file and the field (``reef.toml: obstacles[1].radius: must be > 0, got -1.0``):
missing or unknown fields, wrong types, wrong vector lengths, NaN or inf, non-positive sizes,
unknown obstacle types, empty bounds, too many obstacles, a start or goal inside an obstacle or
outside the bounds. Saving then loading gives back an equal scene (floats are written exactly).
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from uuvkit import validation
from uuvkit.errors import SceneError
from uuvkit.io import atomic_write_text, load_with_source
from uuvkit.scene.checks import describe
from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.mesh.solid import MeshObstacle
from uuvkit.scene.primitives.obstacles import OBSTACLE_TYPES, REQUIRED, Obstacle, obstacle_fields
from uuvkit.scene.scene import MAX_OBSTACLES, Scene
from uuvkit.scene.terrain.solid import Terrain

_SCENE_REQUIRED = ("name", "start", "goal", "bounds")
_SCENE_OPTIONAL = ("description", "clearance", "obstacles", "origin", "terrain", "current")
_BOUNDS_FIELDS = ("min", "max")
_MESH_REQUIRED = ("type", "file")
_MESH_OPTIONAL = ("translate", "rotate_deg", "scale")


def _dotted(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _check_keys(
    data: Mapping[str, Any], required: Iterable[str], optional: Iterable[str], prefix: str,
    what: str,
) -> None:
    """Refuse unknown and missing keys of one table, naming the first one."""
    validation.check_keys(data, required, optional, error=SceneError, prefix=prefix, what=what)


def _table(value: Any, field: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SceneError(f"must be a table, got {describe(value)}", field=field)
    return value


def _resolve(value: Any, base: Path | None, field: str) -> str:
    """A file path from a scene file, relative to the scene file's folder ``base``."""
    if not isinstance(value, str) or not value.strip():
        raise SceneError(f"must be a file path, got {describe(value)}", field=field)
    path = Path(value).expanduser()
    if not path.is_absolute() and base is not None:
        path = base / path
    return os.path.normpath(os.path.abspath(path))


def mesh_from_mapping(data: Mapping[str, Any], field: str, base: Path | None) -> MeshObstacle:
    """One ``type = "mesh"`` obstacle table (file relative to ``base``)."""
    _check_keys(data, _MESH_REQUIRED, _MESH_OPTIONAL, field, "a mesh")
    try:
        return MeshObstacle(file=_resolve(data["file"], base, "file"),
                            **{k: data[k] for k in _MESH_OPTIONAL if k in data})
    except SceneError as exc:
        raise exc.with_prefix(field) from None


def obstacle_from_mapping(data: Any, field: str = "obstacle") -> Obstacle:
    """Build one obstacle from its table (``type`` plus the class's fields)."""
    table = _table(data, field)
    known = ", ".join([*OBSTACLE_TYPES, "mesh"])
    if "type" not in table:
        raise SceneError(f"missing; one of {known}", field=f"{field}.type")
    kind = table["type"]
    if not isinstance(kind, str) or kind not in OBSTACLE_TYPES:
        shown = repr(kind) if isinstance(kind, str) else describe(kind)
        raise SceneError(f"unknown obstacle type {shown}; known: {known}", field=f"{field}.type")
    cls = OBSTACLE_TYPES[kind]
    fields = obstacle_fields(cls)
    required = ["type"] + [name for name, default in fields.items() if default is REQUIRED]
    optional = [name for name, default in fields.items() if default is not REQUIRED]
    _check_keys(table, required, optional, field, f"a {kind}")
    try:
        return cls(**{name: table[name] for name in fields if name in table})
    except SceneError as exc:
        raise exc.with_prefix(field) from None


def obstacle_to_mapping(obstacle: Obstacle) -> dict[str, Any]:
    """One obstacle as a table (``None`` fields, i.e. an infinite cylinder's length, left out)."""
    out: dict[str, Any] = {"type": obstacle.kind}
    for name in obstacle_fields(type(obstacle)):
        value = getattr(obstacle, name)
        if value is not None:
            out[name] = list(value) if isinstance(value, tuple) else value
    return out


def scene_from_mapping(data: Mapping[str, Any], base: str | os.PathLike[str] | None = None
                       ) -> Scene:
    """Build a :class:`Scene` from a parsed TOML mapping in the schema of ``docs/scenes.md``.

    ``base`` is the folder that relative data file paths (``[terrain].file``, mesh ``file``)
    are taken from: the scene file's folder (None: the working folder).
    """
    folder = Path(base) if base is not None else None
    table = _table(data, "scene")
    _check_keys(table, _SCENE_REQUIRED, _SCENE_OPTIONAL, "", "a scene")
    bounds = _table(table["bounds"], "bounds")
    _check_keys(bounds, _BOUNDS_FIELDS, (), "bounds", "bounds")
    raw_obstacles = table.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        raise SceneError(
            f"must be an array of tables ([[obstacles]]), got {describe(raw_obstacles)}",
            field="obstacles",
        )
    if len(raw_obstacles) > MAX_OBSTACLES:
        raise SceneError(
            f"at most {MAX_OBSTACLES} obstacles, got {len(raw_obstacles)}", field="obstacles"
        )
    primitives: list[Obstacle] = []
    meshes: list[MeshObstacle] = []
    for j, item in enumerate(raw_obstacles):
        if isinstance(item, Mapping) and item.get("type") == "mesh":
            meshes.append(mesh_from_mapping(item, f"obstacles[{j}]", folder))
        else:
            primitives.append(obstacle_from_mapping(item, f"obstacles[{j}]"))
    obstacles = tuple(primitives)
    origin = None
    if "origin" in table:
        raw = _table(table["origin"], "origin")
        _check_keys(raw, ("latitude", "longitude"), (), "origin", "[origin]")
        origin = LocalFrame(latitude=raw["latitude"], longitude=raw["longitude"])
    terrain = None
    if "terrain" in table:
        raw = _table(table["terrain"], "terrain")
        _check_keys(raw, ("file",), ("variable",), "terrain", "[terrain]")
        terrain = Terrain(file=_resolve(raw["file"], folder, "terrain.file"),
                          variable=raw.get("variable"))
        if terrain.data.geographic and origin is None:
            raise SceneError("a lat/lon grid needs an [origin] table (latitude, longitude)",
                             field="terrain.file")
    current = current_from_mapping(table["current"], folder, origin) if "current" in table \
        else None
    return Scene(
        name=table["name"],
        description=table.get("description", ""),
        start=table["start"],
        goal=table["goal"],
        bounds_min=bounds["min"],
        bounds_max=bounds["max"],
        clearance=table.get("clearance", 0.0),
        obstacles=obstacles,
        origin=origin,
        terrain=terrain,
        meshes=tuple(meshes),
        current=current,
    )


def current_from_mapping(data: Any, base: Path | None, origin: LocalFrame | None
                         ) -> CurrentField:
    """The ``[current]`` table: ``velocity = [x, y, z]`` (m/s) or ``file = "..."``."""
    raw = _table(data, "current")
    _check_keys(raw, (), ("velocity", "file"), "current", "[current]")
    if ("velocity" in raw) == ("file" in raw):
        raise SceneError("give exactly one of velocity = [x, y, z] (m/s) or file = \"...\"",
                         field="current")
    if "velocity" in raw:
        return CurrentField.constant(raw["velocity"])
    from uuvkit.scene.current.reader import read_current

    return read_current(_resolve(raw["file"], base, "current.file"), frame=origin)


def _written_path(path: str, base: Path | None) -> str:
    if base is None:
        return str(Path(path).resolve())
    try:
        return os.path.relpath(Path(path).resolve(), base.resolve())
    except ValueError:  # another drive (Windows)
        return str(Path(path).resolve())


def scene_to_mapping(scene: Scene, base: str | os.PathLike[str] | None = None
                     ) -> dict[str, Any]:
    """The scene as a mapping in the TOML schema (inverse of :func:`scene_from_mapping`).

    Data file paths are written absolute, or relative to ``base`` (a folder) when given.
    """
    folder = Path(base) if base is not None else None
    out: dict[str, Any] = {"name": scene.name}
    if scene.description:
        out["description"] = scene.description
    out["start"] = list(scene.start)
    out["goal"] = list(scene.goal)
    out["clearance"] = scene.clearance
    out["bounds"] = {"min": list(scene.bounds_min), "max": list(scene.bounds_max)}
    if scene.origin is not None:
        out["origin"] = {"latitude": scene.origin.latitude,
                         "longitude": scene.origin.longitude}
    if scene.terrain is not None:
        out["terrain"] = {"file": _written_path(scene.terrain.file, folder)}
        if scene.terrain.variable is not None:
            out["terrain"]["variable"] = scene.terrain.variable
    if scene.current is not None:
        out["current"] = current_to_mapping(scene.current, folder)
    obstacles = [obstacle_to_mapping(o) for o in scene.obstacles]
    for mesh in scene.meshes:
        entry: dict[str, Any] = {"type": "mesh", "file": _written_path(mesh.file, folder)}
        if mesh.translate != (0.0, 0.0, 0.0):
            entry["translate"] = list(mesh.translate)
        if mesh.rotate_deg != (0.0, 0.0, 0.0):
            entry["rotate_deg"] = list(mesh.rotate_deg)
        if mesh.scale != 1.0:
            entry["scale"] = mesh.scale
        obstacles.append(entry)
    if obstacles:
        out["obstacles"] = obstacles
    return out


def current_to_mapping(current: CurrentField, base: Path | None) -> dict[str, Any]:
    """The ``[current]`` table of a field (a constant's velocity, or its file)."""
    if current.file is not None:
        return {"file": _written_path(current.file, base)}
    if not current.is_constant:
        raise SceneError("a gridded current built in memory has no file to name: write it "
                         "with uuvkit.scene.current.reader.write_current first",
                         field="current")
    return {"velocity": [float(c) for c in current.values[0, 0, 0, 0]]}


#: A multi-line array of number literals as tomli_w writes it (strings never match: tomli_w
#: escapes newlines inside them).
_NUMBER_ARRAY = re.compile(r"\[\n((?:[ ]+[-+0-9.eE]+,\n)+)[ ]*\]")


def _one_line_arrays(text: str) -> str:
    """``[\n    1.0,\n    2.0,\n]`` -> ``[1.0, 2.0]``, as people write vectors by hand."""
    return _NUMBER_ARRAY.sub(
        lambda m: "[" + ", ".join(v.strip().rstrip(",") for v in m.group(1).splitlines()) + "]",
        text,
    )


def scene_to_toml(scene: Scene, base: str | os.PathLike[str] | None = None) -> str:
    """The scene as TOML text (vectors on one line); data paths relative to ``base``."""
    import tomli_w

    return _one_line_arrays(tomli_w.dumps(scene_to_mapping(scene, base)))


def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read a scene file; any problem raises :class:`SceneError` naming the file and the field.

    Data files (``[terrain]``, meshes) are found relative to the scene file's folder.
    """
    folder = Path(path).parent
    return load_with_source(path, lambda data: scene_from_mapping(data, folder))


def save_scene(scene: Scene, path: str | os.PathLike[str]) -> Path:
    """Write the scene as TOML, atomically (data paths relative to its folder); returns it."""
    return atomic_write_text(path, scene_to_toml(scene, Path(path).parent))
