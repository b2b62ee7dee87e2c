"""The one list of mission formats: name -> the file it writes, its writer, what it needs.

Adding a format is one module with a writer ``write(export, target)`` (``export`` an
:class:`uuvkit.export.mission.Export`, ``target`` the path to write) and one line in
:data:`BUILTIN`; or, from outside uuvkit, one :func:`register_format` call. ``uuvkit export
--format`` lists and accepts exactly the registered names, and an unknown name is refused with
the known ones. This module imports nothing heavy, so the command's ``--help`` stays fast.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uuvkit.errors import ParameterError

Writer = Callable[[Any, Path], None]


@dataclass(frozen=True, kw_only=True)
class ExportFormat:
    """One mission format.

    Attributes
    ----------
    name
        What ``--format`` says (``"qgc-plan"``).
    filename
        The file (or folder) written into the output folder.
    writer
        ``write(export, target)``.
    needs_earth
        True when the format carries latitude and longitude (so needs an origin).
    description
        One line for ``--help``.
    """

    name: str
    filename: str
    writer: Writer
    needs_earth: bool = True
    description: str = ""

    def write(self, export: Any, target: Path) -> None:
        """Write ``export`` to ``target`` with this format's writer."""
        self.writer(export, target)


def builtin_writer(name: str) -> Writer:
    """The writer ``name`` of :mod:`uuvkit.export.writers`, imported when it first writes (so
    that this module, and ``uuvkit export --help``, import no numerics)."""

    def write(export: Any, target: Path) -> None:
        from uuvkit.export import writers

        getattr(writers, name)(export, target)

    write.__name__ = name
    return write


#: The formats uuvkit ships, one line each.
BUILTIN = (
    ExportFormat(name="qgc-plan", filename="mission.plan",
                 writer=builtin_writer("write_qgc_plan"),
                 description="QGroundControl plan (ArduSub)"),
    ExportFormat(name="qgc-wpl", filename="mission.waypoints",
                 writer=builtin_writer("write_qgc_wpl"),
                 description="QGC WPL 110 text (ArduSub, Mission Planner)"),
    ExportFormat(name="geojson", filename="path.geojson",
                 writer=builtin_writer("write_geojson"), description="GeoJSON (GIS)"),
    ExportFormat(name="csv", filename="waypoints.csv",
                 writer=builtin_writer("write_csv"), description="CSV, one row a waypoint"),
    ExportFormat(name="rosbag2", filename="rosbag2",
                 writer=builtin_writer("write_rosbag2"), needs_earth=False,
                 description="ROS 2 bag with a nav_msgs/Path (local frame)"),
)
#: Name -> format: every format ``uuvkit export`` knows.
FORMATS: dict[str, ExportFormat] = {}


def register_format(format: ExportFormat, *, replace: bool = False) -> ExportFormat:
    """Add ``format`` to :data:`FORMATS` (a name already there is refused unless ``replace``)."""
    if not isinstance(format, ExportFormat):
        raise ParameterError(f"must be an ExportFormat, got {type(format).__name__}",
                             field="format")
    if format.name in FORMATS and not replace:
        raise ParameterError(f"{format.name!r} is registered already", field="format")
    FORMATS[format.name] = format
    return format


def unregister_format(name: str) -> None:
    """Remove a format (an unknown name is an error)."""
    export_format(name)
    del FORMATS[name]


def export_format(name: str) -> ExportFormat:
    """The registered format ``name``; an unknown one raises ``ParameterError`` (``format``)."""
    found = FORMATS.get(name) if isinstance(name, str) else None
    if found is None:
        raise ParameterError(f"unknown format {name!r}: one of {', '.join(FORMATS)}",
                             field="format")
    return found


def format_names() -> tuple[str, ...]:
    """The registered names, in registration order."""
    return tuple(FORMATS)


for _format in BUILTIN:
    register_format(_format)
