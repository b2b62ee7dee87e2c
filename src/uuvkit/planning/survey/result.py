"""What :func:`uuvkit.survey` returns (the fields of ``survey.json``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.planning.records import Certification
from uuvkit.planning.result import PlanResult
from uuvkit.planning.survey.coverage import CoverageMap, coverage_map, sample_spacing
from uuvkit.planning.survey.profile import Gap

#: ``survey.json``'s version: 2 has the path's ``certification`` record (the scene's and the
#: extra clearance, the proven and the measured smallest margin) where version 1 had
#: ``certified``, ``min_clearance_m`` (the measured margin) and ``clearance_m`` (the extra).
SURVEY_VERSION = 2


@dataclass(frozen=True, kw_only=True)
class SurveyResult:
    """A planned survey and its measured coverage (docs/survey.md).

    Attributes
    ----------
    success, message
        True when the path is certified at the clearance; the message says what was found.
    coverage
        Covered / surveyable area (0-1), by the grid estimator.
    surveyable_area_m2, area_m2, covered_area_m2
        The surveyable area (polygon minus grown footprints), the polygon's, the covered, m^2.
    altitude, altitude_tolerance, depth
        A and T of the coverage band, m; ``depth`` m below the surface for a constant-depth
        survey (None: terrain following).
    fov_deg, overlap, swath_m, spacing_m
        The sensor's full across-track angle (deg), side overlap, swath ``W`` at A and the line
        spacing, m.
    angle_deg, angle_times_s
        The sweep angle (deg from east, counter-clockwise) and the measured total time of each
        angle tried (s), ``((angle, time), ...)``.
    cells, lines, connectors
        Boustrophedon cells, survey lines, and how many turns/transitions of each kind.
    length, travel_time_s, speed_m_s
        Path length (m), travel time in the scene's current (s), speed through the water (m/s).
    gaps
        Stretches of lines flown outside the altitude band.
    certification
        The certificate of the whole path against the seabed, obstacles, meshes and bounds, with
        the three clearances named apart (:class:`uuvkit.planning.records.Certification`, the
        path's own record): the scene's clearance, the extra clearance (``clearance=``, m, on
        top of the scene's), the proven and the measured smallest margin beyond the scene's.
    climb_gradient
        The steepest dz/ds the profile allows.
    coverage_map
        The coverage grid.
    region
        The surveyable area (a shapely polygon, local frame, m).
    path
        The path (``mode = "survey"``), a ``path.json`` for track, view, export and fly.
    wall_time_s
        Planning time, s.
    """

    success: bool
    message: str
    coverage: float
    surveyable_area_m2: float
    area_m2: float
    covered_area_m2: float
    altitude: float
    altitude_tolerance: float
    depth: float | None
    fov_deg: float
    overlap: float
    swath_m: float
    spacing_m: float
    angle_deg: float
    angle_times_s: tuple[tuple[float, float], ...]
    cells: int
    lines: int
    connectors: dict[str, int]
    length: float
    travel_time_s: float
    speed_m_s: float
    gaps: tuple[Gap, ...]
    certification: Certification
    climb_gradient: float
    coverage_map: CoverageMap
    region: Any
    path: PlanResult
    wall_time_s: float

    @property
    def certified(self) -> bool:
        """True when the whole path is certified (``certification.certified``)."""
        return self.certification.certified

    def coverage_of(self, track: FloatArray) -> CoverageMap:
        """The coverage, by the same definition and on the same grid, of another track
        ``(k, 3)`` (m): a flown one (``uuvkit.fly``), or the baseline's.

        The polyline is sampled as the plan's path was (:func:`.coverage.sample_spacing`).
        """
        from uuvkit.planning.survey.seabed import terrain_height

        points = np.asarray(track, dtype=np.float64)
        spacing = sample_spacing(self.coverage_map.step, self.altitude,
                                 self.altitude_tolerance, self.fov_deg)
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(steps)])
        where = np.linspace(0.0, arc[-1], max(2, int(np.ceil(arc[-1] / spacing)) + 1))
        dense = np.column_stack([np.interp(where, arc, points[:, k]) for k in range(3)])
        return coverage_map(self.region, dense, terrain_height(self.path.scene),
                            altitude=self.altitude, tolerance=self.altitude_tolerance,
                            fov_deg=self.fov_deg, step=self.coverage_map.step)

    def to_json(self) -> dict[str, Any]:
        """The ``survey.json`` document (docs/survey.md: the schema)."""
        return {
            "format": "uuvkit.survey", "version": SURVEY_VERSION,
            "success": self.success, "message": self.message,
            "coverage": self.coverage, "surveyable_area_m2": self.surveyable_area_m2,
            "area_m2": self.area_m2, "covered_area_m2": self.covered_area_m2,
            "altitude_m": self.altitude, "altitude_tolerance_m": self.altitude_tolerance,
            "depth_m": self.depth, "fov_deg": self.fov_deg, "overlap": self.overlap,
            "swath_m": self.swath_m, "spacing_m": self.spacing_m,
            "angle_deg": self.angle_deg,
            "angle_times_s": [[a, t] for a, t in self.angle_times_s],
            "cells": self.cells, "lines": self.lines, "connectors": dict(self.connectors),
            "length_m": self.length, "travel_time_s": self.travel_time_s,
            "speed_m_s": self.speed_m_s, "gaps": [g.to_json() for g in self.gaps],
            "certification": self.certification.to_json(),
            "climb_gradient": self.climb_gradient,
            "wall_time_s": self.wall_time_s,
            "coverage_grid": self.coverage_map.to_json(),
        }
