"""The writers of the built-in formats (:data:`uuvkit.export.registry.BUILTIN`): each takes an
:class:`uuvkit.export.mission.Export` and the path to write."""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from uuvkit.export.formats import (
    Mission,
    dump_json,
    geojson,
    qgc_plan,
    qgc_wpl,
    waypoints_csv,
)
from uuvkit.export.formats import write_rosbag2 as _rosbag2
from uuvkit.io import atomic_write_text
from uuvkit.planning.result import PlanResult


class Export(Protocol):
    """What a writer reads of an :class:`uuvkit.export.mission.Export` (named by its members,
    not imported: the mission module looks the writers up, so importing it would be a ring)."""

    @property
    def mission(self) -> Mission:
        """The certified waypoints as a mission."""
        ...

    @property
    def plan(self) -> PlanResult:
        """The plan the mission flies."""
        ...

    @property
    def ros_distro(self) -> str:
        """The ROS 2 distribution of a bag."""
        ...

#: Spacing of the poses of the ROS 2 path and of GeoJSON's LineString, m.
POSE_SPACING = 0.1


def write_qgc_plan(export: Export, target: Path) -> None:
    """QGroundControl's ``.plan``."""
    atomic_write_text(target, dump_json(qgc_plan(export.mission)))


def write_qgc_wpl(export: Export, target: Path) -> None:
    """QGC WPL 110 text."""
    atomic_write_text(target, qgc_wpl(export.mission))


def write_geojson(export: Export, target: Path) -> None:
    """A GeoJSON FeatureCollection with the spline sampled every POSE_SPACING m."""
    path = export.plan.path()
    atomic_write_text(target, dump_json(geojson(export.mission, path.resample(POSE_SPACING))))


def write_csv(export: Export, target: Path) -> None:
    """One CSV row a waypoint."""
    atomic_write_text(target, waypoints_csv(export.mission))


def write_rosbag2(export: Export, target: Path) -> None:
    """A ROS 2 bag for ``export.ros_distro`` with the spline's poses every POSE_SPACING m."""
    path = export.plan.path()
    k = path.resample_parameters(POSE_SPACING)
    _rosbag2(target, path.position(k), path.derivative(k, 1), distro=export.ros_distro)
