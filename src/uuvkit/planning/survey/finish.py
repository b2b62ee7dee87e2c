"""The last step of a survey: the spline through the knots, its certificate, its coverage, and
the :class:`~uuvkit.planning.result.PlanResult` (``mode = "survey"``) and
:class:`~uuvkit.planning.survey.result.SurveyResult` made of them."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.planning.records import Certification, Mode, PlannedVehicle
from uuvkit.planning.result import DENSE_SPACING, MAX_DENSE_SAMPLES, PlanResult
from uuvkit.planning.survey.coverage import coverage_map, sample_spacing
from uuvkit.planning.survey.lines import swath_width
from uuvkit.planning.survey.profile import Gap
from uuvkit.planning.survey.records import SurveyLine, SurveyReport
from uuvkit.planning.survey.result import SurveyResult

#: Spacing of the samples written with a survey path, m (``path.json`` stays under the 16 MB
#: a reader accepts: a 5 km survey at the planner's 2 cm would be 30 MB; the certificate is
#: of the spline itself, and the smallest clearance is measured at 2 cm all the same).
SAMPLE_SPACING = 0.25


def _lines(line: Any) -> tuple[SurveyLine, ...]:
    """Each survey line's first and last point (3-D, m), flying order: the camera triggers."""
    out = []
    for index in np.unique(line.line[line.line >= 0]):
        where = np.flatnonzero(line.line == index)
        out.append(SurveyLine(line=int(index), start=line.xyz[where[0]].copy(),
                              end=line.xyz[where[-1]].copy(),
                              length_m=float(line.s[where[-1]] - line.s[where[0]])))
    return tuple(out)


def parameter_samples(path: Any, spacing: float, most: int) -> FloatArray:
    """Points of ``path`` at uniform parameters, consecutive ones at most ``spacing`` apart
    (unless that needs more than ``most`` points).

    The survey's knots are equally spaced by arc length, so uniform parameters are nearly so
    too: this is the arc-length resampling of :meth:`SplinePath.resample` without its
    Gauss-Legendre inversion (10^6 speed evaluations on a 10 km survey).
    """
    count = min(most, max(2, path.knots.shape[0] * 4))
    for _ in range(4):
        points = path.position(np.linspace(0.0, 1.0, count))
        chord = float(np.max(np.linalg.norm(np.diff(points, axis=0), axis=1)))
        if chord <= spacing or count >= most:
            return points
        count = min(most, int(np.ceil(count * chord / spacing * 1.01)) + 1)
    return points


def _message(certified: bool, coverage: float, gaps: tuple[Gap, ...], connectors: dict) -> str:
    verdict = "certified" if certified else "NOT certified at the scene's plus the extra clearance"
    words = [f"coverage {coverage:.2%}", verdict]
    if gaps:
        words.append(f"{len(gaps)} gap(s) outside the altitude band "
                     f"({sum(g.length for g in gaps):.1f} m of line)")
    if connectors.get("blocked"):
        words.append(f"{connectors['blocked']} transition(s) found no free track")
    return "; ".join(words)


def finish(setting: Any, plan: Any, line: Any, gaps: tuple[Gap, ...], *, surveyable: Any,
           area_m2: float, angle: float, times: list[tuple[float, float]], clearance: float,
           seed: int, began: float, connectors: dict[str, int], knots: FloatArray
           ) -> SurveyResult:
    """Spline, certificate, coverage and the results (see the module docstring)."""
    from uuvkit.planning.certify import certify_curve
    from uuvkit.planning.objective import COVERAGE
    from uuvkit.planning.spline import SplinePath
    from uuvkit.planning.travel import travel_report
    from uuvkit.planning.travel_result import with_travel

    scene, sensor = setting.scene, setting.sensor
    path = SplinePath(knots)
    dense = parameter_samples(path, DENSE_SPACING, MAX_DENSE_SAMPLES)
    length = float(np.sum(np.linalg.norm(np.diff(dense, axis=0), axis=1)))
    certificate = certify_curve(path, scene.field(clearance=clearance), margin=0.0)
    measured = float(np.min(scene.field()(dense)))  # the margin beyond the scene's clearance
    grid_step = setting.grid_step  # the definition: at most a quarter of the spacing
    samples = parameter_samples(path, sample_spacing(grid_step, sensor.altitude, sensor.band,
                                                      sensor.fov_deg), MAX_DENSE_SAMPLES)
    grid = coverage_map(surveyable, samples, setting.height, altitude=sensor.altitude,
                        tolerance=sensor.band, fov_deg=sensor.fov_deg, step=grid_step)
    seconds = float(travel_report(setting.travel, samples).travel_time_s)
    certified = bool(certificate.clear)
    message = _message(certified, grid.coverage, gaps, connectors)
    wall = time.perf_counter() - began
    report = SurveyReport(
        altitude_m=sensor.altitude, altitude_tolerance_m=sensor.band, depth_m=setting.depth,
        fov_deg=sensor.fov_deg, overlap=sensor.overlap, spacing_m=setting.spacing,
        trigger_distance_m=setting.spacing, angle_deg=angle, coverage=grid.coverage,
        surveyable_area_m2=float(surveyable.area), lines=_lines(line))
    certification = Certification(
        certified=certified, scene_clearance_m=float(scene.clearance),
        extra_clearance_m=clearance,
        proven_min_margin_m=clearance + float(certificate.lower_bound) if certified else None,
        measured_min_margin_m=measured)
    model = setting.vehicle
    planned = with_travel(PlanResult(
        scene=scene, algorithm="boustrophedon", seed=int(seed), mode=Mode.SURVEY,
        iterations=0, nfev=0, cost=seconds, length=length, certification=certification,
        control_points=knots[1:-1], knots=knots,
        samples=parameter_samples(path, max(SAMPLE_SPACING, length / 50_000),
                                  MAX_DENSE_SAMPLES),
        history=np.zeros(0), wall_time_s=wall, message=message, objective=COVERAGE.name,
        vehicle=PlannedVehicle(name=str(model.params.name),
                               cruise_speed_m_s=float(model.params.cruise_speed),
                               speed_through_water_m_s=setting.travel.speed),
        survey=report), setting.travel, COVERAGE.name, model)
    return SurveyResult(
        success=certified, message=message, coverage=grid.coverage,
        surveyable_area_m2=float(surveyable.area), area_m2=area_m2,
        covered_area_m2=grid.covered_area_m2, altitude=sensor.altitude,
        altitude_tolerance=sensor.band, depth=setting.depth, fov_deg=sensor.fov_deg,
        overlap=sensor.overlap,
        swath_m=swath_width(sensor.altitude, sensor.fov_deg),
        spacing_m=setting.spacing, angle_deg=angle, angle_times_s=tuple(times),
        cells=plan.cells, lines=plan.lines, connectors=connectors, length=length,
        travel_time_s=seconds, speed_m_s=setting.travel.speed, gaps=gaps,
        certification=certification, climb_gradient=setting.gradient, coverage_map=grid,
        region=surveyable, path=planned, wall_time_s=wall)
