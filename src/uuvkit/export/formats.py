"""Mission files out (QGroundControl plan and WPL, GeoJSON, CSV, ROS 2 bag) and back in.

Every writer takes a :class:`Mission`: waypoints in the scene's local frame (x east, y north,
z up, m) and the WGS 84 tangent plane (:class:`uuvkit.scene.geodesy.frame.LocalFrame`) that ties it
to the Earth. The MAVLink numbers come from pymavlink's ArduPilot dialect (not typed in by
hand): ``MAV_CMD_NAV_WAYPOINT`` (16), ``MAV_CMD_DO_CHANGE_SPEED`` (178),
``MAV_FRAME_GLOBAL_RELATIVE_ALT`` (3), ``MAV_FRAME_GLOBAL_TERRAIN_ALT`` (10),
``MAV_FRAME_MISSION`` (2, the frame of the speed items),
``MAV_AUTOPILOT_ARDUPILOTMEGA`` (3, QGroundControl's ``firmwareType``) and
``MAV_TYPE_SUBMARINE`` (12, its ``vehicleType``).

Altitudes: in the relative frame (3) a waypoint's altitude is its z, negative below the surface,
which is how ArduSub reads a depth; in the terrain frame (10) it is the height above the seabed,
positive. **Datum**: latitude and longitude are always those of (x, y, 0), the point on the
surface above the waypoint (the convention of the terrain and current files too); z travels
separately, as the altitude (GeoJSON's third coordinate is z, not RFC 7946's ellipsoidal height:
:data:`GEOJSON_Z`).

Speeds: every leg carries the ground speed the plan assumed on it (:mod:`uuvkit.export.speeds`),
a ``DO_CHANGE_SPEED`` item (ground speed, frame 2) where it changes; ``cruiseSpeed`` of a
``.plan`` is the vehicle's speed through the water.

**Departure**: the leg speeds hold for a departure at the plan's start time in a time-varying
current, so the mission carries that field time (and the plan's vehicle) where the format
allows: a ``.plan``'s top-level :data:`QGC_PLAN_KEY` block, the GeoJSON path feature's
properties, the CSV's ``field_time_s`` column (departure + ``time_s``); a QGC WPL
(``.waypoints``) has no place for it. ``uuvkit fly`` departs at it by default.

The ROS 2 bag holds one ``nav_msgs/msg/Path`` in frame ``map`` (ENU, the local frame) with poses
along the spline at a fixed spacing, each oriented along the tangent (yaw from the horizontal
tangent, pitch from its climb, no roll), written with the pure-Python ``rosbags``.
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
from uuvkit.scene.geodesy.frame import LocalFrame

AltitudeFrame = Literal["relative", "terrain"]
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


#: QGroundControl's altitude modes (``QGroundControlQmlGlobal::AltMode``,
#: src/QmlControls/QGroundControlQmlGlobal.h): a plan item's ``AltitudeMode`` and the mission's
#: ``globalPlanAltitudeMode``. Mixed 0, Relative 1, Absolute 2, CalcAboveTerrain 3 (QGC turns
#: the item into an absolute altitude from its land terrain tiles), TerrainFrame 4 (the item is
#: sent in MAV_FRAME_GLOBAL_TERRAIN_ALT), None 5.
QGC_ALTITUDE_MODE_RELATIVE = 1
QGC_ALTITUDE_MODE_TERRAIN_FRAME = 4
#: ``DO_CHANGE_SPEED`` param 1: the speed is a ground speed (0 would be air/water speed).
SPEED_TYPE_GROUND = 1.0
#: The top-level key of uuvkit's block in a ``.plan`` (departure time, vehicle, speed through
#: the water). QGroundControl ignores it: ``PlanMasterController::loadFromFile`` checks only
#: ``groundStation``, ``fileType``, ``version`` and the ``mission``, ``geoFence`` and
#: ``rallyPoints`` objects (``JsonHelper::validateKeys`` looks at the keys it is given, no
#: others), then loads those three (mavlink/qgroundcontrol,
#: src/MissionManager/PlanMasterController.cc and src/Utilities/JsonHelper.cc, commit
#: 00d5b5e). A plan saved again by QGroundControl loses the block.
QGC_PLAN_KEY = "uuvkit"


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
        The vehicle's speed through the water, m/s (> 0): QGroundControl's ``cruiseSpeed``.
    altitude_frame
        ``"relative"`` (altitude = z, negative below the surface) or ``"terrain"``.
    terrain_height
        ``(m,)`` the waypoints' height above the seabed, m (for the terrain frame).
    leg_speeds
        ``(m - 1,)`` the ground speed commanded on each leg, m/s (> 0); default ``speed`` on
        every leg (still water).
    triggers
        ``((waypoint index, distance m), ...)``: a ``MAV_CMD_DO_SET_CAM_TRIGG_DIST`` item after
        that waypoint (distance 0 stops the camera), in order.
    departure_time
        Field time of the start in the scene's current, s (the plan's start time: the leg
        speeds assume it; 0: the field's first time, or a steady current).
    vehicle
        The name of the vehicle the mission is for (None: not known).
    """

    points: FloatArray
    frame: LocalFrame
    speed: float
    altitude_frame: AltitudeFrame = "relative"
    terrain_height: FloatArray | None = None
    leg_speeds: FloatArray | None = None
    triggers: tuple[tuple[int, float], ...] = ()
    departure_time: float = 0.0
    vehicle: str | None = None

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2 \
                or not np.all(np.isfinite(points)):
            raise ParameterError("must be at least two finite [x, y, z]", field="points")
        if not (math.isfinite(self.speed) and self.speed > 0):
            raise ParameterError(f"must be > 0 m/s, got {self.speed}", field="speed")
        if not math.isfinite(self.departure_time):
            raise ParameterError(f"must be a finite field time, s, got {self.departure_time}",
                                 field="departure_time")
        if self.altitude_frame == "terrain" and self.terrain_height is None:
            raise ParameterError("the terrain frame needs a seabed in the scene",
                                 field="altitude_frame")
        legs = np.full(points.shape[0] - 1, float(self.speed)) if self.leg_speeds is None \
            else np.asarray(self.leg_speeds, dtype=np.float64)
        if legs.shape != (points.shape[0] - 1,) or not np.all(np.isfinite(legs)) \
                or np.any(legs <= 0.0):
            raise ParameterError(f"must be {points.shape[0] - 1} ground speeds > 0 m/s (one a "
                                 "leg)", field="leg_speeds")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "leg_speeds", legs)

    @property
    def ground_speeds(self) -> FloatArray:
        """``(m - 1,)`` the ground speed commanded on each leg, m/s."""
        assert self.leg_speeds is not None
        return self.leg_speeds

    def geodetic(self) -> tuple[FloatArray, FloatArray]:
        """``(latitude, longitude)`` of the waypoints, degrees: of (x, y, 0), the datum
        convention of every uuvkit file (the terrain and the currents use it too); z is
        carried separately as the altitude."""
        zero = np.zeros(self.points.shape[0])
        lat, lon, _ = self.frame.to_geodetic(self.points[:, 0], self.points[:, 1], zero)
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

    def qgc_altitude_mode(self) -> int:
        """QGroundControl's ``AltitudeMode`` of the waypoint items (the table above)."""
        return QGC_ALTITUDE_MODE_TERRAIN_FRAME if self.altitude_frame == "terrain" \
            else QGC_ALTITUDE_MODE_RELATIVE

    def leg_lengths(self) -> FloatArray:
        """``(m - 1,)`` leg lengths, m."""
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)

    def arrival_times(self) -> FloatArray:
        """``(m,)`` time of each waypoint from the start at the commanded ground speeds, s."""
        return np.concatenate([[0.0], np.cumsum(self.leg_lengths() / self.ground_speeds)])

    def metadata(self) -> dict[str, Any]:
        """What travels with the mission beside its items (:data:`QGC_PLAN_KEY`): the
        departure's field time (s), the speed through the water (m/s) and the vehicle."""
        data: dict[str, Any] = {"departure_time_s": float(self.departure_time),
                                "speed_through_water_m_s": float(self.speed)}
        if self.vehicle is not None:
            data["vehicle"] = self.vehicle
        return data


def _speed_item(speed: float) -> tuple[int, int, list[float]]:
    """A ``DO_CHANGE_SPEED`` of a ground speed (frame 2, MAV_FRAME_MISSION, as QGC writes it;
    throttle -1: unchanged)."""
    mav = mavlink()
    return (int(mav.MAV_CMD_DO_CHANGE_SPEED), int(mav.MAV_FRAME_MISSION),
            [SPEED_TYPE_GROUND, float(speed), -1.0, 0.0, 0.0, 0.0, 0.0])


def _items(mission: Mission) -> list[tuple[int, int, list[float]]]:
    """(command, frame, params[7]) of every mission item: the first leg's speed, the start
    waypoint, then each waypoint, followed by a speed item where the next leg's speed changes.

    ArduPilot runs the DO items between waypoint k and waypoint k + 1 when it reaches waypoint
    k (AP_Mission::advance_current_nav_cmd), so a speed item placed there holds on leg k.
    """
    mav = mavlink()
    lat, lon = mission.geodetic()
    alt = mission.altitudes()
    speeds = mission.ground_speeds
    items = [_speed_item(speeds[0])]
    after: dict[int, list[float]] = {}
    for k, distance in mission.triggers:
        after.setdefault(int(k), []).append(float(distance))
    for k in range(mission.points.shape[0]):
        items.append((int(mav.MAV_CMD_NAV_WAYPOINT), mission.mav_frame(),
                      [0.0, 0.0, 0.0, 0.0, float(lat[k]), float(lon[k]), float(alt[k])]))
        if 1 <= k < speeds.size and speeds[k] != speeds[k - 1]:
            items.append(_speed_item(speeds[k]))  # leg k, from waypoint k on
        # camera: trigger every `distance` m from here on (0: stop); shutter 0, trigger once
        # at once (param 3 = 1), as QGroundControl's survey writes it
        items += [(int(mav.MAV_CMD_DO_SET_CAM_TRIGG_DIST), int(mav.MAV_FRAME_MISSION),
                   [d, 0.0, 1.0 if d > 0 else 0.0, 0.0, 0.0, 0.0, 0.0]) for d in after.get(k, [])]
    return items


def item_count(mission: Mission) -> int:
    """Number of mission items a flight controller stores (speed, waypoints, camera items)."""
    return len(_items(mission))


def qgc_plan(mission: Mission) -> dict[str, Any]:
    """QGroundControl's JSON plan (``fileType`` "Plan", version 1; mission version 2)."""
    mav = mavlink()
    items = []
    mode = mission.qgc_altitude_mode()
    for n, (command, frame, params) in enumerate(_items(mission), start=1):
        item: dict[str, Any] = {"autoContinue": True, "command": command, "doJumpId": n,
                                "frame": frame, "params": params, "type": "SimpleItem"}
        if command == mav.MAV_CMD_NAV_WAYPOINT:  # QGC saves these three for coordinate items
            item.update({"AMSLAltAboveTerrain": None, "Altitude": params[6],
                         "AltitudeMode": mode})
        items.append(item)
    return {
        "fileType": "Plan", "version": 1, "groundStation": "uuvkit",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {
            "cruiseSpeed": float(mission.speed), "hoverSpeed": float(mission.speed),
            "firmwareType": int(mav.MAV_AUTOPILOT_ARDUPILOTMEGA),
            "vehicleType": int(mav.MAV_TYPE_SUBMARINE), "version": 2,
            "globalPlanAltitudeMode": mode,  # every item shares it: not Mixed (0)
            "plannedHomePosition": [mission.frame.latitude, mission.frame.longitude, 0.0],
            "items": items,
        },
        QGC_PLAN_KEY: mission.metadata(),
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


def _arriving(mission: Mission) -> tuple[FloatArray, FloatArray]:
    """``(m,)`` length and ground speed of the leg arriving at each waypoint (0 at the start)."""
    return (np.concatenate([[0.0], mission.leg_lengths()]),
            np.concatenate([[0.0], mission.ground_speeds]))


#: GeoJSON's third coordinate in uuvkit's files (a foreign member of the FeatureCollection):
#: RFC 7946 means an ellipsoidal height, ours is z of the local frame.
GEOJSON_Z = ("z of the local frame, m, up from the sea surface (negative: depth); not the "
             "ellipsoidal height of RFC 7946 section 3.1.1; latitude and longitude are those "
             "of (x, y, 0)")


def geojson(mission: Mission, samples: FloatArray) -> dict[str, Any]:
    """A FeatureCollection: the path as a LineString of (lon, lat, z) and each waypoint as a
    Point with its index, depth, and the length, commanded ground speed and arrival time of
    the leg arriving there (RFC 7946: longitude first; z as :data:`GEOJSON_Z` says)."""
    zero = np.zeros(samples.shape[0])
    lat, lon, _ = mission.frame.to_geodetic(samples[:, 0], samples[:, 1], zero)
    wlat, wlon = mission.geodetic()
    legs, speeds = _arriving(mission)
    times = mission.arrival_times()
    features: list[dict[str, Any]] = [{
        "type": "Feature",
        "geometry": {"type": "LineString",
                     "coordinates": [[float(a), float(b), float(z)]
                                     for a, b, z in zip(lon, lat, samples[:, 2], strict=True)]},
        "properties": {"name": "planned path", **mission.metadata()}}]
    for k, point in enumerate(mission.points):
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point",
                         "coordinates": [float(wlon[k]), float(wlat[k]), float(point[2])]},
            "properties": {"index": k, "x_m": float(point[0]), "y_m": float(point[1]),
                           "z_m": float(point[2]), "depth_m": float(-point[2]),
                           "leg_length_m": float(legs[k]),
                           "leg_ground_speed_m_s": float(speeds[k]),
                           "time_s": float(times[k])}})
    return {"type": "FeatureCollection", "uuvkit_z": GEOJSON_Z, "features": features}


#: The CSV's columns; the leg of a row is the one arriving at its waypoint (none at row 0).
#: ``time_s`` counts from the departure, ``field_time_s`` is the current's time (departure +
#: ``time_s``: row 0 holds the departure).
CSV_COLUMNS = ("index", "x_m", "y_m", "z_m", "latitude_deg", "longitude_deg", "depth_m",
               "leg_length_m", "leg_ground_speed_m_s", "time_s", "field_time_s")


def waypoints_csv(mission: Mission) -> str:
    """:data:`CSV_COLUMNS`, one row a waypoint."""
    lat, lon = mission.geodetic()
    legs, speeds = _arriving(mission)
    times = mission.arrival_times()
    rows = [",".join(CSV_COLUMNS)]
    for k, (x, y, z) in enumerate(mission.points):
        rows.append(",".join([str(k), *(repr(float(v)) for v in (
            x, y, z, lat[k], lon[k], -z, legs[k], speeds[k], times[k],
            mission.departure_time + times[k]))]))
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


#: The rosbag2 metadata version (``metadata.yaml``'s ``version``) each ROS 2 distribution's
#: rosbag2 writes and reads: Humble's is 5, Jazzy's 8 (a Humble install refuses a newer one).
ROS_DISTROS = {"humble": 5, "jazzy": 8}
#: Metadata keys a version-5 (Humble) bag does not have: custom_data (v6), ros_distro (v7) and
#: the topics' type_description_hash (v8).
_NEWER_THAN_HUMBLE = ("custom_data", "ros_distro")


def write_rosbag2(folder: Path, samples: FloatArray, tangents: FloatArray, *,
                  stamp_ns: int = 0, distro: str = "jazzy") -> None:
    """A ROS 2 bag (sqlite3) with one ``nav_msgs/msg/Path`` on :data:`PATH_TOPIC`, whose
    metadata is the version ``distro`` (:data:`ROS_DISTROS`) reads.

    rosbags writes version 8; for Humble the metadata is rewritten as version 5 (the newer
    keys dropped; the sqlite3 tables Humble reads are the same).
    """
    from uuvkit import validation

    validation.choice(distro, tuple(ROS_DISTROS), "ros_distro", ParameterError)
    try:
        from rosbags.rosbag2 import Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:  # pragma: no cover - installed with the export extra
        raise ParameterError("the rosbag2 format needs rosbags: pip install 'uuvkit[export]'",
                             field="format") from exc
    store = get_typestore(Stores.ROS2_HUMBLE if distro == "humble" else Stores.ROS2_JAZZY)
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
        if ROS_DISTROS[distro] < 8:
            _downgrade_metadata(staged / "metadata.yaml", ROS_DISTROS[distro])

    # a temporary folder renamed when complete: a full disk never leaves a rosbag2.db3
    # without its metadata.yaml under the final name, and re-exporting replaces the old bag
    atomic_write_folder(folder, fill)


def _downgrade_metadata(path: Path, version: int) -> None:
    """Rewrite the version-8 ``metadata.yaml`` rosbags writes as ``version`` (5: Humble): the
    newer keys and their continuation lines dropped, the version replaced (the block layout
    of rosbags' writer is kept, so no YAML library is needed)."""
    from uuvkit.io import atomic_write_text

    newer = (*_NEWER_THAN_HUMBLE, "type_description_hash")
    kept: list[str] = []
    skipping: int | None = None  # the indentation of a dropped key
    for line in path.read_text().splitlines():
        indent = len(line) - len(line.lstrip(" "))
        if skipping is not None and indent > skipping:
            continue  # the dropped key's value, folded onto further lines
        skipping = None
        key = line.strip().split(":", 1)[0]
        if key in newer:
            skipping = indent
            continue
        if key == "version" and indent == 2:
            line = f"  version: {version}"
        kept.append(line)
    atomic_write_text(path, "\n".join(kept) + "\n")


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
    ground_speeds
        ``(m - 1,)`` the ground speed commanded on each leg, m/s, NaN where the file sets
        none (``DO_CHANGE_SPEED`` items, or GeoJSON's ``leg_ground_speed_m_s``).
    cruise_speed
        A ``.plan``'s ``cruiseSpeed``, m/s (None: not given).
    departure_time
        The field time of the start the file records, s (a ``.plan``'s :data:`QGC_PLAN_KEY`
        block, GeoJSON properties); None: it records none (a ``.waypoints`` never does).
    vehicle
        The vehicle the file names (the same places), or None.
    """

    latitude: FloatArray
    longitude: FloatArray
    altitude: FloatArray
    frame: int
    ground_speeds: FloatArray | None = None
    cruise_speed: float | None = None
    departure_time: float | None = None
    vehicle: str | None = None

    def local(self, frame: LocalFrame) -> FloatArray:
        """``(m, 3)`` waypoints in the local frame; z is the relative altitude (the inverse of
        :meth:`Mission.geodetic`: latitude and longitude are those of (x, y, 0))."""
        x, y, _ = frame.from_geodetic(self.latitude, self.longitude, 0.0)
        return np.column_stack([x, y, self.altitude])

    def leg_speeds(self, default: float) -> FloatArray:
        """``(m - 1,)`` each leg's commanded ground speed, m/s: the file's, else
        ``cruise_speed``, else ``default``."""
        fallback = default if self.cruise_speed is None else self.cruise_speed
        legs = self.latitude.size - 1
        given = np.full(legs, np.nan) if self.ground_speeds is None else self.ground_speeds
        return np.where(np.isfinite(given), given, fallback)


#: Largest |altitude| (m) a mission waypoint may have: deeper than any ocean, higher than any
#: launch site; 1e308 would overflow the geodesy to inf.
MAX_ALTITUDE = 20_000.0


class _SpeedTracker:
    """The commanded speed in force at each waypoint of an item list (ArduPilot's order: a
    speed item after waypoint k holds from waypoint k on, so it is the speed of leg k,
    recorded when waypoint k + 1 is reached)."""

    def __init__(self) -> None:
        self.current = math.nan
        self.arriving: list[float] = []

    def speed_item(self, params: list[float]) -> None:
        # param 1: 0 air (water) speed or 1 ground speed; 2, 3 are climb and descent rates
        if int(params[0]) in (0, 1) and params[1] > 0:
            self.current = float(params[1])

    def waypoint(self) -> None:
        self.arriving.append(self.current)


@dataclass
class _Waypoints:
    """The waypoints of a mission file as they are read, each with the field that holds it,
    and the speeds in force."""

    source: str
    lat: list[float] = field(default_factory=list)
    lon: list[float] = field(default_factory=list)
    alt: list[float] = field(default_factory=list)
    frames: list[int] = field(default_factory=list)
    fields: list[str] = field(default_factory=list)
    speeds: _SpeedTracker = field(default_factory=_SpeedTracker)
    cruise: float | None = None
    departure: float | None = None
    vehicle: str | None = None

    def add(self, where: str, lat: float, lon: float, alt: float, frame: int) -> None:
        self.lat.append(lat)
        self.lon.append(lon)
        self.alt.append(alt)
        self.frames.append(frame)
        self.fields.append(where)

    def error(self, problem: str, field_name: str) -> InvalidInputError:
        return InvalidInputError(problem, source=self.source, field=field_name)

    def metadata(self, block: Any, where: str) -> None:
        """The departure time and vehicle of :meth:`Mission.metadata`'s block (either may be
        missing; present, each must be what it says)."""
        if not isinstance(block, dict):
            raise self.error("must be an object", where)
        departure = block.get("departure_time_s")
        if departure is not None:
            if not (_number(departure) and math.isfinite(departure)):
                raise self.error(f"must be a finite field time, s, got "
                                 f"{json.dumps(departure)[:40]}", f"{where}.departure_time_s")
            self.departure = float(departure)
        vehicle = block.get("vehicle")
        if vehicle is not None:
            if not (isinstance(vehicle, str) and vehicle.strip()):
                raise self.error(f"must be a vehicle name, got {json.dumps(vehicle)[:40]}",
                                 f"{where}.vehicle")
            self.vehicle = vehicle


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
    legs = np.array(found.speeds.arriving[1:len(found.lat)], dtype=np.float64)
    for k, value in enumerate(legs):
        if not (math.isnan(value) or (math.isfinite(value) and value > 0.0)):
            raise found.error(f"the ground speed of leg {k} must be > 0 m/s, got {value}",
                              "speed")
    return ForeignMission(latitude=np.array(found.lat), longitude=np.array(found.lon),
                          altitude=np.array(found.alt, dtype=np.float64),
                          frame=found.frames[0], ground_speeds=legs, cruise_speed=found.cruise,
                          departure_time=found.departure, vehicle=found.vehicle)


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _read_wpl(path: Path, found: _Waypoints) -> None:
    """The NAV_WAYPOINT and DO_CHANGE_SPEED lines of a QGC WPL file (blank lines, a trailing
    one included, are skipped)."""
    from uuvkit.io import read_text

    mav = mavlink()
    waypoint, change_speed = int(mav.MAV_CMD_NAV_WAYPOINT), int(mav.MAV_CMD_DO_CHANGE_SPEED)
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
            values = [float(c) for c in cells[4:11]]
        except ValueError:
            raise found.error("frame and command must be integers, the parameters, latitude, "
                              "longitude and altitude numbers", f"line {number}") from None
        if command == change_speed:
            found.speeds.speed_item(values)
        if command == waypoint:
            found.add(f"line {number}", values[4], values[5], values[6], frame)
            found.speeds.waypoint()


def _read_plan(data: dict[str, Any], found: _Waypoints) -> None:
    """The NAV_WAYPOINT and DO_CHANGE_SPEED SimpleItems of a QGroundControl ``.plan``."""
    mav = mavlink()
    waypoint, change_speed = int(mav.MAV_CMD_NAV_WAYPOINT), int(mav.MAV_CMD_DO_CHANGE_SPEED)
    items = data.get("mission", {}).get("items") if isinstance(data.get("mission"),
                                                                dict) else None
    if not isinstance(items, list):
        raise found.error("mission.items must be a list", "mission.items")
    for k, item in enumerate(items):
        where = f"mission.items[{k}]"
        if not isinstance(item, dict) or item.get("type") != "SimpleItem":
            continue
        params = item.get("params")
        if item.get("command") == change_speed and isinstance(params, list) \
                and len(params) == 7 and all(_number(v) for v in params[:2]):
            found.speeds.speed_item([float(v) for v in params[:2]])
        if item.get("command") != waypoint:
            continue
        if not isinstance(params, list) or len(params) != 7 or not all(
                _number(v) for v in params[4:]):
            raise found.error("params must be 7 numbers", f"{where}.params")
        frame = item.get("frame")
        if not isinstance(frame, int | float) or isinstance(frame, bool) or frame != int(frame):
            # 3.9 is no frame (not frame 3), nor are "three" and null
            raise found.error(f"must be an integer MAVLink frame, got "
                              f"{json.dumps(frame)[:40]}", f"{where}.frame")
        found.add(where, float(params[4]), float(params[5]), float(params[6]), int(frame))
        found.speeds.waypoint()
    cruise = data["mission"].get("cruiseSpeed")
    found.cruise = float(cruise) if _number(cruise) and math.isfinite(cruise) and cruise > 0 \
        else None
    if QGC_PLAN_KEY in data:
        found.metadata(data[QGC_PLAN_KEY], QGC_PLAN_KEY)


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
        properties = feature.get("properties")
        if geometry.get("type") == "LineString" and isinstance(properties, dict) \
                and "departure_time_s" in properties:  # our path feature
            found.metadata(properties, f"features[{k}].properties")
        if geometry.get("type") != "Point":
            continue
        coords = geometry.get("coordinates")
        if not isinstance(coords, list) or len(coords) != 3 or not all(
                _number(c) for c in coords):
            raise found.error("a waypoint Point needs [lon, lat, z] numbers",
                              f"features[{k}].geometry.coordinates")
        found.add(f"features[{k}]", float(coords[1]), float(coords[0]), float(coords[2]),
                  relative)
        speed: Any = properties.get("leg_ground_speed_m_s") if isinstance(properties,
                                                                          dict) else None
        found.speeds.arriving.append(float(speed) if _number(speed) and speed > 0
                                     else math.nan)


def read_mission(path: Path) -> ForeignMission:
    """The waypoints and leg speeds of a ``.plan``, ``.waypoints`` or GeoJSON file (other
    items are skipped)."""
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
