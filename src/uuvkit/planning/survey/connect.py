"""Turns and transitions of a survey path: the horizontal track between one line's end and the
next line's start.

In order of preference (docs/survey.md):

1. the straight chord, when it stays in the free plane (the bounds less the grown footprints);
2. around the one footprint that blocks it, along that footprint's boundary grown by
   :data:`EDGE_MARGIN` (the shorter way round): the usual case of a turn beside a piling;
3. a certified robust plan (:func:`uuvkit.planning.robust.plan_robust`) between the two ends at
   the survey altitude, whose horizontal track is kept (its depth then follows the survey's
   profile like the rest of the path, and the whole path is certified again).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray

#: The lines and turns keep this far inside the surveyable region (m): a point exactly on a
#: grown footprint is exactly at the clearance, which a certificate cannot prove (it is strict).
EDGE_MARGIN = 0.2


@dataclass(frozen=True)
class FreePlane:
    """Where the horizontal track may go: ``free`` (shapely), and the blocked components."""

    free: Any
    blocked: Any

    def __post_init__(self) -> None:
        import shapely

        # a hair of slack for the points on the edge (a line's end), tested prepared
        cover = self.free.buffer(1e-9)
        shapely.prepare(cover)
        object.__setattr__(self, "_cover", cover)

    def contains(self, track: FloatArray) -> bool:
        """True when the polyline ``track (k, 2)`` stays in the free plane."""
        from shapely.geometry import LineString, Point

        shape = LineString(track) if track.shape[0] > 1 else Point(track[0])
        return bool(self._cover.covers(shape))  # type: ignore[attr-defined]


def free_plane(lower: Any, upper: Any, forbidden: Any) -> FreePlane:
    """The bounds' rectangle (less :data:`EDGE_MARGIN`) minus ``forbidden`` grown likewise."""
    from shapely.geometry import box

    grown = forbidden.buffer(EDGE_MARGIN, 16) if not forbidden.is_empty else forbidden
    rectangle = box(lower[0] + EDGE_MARGIN, lower[1] + EDGE_MARGIN, upper[0] - EDGE_MARGIN,
                    upper[1] - EDGE_MARGIN)
    return FreePlane(free=rectangle.difference(grown), blocked=grown)


def _around(plane: FreePlane, a: FloatArray, b: FloatArray) -> FloatArray | None:
    """a -> along the one blocking component's boundary -> b, the shorter way; None if more
    than one component blocks or the detour leaves the free plane."""
    from shapely.geometry import LineString, Point

    chord = LineString([a, b])
    parts = [p for p in getattr(plane.blocked, "geoms", [plane.blocked])
             if p.intersects(chord)]
    if len(parts) != 1:
        return None
    # a hair outside: the buffered polygon's chords cut its arcs by under a millimetre
    ring = parts[0].buffer(0.01, 16).exterior
    ta, tb = ring.project(Point(a)), ring.project(Point(b))
    total = ring.length
    forward = (tb - ta) % total
    backward = (ta - tb) % total
    n = max(2, int(min(forward, backward) / 0.1) + 2)
    along = ta + np.linspace(0.0, forward if forward <= backward else -backward, n)
    points = np.array([ring.interpolate(t % total).coords[0] for t in along])
    track = np.vstack([a, points, b])
    return track if plane.contains(track) else None


def connect(plane: FreePlane, a: FloatArray, b: FloatArray,
            robust: Any = None) -> tuple[FloatArray, str]:
    """The track ``(k, 2)`` from ``a`` to ``b`` and how it was found (``straight``,
    ``around`` or ``robust``; ``blocked`` when nothing free was found: the straight chord)."""
    straight = np.vstack([a, b])
    if plane.contains(straight):
        return straight, "straight"
    detour = _around(plane, a, b)
    if detour is not None:
        return detour, "around"
    if robust is not None:
        track = robust(a, b)
        if track is not None:
            return track, "robust"
    return straight, "blocked"


def robust_connector(scene: Any, clearance: float, height: Any, altitude: float,
                     ceiling: float) -> Any:
    """A function ``(a, b) -> track (k, 2) | None``: a certified robust plan between a and b at
    the survey altitude in ``scene`` (its horizontal track), None when it does not certify."""
    from uuvkit.errors import UuvkitError
    from uuvkit.planning.robust import plan_robust

    def plan(a: FloatArray, b: FloatArray) -> FloatArray | None:
        ends = []
        for p in (a, b):
            z = min(float(height(np.array([p[0]]), np.array([p[1]]))[0]) + altitude, ceiling)
            ends.append((float(p[0]), float(p[1]), z))
        try:
            local = dataclasses.replace(scene, start=ends[0], goal=ends[1])
            result = plan_robust(local, clearance=clearance, seed=0)
        except UuvkitError:
            return None
        if not result.collision_free:
            return None
        samples = np.asarray(result.samples)
        keep = np.unique(np.linspace(0, samples.shape[0] - 1,
                                     max(2, samples.shape[0] // 10)).astype(int))
        return np.asarray(samples[keep, :2])

    return plan
