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
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from uuvkit.errors import SceneError
from uuvkit.io import atomic_write_text, load_with_source
from uuvkit.scene.checks import describe
from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.primitives.obstacles import OBSTACLE_TYPES, REQUIRED, Obstacle, obstacle_fields
from uuvkit.scene.scene import MAX_OBSTACLES, Scene
from uuvkit.scene.solids import SOLIDS, obstacle_table, scene_tables
from uuvkit.scene.tables import (
    LAYERS,
    SceneTable,
    SolidSource,
    TableContext,
    as_table,
    check_table_keys,
    resolve_path,
    written_path,
)

_SCENE_REQUIRED = ("name", "start", "goal", "bounds")
_BOUNDS_FIELDS = ("min", "max")


def obstacle_from_mapping(data: Any, field: str = "obstacle") -> Obstacle:
    """Build one obstacle from its table (``type`` plus the class's fields)."""
    table = as_table(data, field)
    if "type" not in table:
        raise SceneError(f"missing; one of {_known_types()}", field=f"{field}.type")
    kind = table["type"]
    if not isinstance(kind, str) or kind not in OBSTACLE_TYPES:
        shown = repr(kind) if isinstance(kind, str) else describe(kind)
        raise SceneError(f"unknown obstacle type {shown}; known: {_known_types()}",
                         field=f"{field}.type")
    cls = OBSTACLE_TYPES[kind]
    fields = obstacle_fields(cls)
    required = ["type"] + [name for name, default in fields.items() if default is REQUIRED]
    optional = [name for name, default in fields.items() if default is not REQUIRED]
    check_table_keys(table, required, optional, field, f"a {kind}")
    try:
        return cls(**{name: table[name] for name in fields if name in table})
    except SceneError as exc:
        raise exc.with_prefix(field) from None


def _known_types() -> str:
    """The ``type`` values an ``[[obstacles]]`` entry may have (for a refusal's message: a
    walk of the solid registry, not made per obstacle read)."""
    return ", ".join([*OBSTACLE_TYPES, *(t.key for t in scene_tables() if t.in_obstacles)])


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
    are taken from: the scene file's folder (None: the working folder). Each solid table is
    read by its kind's reader (:func:`uuvkit.scene.solids.scene_tables`).
    """
    folder = Path(base) if base is not None else None
    table = as_table(data, "scene")
    _check_scene_keys(table)
    bounds = as_table(table["bounds"], "bounds")
    check_table_keys(bounds, _BOUNDS_FIELDS, (), "bounds", "bounds")
    origin = _origin(table)
    context = TableContext(base=folder, origin=origin, bounds_min=bounds.get("min"),
                           bounds_max=bounds.get("max"), field="")
    primitives, found = _obstacles(table.get("obstacles", []), context)
    found += _solid_tables(table, context)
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
        obstacles=primitives,
        origin=origin,
        current=current,
        **_slots(found),
    )


def _check_scene_keys(table: Mapping[str, Any]) -> None:
    """The scene's keys: the fixed ones and the registered kinds' tables; an unknown table is
    refused as a table (``toy_floor: unknown table; ...``)."""
    tables = [t.key for t in scene_tables() if not t.in_obstacles]
    optional = ("description", "clearance", "obstacles", "origin", *tables, "current")
    for key, value in table.items():
        if key not in (*_SCENE_REQUIRED, *optional) and _is_table(value):
            known = ", ".join(("bounds", "origin", *tables, "current", "obstacles"))
            raise SceneError(f"unknown table; a scene's tables are {known}", field=str(key))
    check_table_keys(table, _SCENE_REQUIRED, optional, "", "a scene")


def _is_table(value: Any) -> bool:
    """A TOML table or array of tables."""
    return isinstance(value, Mapping) or (
        isinstance(value, list) and bool(value) and all(isinstance(v, Mapping) for v in value))


def _origin(table: Mapping[str, Any]) -> LocalFrame | None:
    """The ``[origin]`` table's frame, or None."""
    if "origin" not in table:
        return None
    raw = as_table(table["origin"], "origin")
    check_table_keys(raw, ("latitude", "longitude"), (), "origin", "[origin]")
    return LocalFrame(latitude=raw["latitude"], longitude=raw["longitude"])


Found = list[tuple[SceneTable, SolidSource]]


def _obstacles(raw: Any, context: TableContext) -> tuple[tuple[Obstacle, ...], Found]:
    """The ``[[obstacles]]``: the primitives, and the solids of kinds kept there (meshes)."""
    if not isinstance(raw, list):
        raise SceneError(f"must be an array of tables ([[obstacles]]), got {describe(raw)}",
                         field="obstacles")
    if len(raw) > MAX_OBSTACLES:
        raise SceneError(f"at most {MAX_OBSTACLES} obstacles, got {len(raw)}",
                         field="obstacles")
    primitives: list[Obstacle] = []
    found: Found = []
    for j, item in enumerate(raw):
        field = f"obstacles[{j}]"
        kind = obstacle_table(item.get("type")) if isinstance(item, Mapping) else None
        if kind is None:
            primitives.append(obstacle_from_mapping(item, field))
        else:
            found.append((kind, kind.reader()(item, replace(context, field=field))))
    return tuple(primitives), found


def _solid_tables(table: Mapping[str, Any], context: TableContext) -> Found:
    """The top-level solid tables present (``[terrain]``, ``[[key]]`` of a ``many`` kind),
    each read by its kind's reader."""
    found: Found = []
    for kind in scene_tables():
        if kind.in_obstacles or kind.key not in table:
            continue
        value = table[kind.key]
        if not kind.many:
            items = [(kind.key, as_table(value, kind.key))]
        elif isinstance(value, list):
            items = [(f"{kind.key}[{i}]", as_table(v, f"{kind.key}[{i}]"))
                     for i, v in enumerate(value)]
        else:
            raise SceneError(f"must be an array of tables ([[{kind.key}]]), got "
                             f"{describe(value)}", field=kind.key)
        found += [(kind, kind.reader()(item, replace(context, field=field)))
                  for field, item in items]
    return found


def _slots(found: Found) -> dict[str, Any]:
    """The ``Scene`` keyword arguments holding the sources read (each kind's ``slot``)."""
    slots: dict[str, Any] = {}
    for kind, source in found:
        if kind.slot == LAYERS or kind.many:
            slots[kind.slot] = (*slots.get(kind.slot, ()), source)
        else:
            slots[kind.slot] = source
    return slots


def current_from_mapping(data: Any, base: Path | None, origin: LocalFrame | None
                         ) -> CurrentField:
    """The ``[current]`` table: ``velocity = [x, y, z]`` (m/s) or ``file = "..."``."""
    raw = as_table(data, "current")
    check_table_keys(raw, (), ("velocity", "file"), "current", "[current]")
    if ("velocity" in raw) == ("file" in raw):
        raise SceneError("give exactly one of velocity = [x, y, z] (m/s) or file = \"...\"",
                         field="current")
    if "velocity" in raw:
        return CurrentField.constant(raw["velocity"])
    from uuvkit.scene.current.reader import read_current

    return read_current(resolve_path(raw["file"], base, "current.file"), frame=origin)


def scene_to_mapping(scene: Scene, base: str | os.PathLike[str] | None = None
                     ) -> dict[str, Any]:
    """The scene as a mapping in the TOML schema (inverse of :func:`scene_from_mapping`).

    Data file paths are written absolute, or relative to ``base`` (a folder) when given; each
    solid is written by its kind's writer.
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
    obstacles = [obstacle_to_mapping(o) for o in scene.obstacles]
    for source in scene.solid_sources:
        _write_source(source, folder, out, obstacles)
    if scene.current is not None:
        out["current"] = current_to_mapping(scene.current, folder)
    if obstacles:
        out["obstacles"] = obstacles
    return out


def _write_source(source: SolidSource, base: Path | None, out: dict[str, Any],
                  obstacles: list[dict[str, Any]]) -> None:
    """Add one solid's table to ``out`` (or its entry to ``obstacles``) by its kind's writer."""
    kind = SOLIDS.get(source.solid_kind).table
    if kind is None:
        raise SceneError(f"solid kind {source.solid_kind!r} has no scene-file table to write "
                         "(register its SolidKind with a SceneTable)", field="layers")
    entry = kind.writer()(source, base)
    if kind.in_obstacles:
        obstacles.append({"type": kind.key, **entry})
    elif kind.many:
        out.setdefault(kind.key, []).append(entry)
    elif kind.key in out:
        raise SceneError(f"a scene file holds one [{kind.key}] table, the scene has more",
                         field="layers")
    else:
        out[kind.key] = entry


def current_to_mapping(current: CurrentField, base: Path | None) -> dict[str, Any]:
    """The ``[current]`` table of a field (a constant's velocity, or its file)."""
    if current.file is not None:
        return {"file": written_path(current.file, base)}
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
