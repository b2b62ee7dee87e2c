"""The global stage of the time objective (issue 23): the fastest corridors on a 3-D lattice.

A current's fastest route may ride a jet at the surface, at depth or cross from one to
another; the roadmap's cubic cells (:mod:`uuvkit.planning.seeding`) are too coarse in depth
to see a shallow jet, and the local polish only improves the corridor it is given. So the
time objective searches a lattice over the bounds, in depth as well as horizontally, in
time:

1. **Lattice.** About ``nodes`` nodes over the box, at least ``layers`` depth layers (the
   horizontal spacing h follows), inset a little from the bounds so the surface and bottom
   layers are in the water. A node is free when its obstacle distance (the scene's obstacles,
   land and seabed, grown by the clearance; the box is convex, so a segment between nodes
   inside it stays inside) exceeds ``offset``.
2. **Edges.** From each node to 16 horizontal headings (the offsets (1, 0), (1, 1), (2, 1)
   and their turns, 22.5 degrees apart on average), to the same 16 in the layers above and
   below, and straight up and down: 50 edges. An edge is kept when both ends are free and its
   segment is (proven by the balls of the ends' distances, else sampled at its quarter
   points: the lattice only chooses the corridor; the final curve is certified).
3. **Time-dependent Dijkstra** (:mod:`uuvkit.planning.time_search_kernels`): a node's label
   is the time the vehicle reaches it, from the start time; an edge takes
   ``length / V_g`` (the ground speed of :mod:`uuvkit.planning.ground_speed`) in the mean
   current of its ends at the departure time; edges the vehicle cannot hold are left out.
4. **Distinct corridors.** The search is run again with the cost of the nodes within
   ``tube`` of the routes found so far raised by ``penalty`` (a multiplier), up to
   ``routes`` times; a new route counts when it leaves that tube somewhere and its true
   lattice time is within ``keep_ratio`` of the fastest. Each route is a seed the polish
   refines on time (:mod:`uuvkit.planning.robust`).

Start and goal join the route at their nearest free nodes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.planning.seeding import lattice_pairs

if TYPE_CHECKING:
    from uuvkit.planning.graded import PlanningField
    from uuvkit.planning.travel import TravelModel

#: The 8 horizontal offsets of one half-plane of the 16 headings (the others are negatives).
_HALF = ((1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2))
HEADINGS = _HALF + tuple((-i, -j) for i, j in _HALF)
#: The 50 lattice offsets: 16 headings in the layer, the same 16 and straight up/down to the
#: layers above and below.
OFFSETS = np.array([(i, j, 0) for i, j in HEADINGS]
                   + [(i, j, k) for k in (-1, 1) for i, j in ((0, 0), *HEADINGS)],
                   dtype=np.int64)
#: Most field times the search caches per node (later times take the last one's field).
MAX_LEVELS = 64


@dataclass(frozen=True, kw_only=True)
class TimeSearchOptions:
    """Resolution and corridors of the time objective's lattice search.

    Attributes
    ----------
    nodes
        Target number of lattice nodes over the box.
    layers
        Fewest depth layers (the vertical spacing is at most the horizontal one).
    offset
        Smallest obstacle distance of a free node, m.
    routes
        Most distinct corridors returned (the fastest first).
    tube
        Radius around a route, in horizontal spacings, within which the next search's nodes
        cost more (and outside of which a new route must pass to count as distinct).
    penalty
        Cost multiplier of the nodes in the tubes of the routes found.
    keep_ratio
        A further corridor is kept when its lattice time is at most this times the fastest.
    """

    nodes: int = 30_000
    layers: int = 7
    offset: float = 0.05
    routes: int = 3
    tube: float = 2.5
    penalty: float = 1.5
    keep_ratio: float = 1.05

    def __post_init__(self) -> None:
        validation.integer(self.nodes, "nodes", ParameterError, low=8)
        validation.integer(self.layers, "layers", ParameterError, low=1)
        validation.integer(self.routes, "routes", ParameterError, low=1)
        for name, low in (("offset", 0.0), ("tube", 0.0), ("penalty", 1.0),
                          ("keep_ratio", 1.0)):
            validation.real(getattr(self, name), name, ParameterError, low=low, low_open=True)


@dataclass(frozen=True)
class TimeRoute:
    """One corridor: the polyline ``points (m, 3)`` (m, start to goal) and its lattice time (s,
    the edges' times summed, from the start time)."""

    points: FloatArray
    lattice_time: float


@dataclass(frozen=True)
class TimeSearchResult:
    """The corridors found (fastest first; empty when the lattice joins no feasible route),
    the spacings ``(h, h, v)`` (m), the lattice nodes and the searches run."""

    routes: tuple[TimeRoute, ...]
    spacing: tuple[float, float, float]
    nodes: int
    searches: int


def lattice_axes(lower: FloatArray, upper: FloatArray, nodes: int, layers: int
                 ) -> list[FloatArray]:
    """The three axes of about ``nodes`` nodes over the box, at least ``layers`` in depth.

    Inset from the bounds by a fifth of a spacing (at most 0.25 m), so that every node is in
    the water and a route can run along the surface or the bottom.
    """
    extent = upper - lower
    h = (float(np.prod(extent)) / nodes) ** (1.0 / 3.0)
    nz = max(layers, int(round(extent[2] / h)) + 1)
    h = float(np.sqrt(extent[0] * extent[1] * nz / nodes))  # the horizontal spacing with nz
    counts = [max(2, int(round(extent[a] / h)) + 1) for a in (0, 1)] + [nz]
    axes = []
    for a in range(3):
        step = extent[a] / max(counts[a] - 1, 1)
        inset = min(0.2 * step, 0.25)
        axes.append(np.linspace(lower[a] + inset, upper[a] - inset, counts[a]))
    return axes


def _edge_mask(obstacle: Any, nodes: FloatArray, counts: tuple[int, ...], offset: float
               ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Free nodes ``(N,)`` and ``edge_ok (N, K)`` for :data:`OFFSETS` (module docstring)."""
    values = np.asarray(obstacle(nodes), dtype=np.float64)
    free = values > offset
    lipschitz = max(1.0, float(obstacle.guarantee.lipschitz))
    mask = np.zeros((nodes.shape[0], OFFSETS.shape[0]), dtype=bool)
    for k, step in enumerate(OFFSETS):
        a, b = lattice_pairs(counts, [tuple(step)], free)
        length = np.linalg.norm(nodes[b] - nodes[a], axis=1)
        doubt = np.flatnonzero((values[a] + values[b]) / lipschitz <= length)
        ok = np.ones(a.size, dtype=bool)
        if doubt.size:
            quarters = np.array([0.25, 0.5, 0.75])
            points = nodes[a[doubt]][None] + quarters[:, None, None] \
                * (nodes[b[doubt]] - nodes[a[doubt]])[None]
            ok[doubt] = np.all(np.asarray(obstacle(points)) > 0.0, axis=0)
        mask[a[ok], k] = True
    return free, mask


def _levels(current: Any, start_time: float) -> FloatArray:
    """The field times the search uses: from the one at or before the start, at most
    :data:`MAX_LEVELS` (a steady field: one)."""
    times = np.asarray(current.time, dtype=np.float64)
    first = max(0, int(np.searchsorted(times, start_time, side="right")) - 1)
    return np.ascontiguousarray(times[first:first + MAX_LEVELS])


def _route(previous: NDArray[Any], source: int, target: int, nodes: FloatArray,
           start: FloatArray, goal: FloatArray) -> FloatArray:
    order = [target]
    while order[-1] != source:
        order.append(int(previous[order[-1]]))
    return np.vstack([start, nodes[order[::-1]], goal])


def time_search(field: PlanningField, travel: TravelModel,
                options: TimeSearchOptions | None = None) -> TimeSearchResult:
    """The fastest corridors from the scene's start to its goal (module docstring)."""
    from uuvkit.planning.time_search_kernels import time_dijkstra
    from uuvkit.scene.current.field import CurrentField

    options = options if options is not None else TimeSearchOptions()
    scene = field.scene
    lower = np.asarray(scene.bounds_min, dtype=np.float64)
    upper = np.asarray(scene.bounds_max, dtype=np.float64)
    start = np.asarray(scene.start, dtype=np.float64)
    goal = np.asarray(scene.goal, dtype=np.float64)
    axes = lattice_axes(lower, upper, options.nodes, options.layers)
    counts = tuple(a.size for a in axes)
    nodes = np.ascontiguousarray(
        np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3))
    obstacle = scene.field(clearance=field.clearance, bounds=False)
    free, mask = _edge_mask(obstacle, nodes, counts, options.offset)
    spacing = (float(axes[0][1] - axes[0][0]), float(axes[1][1] - axes[1][0]),
               float(axes[2][1] - axes[2][0]))
    empty = TimeSearchResult((), spacing, nodes.shape[0], 0)
    current = travel.current if travel.current is not None else CurrentField.constant([0, 0, 0])
    if not free.any():
        return empty
    candidates = np.flatnonzero(free)
    source = int(candidates[np.argmin(np.linalg.norm(nodes[candidates] - start, axis=1))])
    target = int(candidates[np.argmin(np.linalg.norm(nodes[candidates] - goal, axis=1))])
    levels = _levels(current, travel.start_time)
    cache = np.zeros((levels.size, nodes.shape[0], 3))
    filled = np.zeros((levels.size, nodes.shape[0]), dtype=bool)
    weight = np.ones(nodes.shape[0])
    # distances in cells (a tube of 2.5 cells is 2.5 layers deep, not the whole depth)
    scale = 1.0 / np.asarray(spacing)
    cells = nodes * scale
    routes: list[TimeRoute] = []
    searches = 0
    for _ in range(options.routes):
        searches += 1
        cost, clock, previous = time_dijkstra(
            nodes, np.asarray(counts, dtype=np.int64), OFFSETS, mask, weight, current.packed(),
            levels, cache, filled, travel.speed, source, target, travel.start_time)
        if not np.isfinite(cost[target]):
            break
        points = _route(previous, source, target, nodes, start, goal)
        lattice_time = float(clock[target] - travel.start_time)
        near = _near_route(cells, points * scale, options.tube)
        if routes and (lattice_time > options.keep_ratio * routes[0].lattice_time
                       or not _leaves(points * scale, [r.points * scale for r in routes],
                                      options.tube)):
            weight[near] *= options.penalty
            continue
        routes.append(TimeRoute(points, lattice_time))
        weight[near] *= options.penalty
    return TimeSearchResult(tuple(routes), spacing, nodes.shape[0], searches)


def _near_route(nodes: FloatArray, route: FloatArray, radius: float) -> NDArray[np.bool_]:
    """Nodes within ``radius`` of the route's vertices (both in cells)."""
    from scipy.spatial import cKDTree

    hits = cKDTree(route).query_ball_point(nodes, radius, return_length=True)
    return np.asarray(hits) > 0


def _leaves(route: FloatArray, others: list[FloatArray], radius: float) -> bool:
    """True when some vertex of ``route`` is farther than ``radius`` from every vertex of the
    ``others`` (all in cells)."""
    from scipy.spatial import cKDTree

    gap = np.full(route.shape[0], np.inf)
    for other in others:
        gap = np.minimum(gap, cKDTree(other).query(route)[0])
    return bool(np.max(gap) > radius)


def time_seeds(field: PlanningField, travel: TravelModel, counts: tuple[int, ...],
               options: TimeSearchOptions | None = None) -> list[tuple[str, FloatArray]]:
    """Seeds of the time objective's polish: (label, control points ``(n, 3)``).

    The fastest corridor is fitted with each count of ``counts``; the further corridors with
    the largest only (a polish on time costs 10-20 times one on length).
    """
    found = time_search(field, travel, options)
    lower = np.asarray(field.scene.bounds_min, dtype=np.float64)
    upper = np.asarray(field.scene.bounds_max, dtype=np.float64)
    seeds: list[tuple[str, FloatArray]] = []
    for rank, route in enumerate(found.routes):
        label = "fastest lattice corridor" if rank == 0 else f"lattice corridor {rank + 1}"
        for n in counts if rank == 0 else counts[-1:]:
            seeds.append((f"{label} ({route.lattice_time:.1f} s on the lattice), "
                          f"{n} control points", fit_inside(route.points, n, lower, upper)))
    return seeds


#: The fitted seed keeps this far inside the bounds, m.
SEED_INSET = 0.05


def fit_inside(route: FloatArray, n: int, lower: FloatArray, upper: FloatArray,
               tries: int = 4) -> FloatArray:
    """Control points ``(n, 3)`` fitted to ``route`` whose spline stays inside the bounds.

    A route along the surface or the bottom layer is fitted by a spline that overshoots it
    (0.2-0.5 m in the tidal channel), which would start the polish outside the box (an
    infeasible start costs it a penalty descent first): the route is squeezed away from each
    bound by the overshoot measured and fitted again, at most ``tries`` times.
    """
    from uuvkit.planning.seeding import fit_control_points
    from uuvkit.planning.spline import SplinePath

    start, goal = route[0], route[-1]
    limit_low, limit_high = lower + SEED_INSET, upper - SEED_INSET
    low, high = limit_low, limit_high  # where the route is clipped before the fit
    points = fit_control_points(route, n)
    k = np.linspace(0.0, 1.0, 16 * (n + 1) + 1)
    middle = 0.5 * (lower + upper)
    for _ in range(tries):
        curve = SplinePath(np.vstack([start, points, goal])).position(k)
        below = np.maximum(0.0, limit_low - curve.min(axis=0))
        above = np.maximum(0.0, curve.max(axis=0) - limit_high)
        if not (below.any() or above.any()):
            break
        low, high = np.minimum(low + below, middle), np.maximum(high - above, middle)
        points = fit_control_points(np.vstack([start, np.clip(route[1:-1], low, high), goal]), n)
    return points
