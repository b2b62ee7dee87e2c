"""The vertical profile of a survey path: the seabed at altitude A, smoothed to what the vehicle
can climb, held below the surface; and the gaps where that leaves the altitude band.

Along the horizontal track (arc length s, samples ``s_i``) the target height is
``t_i = min(h(x_i, y_i) + A, ceiling)`` (``ceiling`` = the bounds' top less
:data:`SURFACE_MARGIN`). The profile is the *lowest* curve above the target whose slope never
exceeds the climb gradient g::

    z_i = max_j (t_j - g |s_i - s_j|)

(two passes: forward ``z_i = max(t_i, z_{i-1} - g ds)``, then backward). It never goes below
the target, so the altitude is at least A wherever the surface allows; it rises early before a
slope steeper than g and comes down late after it, where the altitude exceeds A. Where it
leaves ``[A - T, A + T]`` (behind a wall, on an outcrop steeper than the vehicle climbs, under
the surface) the seabed there is not covered and the stretch is a reported *gap*.

The climb gradient: a vehicle moving at V along the path, with the largest steady heave speed
w it can hold (its vertical thrust against its heave damping, eq. 25), climbs at most
``sin(gamma) = w / V``; uuvkit caps gamma at :data:`MAX_CLIMB_DEG` (a downward camera pitched
further sees the seabed obliquely), so ``g = tan(min(gamma, MAX_CLIMB_DEG))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvkit.arrays import FloatArray

#: The profile stays this far below the bounds' top (the surface), m.
SURFACE_MARGIN = 0.5
#: Steepest climb or descent of a survey path, degrees.
MAX_CLIMB_DEG = 30.0


def heave_speed(vehicle: object) -> float:
    """Largest steady vertical speed of ``vehicle`` (a VehicleModel), m/s (inf: ideal jets).

    The most upward body-z force its thrusters give (each at its limit in the helpful
    direction) balanced by the heave damping ``D_w w + D_|w|w w^2`` (eq. 25).
    """
    config = np.asarray(vehicle.configuration_matrix(), dtype=np.float64)  # type: ignore[attr-defined]
    low, high = (np.asarray(b, dtype=np.float64) for b in vehicle.thrust_bounds())  # type: ignore[attr-defined]
    heave_row = config[2]
    force = float(np.sum(np.where(heave_row > 0, heave_row * high, heave_row * low)))
    if not math.isfinite(force):
        return math.inf
    params = vehicle.params  # type: ignore[attr-defined]
    linear, quadratic = float(params.linear_damping[2]), float(params.quadratic_damping[2])
    if quadratic <= 0.0:
        return force / linear if linear > 0 else math.inf
    return (-linear + math.sqrt(linear * linear + 4.0 * quadratic * force)) / (2.0 * quadratic)


def climb_gradient(vehicle: object, speed: float) -> float:
    """g = tan(gamma), the steepest dz/ds of the profile at ``speed`` (m/s)."""
    ratio = heave_speed(vehicle) / speed
    gamma = math.degrees(math.asin(min(1.0, ratio)))
    return math.tan(math.radians(min(gamma, MAX_CLIMB_DEG)))


def envelope(s: FloatArray, target: FloatArray, gradient: float) -> FloatArray:
    """``max_j (target_j - gradient |s_i - s_j|)``: the lowest g-Lipschitz curve above target.

    Split at j <= i and j >= i: ``max_{j<=i} (t_j + g s_j) - g s_i`` and
    ``max_{j>=i} (t_j - g s_j) + g s_i``, two running maxima (``s`` increasing).
    """
    t = np.asarray(target, dtype=np.float64)
    gs = gradient * np.asarray(s, dtype=np.float64)
    before = np.maximum.accumulate(t + gs) - gs
    after = np.maximum.accumulate((t - gs)[::-1])[::-1] + gs
    return np.maximum(before, after)


@dataclass(frozen=True)
class Gap:
    """A stretch of a survey line flown outside the altitude band.

    Attributes
    ----------
    line
        Index of the line (flying order).
    start, end
        ``(x, y)`` where the stretch starts and ends, m.
    length
        Its length, m.
    altitude_min, altitude_max
        The altitude range flown on it, m.
    reason
        ``"too high"`` (the climb limit or a wall), ``"too low"`` (the surface).
    """

    line: int
    start: tuple[float, float]
    end: tuple[float, float]
    length: float
    altitude_min: float
    altitude_max: float
    reason: str

    def to_json(self) -> dict[str, object]:
        """The gap as JSON values."""
        return {"line": self.line, "start": list(self.start), "end": list(self.end),
                "length_m": self.length, "altitude_min_m": self.altitude_min,
                "altitude_max_m": self.altitude_max, "reason": self.reason}


def line_gaps(line: int, xy: FloatArray, s: FloatArray, altitude: FloatArray, low: float,
              high: float) -> list[Gap]:
    """The stretches of one line (samples ``xy (k, 2)``, arc ``s``) outside ``[low, high]``."""
    out_of_band = (altitude < low) | (altitude > high)
    gaps = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], out_of_band.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        i0, i1 = max(a - 1, 0), min(b, xy.shape[0] - 1)
        part = altitude[a:b]
        gaps.append(Gap(line=line, start=(float(xy[i0, 0]), float(xy[i0, 1])),
                        end=(float(xy[i1, 0]), float(xy[i1, 1])), length=float(s[i1] - s[i0]),
                        altitude_min=float(part.min()), altitude_max=float(part.max()),
                        reason="too high" if float(part.max()) > high else "too low"))
    return gaps
