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
    """The extra clearance (m, >= 0); the altitude must exceed it plus the scene's."""
    value = validation.real(clearance, "clearance", ParameterError, low=0.0)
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
