"""Certified straight legs: the fewest waypoints whose legs are as safe as the spline.

An autopilot flies straight legs between waypoints, not our spline, so a safe spline can become
an unsafe mission. :func:`certified_waypoints` chooses waypoints such that every leg

(a) keeps the clearance from every obstacle, the seabed and the bounds, **certified**: the leg
    is a straight line, checked by :func:`uuvkit.planning.certify.certify_curve` against the
    scene's :class:`~uuvkit.scene.field.DistanceField` (which declares what its value means:
    exact, or a Lipschitz lower bound), not sampled; and
(b) stays within ``tolerance`` of the spline: every dense sample (at most 2 cm apart) of the
    spline between the leg's ends lies within ``tolerance`` of the leg, and so does each
    waypoint.

Why waypoints are pushed off the curve. Where a spline wraps round an obstacle at just its
clearance (robust paths do: they are near-shortest), any chord between two of its points cuts
inside the bend, closer than the clearance. So a waypoint may be moved away from the nearest
solid along the field's gradient by up to ``tolerance``: the legs then circumscribe the bend, as
a polygon circumscribes a circle, instead of inscribing it.

The choice is greedy and farthest-reaching: from the last waypoint, the farthest point of the
spline that a certified, tolerant leg can reach (found by galloping then bisection over the
dense samples, for each of a few push distances: first the farthest the tolerance allows, then
the certificate within that) becomes the next waypoint. Greedy farthest reach gives the
fewest waypoints when reachability is monotone along the path (if a leg to a point is
feasible, so is a leg to any earlier one), which holds for the tolerance and nearly always for
the clearance; every leg it returns is checked whatever the case. When no leg leaves a
waypoint, the curve bends closer than the clearance allows at the tolerance: the error says
where.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TypeVar

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray, IntArray
from uuvkit.errors import InfeasibleError, ParameterError
from uuvkit.planning.certify import certify_curve
from uuvkit.planning.result import DENSE_SPACING
from uuvkit.planning.spline import SplinePath, as_spline_path
from uuvkit.scene.field import DistanceField, evaluate, require_certifiable, value_and_gradient

T = TypeVar("T")

#: Fractions of the tolerance a waypoint may be pushed off the spline (0: on it).
PUSH_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)


@dataclass(frozen=True, kw_only=True)
class Waypoints:
    """Waypoints whose straight legs are certified (module docstring).

    Attributes
    ----------
    points
        ``(m, 3)`` waypoints in the scene's local frame, m; the first is the start, the last the
        goal.
    clearance
        The clearance every leg is certified to keep, m.
    tolerance
        The largest distance allowed between a leg and the spline, m.
    leg_clearances
        ``(m - 1,)`` a proven lower bound of each leg's distance to the solids and bounds
        (beyond ``clearance``: the field the legs were certified against includes it), m.
    deviations
        ``(m - 1,)`` the largest distance of the spline's dense samples between a leg's ends
        from the leg, m (a leg split in pieces: of the whole leg, for each piece).
    arc_lengths
        ``(m,)`` the spline arc length each waypoint stands for (the dense sample it was
        chosen at, or pushed off), m; None when unknown.
    stops
        ``(k,)`` the waypoint index of each of the ``stops`` asked for, in their order (empty
        when none was asked).
    """

    points: FloatArray
    clearance: float
    tolerance: float
    leg_clearances: FloatArray
    deviations: FloatArray
    arc_lengths: FloatArray | None = None
    stops: tuple[int, ...] = ()

    @property
    def count(self) -> int:
        """Number of waypoints m (start and goal included)."""
        return int(self.points.shape[0])

    @property
    def leg_lengths(self) -> FloatArray:
        """``(m - 1,)`` leg lengths, m."""
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)

    @property
    def min_leg_clearance(self) -> float:
        """The smallest proven clearance of any leg, m (with ``clearance`` added back)."""
        return float(np.min(self.leg_clearances)) + self.clearance

    @property
    def max_deviation(self) -> float:
        """The largest distance of the spline from its legs, m."""
        return float(np.max(self.deviations))

    def split(self, points: FloatArray, arc_lengths: FloatArray, parents: IntArray
              ) -> Waypoints:
        """The same polyline with legs cut in pieces: ``points`` ``(m', 3)`` lie on the legs,
        ``parents`` ``(m' - 1,)`` names each piece's leg. A piece of a certified straight leg
        is certified with the leg's bound (a sub-segment keeps the segment's clearance)."""
        last = self.points.shape[0] - 1
        # a stop at the start of leg k is now the start of that leg's first piece
        stops = tuple(int(np.searchsorted(parents, k)) if k < last else len(points) - 1
                      for k in self.stops)
        return replace(self, points=np.asarray(points, dtype=np.float64),
                       arc_lengths=np.asarray(arc_lengths, dtype=np.float64),
                       leg_clearances=self.leg_clearances[parents],
                       deviations=self.deviations[parents], stops=stops)


def segment_distances(points: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distance (m) of points ``(k, 3)`` from the segment ``a``-``b`` (exact)."""
    return _segments_distances(points, a, np.asarray(b, dtype=np.float64)[None])[:, 0]


def _segments_distances(points: FloatArray, a: FloatArray, ends: FloatArray) -> FloatArray:
    """Distance (m) of points ``(k, 3)`` from each segment ``a``-``ends[e]``: ``(k, e)``."""
    ab = ends - a  # (e, 3)
    length2 = np.einsum("ed,ed->e", ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip((points - a) @ ab.T / length2, 0.0, 1.0)  # (k, e)
    t = np.where(length2 > 0.0, t, 0.0)  # a segment of no length is its point a
    gap = (points - a)[:, None, :] - t[:, :, None] * ab[None]
    return np.sqrt(np.einsum("ked,ked->ke", gap, gap))


def certify_leg(a: FloatArray, b: FloatArray, field: DistanceField) -> tuple[bool, float]:
    """Whether the segment ``a``-``b`` keeps ``field > 0`` everywhere (certified), and a proven
    lower bound of the field along it (``-inf`` when it is not clear)."""
    if np.array_equal(a, b):
        value = float(evaluate(field, a[None])[0])
        return value > 0.0, value
    certificate = certify_curve(np.vstack([a, b]), field, initial_pieces=64)
    return certificate.clear, certificate.lower_bound


def _normals(field: DistanceField, points: FloatArray) -> FloatArray:
    """Unit gradients ``(k, 3)`` of the field (away from the nearest solid); zero where flat."""
    _, grad = value_and_gradient(field, points)
    norm = np.linalg.norm(grad, axis=1, keepdims=True)
    return np.where(norm > 0.0, grad / np.where(norm > 0.0, norm, 1.0), 0.0)


def certified_waypoints(knots: FloatArray | SplinePath, field: DistanceField, *,
                        clearance: float, tolerance: float = 0.5,
                        stops: FloatArray | None = None) -> Waypoints:
    """The fewest waypoints (greedy, module docstring) whose legs are certified and tolerant.

    Parameters
    ----------
    knots
        ``(n + 2, 3)`` the spline's knots (start, control points, goal), m; or the spline
        itself (a :class:`~uuvkit.planning.spline.SplinePath`, whose arc lengths are then
        not computed again).
    field
        The scene's field *with the clearance in it* (``scene.field(clearance=...)``): a leg
        is certified when this field stays > 0 along it.
    clearance
        The clearance ``field`` includes, m (recorded; legs are certified at it).
    tolerance
        Largest distance of a leg from the spline, m (> 0).
    stops
        ``(k, 3)`` points of the path, in the order flown, that must be waypoints (a survey
        line's ends, where the camera is switched): the dense sample nearest each (searched
        from the previous one on) ends a leg.

    Returns
    -------
    Waypoints
        ``(m, 3)`` waypoints from start to goal, their clearance and tolerance, and each leg's
        proven clearance.

    Raises
    ------
    InfeasibleError
        When no certified leg within the tolerance leaves some waypoint: names where.
    """
    require_certifiable(field, "field")
    tolerance = validation.real(tolerance, "tolerance", ParameterError, low=0.0, low_open=True)
    clearance = validation.real(clearance, "clearance", ParameterError, low=0.0)
    path = as_spline_path(knots)
    samples = path.resample(max(DENSE_SPACING, float(path.length) / 100_000))
    normals = _normals(field, samples)
    last = samples.shape[0] - 1
    forced = _stop_samples(samples, stops)
    points = [samples[0]]
    chosen = [0]
    clears: list[float] = []
    deviations: list[float] = []
    reached: dict[int, int] = {0: 0}
    i = 0
    while i < last:
        ahead = forced[forced > i]
        best = _next_waypoint(points[-1], samples, normals, i,
                              int(ahead[0]) if ahead.size else last, last, field, tolerance)
        if best is None:
            where = ", ".join(f"{v:.3f}" for v in samples[i])
            raise InfeasibleError(
                f"no straight leg from ({where}) m keeps the clearance {clearance:g} m within "
                f"{tolerance:g} m of the path: the path bends closer than that allows; "
                "raise the tolerance or plan with more clearance", field="tolerance")
        i, point, bound, deviation = best
        chosen.append(i)
        points.append(point)
        clears.append(bound)
        deviations.append(deviation)
        reached[i] = len(points) - 1
    # the dense samples are equally spaced by arc length (SplinePath.resample)
    arc = np.array(chosen, dtype=np.float64) * (float(path.length) / max(last, 1))
    return Waypoints(points=np.array(points), clearance=clearance, tolerance=tolerance,
                     leg_clearances=np.array(clears), deviations=np.array(deviations),
                     arc_lengths=arc, stops=tuple(reached[int(k)] for k in forced))


def _stop_samples(samples: FloatArray, stops: FloatArray | None) -> np.ndarray:
    """``(k,)`` non-decreasing indices of the samples nearest each stop, in order."""
    if stops is None or len(stops) == 0:
        return np.zeros(0, dtype=np.int64)
    out = []
    begin = 0
    for stop in np.asarray(stops, dtype=np.float64).reshape(-1, 3):
        # the nearest sample from the previous stop on (a line's ends come in flying order)
        k = begin + int(np.argmin(np.linalg.norm(samples[begin:] - stop, axis=1)))
        out.append(k)
        begin = k
    return np.asarray(out, dtype=np.int64)


def _farthest(low: int, high: int, test: Callable[[int], T | None]) -> tuple[int, T] | None:
    """The largest j in [low, high] with ``test(j)`` not None, and its result (None if
    none), for a ``test`` that holds up to some j and fails beyond it: galloping (low, low + 1,
    low + 3, low + 7, ...) then bisection. A leg's cost is then O(its own samples x log), not
    O(the whole path's): bisection over all samples left took 23 s on a 100 km survey."""
    best: tuple[int, T] | None = None
    step, j = 1, low
    while True:
        j = min(j, high)
        found = test(j)
        if found is None:
            break
        best = (j, found)
        if j == high:
            return best
        low, j, step = j + 1, j + step, 2 * step
    high = j - 1
    while low <= high:
        mid = (low + high) // 2
        found = test(mid)
        if found is None:
            high = mid - 1
        else:
            best, low = (mid, found), mid + 1
    return best


def _next_waypoint(start: FloatArray, samples: FloatArray, normals: FloatArray, i: int,
                   high: int, last: int, field: DistanceField, tolerance: float
                   ) -> tuple[int, FloatArray, float, float] | None:
    """The farthest sample in (i, high] a certified, tolerant leg from ``start`` reaches:
    ``(j, point, proven clearance, deviation)``, or None. The tolerance (cheap) bounds the
    search first; the certificate (a field evaluation per piece) is asked only within it,
    first at its end: in open water that one leg is the answer."""
    from uuvkit.export.reach_kernels import reach

    top = reach(samples, normals, start, i, high, last, tolerance, PUSH_FRACTIONS)
    if top is None:
        return None
    found = _leg_to(start, samples, normals, i, top, last, field, tolerance)
    if found is not None:
        return (top, *found)
    below = _farthest(i + 1, top - 1, lambda j: _leg_to(start, samples, normals, i, j, last,
                                                        field, tolerance))
    return None if below is None else (below[0], *below[1])


def _tolerant_ends(start: FloatArray, samples: FloatArray, normals: FloatArray, i: int, j: int,
                   last: int, tolerance: float) -> list[tuple[FloatArray, float]]:
    """The ends near sample j (pushed off by :data:`PUSH_FRACTIONS` of the tolerance, in their
    order) whose leg from ``start`` keeps the samples ``i..j`` within ``tolerance``, each with
    that largest distance. The goal is never pushed."""
    pushes = np.array((0.0,) if j == last else PUSH_FRACTIONS) * tolerance
    ends = samples[j] + pushes[:, None] * normals[j]
    section = samples[i:j + 1]
    on_curve = float(np.max(segment_distances(section, start, ends[0])))
    # moving an end by d moves every point of the leg by at most d, so no push of d can bring
    # a leg deviating by more than tolerance + d within the tolerance
    keep = on_curve - pushes <= tolerance
    if not np.any(keep[1:]):
        return [(ends[0], on_curve)] if keep[0] else []
    deviations = np.max(_segments_distances(section, start, ends[keep]), axis=0)
    return [(end, float(d)) for end, d in zip(ends[keep], deviations, strict=True)
            if d <= tolerance]


def _leg_to(start: FloatArray, samples: FloatArray, normals: FloatArray, i: int, j: int,
            last: int, field: DistanceField, tolerance: float
            ) -> tuple[FloatArray, float, float] | None:
    """A waypoint near sample j reached from ``start`` by a certified, tolerant leg:
    ``(point, proven clearance, deviation)``, or None (the first push that works)."""
    for end, deviation in _tolerant_ends(start, samples, normals, i, j, last, tolerance):
        clear, bound = certify_leg(start, end, field)
        if clear:
            return end, bound, deviation
    return None
