"""How a solid kind sits in a scene and in a scene file: its source, its table, its reader.

A scene holds each solid as a **source** (:class:`SolidSource`: what its file says, such as
:class:`~uuvkit.scene.terrain.solid.Terrain`), which builds the solid's distance field for the
scene's frame and bounds (:class:`SolidSite`). A kind that a scene file can name registers a
:class:`SceneTable` with its :class:`~uuvkit.scene.solids.SolidKind`: the TOML key, a reader
``read(table, context) -> source`` and a writer ``write(source, base) -> dict``; the scene file
reader and writer (:mod:`uuvkit.scene.serialize`) look the kinds up instead of naming them.
The helpers below (keys, file paths) are the ones every reader and writer shares.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from uuvkit import validation
from uuvkit.errors import SceneError
from uuvkit.registry import load
from uuvkit.scene.checks import Vector3, describe
from uuvkit.scene.field import SolidField
from uuvkit.scene.geodesy.frame import LocalFrame

#: The :class:`~uuvkit.scene.scene.Scene` field holding the sources of kinds without a field
#: of their own (every kind but the shipped terrain and meshes).
LAYERS = "layers"


@dataclass(frozen=True, kw_only=True)
class SolidSite:
    """Where a scene places its solids: its local frame and its bounds (m)."""

    origin: LocalFrame | None
    lower: Vector3
    upper: Vector3


@runtime_checkable
class SolidSource(Protocol):
    """One solid of a scene as its file describes it (frozen; equality compares the file's
    values)."""

    @property
    def solid_kind(self) -> str:
        """Its kind in :data:`uuvkit.scene.solids.SOLIDS` (the compiled tuple's ``kind``)."""
        ...

    @property
    def label(self) -> str:
        """How messages name it (``"seabed"``, ``"mesh /data/pier.stl"``)."""
        ...

    def solid_field(self, site: SolidSite) -> SolidField:
        """Its distance field in the scene's frame and bounds."""
        ...


@dataclass(frozen=True, kw_only=True)
class TableContext:
    """What a reader knows besides its table.

    Attributes
    ----------
    base
        The scene file's folder (relative data paths start there), or None (the working folder).
    origin
        The scene's ``[origin]`` frame, or None.
    bounds_min, bounds_max
        The scene's ``bounds`` as written (not yet checked: the scene checks them).
    field
        The table's field in messages (``"terrain"``, ``"obstacles[2]"``).
    """

    base: Path | None
    origin: LocalFrame | None
    bounds_min: Any
    bounds_max: Any
    field: str


Reader = Callable[[Mapping[str, Any], TableContext], SolidSource]
Writer = Callable[[Any, "Path | None"], dict[str, Any]]


@dataclass(frozen=True, kw_only=True)
class SceneTable:
    """How a scene file holds one solid kind.

    Attributes
    ----------
    key
        The top-level table's name (``[terrain]``), or with ``in_obstacles`` the ``type`` of
        its ``[[obstacles]]`` entries (``"mesh"``).
    read
        ``read(table, context) -> source``, or ``"module:function"`` naming it; the table of an
        obstacle entry includes its ``type``. It raises a ``SceneError`` naming the field.
    write
        ``write(source, base) -> dict``: the table again (without an obstacle entry's ``type``),
        data paths relative to the folder ``base`` (absolute when None).
    many
        A scene may hold several: an array of tables (``[[key]]``); otherwise one ``[key]``.
    in_obstacles
        Its entries are ``[[obstacles]]`` of ``type = key`` (always ``many``).
    slot
        The ``Scene`` field holding its sources: :data:`LAYERS` for every new kind.
    """

    key: str
    read: str | Reader
    write: str | Writer
    many: bool = False
    in_obstacles: bool = False
    slot: str = LAYERS

    def reader(self) -> Reader:
        """The reader (imported on first use)."""
        return load(self.read) if isinstance(self.read, str) else self.read  # type: ignore[no-any-return]

    def writer(self) -> Writer:
        """The writer (imported on first use)."""
        return load(self.write) if isinstance(self.write, str) else self.write  # type: ignore[no-any-return]


def check_table_keys(data: Mapping[str, Any], required: Iterable[str],
                     optional: Iterable[str], prefix: str, what: str) -> None:
    """Refuse unknown and missing keys of one table, naming the first one."""
    validation.check_keys(data, required, optional, error=SceneError, prefix=prefix, what=what)


def as_table(value: Any, field: str) -> Mapping[str, Any]:
    """``value`` if it is a table, else a ``SceneError`` naming ``field``."""
    if not isinstance(value, Mapping):
        raise SceneError(f"must be a table, got {describe(value)}", field=field)
    return value


def resolve_path(value: Any, base: Path | None, field: str) -> str:
    """A file path from a scene file, relative to the scene file's folder ``base``."""
    if not isinstance(value, str) or not value.strip():
        raise SceneError(f"must be a file path, got {describe(value)}", field=field)
    path = Path(value).expanduser()
    if not path.is_absolute() and base is not None:
        path = base / path
    return os.path.normpath(os.path.abspath(path))


def written_path(path: str, base: Path | None) -> str:
    """``path`` as a scene file writes it: relative to the folder ``base``, or absolute."""
    if base is None:
        return str(Path(path).resolve())
    try:
        return os.path.relpath(Path(path).resolve(), base.resolve())
    except ValueError:  # another drive (Windows)
        return str(Path(path).resolve())
