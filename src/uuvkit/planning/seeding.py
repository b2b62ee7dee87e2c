"""Topology seeding for robust mode: a shortest route on a projected-grid roadmap of free water.

A metaheuristic with the paper's 0/1 penalty rarely finds the hole of env 3 (``docs/robust.md``). A
shortest path on a coarse graph of free space finds the right topology directly, for any scene:

1. **Grid.** About ``cells`` cubic cells over the search box; one node per cell, at its centre.
2. **Projection.** A centre inside an obstacle (or closer than ``offset`` to it) is moved along
   the field's gradient to the level ``d = 1.5 offset`` (Newton steps ``p += (level - d) grad d``;
   the primitives' distances are exact, so one step lands on the nearest surface). A cell that
   straddles a hole or gap narrower than the grid thus still gets a node *in* it: the nearest
   surface of a point in a wall next to a hole is the hole's wall. Nodes that stay inside are
   dropped.
3. **Edges.** Each node is joined to its 26 lattice neighbours when ``edge_samples - 1`` points
   along the segment are free (a sampled check: the roadmap only chooses the topology; the final
   curve is certified). Start and goal join the free nodes of the 5 x 5 x 5 cells around them.
4. **Route.** Dijkstra (``scipy.sparse.csgraph``) from start to goal, then string pulling: from
   each kept vertex, jump to the farthest later vertex whose segment is free (checked every
   ``check_spacing``). The result is a nearly taut polyline hugging the obstacles.

The time objective's corridors come from a lattice search in time of their own
(:mod:`uuvkit.planning.time_search`): this roadmap's cubic cells are too coarse in depth to see
a shallow jet.

:func:`fit_control_points` turns a polyline into the n control points of the spline (eq. 59-61)
by least squares against the polyline resampled by arc length.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.planning.graded import PlanningField
from uuvkit.planning.spline import spline_matrix

#: The 13 lattice offsets of one half of the 26-neighbourhood (the other half are their negatives).
_OFFSETS = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                     if (i, j, k) > (0, 0, 0)], dtype=np.int64)


@dataclass(frozen=True, kw_only=True)
class RoadmapOptions:
    """Resolution and checks of the roadmap.

    Attributes
    ----------
    cells
        Target number of grid cells over the search box (the cell size follows).
    offset
        Smallest distance a node keeps from obstacles and bounds, m (after projection they sit at
        about 1.5 x this).
    edge_samples
        Segments are checked at ``edge_samples - 1`` interior points.
    check_spacing
        Spacing of the checks of shortcut segments, m.
    max_cells
        The cell size adapts to the scene: when the roadmap of ``cells`` cells finds no route
        (a gap narrower than a cell, a harbour's pilings), it is built again with 8 times as
        many cells (half the size) while that stays within ``max_cells``. The result says
        the cell size used and whether a route was found (:class:`RoadmapResult`).
    """

    cells: int = 30_000
    offset: float = 0.04
    edge_samples: int = 4
    check_spacing: float = 0.05
    max_cells: int = 1_000_000

    def __post_init__(self) -> None:
        if isinstance(self.cells, bool) or not isinstance(self.cells, int) or self.cells < 8:
            raise ParameterError(f"must be an integer >= 8, got {self.cells!r}", field="cells")
        if isinstance(self.max_cells, bool) or not isinstance(self.max_cells, int) \
                or self.max_cells < 8:
            raise ParameterError(f"must be an integer >= 8, got {self.max_cells!r}",
                                 field="max_cells")
        if isinstance(self.edge_samples, bool) or not isinstance(self.edge_samples, int) \
                or self.edge_samples < 1:
            raise ParameterError(f"must be an integer >= 1, got {self.edge_samples!r}",
                                 field="edge_samples")
        for name in ("offset", "check_spacing"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise ParameterError(f"must be a finite number > 0, got {value!r}", field=name)


#: Rounds of Lipschitz jumps of :func:`_segments_free` before the samples still unproven are
#: evaluated all at once (each round is one batched evaluation).
SKIP_ROUNDS = 64


def _lattice(lower: FloatArray, upper: FloatArray, cells: int) -> tuple[FloatArray, NDArray[Any]]:
    """Cell centres ``(N, 3)`` (C order over the three axes) and the counts per axis ``(3,)``."""
    extent = upper - lower
    size = (float(np.prod(extent)) / cells) ** (1.0 / 3.0)
    counts = np.maximum(2, np.rint(extent / size).astype(np.int64))
    axes = [lower[a] + (np.arange(counts[a]) + 0.5) * extent[a] / counts[a] for a in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return grid, counts


def _project(field: PlanningField, points: FloatArray, level: float, reach: float,
             steps: int = 3) -> tuple[FloatArray, FloatArray]:
    """Move points with ``d < level`` (and ``d > -reach``) onto ``d = level``: nodes and their d."""
    nodes = points.copy()
    values = field(nodes)
    for _ in range(steps):
        need = np.flatnonzero((values < level) & (values > -reach))
        if need.size == 0:
            break
        value, gradient = field.value_and_gradient(nodes[need])
        norm = np.linalg.norm(gradient, axis=1)
        ok = norm > 1e-9
        need, value, gradient, norm = need[ok], value[ok], gradient[ok], norm[ok]
        nodes[need] += ((level - value) / norm**2)[:, None] * gradient
        values[need] = field(nodes[need])
    return nodes, values


def _segments_free(field: PlanningField, a: FloatArray, b: FloatArray, samples: int,
                   threshold: float) -> NDArray[np.bool_]:
    """True for segments ``a[i] -> b[i]`` whose ``samples - 1`` interior points have
    d > threshold.

    Exactly that test, with fewer evaluations: a sample with value d proves every sample
    closer than ``(d - threshold) / L`` to it (L the field's Lipschitz constant) above the
    threshold too, so the walk along each segment jumps over them (for :data:`SKIP_ROUNDS`
    rounds, all segments at once; the samples still unproven then are evaluated together).
    Far from obstacles a 300 m segment at 5 cm spacing costs a few evaluations, not 6,000.
    """
    if samples < 2 or a.shape[0] == 0:
        return np.ones(a.shape[0], dtype=bool)
    lipschitz = field.guarantee.lipschitz
    free = np.ones(a.shape[0], dtype=bool)
    active = np.arange(a.shape[0])
    if np.isfinite(lipschitz):
        chord = b - a
        step = lipschitz * np.linalg.norm(chord, axis=1) / samples  # L x sample spacing
        index = np.ones(a.shape[0], dtype=np.int64)  # the next sample not yet proven
        for _ in range(SKIP_ROUNDS):
            if active.size == 0:
                return free
            t = index[active] / samples
            d = field(a[active] + t[:, None] * chord[active])
            good = d > threshold
            free[active[~good]] = False
            active, d = active[good], d[good]
            with np.errstate(divide="ignore", invalid="ignore"):
                reach = (d - threshold) / step[active] * (1.0 - 1e-9)  # proven: j - k < reach
            jump = np.where(np.isfinite(reach), np.maximum(1.0, np.ceil(reach)), samples)
            index[active] = np.minimum(index[active] + jump.astype(np.int64), samples)
            active = active[index[active] < samples]
        if active.size == 0:
            return free
        # the samples not yet proven, of every segment still open, in one evaluation
        left = samples - index[active]
        owner = np.repeat(active, left)
        k = np.arange(owner.size) - np.repeat(np.cumsum(left) - left, left) \
            + np.repeat(index[active], left)
        d = field(a[owner] + (k / samples)[:, None] * chord[owner])
        bad = np.unique(owner[~(d > threshold)])
        free[bad] = False
        return free
    t = np.arange(1, samples) / samples
    points = a[active][None] + t[:, None, None] * (b[active] - a[active])[None]
    free[active] = np.all(field(points) > threshold, axis=0)
    return free


def lattice_pairs(counts: Any, offsets: Any, free: NDArray[np.bool_]
                  ) -> tuple[NDArray[Any], NDArray[Any]]:
    """Index pairs (a, b) of a C-ordered lattice of ``counts`` nodes per axis with b = a +
    offset (in cells) for every offset, both ends ``free`` (flat, one per node)."""
    counts = tuple(int(c) for c in counts)
    index = np.arange(int(np.prod(counts))).reshape(counts)
    heads, tails = [], []
    for offset in offsets:
        src = tuple(slice(max(0, -o), c - max(0, o)) for o, c in zip(offset, counts, strict=True))
        dst = tuple(slice(max(0, o), c - max(0, -o)) for o, c in zip(offset, counts, strict=True))
        a, b = index[src].ravel(), index[dst].ravel()
        keep = free[a] & free[b]
        heads.append(a[keep])
        tails.append(b[keep])
    return np.concatenate(heads), np.concatenate(tails)


def _roadmap_edges(field: PlanningField, nodes: FloatArray, values: FloatArray,
                   free: NDArray[np.bool_], counts: NDArray[Any], samples: int
                   ) -> tuple[NDArray[Any], NDArray[Any], FloatArray]:
    """Lattice edges between free nodes whose segment is free: heads, tails, lengths (m)."""
    a, b = lattice_pairs(counts, _OFFSETS, free)
    # 1-Lipschitz field: the balls of radius d around both ends cover a segment shorter than
    # d_a + d_b, so such an edge is free without sampling (most edges, away from obstacles)
    length = np.linalg.norm(nodes[a] - nodes[b], axis=1)
    lipschitz = max(1.0, field.guarantee.lipschitz)  # a lower bound of L-Lipschitz: balls d / L
    doubt = np.flatnonzero((values[a] + values[b]) / lipschitz <= length)
    ok = np.ones(a.size, dtype=bool)
    ok[doubt] = _segments_free(field, nodes[a[doubt]], nodes[b[doubt]], samples, 0.0)
    return a[ok], b[ok], length[ok]


def _terminal_edges(field: PlanningField, point: FloatArray, nodes: FloatArray,
                    free: NDArray[np.bool_], lower: FloatArray, upper: FloatArray,
                    counts: NDArray[Any], spacing: float) -> tuple[NDArray[Any], FloatArray]:
    """Free nodes of the cells around ``point`` (5 x 5 x 5, widened if none) it can reach."""
    cell = np.clip(((point - lower) / (upper - lower) * counts).astype(np.int64), 0, counts - 1)
    for radius in (2, 4, 8):
        ranges = [np.arange(max(0, cell[a] - radius), min(counts[a], cell[a] + radius + 1))
                  for a in range(3)]
        block = np.stack(np.meshgrid(*ranges, indexing="ij"), axis=-1).reshape(-1, 3)
        near = np.ravel_multi_index(block.T, tuple(counts))
        near = near[free[near]]
        if near.size == 0:
            continue
        lengths = np.linalg.norm(nodes[near] - point, axis=1)
        samples = _segment_samples(float(np.max(lengths)), spacing)
        ok = _segments_free(field, np.broadcast_to(point, nodes[near].shape), nodes[near],
                            samples, 0.0)
        if np.any(ok):
            return near[ok], lengths[ok]
    return np.empty(0, dtype=np.int64), np.empty(0)


def _string_pull(field: PlanningField, path: FloatArray, spacing: float) -> FloatArray:
    """Shortcut a polyline: from each kept vertex to the farthest later vertex visible from it."""
    kept = [0]
    i = 0
    last = path.shape[0] - 1
    while i < last:
        later = np.arange(i + 1, last + 1)
        lengths = np.linalg.norm(path[later] - path[i], axis=1)
        samples = _segment_samples(float(np.max(lengths)), spacing)
        ok = _segments_free(field, np.broadcast_to(path[i], path[later].shape), path[later],
                            samples, 0.0)
        ok[0] = True  # a roadmap edge (checked at coarser samples): always kept as a fallback
        i = int(later[np.flatnonzero(ok)[-1]])
        kept.append(i)
    return path[kept]


@dataclass(frozen=True)
class RoadmapResult:
    """What the roadmap found.

    Attributes
    ----------
    route
        The polyline ``(m, 3)`` (m), or None when no roadmap connected start and goal.
    cell_size
        Edge of the cells of the last roadmap built, m (0 for the straight segment).
    cells
        Cells of that roadmap.
    attempts
        Roadmaps built (each with 8 times the cells of the one before).
    """

    route: FloatArray | None
    cell_size: float
    cells: int
    attempts: int

    @property
    def message(self) -> str:
        """One line for the plan's result."""
        if self.route is not None:
            return (f"roadmap route found (cell {self.cell_size:.3g} m, {self.cells} cells, "
                    f"{self.attempts} roadmap(s))")
        return (f"the roadmap found no route (finest cell {self.cell_size:.3g} m, {self.cells} "
                "cells): a gap narrower than a cell may have been missed; the global search's "
                "curve was used")


def roadmap_search(field: PlanningField, options: RoadmapOptions | None = None
                   ) -> RoadmapResult:
    """:func:`roadmap_route` with the cell size adapted to the scene (``max_cells``)."""
    options = options if options is not None else RoadmapOptions()
    cells = options.cells
    attempts = 0
    while True:
        attempts += 1
        route, size, built = _roadmap_once(field, options, cells)
        if route is not None or cells * 8 > options.max_cells:
            return RoadmapResult(route, size, built, attempts)
        cells *= 8


def roadmap_route(field: PlanningField, options: RoadmapOptions | None = None
                  ) -> FloatArray | None:
    """A nearly taut free polyline ``(m, 3)`` from the scene's start to its goal, or None.

    None when the roadmap does not connect them (gaps finer than the grid, or no way through).
    The roadmap is refined as :class:`RoadmapOptions` ``max_cells`` allows.
    """
    return roadmap_search(field, options).route


def _segment_samples(length: float, spacing: float) -> int:
    return max(2, int(min(length / spacing, 20_000)))


def _roadmap_once(field: PlanningField, options: RoadmapOptions, cells: int
                  ) -> tuple[FloatArray | None, float, int]:
    """One roadmap of about ``cells`` cells: the route (or None), the cell size and the
    cells."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    scene = field.scene
    lower = np.asarray(scene.bounds_min, dtype=np.float64)
    upper = np.asarray(scene.bounds_max, dtype=np.float64)
    start = np.asarray(scene.start, dtype=np.float64)
    goal = np.asarray(scene.goal, dtype=np.float64)
    straight = _segments_free(field, start[None], goal[None],
                              _segment_samples(float(np.linalg.norm(goal - start)),
                                               options.check_spacing), 0.0)[0]
    if straight:
        return np.vstack([start, goal]), 0.0, 0
    grid, counts = _lattice(lower, upper, cells)
    size = float(np.max((upper - lower) / counts))
    nodes, values = _project(field, grid, 1.5 * options.offset, reach=1.5 * size)
    free = values > options.offset
    a, b, length = _roadmap_edges(field, nodes, values, free, counts, options.edge_samples)
    n = nodes.shape[0]
    heads, tails, weights = [a], [b], [length]
    for terminal, point in ((n, start), (n + 1, goal)):
        near, lengths = _terminal_edges(field, point, nodes, free, lower, upper, counts,
                                        options.check_spacing)
        heads.append(np.full(near.size, terminal))
        tails.append(near)
        weights.append(lengths)
    heads_all, tails_all = np.concatenate(heads), np.concatenate(tails)
    everything = np.vstack([nodes, start, goal])
    graph = coo_matrix((np.concatenate(weights) + 1e-12, (heads_all, tails_all)),
                       shape=(n + 2, n + 2))
    distances, predecessors = dijkstra(graph.tocsr(), directed=False, indices=n,
                                       return_predecessors=True)
    if not np.isfinite(distances[n + 1]):
        return None, size, n
    order = [n + 1]
    while order[-1] != n:
        order.append(int(predecessors[order[-1]]))
    return _string_pull(field, everything[order[::-1]], options.check_spacing), size, n


def fit_control_points(polyline: FloatArray, n_control_points: int,
                       samples_per_knot: int = 16) -> FloatArray:
    """Control points ``(n, 3)`` whose spline (eq. 59-61) best fits ``polyline (m, 3)``.

    The spline's parameter k is matched to the polyline's normalised arc length; start and goal
    stay fixed; the inner knots solve the linear least-squares fit at
    ``samples_per_knot * (n + 1)`` points (the spline is linear in its knots).
    """
    steps = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    if arc[-1] <= 0.0:
        raise ParameterError("the polyline has zero length", field="polyline")
    n_knots = n_control_points + 2
    k = np.linspace(0.0, 1.0, samples_per_knot * (n_knots - 1) + 1)
    target = np.column_stack([np.interp(k * arc[-1], arc, polyline[:, c]) for c in range(3)])
    matrix = spline_matrix(n_knots, k)
    rhs = target - np.outer(matrix[:, 0], polyline[0]) - np.outer(matrix[:, -1], polyline[-1])
    inner, *_ = np.linalg.lstsq(matrix[:, 1:-1], rhs, rcond=None)
    return np.asarray(inner, dtype=np.float64)
