"""Mission files out (QGroundControl plan and WPL, GeoJSON, CSV, ROS 2 bag) and back in.

Every writer takes a :class:`Mission`: waypoints in the scene's local frame (x east, y north,
z up, m) and the WGS 84 tangent plane (:class:`uuvkit.scene.geodesy.LocalFrame`) that ties it
to the Earth. The MAVLink numbers come from pymavlink's ArduPilot dialect (not typed in by
hand): ``MAV_CMD_NAV_WAYPOINT`` (16), ``MAV_CMD_DO_CHANGE_SPEED`` (178),
``MAV_FRAME_GLOBAL_RELATIVE_ALT`` (3), ``MAV_FRAME_GLOBAL_TERRAIN_ALT`` (10),
``MAV_AUTOPILOT_ARDUPILOTMEGA`` (3, QGroundControl's ``firmwareType``) and
``MAV_TYPE_SUBMARINE`` (12, its ``vehicleType``).

Altitudes: in the relative frame (3) a waypoint's altitude is its z, negative below the surface,
which is how ArduSub reads a depth; in the terrain frame (10) it is the height above the seabed,
positive. The ROS 2 bag holds one ``nav_msgs/msg/Path`` in frame ``map`` (ENU, the local frame)
with poses along the spline at a fixed spacing, each oriented along the tangent (yaw from the
horizontal tangent, pitch from its climb, no roll), written with the pure-Python ``rosbags``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.io import atomic_write_folder
from uuvkit.scene.geodesy import LocalFrame

AltitudeFrame = Literal["relative", "terrain"]
#: The formats ``uuvkit export`` writes, and the file each writes.
FORMATS = {"qgc-plan": "mission.plan", "qgc-wpl": "mission.waypoints",
           "geojson": "path.geojson", "csv": "waypoints.csv", "rosbag2": "rosbag2"}
#: The ROS 2 topic of the path.
PATH_TOPIC = "/uuvkit/path"


def mavlink() -> Any:
    """pymavlink's ArduPilot dialect (the MAVLink enum values), imported on first use."""
    try:
        from pymavlink.dialects.v20 import ardupilotmega
    except ImportError as exc:  # pragma: no cover - installed with the export extra
        raise ParameterError("mission export needs pymavlink: pip install 'uuvkit[export]'",
                             field="format") from exc
    return ardupilotmega


@dataclass(frozen=True, kw_only=True)
class Mission:
    """Waypoints to fly, in the local frame, with the frame's tie to the Earth.

    Attributes
    ----------
    points
        ``(m, 3)`` waypoints (x east, y north, z up), m; the first is where the vehicle starts.
    frame
        The local frame's WGS 84 tangent plane.
    speed
        Planned speed through the water, m/s (> 0).
    altitude_frame
        ``"relative"`` (altitude = z, negative below the surface) or ``"terrain"``.
    terrain_height
        ``(m,)`` the waypoints' height above the seabed, m (for the terrain frame).
    """

    points: FloatArray
    frame: LocalFrame
    speed: float
    altitude_frame: AltitudeFrame = "relative"
    terrain_height: FloatArray | None = None

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2 \
                or not np.all(np.isfinite(points)):
            raise ParameterError("must be at least two finite [x, y, z]", field="points")
        if not (math.isfinite(self.speed) and self.speed > 0):
            raise ParameterError(f"must be > 0 m/s, got {self.speed}", field="speed")
        if self.altitude_frame == "terrain" and self.terrain_height is None:
            raise ParameterError("the terrain frame needs a seabed in the scene",
                                 field="altitude_frame")
        object.__setattr__(self, "points", points)

    def geodetic(self) -> tuple[FloatArray, FloatArray]:
        """``(latitude, longitude)`` of the waypoints, degrees."""
        lat, lon, _ = self.frame.to_geodetic(self.points[:, 0], self.points[:, 1],
                                             self.points[:, 2])
        return np.asarray(lat), np.asarray(lon)

    def altitudes(self) -> FloatArray:
        """``(m,)`` the altitude each item carries, m (z, or the height above the seabed)."""
        if self.altitude_frame == "terrain":
            return np.asarray(self.terrain_height, dtype=np.float64)
        return self.points[:, 2].copy()

    def mav_frame(self) -> int:
        """The MAVLink frame of the waypoint items."""
        mav = mavlink()
        return int(mav.MAV_FRAME_GLOBAL_TERRAIN_ALT if self.altitude_frame == "terrain"
                   else mav.MAV_FRAME_GLOBAL_RELATIVE_ALT)

    def leg_lengths(self) -> FloatArray:
        """``(m - 1,)`` leg lengths, m."""
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)


def _items(mission: Mission) -> list[tuple[int, int, list[float]]]:
    """(command, frame, params[7]) of every mission item: a speed item, then the waypoints."""
    mav = mavlink()
    lat, lon = mission.geodetic()
    alt = mission.altitudes()
    # ground-speed type (1) per MAV_CMD_DO_CHANGE_SPEED; throttle -1: unchanged
    items = [(int(mav.MAV_CMD_DO_CHANGE_SPEED), mission.mav_frame(),
              [1.0, float(mission.speed), -1.0, 0.0, 0.0, 0.0, 0.0])]
    for k in range(mission.points.shape[0]):
        items.append((int(mav.MAV_CMD_NAV_WAYPOINT), mission.mav_frame(),
                      [0.0, 0.0, 0.0, 0.0, float(lat[k]), float(lon[k]), float(alt[k])]))
    return items


def qgc_plan(mission: Mission) -> dict[str, Any]:
    """QGroundControl's JSON plan (``fileType`` "Plan", version 1; mission version 2)."""
    mav = mavlink()
    items = []
    for n, (command, frame, params) in enumerate(_items(mission), start=1):
        is_waypoint = command == mav.MAV_CMD_NAV_WAYPOINT
        items.append({
            "AMSLAltAboveTerrain": None, "Altitude": params[6] if is_waypoint else 0.0,
            "AltitudeMode": 3 if frame == mav.MAV_FRAME_GLOBAL_TERRAIN_ALT else 1,
            "autoContinue": True, "command": command, "doJumpId": n, "frame": frame,
            # QGC writes unused trailing params as 0 for non-navigation items
            "params": params, "type": "SimpleItem"})
    return {
        "fileType": "Plan", "version": 1, "groundStation": "uuvkit",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {
            "cruiseSpeed": float(mission.speed), "hoverSpeed": float(mission.speed),
            "firmwareType": int(mav.MAV_AUTOPILOT_ARDUPILOTMEGA),
            "vehicleType": int(mav.MAV_TYPE_SUBMARINE), "version": 2,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [mission.frame.latitude, mission.frame.longitude, 0.0],
            "items": items,
        },
    }


def qgc_wpl(mission: Mission) -> str:
    """The "QGC WPL 110" text of the same items; line 0 is the home position (frame 0)."""
    mav = mavlink()
    lines = ["QGC WPL 110",
             "\t".join(["0", "1", str(int(mav.MAV_FRAME_GLOBAL)),
                        str(int(mav.MAV_CMD_NAV_WAYPOINT)), "0", "0", "0", "0",
                        repr(mission.frame.latitude), repr(mission.frame.longitude), "0", "1"])]
    for n, (command, frame, params) in enumerate(_items(mission), start=1):
        lines.append("\t".join([str(n), "0", str(frame), str(command),
                                *(repr(float(p)) for p in params), "1"]))
    return "\n".join(lines) + "\n"


def geojson(mission: Mission, samples: FloatArray) -> dict[str, Any]:
    """A FeatureCollection: the path as a LineString of (lon, lat, z) and each waypoint as a
    Point with its index, depth, leg length and speed (RFC 7946: longitude first)."""
    lat, lon, _ = mission.frame.to_geodetic(samples[:, 0], samples[:, 1], samples[:, 2])
    wlat, wlon = mission.geodetic()
    legs = np.concatenate([[0.0], mission.leg_lengths()])
    features: list[dict[str, Any]] = [{
        "type": "Feature",
        "geometry": {"type": "LineString",
                     "coordinates": [[float(a), float(b), float(z)]
                                     for a, b, z in zip(lon, lat, samples[:, 2], strict=True)]},
        "properties": {"name": "planned path", "speed_m_s": float(mission.speed)}}]
    for k, point in enumerate(mission.points):
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point",
                         "coordinates": [float(wlon[k]), float(wlat[k]), float(point[2])]},
            "properties": {"index": k, "x_m": float(point[0]), "y_m": float(point[1]),
                           "z_m": float(point[2]), "depth_m": float(-point[2]),
                           "leg_length_m": float(legs[k]), "speed_m_s": float(mission.speed)}})
    return {"type": "FeatureCollection", "features": features}


def waypoints_csv(mission: Mission) -> str:
    """index, x, y, z, latitude, longitude, depth, leg length, speed; one row a waypoint."""
    lat, lon = mission.geodetic()
    legs = np.concatenate([[0.0], mission.leg_lengths()])
    rows = ["index,x_m,y_m,z_m,latitude_deg,longitude_deg,depth_m,leg_length_m,speed_m_s"]
    for k, (x, y, z) in enumerate(mission.points):
        rows.append(",".join([str(k), *(repr(float(v)) for v in (x, y, z, lat[k], lon[k], -z,
                                                               legs[k], mission.speed))]))
    return "\n".join(rows) + "\n"


def path_poses(samples: FloatArray, tangents: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Positions ``(k, 3)`` and unit quaternions ``(k, 4)`` [x, y, z, w] along the tangents:
    yaw = atan2(t_y, t_x), pitch = -atan2(t_z, |t_xy|) (ROS: z up, a positive pitch noses down),
    roll 0."""
    yaw = np.arctan2(tangents[:, 1], tangents[:, 0])
    pitch = -np.arctan2(tangents[:, 2], np.hypot(tangents[:, 0], tangents[:, 1]))
    cy, sy, cp, sp = np.cos(yaw / 2), np.sin(yaw / 2), np.cos(pitch / 2), np.sin(pitch / 2)
    quaternions = np.column_stack([-sp * sy, sp * cy, cp * sy, cp * cy])  # q = q_yaw * q_pitch
    return samples, quaternions


def write_rosbag2(folder: Path, samples: FloatArray, tangents: FloatArray, *,
                  stamp_ns: int = 0) -> None:
    """A ROS 2 bag (sqlite3, version 8) with one ``nav_msgs/msg/Path`` on :data:`PATH_TOPIC`."""
    try:
        from rosbags.rosbag2 import Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:  # pragma: no cover - installed with the export extra
        raise ParameterError("the rosbag2 format needs rosbags: pip install 'uuvkit[export]'",
                             field="format") from exc
    store = get_typestore(Stores.ROS2_HUMBLE)
    types = store.types
    stamp = types["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9,
                                                  nanosec=stamp_ns % 10**9)
    header = types["std_msgs/msg/Header"](stamp=stamp, frame_id="map")
    positions, quaternions = path_poses(samples, tangents)
    poses = [types["geometry_msgs/msg/PoseStamped"](
        header=header,
        pose=types["geometry_msgs/msg/Pose"](
            position=types["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]),
                                                      z=float(p[2])),
            orientation=types["geometry_msgs/msg/Quaternion"](
                x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))))
        for p, q in zip(positions, quaternions, strict=True)]
    message = types["nav_msgs/msg/Path"](header=header, poses=poses)

    def fill(staged: Path) -> None:
        with Writer(staged, version=8) as writer:
            connection = writer.add_connection(PATH_TOPIC, "nav_msgs/msg/Path", typestore=store)
            writer.write(connection, stamp_ns, store.serialize_cdr(message, "nav_msgs/msg/Path"))

    # a temporary folder renamed when complete: a full disk never leaves a rosbag2.db3
    # without its metadata.yaml under the final name, and re-exporting replaces the old bag
    atomic_write_folder(folder, fill)


# --------------------------------------------------------------------------- reading back


@dataclass(frozen=True, kw_only=True)
class ForeignMission:
    """Waypoints read from a mission file: geodetic, with their altitude frame.

    Attributes
    ----------
    latitude, longitude
        ``(m,)`` degrees.
    altitude
        ``(m,)`` m, in ``frame``'s sense.
    frame
        The MAVLink frame of the waypoints (3: relative, 10: terrain), or 3 for GeoJSON z.
    """

    latitude: FloatArray
    longitude: FloatArray
    altitude: FloatArray
    frame: int

    def local(self, frame: LocalFrame) -> FloatArray:
        """``(m, 3)`` waypoints in the local frame; z is the relative altitude (the inverse of
        :meth:`Mission.geodetic`, which converts each waypoint at its own height)."""
        height = self.altitude if self.frame == 3 else 0.0
        x, y, _ = frame.from_geodetic(self.latitude, self.longitude, height)
        return np.column_stack([x, y, self.altitude])


#: Largest |altitude| (m) a mission waypoint may have: deeper than any ocean, higher than any
#: launch site; 1e308 would overflow the geodesy to inf.
MAX_ALTITUDE = 20_000.0


@dataclass
class _Waypoints:
    """The waypoints of a mission file as they are read, each with the field that holds it."""

    source: str
    lat: list[float] = field(default_factory=list)
    lon: list[float] = field(default_factory=list)
    alt: list[float] = field(default_factory=list)
    frames: list[int] = field(default_factory=list)
    fields: list[str] = field(default_factory=list)

    def add(self, where: str, lat: float, lon: float, alt: float, frame: int) -> None:
        self.lat.append(lat)
        self.lon.append(lon)
        self.alt.append(alt)
        self.frames.append(frame)
        self.fields.append(where)

    def error(self, problem: str, field_name: str) -> InvalidInputError:
        return InvalidInputError(problem, source=self.source, field=field_name)


def _checked(found: _Waypoints) -> ForeignMission:
    mav = mavlink()
    if len(found.lat) < 2:
        raise found.error(f"a mission needs at least two waypoints, got {len(found.lat)}",
                          "items")
    for a, b, h, where in zip(found.lat, found.lon, found.alt, found.fields, strict=True):
        if not (math.isfinite(a) and -90.0 <= a <= 90.0):
            raise found.error(f"latitude must be in [-90, 90] degrees, got {a}",
                              f"{where}.latitude")
        if not (math.isfinite(b) and -180.0 <= b <= 360.0):
            raise found.error(f"longitude must be in [-180, 360] degrees, got {b}",
                              f"{where}.longitude")
        if not (math.isfinite(h) and abs(h) <= MAX_ALTITUDE):
            raise found.error(f"must be a finite number of metres within "
                              f"+-{MAX_ALTITUDE:g}, got {h}", f"{where}.altitude")
    allowed = {int(mav.MAV_FRAME_GLOBAL_RELATIVE_ALT), int(mav.MAV_FRAME_GLOBAL_TERRAIN_ALT)}
    for frame, where in zip(found.frames, found.fields, strict=True):
        if frame not in allowed:
            raise found.error(
                f"frame {frame} is not one ArduSub flies (3: relative altitude, 10: terrain)",
                f"{where}.frame")
    if len(set(found.frames)) > 1:
        raise found.error("mixes altitude frames", "items")
    return ForeignMission(latitude=np.array(found.lat), longitude=np.array(found.lon),
                          altitude=np.array(found.alt, dtype=np.float64),
                          frame=found.frames[0])


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _read_wpl(path: Path, found: _Waypoints) -> None:
    """The NAV_WAYPOINT lines of a QGC WPL file (blank lines, a trailing one included, are
    skipped)."""
    from uuvkit.io import read_text

    waypoint = int(mavlink().MAV_CMD_NAV_WAYPOINT)
    lines = read_text(path).splitlines()
    if not lines or not lines[0].startswith("QGC WPL"):
        raise found.error("not a QGC WPL file (first line 'QGC WPL 110')", "header")
    for number, line in enumerate(lines[2:], start=3):  # line 2 is the home position
        if not line.strip():
            continue
        cells = line.rstrip("\r").split("\t")
        if len(cells) != 12:
            raise found.error(f"12 tab-separated fields expected, got {len(cells)}",
                              f"line {number}")
        try:
            frame, command = int(cells[2]), int(cells[3])
            values = [float(c) for c in cells[8:11]]
        except ValueError:
            raise found.error("frame and command must be integers, latitude, longitude and "
                              "altitude numbers", f"line {number}") from None
        if command == waypoint:
            found.add(f"line {number}", values[0], values[1], values[2], frame)


def _read_plan(data: dict[str, Any], found: _Waypoints) -> None:
    """The NAV_WAYPOINT SimpleItems of a QGroundControl ``.plan``."""
    waypoint = int(mavlink().MAV_CMD_NAV_WAYPOINT)
    items = data.get("mission", {}).get("items") if isinstance(data.get("mission"),
                                                                dict) else None
    if not isinstance(items, list):
        raise found.error("mission.items must be a list", "mission.items")
    for k, item in enumerate(items):
        where = f"mission.items[{k}]"
        if not isinstance(item, dict) or item.get("type") != "SimpleItem" or \
                item.get("command") != waypoint:
            continue
        params = item.get("params")
        if not isinstance(params, list) or len(params) != 7 or not all(
                _number(v) for v in params[4:]):
            raise found.error("params must be 7 numbers", f"{where}.params")
        frame = item.get("frame")
        if not isinstance(frame, int | float) or isinstance(frame, bool) or frame != int(frame):
            # 3.9 is no frame (not frame 3), nor are "three" and null
            raise found.error(f"must be an integer MAVLink frame, got "
                              f"{json.dumps(frame)[:40]}", f"{where}.frame")
        found.add(where, float(params[4]), float(params[5]), float(params[6]), int(frame))


def _read_geojson(data: dict[str, Any], found: _Waypoints) -> None:
    """The Point features of a GeoJSON FeatureCollection (``[lon, lat, z]``); features
    without a geometry (GeoJSON's null) and other geometries are skipped."""
    relative = int(mavlink().MAV_FRAME_GLOBAL_RELATIVE_ALT)
    features = data.get("features", [])
    if not isinstance(features, list):
        raise found.error("must be a list of features", "features")
    for k, feature in enumerate(features):
        if not isinstance(feature, dict):
            raise found.error("must be a Feature object", f"features[{k}]")
        geometry = feature.get("geometry")
        if geometry is None:
            continue
        if not isinstance(geometry, dict):
            raise found.error("must be a geometry object or null", f"features[{k}].geometry")
        if geometry.get("type") != "Point":
            continue
        coords = geometry.get("coordinates")
        if not isinstance(coords, list) or len(coords) != 3 or not all(
                _number(c) for c in coords):
            raise found.error("a waypoint Point needs [lon, lat, z] numbers",
                              f"features[{k}].geometry.coordinates")
        found.add(f"features[{k}]", float(coords[1]), float(coords[0]), float(coords[2]),
                  relative)


def read_mission(path: Path) -> ForeignMission:
    """The waypoints of a ``.plan``, ``.waypoints`` or GeoJSON file (speed and other items are
    skipped)."""
    from uuvkit.io import read_json

    found = _Waypoints(source=str(path))
    if path.suffix.lower() in (".waypoints", ".txt"):
        _read_wpl(path, found)
        return _checked(found)
    data = read_json(path)
    if isinstance(data, dict) and data.get("fileType") == "Plan":
        _read_plan(data, found)
    elif isinstance(data, dict) and data.get("type") == "FeatureCollection":
        _read_geojson(data, found)
    else:
        raise found.error("not a mission: expected a QGroundControl .plan, a QGC WPL "
                          ".waypoints or a GeoJSON FeatureCollection", "format")
    return _checked(found)


def dump_json(data: dict[str, Any]) -> str:
    """JSON text of a mission document (indented, as QGroundControl writes it)."""
    return json.dumps(data, indent=4) + "\n"
