"""The survey's part of a ``path.json`` (``mode = "survey"``): what export needs to switch the
camera, and the figures a reader of the path alone wants (docs/survey.md)."""

from __future__ import annotations

from dataclasses import dataclass

from uuvkit.arrays import FloatArray


@dataclass(frozen=True, kw_only=True)
class SurveyLine:
    """One survey line as flown.

    Attributes
    ----------
    line
        Its index in flying order.
    start, end
        ``(3,)`` its first and last point, m (the camera starts and stops there).
    length_m
        Its horizontal length, m.
    """

    line: int
    start: FloatArray
    end: FloatArray
    length_m: float


@dataclass(frozen=True, kw_only=True)
class SurveyReport:
    """How a survey path was laid out and what it covers.

    Attributes
    ----------
    altitude_m, altitude_tolerance_m
        A and T of the coverage band, m.
    depth_m
        The constant depth flown, m below z = 0 (None: terrain following).
    fov_deg, overlap, spacing_m
        The sensor's full across-track angle (deg), the side overlap and the line spacing, m.
    trigger_distance_m
        The camera's trigger distance along a line, m (the spacing: the same overlap along
        the track as across it).
    angle_deg
        The sweep angle, degrees counter-clockwise from east.
    coverage, surveyable_area_m2
        The covered fraction of the surveyable area, and that area, m^2.
    lines
        The lines in flying order.
    """

    altitude_m: float
    altitude_tolerance_m: float
    depth_m: float | None
    fov_deg: float
    overlap: float
    spacing_m: float
    trigger_distance_m: float
    angle_deg: float
    coverage: float
    surveyable_area_m2: float
    lines: tuple[SurveyLine, ...]
