"""A planned path as a mission (certified straight legs), and missions made elsewhere checked.

:func:`export_mission` turns a :class:`~uuvkit.planning.result.PlanResult` into one of the
formats of :data:`~uuvkit.export.formats.FORMATS`; its waypoints come from
:func:`~uuvkit.export.waypoints.certified_waypoints`. :func:`check_mission` reads a ``.plan``,
``.waypoints`` or GeoJSON mission, puts it in a scene's local frame and certifies each leg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.export.formats import (
    FORMATS,
    AltitudeFrame,
    Mission,
    dump_json,
    geojson,
    item_count,
    qgc_plan,
    qgc_wpl,
    read_mission,
    waypoints_csv,
    write_rosbag2,
)
from uuvkit.export.waypoints import Waypoints, certified_waypoints, certify_leg
from uuvkit.planning.result import PlanResult
from uuvkit.planning.spline import SplinePath
from uuvkit.scene import Scene
from uuvkit.scene.field import evaluate
from uuvkit.scene.geodesy import LocalFrame

#: Spacing of the poses of the ROS 2 path, m.
POSE_SPACING = 0.1
#: Most mission items exported by default: about what an ArduSub flight controller stores.
MAX_ITEMS = 700


def scene_origin(scene: Scene, origin: tuple[float, float] | None) -> LocalFrame:
    """The local frame's tie to the Earth: ``origin`` (latitude, longitude, degrees) when given,
    else the scene's ``[origin]``; neither is an error."""
    if origin is not None:
        return LocalFrame(latitude=origin[0], longitude=origin[1])
    frame = scene.origin
    if frame is None:
        raise ParameterError("the scene has no [origin]; give one as LATITUDE,LONGITUDE",
                             field="origin")
    return frame


def path_clearance(plan: PlanResult) -> float:
    """The extra clearance a path was planned with, m (robust mode's; paper mode: 0)."""
    value = plan.certification.extra_clearance_m
    return float(value) if math.isfinite(value) else 0.0


@dataclass(frozen=True, kw_only=True)
class Export:
    """A planned path made a mission: what :func:`plan_mission` found and what to write.

    Attributes
    ----------
    format
        One of :data:`~uuvkit.export.formats.FORMATS`.
    plan
        The planned path.
    waypoints
        The certified waypoints (count, clearance, deviation).
    mission
        The mission in the local frame.
    path
        The file (or, for ``rosbag2``, the folder) written, once :meth:`write` ran.
    """

    format: str
    plan: PlanResult
    waypoints: Waypoints
    mission: Mission
    path: Path | None = None

    def write(self, out: Path) -> Export:
        """Write the mission into the folder ``out`` (it must exist); the same with ``path``."""
        from dataclasses import replace

        from uuvkit.io import atomic_write_text

        mission = self.mission
        target = Path(out) / FORMATS[self.format]
        path = SplinePath(self.plan.knots)
        if self.format == "qgc-plan":
            atomic_write_text(target, dump_json(qgc_plan(mission)))
        elif self.format == "qgc-wpl":
            atomic_write_text(target, qgc_wpl(mission))
        elif self.format == "geojson":
            atomic_write_text(target, dump_json(geojson(mission, path.resample(POSE_SPACING))))
        elif self.format == "csv":
            atomic_write_text(target, waypoints_csv(mission))
        else:
            k = path.resample_parameters(POSE_SPACING)
            write_rosbag2(target, path.position(k), path.derivative(k, 1))
        return replace(self, path=target)


def export_mission(plan: PlanResult, format: str, out: Path, **options: Any) -> Export:
    """:func:`plan_mission` then :meth:`Export.write` into the folder ``out``."""
    return plan_mission(plan, format, **options).write(out)


def plan_mission(plan: PlanResult, format: str, *,
                 origin: tuple[float, float] | None = None, clearance: float | None = None,
                 tolerance: float = 0.5, speed: float | None = None,
                 altitude_frame: AltitudeFrame = "relative",
                 max_items: int = MAX_ITEMS) -> Export:
    """``plan`` as a mission of ``format``: certified waypoints, nothing written yet.

    Parameters
    ----------
    origin
        (latitude, longitude) of the local origin, degrees; default the scene's ``[origin]``.
    clearance
        The clearance every leg is certified at, m; default the path's own.
    tolerance
        Largest distance of a leg from the planned spline, m.
    speed
        Planned speed, m/s; default the speed through the water the plan is for (its
        ``vehicle`` record: the planner's speed, else the vehicle's cruise speed; 0.2 m/s for a
        path.json without one).
    altitude_frame
        ``"relative"`` (altitude = z) or ``"terrain"`` (height above the seabed).
    max_items
        Most mission items a QGC plan or WPL may hold (default :data:`MAX_ITEMS`); more is an
        error, not a file the vehicle would truncate.

    A survey path (``mode = "survey"``) gets a waypoint at each line's ends and camera
    triggering: ``MAV_CMD_DO_SET_CAM_TRIGG_DIST`` at the line's start (the distance is the line
    spacing: the same overlap along the track as across it), 0 at its end (docs/survey.md).
    """
    validation.choice(format, tuple(FORMATS), "format", ParameterError)
    validation.choice(altitude_frame, ("relative", "terrain"), "altitude_frame", ParameterError)
    scene = plan.scene
    needs_earth = format in ("qgc-plan", "qgc-wpl", "geojson", "csv")
    frame = scene_origin(scene, origin) if needs_earth or origin is not None else None
    clearance = path_clearance(plan) if clearance is None else validation.real(
        clearance, "clearance", ParameterError, low=0.0)
    cruise = plan.vehicle.speed_through_water_m_s if plan.vehicle is not None else 0.2
    speed = float(cruise if speed is None else speed)
    max_items = validation.integer(max_items, "max_items", ParameterError, low=2)
    stops, distances = survey_stops(plan)
    waypoints = certified_waypoints(plan.knots, scene.field(clearance=clearance),
                                    clearance=clearance, tolerance=tolerance,
                                    stops=stops if distances else None)
    triggers = tuple((k, d) for k, d in zip(waypoints.stops, distances, strict=True))
    terrain_height = None
    if altitude_frame == "terrain":
        terrain_height = seabed_height(scene, waypoints.points)
    # a ROS 2 bag is in the local frame (ENU "map") and needs no tie to the Earth
    mission = Mission(points=waypoints.points, frame=frame or LocalFrame(latitude=0.0,
                                                                        longitude=0.0),
                      speed=speed, altitude_frame=altitude_frame,
                      terrain_height=terrain_height, triggers=triggers)
    items = item_count(mission)
    if format in ("qgc-plan", "qgc-wpl") and items > max_items:
        raise ParameterError(f"the mission has {items} items, more than {max_items} (about what "
                             "an ArduSub flight controller stores): survey a smaller area, or "
                             "raise the limit if the vehicle stores more", field="max_items")
    return Export(format=format, plan=plan, waypoints=waypoints, mission=mission)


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
    from uuvkit.scene.terrain import TerrainField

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
    min_clearance
        The smallest distance to the solids and bounds seen along it (sampled), m.
    where
        ``(3,)`` the point of that smallest distance, m.
    """

    index: int
    start: FloatArray
    end: FloatArray
    safe: bool
    lower_bound: float
    min_clearance: float
    where: FloatArray

    def to_json(self) -> dict[str, Any]:
        """The leg as JSON values."""
        return {"leg": self.index, "from": self.start.tolist(), "to": self.end.tolist(),
                "safe": self.safe,
                "proven_margin_m": self.lower_bound if math.isfinite(self.lower_bound) else None,
                "min_clearance_m": self.min_clearance, "where": self.where.tolist()}


def check_mission(mission_file: Path, scene: Scene, *, clearance: float = 0.0,
                  origin: tuple[float, float] | None = None) -> tuple[FloatArray, list[LegCheck]]:
    """The waypoints ``(m, 3)`` of a mission file in the scene's frame and a verdict per leg.

    A leg is safe when it is certified against ``scene.field(clearance=clearance)`` (obstacles,
    seabed and bounds). Terrain-frame altitudes are turned into z with the scene's seabed.
    """
    clearance = validation.real(clearance, "clearance", ParameterError, low=0.0)
    foreign = read_mission(Path(mission_file))
    frame = scene_origin(scene, origin)
    points = foreign.local(frame)
    if foreign.frame == 10:  # MAV_FRAME_GLOBAL_TERRAIN_ALT: height above the seabed
        if scene.terrain is None:
            raise InvalidInputError("terrain-frame altitudes need a scene with a [terrain]",
                                    source=str(mission_file), field="frame")
        points[:, 2] = points[:, 2] + seabed_elevation(scene, points, "frame")
    field = scene.field(clearance=clearance)
    plain = scene.field()
    legs = []
    for k in range(points.shape[0] - 1):
        a, b = points[k], points[k + 1]
        safe, bound = certify_leg(a, b, field)
        t = np.linspace(0.0, 1.0, max(2, int(np.linalg.norm(b - a) / 0.01) + 1))
        along = a + t[:, None] * (b - a)
        distance = evaluate(plain, along)
        worst = int(np.argmin(distance))
        legs.append(LegCheck(index=k, start=a, end=b, safe=safe, lower_bound=bound,
                             min_clearance=float(distance[worst]), where=along[worst]))
    return points, legs
