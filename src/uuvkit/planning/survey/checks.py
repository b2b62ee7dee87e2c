"""The checks of :func:`uuvkit.survey`'s arguments: one ``ParameterError`` naming the field."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from uuvkit import validation
from uuvkit.errors import ParameterError


@dataclass(frozen=True, kw_only=True)
class Sensor:
    """The survey's sensor and altitude band (checked).

    Attributes
    ----------
    altitude
        A, m above the seabed (> 0).
    fov_deg
        Full across-track angle, degrees, in (0, 180).
    overlap
        Side overlap of neighbouring swaths, in [-1, 1) (negative: gaps between swaths).
    tolerance
        T, m: altitudes in [A - T, A + T] count (default A / 4), in [0, A).
    """

    altitude: float
    fov_deg: float
    overlap: float = 0.2
    tolerance: float | None = None

    def __post_init__(self) -> None:
        altitude = validation.real(self.altitude, "altitude", ParameterError, low=0.0,
                                   low_open=True)
        fov = validation.real(self.fov_deg, "fov", ParameterError)
        if not 0.0 < fov < 180.0:
            raise ParameterError(f"must be in (0, 180) degrees (the full across-track angle), "
                                 f"got {fov:g}", field="fov")
        overlap = validation.real(self.overlap, "overlap", ParameterError)
        if not -1.0 <= overlap < 1.0:
            raise ParameterError(f"must be in [-1, 1), got {overlap:g}", field="overlap")
        tolerance = 0.25 * altitude if self.tolerance is None else validation.real(
            self.tolerance, "altitude_tolerance", ParameterError, low=0.0)
        if tolerance >= altitude:
            raise ParameterError(f"must be below the altitude {altitude:g} m, got "
                                 f"{tolerance:g}", field="altitude_tolerance")
        object.__setattr__(self, "altitude", altitude)
        object.__setattr__(self, "fov_deg", fov)
        object.__setattr__(self, "overlap", overlap)
        object.__setattr__(self, "tolerance", tolerance)

    @property
    def band(self) -> float:
        """T, m (set after the checks)."""
        assert self.tolerance is not None
        return float(self.tolerance)


def check_clearance(sensor: Sensor, scene: Any, clearance: Any) -> float:
    """The extra clearance (m, >= 0); the altitude must exceed it plus the scene's, and fit in
    the bounds' z range (an altitude of 1e308 m made an infinite line spacing)."""
    value = validation.real(clearance, "clearance", ParameterError, low=0.0)
    column = float(scene.bounds_max[2] - scene.bounds_min[2])
    if sensor.altitude >= column:
        raise ParameterError(f"{sensor.altitude:g} m is not within the scene's bounds, "
                             f"{column:g} m from bottom to top", field="altitude")
    total = value + float(scene.clearance)
    if sensor.altitude <= total:
        raise ParameterError(f"{sensor.altitude:g} m is not above the clearance {total:g} m "
                             f"(the scene's {float(scene.clearance):g} m plus {value:g} m)",
                             field="altitude")
    return value


def check_depth(depth: Any, scene: Any) -> float | None:
    """A constant depth (m below z = 0, > 0) inside the bounds, or None."""
    if depth is None:
        return None
    value = validation.real(depth, "depth", ParameterError, low=0.0, low_open=True)
    if not scene.bounds_min[2] <= -value <= scene.bounds_max[2]:
        raise ParameterError(f"z = -{value:g} m is outside the bounds' z range "
                             f"[{scene.bounds_min[2]:g}, {scene.bounds_max[2]:g}] m",
                             field="depth")
    return value


def check_angle(angle: Any) -> float | None:
    """A sweep angle in degrees (any finite number, taken modulo 180), or None."""
    if angle is None:
        return None
    return math.fmod(validation.real(angle, "angle", ParameterError), 180.0) % 180.0


def check_work(area_m2: float, box: tuple[float, float, float, float], spacing: float,
               step: float, grid_step: float) -> None:
    """Refuse a survey whose lines, ``spacing`` (m) apart over ``area_m2``, would make more
    knots (one per ``step`` m) than a path.json holds, or whose coverage grid (``grid_step``
    over the area's bounding ``box`` (x0, y0, x1, y1), m) more cells than it may have: before
    any line is laid (a field of view of 1e-9 degrees asked for 6 TiB, an overlap of 0.999999
    ran for minutes)."""
    from uuvkit.planning.path_json import MAX_KNOTS
    from uuvkit.planning.survey.coverage import MAX_CENTRES, grid_shape

    length = area_m2 / spacing  # the lines' total length
    why = (f"lines {spacing:.3g} m apart (from the altitude, field of view and overlap) over "
           f"{area_m2:.3g} m^2")
    if length / step > MAX_KNOTS:
        raise ParameterError(f"{why} make about {length / 1000.0:.3g} km of path, "
                             f"{length / step:.3g} knots, more than the {MAX_KNOTS} a path.json "
                             "holds: survey a smaller area or space the lines wider",
                             field="area")
    nx, ny = grid_shape(box, grid_step)  # the grid coverage_map will lay
    cells = nx * ny
    if cells > MAX_CENTRES:
        raise ParameterError(f"{why} need a coverage grid of {cells:.3g} cells, more than "
                             f"{MAX_CENTRES}: survey a smaller area or space the lines wider",
                             field="area")
