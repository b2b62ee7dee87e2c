"""``uuvkit.survey``: certified terrain-following coverage of an area of seabed (issue 24).

The steps (each documented in docs/survey.md and in its module):

1. the area (:mod:`.area`) minus the obstacles' footprints grown by the clearance
   (:mod:`.footprints`) is the surveyable region;
2. the line spacing comes from the sensor's footprint (:mod:`.lines`);
3. for each sweep angle tried (every :data:`ANGLE_STEP` degrees and the area's own edge
   directions, or the one given) the region is decomposed into boustrophedon cells, the cells
   ordered (:mod:`.route`), joined (:mod:`.connect`) and given their profile (:mod:`.profile`);
   the angle of least measured travel time (in the scene's current) wins;
4. the winner's turns and transitions that no straight or around-the-footprint track can make
   become robust plans; the 3-D polyline is resampled into the knots of the spline path, which is
   certified against seabed, obstacles, meshes and bounds, and its coverage measured
   (:mod:`.coverage`).
"""

from __future__ import annotations

import math
import os
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.planning.survey.checks import (
    Sensor,
    check_angle,
    check_clearance,
    check_depth,
    check_work,
)
from uuvkit.planning.survey.connect import FreePlane, free_plane, robust_connector
from uuvkit.planning.survey.layout import Layout, Polyline, layout, polyline, resample_knots
from uuvkit.planning.survey.lines import line_spacing
from uuvkit.planning.survey.profile import SURFACE_MARGIN, Gap, climb_gradient, line_gaps
from uuvkit.planning.survey.result import SurveyResult
from uuvkit.planning.survey.seabed import terrain_height
from uuvkit.scene import Scene

#: The sweep angles tried are multiples of this, degrees (plus the area's edge directions).
ANGLE_STEP = 15.0


@dataclass(frozen=True)
class _Setting:
    """What every angle's layout shares."""

    scene: Scene
    sensor: Sensor
    region: Any
    plane: FreePlane
    spacing: float
    step: float
    height: Any
    ceiling: float
    gradient: float
    depth: float | None
    travel: Any
    grid_step: float
    vehicle: Any
    clearance: float
    angle: float | None


def _angles(area: Any, given: float | None) -> list[float]:
    """The sweep angles to try, degrees in [0, 180)."""
    if given is not None:
        return [given]
    angles = set(np.arange(0.0, 180.0, ANGLE_STEP).tolist())
    corners = np.asarray(area.minimum_rotated_rectangle.exterior.coords)
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        if np.linalg.norm(b - a) > 0:
            angles.add(round(math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 180.0, 6))
    return sorted(angles)


def _profiled(setting: _Setting, plan: Layout) -> Polyline:
    return polyline(plan, setting.step, setting.height, altitude=setting.sensor.altitude,
                    ceiling=setting.ceiling, gradient=setting.gradient, depth=setting.depth)


def _time(setting: _Setting, xyz: FloatArray) -> float:
    from uuvkit.planning.travel import travel_report

    return float(travel_report(setting.travel, xyz).travel_time_s)


def _best_angle(setting: _Setting, angles: list[float]) -> tuple[float, list[tuple[float, float]]]:
    """The angle the coverage objective keeps (the least measured travel time), and every
    angle's time (s)."""
    from uuvkit.planning.objective import COVERAGE

    times = []
    for angle in angles:
        plan = layout(setting.region, setting.plane, angle, setting.spacing, starts=1)
        seconds = _time(setting, _profiled(setting, plan).xyz) if plan.pieces else math.inf
        times.append((float(angle), seconds))
    best = COVERAGE.best_sweep(times)
    if not math.isfinite(best[1]):
        raise ParameterError("no survey line fits in the surveyable area (the area is "
                             "narrower than the footprints and margins leave)", field="area")
    return best[0], times


def _gaps(setting: _Setting, line: Polyline) -> tuple[Gap, ...]:
    altitude = line.xyz[:, 2] - line.seabed
    low = setting.sensor.altitude - setting.sensor.band
    high = setting.sensor.altitude + setting.sensor.band
    gaps: list[Gap] = []
    for index in np.unique(line.line[line.line >= 0]):
        on = line.line == index
        gaps += line_gaps(int(index), line.xyz[on, :2], line.s[on], altitude[on], low, high)
    return tuple(gaps)


def _grid_step(spacing: float, given: Any) -> float:
    """The coverage grid's step: an eighth of the spacing (the definition asks for at most a
    quarter; the midpoint rule's error is O(step x the covered set's perimeter), and halving
    the step costs four times the cells of a grid that is small anyway), or one given (m)."""
    if given is None:
        return spacing / 8.0
    step = validation.real(given, "grid_step", ParameterError, low=0.0, low_open=True)
    if step > spacing / 4.0:
        raise ParameterError(f"must be at most a quarter of the line spacing "
                             f"({spacing / 4.0:.6g} m), got {step:g}", field="grid_step")
    return step


def _setting(scene: Any, area: Any, *, altitude: Any, fov: Any, overlap: Any,
             altitude_tolerance: Any, clearance: Any, depth: Any, angle: Any, vehicle: Any,
             speed: Any, start_time: Any, origin: Any,
             grid_step: Any) -> tuple[_Setting, Any, Any]:
    """:func:`survey`'s arguments checked (in this order: the first bad one is named), and what
    every angle's layout shares, with the area and its surveyable part."""
    from uuvkit.planning.survey.area import check_inside, read_area
    from uuvkit.planning.survey.footprints import footprints
    from uuvkit.planning.travel import TravelModel, start_seconds
    from uuvkit.scene import resolve_scene
    from uuvkit.scene.geodesy.frame import LocalFrame
    from uuvkit.vehicle import resolve_vehicle

    scene = resolve_scene(scene)
    sensor = Sensor(altitude=altitude, fov_deg=fov, overlap=overlap, tolerance=altitude_tolerance)
    clearance = check_clearance(sensor, scene, clearance)
    depth = check_depth(depth, scene)
    angle = check_angle(angle)
    vehicle = resolve_vehicle(vehicle)
    speed = float(vehicle.params.cruise_speed) if speed is None else speed
    speed = validation.real(speed, "speed", ParameterError, low=0.0, low_open=True)
    height = terrain_height(scene)
    frame = LocalFrame(latitude=origin[0], longitude=origin[1]) if origin is not None \
        else scene.origin
    polygon = read_area(area, frame=frame)
    check_inside(polygon, scene.bounds_min, scene.bounds_max)
    forbidden = footprints(scene, clearance)
    surveyable = polygon.difference(forbidden)
    if surveyable.is_empty:
        raise ParameterError("lies wholly inside the obstacles' footprints", field="area")
    plane = free_plane(scene.bounds_min, scene.bounds_max, forbidden)
    spacing = line_spacing(sensor.altitude, sensor.fov_deg, sensor.overlap)
    step = float(np.clip(spacing / 4.0, 0.1, 1.0))
    grid = _grid_step(spacing, grid_step)
    check_work(float(polygon.area), polygon.bounds, spacing, step, grid)
    current = scene.current
    travel = TravelModel(speed=speed, current=current,
                         start_time=start_seconds(current, start_time))
    setting = _Setting(scene=scene, sensor=sensor, region=polygon.intersection(plane.free),
                       plane=plane, spacing=spacing, step=step, height=height,
                       ceiling=float(scene.bounds_max[2]) - SURFACE_MARGIN,
                       gradient=climb_gradient(vehicle, speed), depth=depth, travel=travel,
                       grid_step=grid, vehicle=vehicle, clearance=clearance, angle=angle)
    return setting, polygon, surveyable


def survey(
    scene: Scene | str | os.PathLike[str],
    area: Any,
    *,
    altitude: float,
    fov: float,
    overlap: float = 0.2,
    altitude_tolerance: float | None = None,
    depth: float | None = None,
    speed: float | None = None,
    vehicle: Any = None,
    clearance: float = 0.0,
    seed: int = 0,
    angle: float | None = None,
    origin: tuple[float, float] | None = None,
    start_time: float | str = 0.0,
    grid_step: float | None = None,
) -> SurveyResult:
    """Plan a certified survey of ``area`` at ``altitude`` above the seabed.

    Parameters
    ----------
    scene
        A :class:`uuvkit.scene.Scene`, a preset or example name, or a TOML file; it needs a
        ``[terrain]`` seabed.
    area
        A GeoJSON Polygon/MultiPolygon (a mapping or a file; lon/lat, holes allowed), local
        ``(x, y)`` vertices (m) or a ``"x,y x,y ..."`` string, or a shapely polygon (local).
    altitude
        A, m above the seabed; also the altitude the spacing is computed at.
    fov
        Full across-track angle of the sensor, degrees, in (0, 180).
    overlap
        Side overlap of neighbouring swaths (default 0.2).
    altitude_tolerance
        T, m: a path point counts when its altitude is in [A - T, A + T] (default A / 4).
    depth
        Fly at this constant depth (m below z = 0) instead of following the seabed: the usual
        practice, the baseline. Same lines, same coverage definition.
    speed
        Speed through the water, m/s (default the vehicle's cruise speed).
    vehicle
        A preset name, a vehicle TOML or a model (default mUUV-WJ-1): its heave authority
        limits the climb.
    clearance
        Margin around every obstacle and the seabed, m, on top of the scene's own.
    seed
        Seed of the robust plans of the transitions.
    angle
        Sweep angle, degrees counter-clockwise from east (default: the fastest found).
    origin
        (latitude, longitude) of the local origin for a lon/lat area (default the scene's).
    start_time
        When the survey starts in a time-varying current (as :func:`uuvkit.plan`).
    grid_step
        Step of the coverage grid, m (default an eighth of the line spacing; at most a quarter).

    Returns
    -------
    SurveyResult
        Coverage, areas, length, travel time, gaps, certificate and the path.
    """
    from uuvkit.planning.survey.finish import finish

    began = time.perf_counter()
    setting, polygon, surveyable = _setting(
        scene, area, altitude=altitude, fov=fov, overlap=overlap,
        altitude_tolerance=altitude_tolerance, clearance=clearance, depth=depth, angle=angle,
        vehicle=vehicle, speed=speed, start_time=start_time, origin=origin, grid_step=grid_step)
    best, times = _best_angle(setting, _angles(polygon, setting.angle))
    robust = robust_connector(setting.scene, setting.clearance, setting.height,
                              setting.sensor.altitude, setting.ceiling)
    plan = layout(setting.region, setting.plane, best, setting.spacing, robust)
    line = _profiled(setting, plan)
    return finish(setting, plan, line, _gaps(setting, line), surveyable=surveyable,
                  area_m2=float(polygon.area), angle=best, times=times, clearance=setting.clearance,
                  seed=seed, began=began, connectors=dict(Counter(plan.connectors)),
                  knots=resample_knots(line.xyz, setting.step))
