"""Time-optimal paths through currents (issue 16): the two shipped current examples.

For each example (``tidal-channel``: a lat/lon CMEMS-layout tidal jet; ``double-gyre``: a
steady double gyre in local metres) at the BlueROV2-like V = 0.5 m/s through the water:

* the time saved by ``--objective time`` against the shortest path in the same field
  (target >= 15 %);
* our travel time against a **fine lattice time-optimal search** run here as the baseline
  (target: within 1 %, issue 23; it was 5 % in issue 16);
* the planning time of one run (target <= 5 s; the better of two runs after a warm-up), and
  how much of it the time objective's own lattice search takes
  (:mod:`uuvkit.planning.time_search`, a coarser lattice in time that seeds the polish).

**The baseline.** Dijkstra on a 3-D lattice over the scene's bounds (horizontal spacing
``LATTICE_SPACING``, vertical ``LATTICE_LAYER``): from each node to its 16 horizontal neighbours
(the offsets (1, 0), (1, 1), (2, 1) and their turns: 16 headings 22.5 degrees apart on
average) and to the same 16 plus the node straight above/below in the adjacent layers. An edge's
time is its length over the ground speed of :func:`uuvkit.planning.ground_speed.ground_speed`
(the issue's formula) in the current at its midpoint, at the start time; edges the vehicle
cannot hold are left out, and so are edges leaving the water (the scene's field, sampled at
the ends and midpoint). The lattice route is then timed like our path (the time-varying field
marched along it), so both figures are the same integral. A lattice path is a real path, so
its time bounds the continuous optimum from above; with 16 headings its detour is ~1-3 %.
Its nodes on the bounds are outside the water (the field is 0 there), so its top layer is 2 m
below the surface bound: the planner's corridors and curves may ride higher.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from benchmarks.harness import Row

#: Speed through the water (a BlueROV2's cruise), m/s.
SPEED = 0.5
#: Lattice spacing (m) horizontally and between layers.
LATTICE_SPACING = 4.0
LATTICE_LAYER = 2.0
#: The 8 horizontal offsets of one half-plane of the 16 headings (the others are negatives).
_HALF = [(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)]
HEADINGS = _HALF + [(-i, -j) for i, j in _HALF]


def lattice_fastest(scene: Any, speed: float, *, spacing: float = LATTICE_SPACING,
                    layer: float = LATTICE_LAYER, start_time: float = 0.0
                    ) -> tuple[float, np.ndarray, int]:
    """Least time (s) on the lattice, its route ``(m, 3)`` and the number of edges."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    from uuvkit.planning.ground_speed import ground_speed
    from uuvkit.planning.seeding import lattice_pairs

    lower = np.asarray(scene.bounds_min, dtype=float)
    upper = np.asarray(scene.bounds_max, dtype=float)
    start = np.asarray(scene.start, dtype=float)
    goal = np.asarray(scene.goal, dtype=float)
    # the lattice is laid through the start so that it is a node; the goal joins its nearest
    axes = []
    for a, step in ((0, spacing), (1, spacing), (2, layer)):
        below = np.arange(start[a], lower[a] - 1e-9, -step)[::-1]
        above = np.arange(start[a], upper[a] + 1e-9, step)
        axes.append(np.concatenate([below, above[1:]]))
    counts = tuple(len(a) for a in axes)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    field = scene.field()
    free = field(grid) > 0.0
    offsets = [(i, j, 0) for i, j in HEADINGS]
    offsets += [(i, j, k) for k in (-1, 1) for i, j in [(0, 0), *HEADINGS]]
    a, b = lattice_pairs(counts, offsets, free)
    middle = 0.5 * (grid[a] + grid[b])
    keep = field(middle) > 0.0
    a, b, middle = a[keep], b[keep], middle[keep]
    chord = grid[b] - grid[a]
    length = np.linalg.norm(chord, axis=1)
    current = (np.zeros_like(middle) if scene.current is None
               else scene.current.compiled_velocity(middle, start_time))
    v_g, _ = ground_speed(chord / length[:, None], current, speed)
    ok = v_g > 0.0
    a, b = a[ok], b[ok]
    weight = length[ok] / v_g[ok]
    n = grid.shape[0]
    source = int(np.argmin(np.linalg.norm(grid - start, axis=1)))
    target = int(np.argmin(np.linalg.norm(grid - goal, axis=1)))
    graph = coo_matrix((weight, (a, b)), shape=(n, n)).tocsr()
    times, previous = dijkstra(graph, directed=True, indices=source, return_predecessors=True)
    order = [target]
    while order[-1] != source:
        order.append(int(previous[order[-1]]))
    route = grid[order[::-1]]
    route = np.vstack([start, route[1:-1], goal]) if len(route) > 2 else np.vstack([start, goal])
    return float(times[target]), route, int(a.size)


def timed_route(scene: Any, route: np.ndarray, speed: float, start_time: float = 0.0) -> float:
    """Travel time (s) of a polyline, chords refined to <= 0.5 m, as uuvkit times paths."""
    from uuvkit.planning.travel import TravelModel

    pieces = [route[:1]]
    for p, q in zip(route[:-1], route[1:], strict=True):
        parts = max(1, int(np.ceil(np.linalg.norm(q - p) / 0.5)))
        pieces.append(p + (q - p) * (np.arange(1, parts + 1) / parts)[:, None])
    dense = np.vstack(pieces)
    model = TravelModel(speed=speed, current=scene.current, start_time=start_time)
    return float(model.chords(dense).travel_time()[0])


def measure(name: str) -> dict[str, Any]:
    """Plan one example on time (timed) and run the lattice; the figures of its rows."""
    from uuvkit.planning import plan
    from uuvkit.scene import resolve_scene

    scene = resolve_scene(name)
    plan(scene, mode="robust", objective="time", speed=SPEED, vehicle="BlueROV2")  # warm
    wall = float("inf")
    for _ in range(2):  # the better of two runs (the machine is shared)
        tick = time.perf_counter()
        result = plan(scene, mode="robust", objective="time", speed=SPEED, vehicle="BlueROV2")
        wall = min(wall, time.perf_counter() - tick)
    lattice_raw, route, edges = lattice_fastest(scene, SPEED)
    return {
        "travel_time": float(result.travel_time_s or np.inf),
        "shortest_time": float(result.shortest_path_travel_time_s or np.inf),
        "lattice_time": timed_route(scene, route, SPEED),
        "lattice_raw": lattice_raw,
        "lattice_edges": float(edges),
        "wall": wall,
        "certified": float(result.collision_free),
        "search": float(result.robust.timings.time_search_s or 0.0),
        "winner": result.robust.winner,
        "length": result.length,
    }


def run() -> list[Row]:
    rows: list[Row] = []
    for name in ("tidal-channel", "double-gyre"):
        m: dict[str, Any] = measure(name)
        saved = 1.0 - m["travel_time"] / m["shortest_time"]
        rows.append(Row("currents", f"{name}: time saved vs the shortest path", 100.0 * saved,
                        "%", target=">= 15 %", met=saved >= 0.15,
                        note=f"{m['travel_time']:.1f} s vs {m['shortest_time']:.1f} s at "
                             f"{SPEED} m/s; certified={bool(m['certified'])}"))
        over = m["travel_time"] / m["lattice_time"] - 1.0
        rows.append(Row("currents", f"{name}: travel time vs fine-lattice optimum",
                        m["travel_time"], "s", peer=f"lattice {LATTICE_SPACING:g} m, 16 headings",
                        peer_value=m["lattice_time"], target="within 1 %", met=over <= 0.01,
                        higher_is_better=False,
                        note=f"{100 * over:+.2f} %; {int(m['lattice_edges'])} lattice edges; "
                             f"winner: {m['winner']}"))
        rows.append(Row("currents", f"{name}: planning time per run (--objective time)",
                        m["wall"], "s", target="<= 5 s", met=m["wall"] <= 5.0,
                        higher_is_better=False,
                        note=f"of which the lattice search in time {m['search']:.2f} s"))
    return rows


if __name__ == "__main__":
    for row in run():
        print(row)
