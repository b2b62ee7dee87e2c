"""Real waters at scale (issue 15): seabed grids, large meshes, many primitives.

Rows: the seabed field's tightness (issue 23: >= 95 % of the brute-force distance to the
bilinear surface everywhere within 10 m of the seabed, >= 99 % at the median) on the shipped
harbour and quay-wall examples, loading and preparing a 2000 x 2000 grid with a 200k-triangle
mesh (<= 5 s) and its memory (<= 1 GiB), a robust 300 m plan through it (<= 5 s, certified;
issue 23) and the same first run in a fresh process with an empty numba cache (compiling
every kernel: what a new user waits; informational),
the paper cost on a 100k-triangle mesh over a 1000 x 1000 seabed (>= 200k paths/s, nop = 100)
and a robust plan among 10,000 primitives (<= 5 s). The data are generated into a temporary folder.
"""

from __future__ import annotations

import math
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.harness import Row, best_time


def _spheres(count: int, subdivisions: int, centres: np.ndarray, radius: float):
    import trimesh

    parts = []
    for c in centres[:count]:
        s = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
        s.apply_translation(c)
        parts.append(s)
    return trimesh.util.concatenate(parts)


def _grid(folder: Path, n: int, half: float) -> Path:
    import xarray as xr

    x = np.linspace(-half, half, n)
    gx, gy = np.meshgrid(x, x)
    z = -30.0 + 0.02 * gy + 1.5 * np.sin(gx / 17.0) * np.cos(gy / 23.0)
    path = folder / f"grid{n}.nc"
    xr.Dataset({"elevation": (("y", "x"), z)}, coords={"x": x, "y": x}).to_netcdf(
        path, engine="netcdf4")
    return path


def _scene(folder: Path, grid: Path, mesh: Path, name: str) -> Path:
    text = f'''name = "{name}"
start = [-150.0, 0.0, -15.0]
goal = [150.0, 0.0, -15.0]
clearance = 0.5
[bounds]
min = [-180.0, -50.0, -36.0]
max = [180.0, 50.0, 0.0]
[terrain]
file = "{grid.name}"
[[obstacles]]
type = "mesh"
file = "{mesh.name}"
'''
    path = folder / f"{name}.toml"
    path.write_text(text)
    return path


def tightness(name: str, count: int = 200) -> list[Row]:
    """Rows: the least and the median ratio of the seabed field to the brute-force distance
    (:func:`uuvkit.scene.terrain.cover.surface_distance`) at ``count`` points 0.3-10 m above
    the seabed of an example scene (uniform over its bounds)."""
    from uuvkit.scene import resolve_scene
    from uuvkit.scene.terrain.cover import surface_distance
    from uuvkit.scene.terrain.field import TerrainField

    scene = resolve_scene(name)
    assert scene.terrain is not None
    field = TerrainField(grid=scene.terrain.data, frame=scene.origin, lower=scene.bounds_min,
                         upper=scene.bounds_max)
    rng = np.random.default_rng(23)
    lo, hi = np.asarray(scene.bounds_min), np.asarray(scene.bounds_max)
    xy = rng.uniform(lo[:2], hi[:2], (count, 2))
    z = field.height(xy[:, 0], xy[:, 1]) + rng.uniform(0.3, 10.0, count)
    points = np.column_stack([xy, z])
    ratio = field(points) / np.array([surface_distance(field.height, p) for p in points])
    note = f"{count} points 0.3-10 m above the seabed; slope bound L = {field.slope:.3g}"
    return [Row("seabed", f"{name}: least field / exact seabed distance", float(ratio.min()),
                "ratio", target=">= 0.95", met=bool(ratio.min() >= 0.95), note=note),
            Row("seabed", f"{name}: median field / exact seabed distance",
                float(np.median(ratio)), "ratio", target=">= 0.99",
                met=bool(np.median(ratio) >= 0.99), note=note)]


def cover_searched(scene: Path) -> Row:
    """Row: the 300 m robust plan with the seabed cover searched although the grid's slope
    bound (L = 0.09) is within 1 % (``SLOPE_TIGHT`` lifted): the cost of the tight distance
    on a grid that needs it (a harbour with a quay wall). Informational."""
    from unittest import mock

    import uuvkit.scene.terrain.field as terrain_field
    from uuvkit.planning.robust import plan_robust
    from uuvkit.scene import load_scene

    with mock.patch.object(terrain_field, "SLOPE_TIGHT", math.inf):
        loaded = load_scene(scene)
        loaded.field()
    assert loaded.solids[0].compiled().cover_cap > 0.0  # type: ignore[attr-defined]
    tick = time.perf_counter()
    result = plan_robust(loaded, seed=0)
    wall = time.perf_counter() - tick
    return Row("seabed", "the same plan with the seabed cover searched (as on a steep grid)",
               wall, "s", higher_is_better=False,
               note=f"certified={result.collision_free}, length {result.length:.2f} m")


#: The child of :func:`first_run`: import, load + prepare, plan; prints the three times (s).
_FIRST_RUN = """
import json, sys, time
tick = time.perf_counter()
from uuvkit.planning.robust import plan_robust
from uuvkit.scene import load_scene
scene = load_scene(sys.argv[1])
scene.field()
loaded = time.perf_counter()
result = plan_robust(scene, seed=0)
done = time.perf_counter()
print(json.dumps([loaded - tick, done - loaded, done - tick, bool(result.collision_free)]))
"""


def first_run(scene: Path) -> Row:
    """Row: what a new user's first run of the 300 m robust plan costs, numba compiling every
    kernel (a child process with an empty numba cache in a temporary folder): import, load and
    prepare the scene, plan. Informational (no target)."""
    import json
    import os
    import subprocess
    import sys

    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = subprocess.run([sys.executable, "-c", _FIRST_RUN, str(scene)], env=env,
                             check=True, capture_output=True, text=True).stdout
    load, plan, total, certified = json.loads(out.strip().splitlines()[-1])
    return Row("seabed", "first run incl. compile (empty numba cache): import + load + robust "
               "300 m plan", total, "s", higher_is_better=False,
               note=f"load + prepare {load:.1f} s, plan {plan:.1f} s, certified={certified}")


def run() -> list[Row]:
    from uuvkit.planning import PaperCost
    from uuvkit.planning.robust import plan_robust
    from uuvkit.scene import Scene, Sphere, load_scene

    # the tightness rows come last: their brute-force distances would raise the process's
    # peak RSS (ru_maxrss) above what the load needs, and the memory row would read 0
    rows: list[Row] = []
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        centres = np.column_stack([np.linspace(-120, 120, 40), rng.uniform(-20, 20, 40),
                                   rng.uniform(-22, -8, 40)])
        _spheres(40, 4, centres, 3.0).export(folder / "big.stl")  # 204,800 triangles
        big = _scene(folder, _grid(folder, 2000, 200.0), folder / "big.stl", "big")
        # warm: the same kernels on a 50^2 grid, planned once, so that the timed rows measure
        # a warm numba cache (the first run with an empty cache is its own row below)
        plan_robust(load_scene(_scene(folder, _grid(folder, 50, 200.0), folder / "big.stl",
                                      "warm")), seed=0)
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        tick = time.perf_counter()
        scene = load_scene(big)
        scene.field()  # prepared: BVH, voxels, slope bound
        load = time.perf_counter() - tick
        grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024.0
        triangles = scene.meshes[0].data.triangles.shape[0]
        rows.append(Row("seabed", f"load + prepare 2000 x 2000 grid + {triangles} triangles",
                        load, "s", target="<= 5 s", met=load <= 5.0, higher_is_better=False))
        rows.append(Row("seabed", "peak memory growth of that load", grown, "MiB",
                        target="<= 1024 MiB", met=grown <= 1024.0, higher_is_better=False))
        tick = time.perf_counter()
        result = plan_robust(scene, seed=0)
        wall = time.perf_counter() - tick
        rows.append(Row("seabed", "robust plan, 300 m route, 2000^2 grid + 200k triangles", wall,
                        "s", target="<= 5 s, certified",
                        met=wall <= 5.0 and result.collision_free, higher_is_better=False,
                        note=f"certified={result.collision_free}, length {result.length:.2f} m"))
        rows.append(cover_searched(big))
        rows.append(first_run(big))

        _spheres(20, 4, centres[::2], 3.0).export(folder / "mid.stl")  # 102,400 triangles
        mid = load_scene(_scene(folder, _grid(folder, 1000, 200.0), folder / "mid.stl", "mid"))
        cost = PaperCost(mid, n_control_points=5, samples=100)
        lower, upper = cost.bounds
        X = rng.uniform(lower, upper, (10_000, lower.size))
        cost(X[:50])
        rate = X.shape[0] / best_time(lambda: cost(X), repeat=3)
        rows.append(Row("seabed", "paper cost, nop=100, 100k-triangle mesh + 1000^2 seabed", rate,
                        "paths/s", target=">= 200,000 paths/s", met=rate >= 2e5))

        lo, hi = np.array([0.0, -50.0, -40.0]), np.array([200.0, 50.0, 0.0])
        spheres = []
        while len(spheres) < 10_000:
            c = rng.uniform(lo + 2, hi - 2)
            if np.linalg.norm(c[[1, 2]] - [0.0, -20.0]) < 3.0 and 0 < c[0] < 200:
                continue  # keep a corridor so that a route exists
            spheres.append(Sphere(center=tuple(c), radius=0.4))
        many = Scene(name="many", start=(2.0, 0.0, -20.0), goal=(198.0, 0.0, -20.0),
                     bounds_min=tuple(lo), bounds_max=tuple(hi), obstacles=tuple(spheres))
        tick = time.perf_counter()
        result = plan_robust(many, seed=0)
        wall = time.perf_counter() - tick
        rows.append(Row("seabed", "robust plan among 10,000 primitives", wall, "s",
                        target="<= 5 s", met=wall <= 5.0, higher_is_better=False,
                        note=f"certified={result.collision_free}"))
    return tightness("harbour") + tightness("quay") + rows


if __name__ == "__main__":
    for row in run():
        print(row)
