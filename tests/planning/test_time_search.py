"""The time objective's global stage (issue 23): the fastest corridor on a 3-D lattice in time.

The oracle of the planner's result is the test's own Dijkstra on a 4 m lattice with 16
headings (written here with scipy and the issue's ground-speed formula, none of uuvkit's
planning code), on fields whose fastest route rides a jet at the surface, at depth, or
crosses between jets.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from uuvkit.errors import ParameterError
from uuvkit.planning import plan
from uuvkit.planning.graded import PlanningField
from uuvkit.planning.time_search import TimeSearchOptions, lattice_axes, time_search
from uuvkit.planning.travel import TravelModel
from uuvkit.scene import Scene
from uuvkit.scene.current.field import CurrentField

SPEED = 0.5
X = np.arange(-10.0, 211.0, 5.0)
Y = np.arange(-70.0, 71.0, 5.0)
DEPTH = np.arange(0.0, 17.0, 1.0)


def _jet(y: np.ndarray, depth: np.ndarray, centre: float, at: float | None) -> np.ndarray:
    """A 0.7 m/s eastward jet 20 m wide at y = centre: at the surface (decaying over 3 m of
    depth) when ``at`` is None, else around the depth ``at`` (2.5 m wide)."""
    across = np.exp(-((y - centre) / 20.0) ** 2)
    down = np.exp(-depth / 3.0) if at is None else np.exp(-((depth - at) / 2.5) ** 2)
    return 0.7 * across * down


def jet_field(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) on (depth, y, x) of the generated fields."""
    gz, gy, gx = np.meshgrid(DEPTH, Y, X, indexing="ij")
    if kind == "surface":
        return _jet(gy, gz, 30.0, None), np.zeros_like(gx)
    if kind == "deep":
        return _jet(gy, gz, 30.0, 12.0), np.zeros_like(gx)
    # crossing: a surface jet north, a deep one south, a head current between them and a
    # northward cross jet at mid-depth half way
    u = _jet(gy, gz, 35.0, None) + _jet(gy, gz, -35.0, 11.0) - 0.3 * np.exp(-(gy / 15.0) ** 2)
    v = 0.35 * np.exp(-((gx - 100.0) / 20.0) ** 2) * np.exp(-((gz - 6.0) / 3.0) ** 2)
    return u, v


def jet_scene(tmp_path: Path, kind: str) -> Scene:
    from uuvkit.scene.current.reader import write_current

    u, v = jet_field(kind)
    field = CurrentField.from_grid(east=u[None], north=v[None], time=[0.0], depth=DEPTH, v=Y,
                                   u=X)
    field = write_current(field, tmp_path / f"{kind}.nc")
    return Scene(name=f"jet-{kind}", start=(10.0, 0.0, -7.0), goal=(190.0, 0.0, -7.0),
                 bounds_min=(0.0, -60.0, -13.0), bounds_max=(200.0, 60.0, -1.0), current=field)


def _ground_speed(tangent: np.ndarray, c: np.ndarray) -> np.ndarray:
    """V_g = c.t + sqrt(V^2 - |c - (c.t) t|^2), 0 where the vehicle cannot hold the heading."""
    along = np.sum(c * tangent, axis=1)
    cross = np.sum((c - along[:, None] * tangent) ** 2, axis=1)
    disc = SPEED**2 - cross
    v_g = along + np.sqrt(np.maximum(disc, 0.0))
    return np.where((disc >= 0.0) & (v_g > 0.0), v_g, 0.0)


def polyline_time(points: np.ndarray, current: CurrentField) -> float:
    """Travel time (s) of a polyline in a steady field, on chords of at most 0.25 m."""
    pieces = [points[:1]]
    for p, q in zip(points[:-1], points[1:], strict=True):
        parts = max(1, int(np.ceil(np.linalg.norm(q - p) / 0.25)))
        pieces.append(p + (q - p) * (np.arange(1, parts + 1) / parts)[:, None])
    dense = np.vstack(pieces)
    step = np.diff(dense, axis=0)
    ds = np.linalg.norm(step, axis=1)
    v_g = _ground_speed(step / ds[:, None], current.velocity(0.5 * (dense[1:] + dense[:-1])))
    assert np.all(v_g > 0.0)
    return float(np.sum(ds / v_g))


def lattice_edges(shape: tuple[int, ...], moves: list[tuple[int, int, int]]
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Flat (C order) node pairs (a, b) of a lattice of ``shape`` with b = a + move."""
    index = np.arange(int(np.prod(shape))).reshape(shape)
    heads, tails = [], []
    for move in moves:
        ranges = [slice(max(0, -m), n - max(0, m)) for m, n in zip(move, shape, strict=True)]
        moved = [slice(max(0, m), n - max(0, -m)) for m, n in zip(move, shape, strict=True)]
        heads.append(index[tuple(ranges)].ravel())
        tails.append(index[tuple(moved)].ravel())
    return np.concatenate(heads), np.concatenate(tails)


def static_dijkstra(scene: Scene, grid: np.ndarray, a: np.ndarray, b: np.ndarray,
                    length: np.ndarray, v_g: np.ndarray) -> tuple[np.ndarray, ...]:
    """scipy's Dijkstra over the edges a -> b of time length / V_g (those the vehicle can
    hold), from the node nearest the start: the times, the predecessors, source and target."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    ok = v_g > 0.0
    graph = coo_matrix((length[ok] / v_g[ok], (a[ok], b[ok])), shape=(grid.shape[0],) * 2)
    source = int(np.argmin(np.linalg.norm(grid - np.array(scene.start), axis=1)))
    target = int(np.argmin(np.linalg.norm(grid - np.array(scene.goal), axis=1)))
    times, previous = dijkstra(graph.tocsr(), indices=source, return_predecessors=True)
    return times, previous, source, target


def lattice_optimum(scene: Scene, spacing: float = 4.0, layer: float = 2.0) -> float:
    """The test's own Dijkstra: a lattice at ``spacing`` (m) horizontally and ``layer`` (m) in
    depth, 16 headings ((1, 0), (1, 1), (2, 1) and their turns) in the layer and to the layers
    above and below, plus straight up and down; each edge at the ground speed in the current at
    its midpoint; the best route timed densely. Scenes without obstacles: every node is free."""
    lower, upper = np.array(scene.bounds_min), np.array(scene.bounds_max)
    axes = [np.arange(lower[a] + 0.5, upper[a] - 0.5 + 1e-9, step)
            for a, step in enumerate((spacing, spacing, layer))]
    shape = tuple(len(a) for a in axes)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    half = [(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)]
    flat = half + [(-i, -j) for i, j in half]
    moves = [(i, j, 0) for i, j in flat] + [(i, j, k) for k in (-1, 1)
                                            for i, j in [(0, 0), *flat]]
    a, b = lattice_edges(shape, moves)
    chord = grid[b] - grid[a]
    length = np.linalg.norm(chord, axis=1)
    assert scene.current is not None
    v_g = _ground_speed(chord / length[:, None], scene.current.velocity(0.5 * (grid[a] + grid[b])))
    _, previous, source, target = static_dijkstra(scene, grid, a, b, length, v_g)
    order = [target]
    while order[-1] != source:
        order.append(int(previous[order[-1]]))
    route = np.vstack([scene.start, grid[order[::-1]], scene.goal])
    return polyline_time(route, scene.current)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["surface", "deep", "crossing"])
def test_the_time_plan_is_within_one_percent_of_the_lattice_optimum(tmp_path: Path,
                                                                    kind: str) -> None:
    scene = jet_scene(tmp_path, kind)
    result = plan(scene, mode="robust", objective="time", speed=SPEED, seed=3)
    assert result.collision_free
    assert result.travel_time_s is not None
    ours = polyline_time(result.samples, scene.current)
    assert result.travel_time_s == pytest.approx(ours, rel=1e-4)
    best = lattice_optimum(scene)
    assert ours <= 1.01 * best, (kind, ours, best)
    middle = result.samples[(result.samples[:, 0] > 60.0) & (result.samples[:, 0] < 140.0)]
    if kind == "surface":  # it rides the jet near the surface, not at the start's depth
        assert np.median(middle[:, 2]) > -3.5 and np.median(middle[:, 1]) > 15.0
    if kind == "deep":
        assert np.median(middle[:, 2]) < -10.0 and np.median(middle[:, 1]) > 15.0
    # reproducible for a seed
    again = plan(scene, mode="robust", objective="time", speed=SPEED, seed=3)
    assert np.array_equal(again.knots, result.knots)


def _search(scene: Scene, **options: object) -> object:
    travel = TravelModel(speed=SPEED, current=scene.current)
    return time_search(PlanningField(scene, 0.0), travel, TimeSearchOptions(**options))


def test_in_a_steady_field_the_search_is_the_static_dijkstra_of_its_edges(tmp_path) -> None:
    """The kernel's least time equals scipy's Dijkstra over the same edges and weights (the
    mean current of the ends, the issue's ground speed), node for node along the route."""
    from uuvkit.planning.time_search import OFFSETS

    scene = jet_scene(tmp_path, "crossing")
    found = _search(scene, nodes=3000, routes=1)
    route = found.routes[0]
    axes = lattice_axes(np.array(scene.bounds_min), np.array(scene.bounds_max), 3000, 7)
    shape = tuple(len(a) for a in axes)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    a, b = lattice_edges(shape, [tuple(int(m) for m in move) for move in OFFSETS])
    water = scene.current.velocity(grid)
    chord = grid[b] - grid[a]
    length = np.linalg.norm(chord, axis=1)
    v_g = _ground_speed(chord / length[:, None], 0.5 * (water[a] + water[b]))
    times, _, source, target = static_dijkstra(scene, grid, a, b, length, v_g)
    assert route.lattice_time == pytest.approx(times[target], rel=1e-9)
    assert np.array_equal(route.points[1], grid[source])
    assert np.array_equal(route.points[-2], grid[target])


def test_in_a_time_varying_field_the_labels_are_the_vehicles_arrival_times(tmp_path) -> None:
    """A uniform eastward current u(t) = 0.2 + 4e-4 t: the fastest lattice route is straight
    along x, and its arrival time is the recurrence t_{k+1} = t_k + h / (V + u(t_k)) (the
    current at the departure time), from the start time."""
    t = np.array([0.0, 500.0, 1000.0])
    u = np.broadcast_to((0.2 + 4e-4 * t)[:, None, None, None], (3, 2, 2, 2)).copy()
    field = CurrentField.from_grid(east=u, north=np.zeros_like(u), time=t, depth=[0.0, 20.0],
                                   v=[-50.0, 50.0], u=[-10.0, 210.0])
    scene = Scene(name="tide", start=(10.0, 0.0, -5.0), goal=(190.0, 0.0, -5.0),
                  bounds_min=(0.0, -20.0, -9.0), bounds_max=(200.0, 20.0, -1.0), current=field)
    travel = TravelModel(speed=SPEED, current=field, start_time=100.0)
    found = time_search(PlanningField(scene, 0.0), travel, TimeSearchOptions(nodes=4000,
                                                                             routes=1))
    route = found.routes[0].points[1:-1]
    assert np.ptp(route[:, 1]) == 0.0 and np.ptp(route[:, 2]) == 0.0  # straight along x
    clock = 100.0
    for p, q in zip(route[:-1], route[1:], strict=True):
        clock += (q[0] - p[0]) / (SPEED + 0.2 + 4e-4 * clock)
    assert found.routes[0].lattice_time == pytest.approx(clock - 100.0, rel=1e-12)


def test_several_distinct_corridors_are_found(tmp_path) -> None:
    """Two equal jets, north and south of the straight line: the fastest corridor rides one,
    the next the other (mirror images, the same lattice time to the lattice's symmetry)."""
    from uuvkit.scene.current.reader import write_current

    gz, gy, _ = np.meshgrid(DEPTH, Y, X, indexing="ij")
    u = _jet(gy, gz, 30.0, 6.0) + _jet(gy, gz, -30.0, 6.0)
    field = write_current(CurrentField.from_grid(east=u[None], north=0.0 * u[None], time=[0.0],
                                                 depth=DEPTH, v=Y, u=X), tmp_path / "two.nc")
    scene = Scene(name="two", start=(10.0, 0.0, -7.0), goal=(190.0, 0.0, -7.0),
                  bounds_min=(0.0, -60.0, -13.0), bounds_max=(200.0, 60.0, -1.0), current=field)
    found = _search(scene, nodes=8000)
    sides = [np.sign(np.median(r.points[:, 1])) for r in found.routes[:2]]
    assert len(found.routes) >= 2 and sorted(sides) == [-1.0, 1.0]
    assert found.routes[1].lattice_time <= 1.05 * found.routes[0].lattice_time


def test_obstacles_keep_the_lattice_routes_out(tmp_path) -> None:
    from uuvkit.scene import Sphere

    scene = dataclasses.replace(jet_scene(tmp_path, "surface"),
                                obstacles=(Sphere(center=(100.0, 25.0, -3.0), radius=12.0),))
    found = _search(scene, nodes=8000)
    for route in found.routes:
        gap = np.linalg.norm(route.points[1:-1] - np.array([100.0, 25.0, -3.0]), axis=1)
        assert np.min(gap) > 12.0


@pytest.mark.parametrize(("name", "value"), [("nodes", 2), ("layers", 0), ("routes", 0),
                                             ("penalty", 1.0), ("tube", -1.0),
                                             ("keep_ratio", 0.5), ("offset", 0.0)])
def test_bad_options_are_refused_naming_the_field(name: str, value: object) -> None:
    with pytest.raises(ParameterError) as error:
        TimeSearchOptions(**{name: value})
    assert error.value.field == name
