"""A planned path as a mission (certified straight legs), and missions made elsewhere checked.

:func:`export_mission` turns a :class:`~uuvkit.planning.result.PlanResult` into one of the
formats of :data:`~uuvkit.export.registry.FORMATS`; its waypoints come from
:func:`~uuvkit.export.waypoints.certified_waypoints` and each leg's ground speed from
:mod:`uuvkit.export.speeds`. :func:`check_mission` reads a ``.plan``, ``.waypoints`` or GeoJSON
mission, puts it in a scene's local frame and certifies each leg.

**Origins.** A mission is tied to the Earth at the local origin (latitude, longitude of
(0, 0, 0)). ``origin`` given where the scene has an ``[origin]`` must agree with it: one more
than the scene's horizontal extent away is refused (latitude and longitude swapped put a mission
thousands of km off). A mission read back whose waypoints all fall outside the scene's bounds
is refused too (the wrong origin, or the wrong scene); a single waypoint outside makes its legs
unsafe (they leave the bounds), found without sampling them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.export.formats import (
    ROS_DISTROS,
    AltitudeFrame,
    ForeignMission,
    Mission,
    item_count,
    read_mission,
)
from uuvkit.export.registry import export_format
from uuvkit.export.speeds import MARGIN, LegSpeeds, Schedule, leg_speeds
from uuvkit.export.waypoints import Waypoints, certified_waypoints, certify_leg
from uuvkit.planning.result import PlanResult
from uuvkit.scene import Scene
from uuvkit.scene.field import evaluate
from uuvkit.scene.geodesy.frame import LocalFrame

#: Most mission items exported by default: about what an ArduSub flight controller stores.
MAX_ITEMS = 700
#: check-mission samples each leg every SAMPLE_SPACING m for its smallest distance, with at
#: most MAX_LEG_SAMPLES samples a leg (a 1000 km leg then costs 2.4 MB, not 2.4 GB).
SAMPLE_SPACING = 0.01
MAX_LEG_SAMPLES = 100_000
#: The speed through the water when neither the plan nor the user gives one, m/s (the default
#: vehicle's, mUUV-WJ-1).
DEFAULT_SPEED = 0.2


def _horizontal_extent(scene: Scene) -> float:
    low, high = np.asarray(scene.bounds_min), np.asarray(scene.bounds_max)
    return float(np.hypot(*(high - low)[:2]))


def scene_origin(scene: Scene, origin: tuple[float, float] | None) -> LocalFrame:
    """The local frame's tie to the Earth: ``origin`` (latitude, longitude, degrees) when given,
    else the scene's ``[origin]``; neither is an error, and one contradicting the other by more
    than the scene's horizontal extent is refused (module docstring)."""
    frame = scene.origin
    if origin is None:
        if frame is None:
            raise ParameterError("the scene has no [origin]; give one as LATITUDE,LONGITUDE",
                                 field="origin")
        return frame
    given = LocalFrame(latitude=origin[0], longitude=origin[1])
    if frame is not None:
        x, y, _ = frame.from_geodetic(np.array([given.latitude]), np.array([given.longitude]),
                                      0.0)
        off = float(np.hypot(x[0], y[0]))
        extent = _horizontal_extent(scene)
        if not off <= extent:
            raise ParameterError(
                f"{origin[0]:g},{origin[1]:g} is {off / 1000:.4g} km from the scene's [origin] "
                f"{frame.latitude:g},{frame.longitude:g}, more than the scene's extent "
                f"{extent:g} m (LATITUDE first?)", field="origin")
    return given


def path_clearance(plan: PlanResult) -> float:
    """The extra clearance a path was planned with beyond the scene's, m (robust mode's;
    paper mode: 0)."""
    value = plan.certification.extra_clearance_m
    return float(value) if math.isfinite(value) else 0.0


def plan_speed(plan: PlanResult) -> float | None:
    """The speed through the water a plan is for (its ``vehicle`` record: the planner's
    speed, else the vehicle's cruise speed), m/s; None for a path.json without one."""
    return None if plan.vehicle is None else float(plan.vehicle.speed_through_water_m_s)


def certified_distance(scene: Scene, clearance: float) -> str:
    """How far every leg is certified to stay from every solid, said in full."""
    return (f"{scene.clearance + clearance:g} m from every solid (scene clearance "
            f"{scene.clearance:g} m + {clearance:g} m)")


@dataclass(frozen=True, kw_only=True)
class Export:
    """A planned path made a mission: what :func:`plan_mission` found and what to write.

    Attributes
    ----------
    format
        One of :data:`~uuvkit.export.registry.FORMATS`.
    plan
        The planned path.
    scene
        Its scene.
    waypoints
        The certified waypoints (count, clearance, deviation), legs split where the speed does.
    mission
        The mission in the local frame, with each leg's ground speed.
    speeds
        How the leg speeds were found (:mod:`uuvkit.export.speeds`).
    ros_distro
        The ROS 2 distribution a ``rosbag2`` is for (``"humble"`` or ``"jazzy"``).
    path
        The file (or, for ``rosbag2``, the folder) written, once :meth:`write` ran.
    """

    format: str
    plan: PlanResult
    scene: Scene
    waypoints: Waypoints
    mission: Mission
    speeds: LegSpeeds
    ros_distro: str = "jazzy"
    path: Path | None = None

    def write(self, out: Path) -> Export:
        """Write the mission into the folder ``out`` (it must exist); the same with ``path``."""
        spec = export_format(self.format)
        target = Path(out) / spec.filename
        spec.write(self, target)
        return replace(self, path=target)

    def summary(self) -> str:
        """One line: the waypoints, the certified distance, the deviation and the speeds."""
        w = self.waypoints
        speeds = self.mission.ground_speeds
        line = (f"{w.count} waypoints; every leg certified at "
                f"{certified_distance(self.scene, w.clearance)} (smallest proven margin "
                f"{float(np.min(w.leg_clearances)):.4f} m beyond that); largest distance from "
                f"the path {w.max_deviation:.3f} m (tolerance {w.tolerance:g} m); ground speed "
                f"{float(np.min(speeds)):.3f}-{float(np.max(speeds)):.3f} m/s at "
                f"{self.mission.speed:g} m/s through the water")
        adjusted = int(np.sum(self.speeds.adjusted))
        if adjusted:
            line += f" ({adjusted} legs slowed to stay within {100 * self.speeds.margin:g} %)"
        if not np.all(self.speeds.feasible):
            line += "; the current beats the vehicle on some legs"
        return line


def export_mission(plan: PlanResult, format: str, out: Path, **options: Any) -> Export:
    """:func:`plan_mission` then :meth:`Export.write` into the folder ``out``."""
    return plan_mission(plan, format, **options).write(out)


def plan_mission(plan: PlanResult, format: str, *,
                 origin: tuple[float, float] | None = None, clearance: float | None = None,
                 tolerance: float = 0.5, speed: float | None = None,
                 altitude_frame: AltitudeFrame = "relative", ros_distro: str = "jazzy",
                 margin: float = MARGIN, max_items: int = MAX_ITEMS) -> Export:
    """``plan`` as a mission of ``format``: certified waypoints, nothing written yet.

    Parameters
    ----------
    origin
        (latitude, longitude) of the local origin, degrees; default the scene's ``[origin]``.
    clearance
        The clearance beyond the scene's every leg is certified at, m; default the path's own.
    tolerance
        Largest distance of a leg from the planned spline, m.
    speed
        Speed through the water, m/s; default the plan's (its vehicle's cruise speed when it
        was planned without one; 0.2 m/s when it records no vehicle).
    altitude_frame
        ``"relative"`` (altitude = z) or ``"terrain"`` (height above the seabed).
    ros_distro
        ``"humble"`` or ``"jazzy"``: the rosbag2 metadata version written.
    margin
        The share by which a leg may need more than ``speed`` through the water
        (:mod:`uuvkit.export.speeds`).
    max_items
        Most mission items a QGC plan or WPL may hold (default :data:`MAX_ITEMS`); more is an
        error, not a file the vehicle would truncate.

    A survey path (``mode = "survey"``) gets a waypoint at each line's ends and camera
    triggering: ``MAV_CMD_DO_SET_CAM_TRIGG_DIST`` at the line's start (the distance is the line
    spacing: the same overlap along the track as across it), 0 at its end (docs/survey.md).

    Returns
    -------
    Export
        The mission (its certified legs, their checks and speeds) in ``format``, ready for
        :meth:`Export.write`.
    """
    spec = export_format(format)
    validation.choice(altitude_frame, ("relative", "terrain"), "altitude_frame", ParameterError)
    validation.choice(ros_distro, tuple(ROS_DISTROS), "ros_distro", ParameterError)
    margin = validation.real(margin, "margin", ParameterError, low=0.0)
    scene = plan.scene
    frame = scene_origin(scene, origin) if spec.needs_earth or origin is not None else None
    clearance = path_clearance(plan) if clearance is None else validation.real(
        clearance, "clearance", ParameterError, low=0.0)
    default = plan_speed(plan)
    speed = validation.real((default or DEFAULT_SPEED) if speed is None else speed, "speed",
                            ParameterError, low=0.0, low_open=True)
    max_items = validation.integer(max_items, "max_items", ParameterError, low=2)
    stops, distances = survey_stops(plan)
    waypoints = certified_waypoints(plan.path(), scene.field(clearance=clearance),
                                    clearance=clearance, tolerance=tolerance,
                                    stops=stops if distances else None)
    legs = leg_speeds(waypoints.points, _arc_lengths(waypoints),
                      _schedule(plan, scene, speed), scene.current, margin=margin)
    waypoints = waypoints.split(legs.points, legs.arc_lengths, legs.parents)
    triggers = tuple((k, d) for k, d in zip(waypoints.stops, distances, strict=True))
    terrain_height = None
    if altitude_frame == "terrain":
        terrain_height = seabed_height(scene, waypoints.points)
    # a ROS 2 bag is in the local frame (ENU "map") and needs no tie to the Earth
    mission = Mission(points=waypoints.points, frame=frame or LocalFrame(latitude=0.0,
                                                                        longitude=0.0),
                      speed=speed, altitude_frame=altitude_frame,
                      terrain_height=terrain_height, leg_speeds=legs.ground_speeds,
                      triggers=triggers, departure_time=plan_start_time(plan),
                      vehicle=None if plan.vehicle is None else plan.vehicle.name)
    items = item_count(mission)
    if format in ("qgc-plan", "qgc-wpl") and items > max_items:
        raise ParameterError(f"the mission has {items} items, more than {max_items} (about what "
                             "an ArduSub flight controller stores): survey a smaller area, or "
                             "raise the limit if the vehicle stores more", field="max_items")
    return Export(format=format, plan=plan, scene=scene, waypoints=waypoints, mission=mission,
                  speeds=legs, ros_distro=ros_distro)


def _arc_lengths(waypoints: Waypoints) -> FloatArray:
    assert waypoints.arc_lengths is not None  # certified_waypoints records them
    return waypoints.arc_lengths


def plan_profile(plan: PlanResult) -> tuple[FloatArray, FloatArray] | None:
    """The ground-speed profile ``(arc length (k,) m, V_g (k,) m/s)`` a plan was made for, or
    None (planned without a speed through the water)."""
    profile = None if plan.travel is None else plan.travel.ground_speed_profile
    if profile is None or np.size(profile.arc_length_m) == 0:
        return None
    return (np.asarray(profile.arc_length_m, dtype=np.float64),
            np.asarray(profile.ground_speed_m_s, dtype=np.float64))


def plan_start_time(plan: PlanResult) -> float:
    """The field time (s) a plan starts at (0 when it records none)."""
    return 0.0 if plan.travel is None else float(plan.travel.start_time_s)


def _schedule(plan: PlanResult, scene: Scene, speed: float) -> Schedule:
    """The plan's times along its spline at ``speed``: from its ground-speed profile when it
    was planned at that speed, else the profile recomputed in the scene's current."""
    path = plan.path()
    start = plan_start_time(plan)
    profile = plan_profile(plan)
    if profile is not None and plan.speed_through_water_m_s == speed:
        return Schedule.of(float(path.length), speed, start, profile)
    if scene.current is None:
        return Schedule.of(float(path.length), speed, start)
    from uuvkit.planning.travel import TravelModel, travel_report

    samples = plan.samples if plan.samples.size else path.resample(0.02)
    report = travel_report(TravelModel(speed=speed, current=scene.current, start_time=start),
                           samples)
    return Schedule.of(float(path.length), speed, start, (report.arc_length,
                                                          report.ground_speed))


def survey_stops(plan: PlanResult) -> tuple[FloatArray, list[float]]:
    """A survey path's line ends ``(2 k, 3)`` in flying order and the camera trigger distance
    at each (the report's trigger distance at a start, 0 at an end); nothing for other paths."""
    if plan.survey is None or not plan.survey.lines:
        return np.zeros((0, 3)), []
    lines = plan.survey.lines
    stops = np.array([[line.start, line.end] for line in lines], dtype=np.float64)
    return stops.reshape(-1, 3), [plan.survey.trigger_distance_m, 0.0] * len(lines)


def seabed_elevation(scene: Scene, points: FloatArray, field: str = "altitude_frame"
                     ) -> FloatArray:
    """``(m,)`` elevation of the scene's seabed below each point (x, y), m (a ``[terrain]``)."""
    from uuvkit.scene.terrain.field import TerrainField

    terrain = next((s for s in scene.solids if isinstance(s, TerrainField)), None)
    if terrain is None:
        raise ParameterError("the terrain frame needs a scene with a [terrain] seabed",
                             field=field)
    return np.asarray(terrain.height(points[:, 0], points[:, 1]), dtype=np.float64)


def seabed_height(scene: Scene, points: FloatArray) -> FloatArray:
    """``(m,)`` height of points above the scene's seabed, m (needs a ``[terrain]``)."""
    return points[:, 2] - seabed_elevation(scene, points)


@dataclass(frozen=True, kw_only=True)
class LegCheck:
    """The verdict on one leg of a mission.

    Attributes
    ----------
    index
        The leg (0: from waypoint 0 to waypoint 1).
    start, end
        ``(3,)`` its ends in the local frame, m.
    safe
        True when the leg is proven to keep the clearance.
    lower_bound
        A proven lower bound of its distance beyond the clearance, m (``-inf`` when unsafe).
    min_margin
        The smallest distance beyond the scene's clearance to the solids and bounds seen
        along it (sampled), m: findings.json's ``measured_min_margin_m``.
    where
        ``(3,)`` the point of that smallest distance, m.
    outside
        True when an end lies outside the scene's bounds (then only the ends were sampled).
    """

    index: int
    start: FloatArray
    end: FloatArray
    safe: bool
    lower_bound: float
    min_margin: float
    where: FloatArray
    outside: bool = False

    @property
    def name(self) -> str:
        """``"leg 2 (waypoint 2 -> 3)"``: an index that cannot be read as a count."""
        return f"leg {self.index} (waypoint {self.index} -> {self.index + 1})"

    def to_json(self) -> dict[str, Any]:
        """The leg as JSON values."""
        return {"leg": self.index, "from_waypoint": self.index,
                "to_waypoint": self.index + 1, "from": self.start.tolist(),
                "to": self.end.tolist(), "safe": self.safe, "outside_bounds": self.outside,
                "proven_margin_m": self.lower_bound if math.isfinite(self.lower_bound) else None,
                "measured_min_margin_m": self.min_margin, "where": self.where.tolist()}


def mission_points(foreign: ForeignMission, scene: Scene,
                   origin: tuple[float, float] | None, source: str) -> FloatArray:
    """``(m, 3)`` the waypoints of a mission read back, in ``scene``'s local frame.

    Terrain-frame altitudes become z with the scene's seabed. A mission none of whose
    waypoints lies inside the scene's bounds is refused (module docstring).
    """
    frame = scene_origin(scene, origin)
    points = foreign.local(frame)
    low, high = np.asarray(scene.bounds_min), np.asarray(scene.bounds_max)
    inside = np.all((points[:, :2] >= low[:2]) & (points[:, :2] <= high[:2]), axis=1)
    if not np.any(inside):
        x, y = points[0, :2]
        raise InvalidInputError(
            f"every waypoint is outside the scene's bounds (the first at x = {x:.4g} m, y = "
            f"{y:.4g} m from the origin {frame.latitude:g},{frame.longitude:g}): the wrong "
            "origin (LATITUDE,LONGITUDE, latitude first) or the wrong scene?",
            source=source, field="origin")
    if foreign.frame == 10:  # MAV_FRAME_GLOBAL_TERRAIN_ALT: height above the seabed
        if scene.terrain is None:
            raise InvalidInputError("terrain-frame altitudes need a scene with a [terrain]",
                                    source=source, field="frame")
        points[:, 2] = points[:, 2] + seabed_elevation(scene, points, "frame")
    return points


def _inside(scene: Scene, point: FloatArray) -> bool:
    low, high = np.asarray(scene.bounds_min), np.asarray(scene.bounds_max)
    return bool(np.all(point >= low) and np.all(point <= high))


def check_leg(index: int, a: FloatArray, b: FloatArray, scene: Scene, clearance: float
              ) -> LegCheck:
    """The verdict on the leg ``a``-``b``: certified against ``scene.field(clearance=...)``,
    and its smallest distance sampled every SAMPLE_SPACING m (at most MAX_LEG_SAMPLES
    samples). A leg with an end outside the scene's bounds is unsafe without either."""
    plain = scene.field()
    if not (_inside(scene, a) and _inside(scene, b)):
        ends = np.vstack([a, b])
        distance = evaluate(plain, ends)
        worst = int(np.argmin(distance))
        return LegCheck(index=index, start=a, end=b, safe=False, lower_bound=-math.inf,
                        min_margin=float(distance[worst]), where=ends[worst],
                        outside=True)
    safe, bound = certify_leg(a, b, scene.field(clearance=clearance))
    length = float(np.linalg.norm(b - a))
    count = int(min(MAX_LEG_SAMPLES, max(2, length / SAMPLE_SPACING + 1)))
    t = np.linspace(0.0, 1.0, count)
    along = a + t[:, None] * (b - a)
    distance = evaluate(plain, along)
    worst = int(np.argmin(distance))
    return LegCheck(index=index, start=a, end=b, safe=safe, lower_bound=bound,
                    min_margin=float(distance[worst]), where=along[worst])


def check_mission(mission_file: Path, scene: Scene, *, clearance: float = 0.0,
                  origin: tuple[float, float] | None = None) -> tuple[FloatArray, list[LegCheck]]:
    """The waypoints ``(m, 3)`` of a mission file in the scene's frame and a verdict per leg
    (:func:`check_leg`: certified against the scene's obstacles, seabed and bounds at the
    scene's clearance plus ``clearance``)."""
    clearance = validation.real(clearance, "clearance", ParameterError, low=0.0)
    foreign = read_mission(Path(mission_file))
    points = mission_points(foreign, scene, origin, str(mission_file))
    legs = [check_leg(k, points[k], points[k + 1], scene, clearance)
            for k in range(points.shape[0] - 1)]
    return points, legs
