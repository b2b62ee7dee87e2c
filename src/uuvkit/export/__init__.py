"""Missions out and in: a planned path as waypoints whose straight legs are certified, written
for QGroundControl / ArduSub (``.plan``, ``.waypoints``), GIS (GeoJSON), spreadsheets (CSV) and
ROS 2 (a bag with a ``nav_msgs/msg/Path``); missions made elsewhere read back and checked.

Names load on first use (pymavlink, rosbags and pyproj are the ``export`` extra)::

    from uuvkit.export import certified_waypoints, export_mission, check_mission
"""

from __future__ import annotations

from uuvkit._lazy import lazy_exports

#: Public name -> module that defines it (loaded on first access).
_EXPORTS = {
    "Waypoints": "uuvkit.export.waypoints",
    "certified_waypoints": "uuvkit.export.waypoints",
    "certify_leg": "uuvkit.export.waypoints",
    "Mission": "uuvkit.export.formats",
    "read_mission": "uuvkit.export.formats",
    "FORMATS": "uuvkit.export.registry",
    "ExportFormat": "uuvkit.export.registry",
    "register_format": "uuvkit.export.registry",
    "export_format": "uuvkit.export.registry",
    "LegSpeeds": "uuvkit.export.speeds",
    "leg_speeds": "uuvkit.export.speeds",
    "Export": "uuvkit.export.mission",
    "export_mission": "uuvkit.export.mission",
    "plan_mission": "uuvkit.export.mission",
    "check_mission": "uuvkit.export.mission",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("uuvkit.export", _EXPORTS, globals())
