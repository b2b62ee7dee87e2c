"""Coverage-guided fuzzing of uuvkit's input loaders with atheris (libFuzzer).

Every input is one file handed to a real loader, chosen by its first byte (the seeds in
``fuzz/corpus/`` start with the letter):

``s``  a scene TOML (``uuvkit.scene.load_scene``, as ``scene check`` and ``plan`` read it)
``v``  a vehicle TOML (``load_vehicle`` and the ``VehicleModel`` built from it)
``p``  a ``path.json`` (what ``uuvkit track`` and ``uuvkit view`` read)
``c``  a controller ``params.json`` (``uuvkit track --params``)
``n``, ``g``, ``a``, ``x``, ``b``  a seabed grid: NetCDF, GeoTIFF, ESRI ASCII, XYZ, BAG (when the
       reader knows ``.bag``) (``uuvkit.scene.terrain.reader.read_terrain``)
``m``, ``o``, ``y``  a mesh: STL, OBJ, PLY (``read_mesh`` and the closed-body check)
``u``  a current field, CF NetCDF (``read_current``, lat/lon grids put at 54.33 N 10.15 E)
``q``, ``w``, ``j``  a mission: QGroundControl ``.plan``, QGC WPL ``.waypoints``, GeoJSON
       (``uuvkit.export.formats.read_mission``, as ``check-mission`` reads it)

Any other first byte picks one of them by its value. The oracle (:func:`check_one`): a loader
either returns or raises a :class:`uuvkit.errors.UuvkitError` whose message is one line of
bounded length naming the file; anything else (a ``KeyError``, a ``RecursionError``, a NaN
accepted as a size, a multi-line message, a ``MemoryError`` once the address space is capped
at :data:`MEMORY_LIMIT`) is a crash. ``tests/hardening/test_fuzz_crashes.py`` replays every
file kept in ``fuzz/crashes/`` through the same oracle.

Run ``fuzz/run.sh [seconds]`` (default 30 s), or directly::

    python fuzz/fuzz_loaders.py WORK_DIR fuzz/corpus -max_total_time=30 \
        -artifact_prefix=fuzz/crashes/
"""

from __future__ import annotations

import atexit
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

#: first byte -> (loader, file ending)
TARGETS = {
    ord("s"): ("scene", ".toml"), ord("v"): ("vehicle", ".toml"), ord("p"): ("path", ".json"),
    ord("c"): ("params", ".json"), ord("n"): ("terrain", ".nc"), ord("g"): ("terrain", ".tif"),
    ord("a"): ("terrain", ".asc"), ord("x"): ("terrain", ".xyz"), ord("b"): ("terrain", ".bag"),
    ord("m"): ("mesh", ".stl"), ord("o"): ("mesh", ".obj"), ord("y"): ("mesh", ".ply"),
    ord("u"): ("current", ".nc"), ord("q"): ("mission", ".plan"),
    ord("w"): ("mission", ".waypoints"), ord("j"): ("mission", ".geojson"),
}
#: Address space a fuzzed process may use, bytes: an input that asks for more (an allocation
#: bomb: a header declaring a huge grid) ends in MemoryError, which the oracle reports.
MEMORY_LIMIT = 3 * 1024**3
#: longest message an input may earn (errors cut the problem text at 2000 characters)
MAX_MESSAGE = 4000

#: where inputs are written (run.sh names one it deletes: libFuzzer exits without atexit)
_FOLDER = Path(os.environ.get("UUVKIT_FUZZ_TMP") or tempfile.mkdtemp(
    prefix="uuvkit-fuzz-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None))
if "UUVKIT_FUZZ_TMP" not in os.environ:
    atexit.register(shutil.rmtree, _FOLDER, ignore_errors=True)


def _available() -> list[int]:
    """The first bytes whose reader exists (a BAG only once the terrain reader knows it)."""
    from uuvkit.scene.terrain.reader import TERRAIN_FORMATS

    return [byte for byte, (target, suffix) in TARGETS.items()
            if target != "terrain" or suffix in TERRAIN_FORMATS]


def target_of(data: bytes) -> tuple[str, str]:
    """The loader an input goes to and its file ending (by its first byte)."""
    available = _available()
    byte = data[0] if data else ord("s")
    if byte not in available:
        byte = available[byte % len(available)]
    return TARGETS[byte]


def _load(target: str, path: Path) -> Any:
    if target == "scene":
        from uuvkit.scene import load_scene

        return load_scene(path)
    if target == "vehicle":
        from uuvkit.vehicle import VehicleModel, load_vehicle

        return VehicleModel(load_vehicle(path))
    if target == "path":
        from uuvkit.cli.control import load_path_knots
        from uuvkit.report.results import read_result

        scene, knots, _ = load_path_knots(str(path), seed=0, iterations=1)
        if not (knots.ndim == 2 and knots.shape[1] == 3 and bool(math.isfinite(knots.sum()))):
            raise AssertionError(f"accepted knots of shape {knots.shape} that are not finite")
        return scene, read_result(path)
    if target == "params":
        from uuvkit.simulation.tuning import load_params

        return load_params(path)
    return _load_data_file(target, path)


def _load_data_file(target: str, path: Path) -> Any:
    """The readers of the files a scene or ``check-mission`` names (they name the field, the
    scene loader the file: the error gets the file here, as the CLI would say it)."""
    from uuvkit.errors import UuvkitError

    try:
        if target == "terrain":
            from uuvkit.scene.terrain.reader import read_terrain

            grid = read_terrain(path)
            if not bool(np.isfinite(grid.u).all() and np.isfinite(grid.v).all()):
                raise AssertionError("accepted a grid with non-finite coordinates")
            return grid
        if target == "mesh":
            from uuvkit.scene.mesh.field import check_closed
            from uuvkit.scene.mesh.reader import read_mesh

            return check_closed(read_mesh(path))
        if target == "current":
            from uuvkit.scene.current.reader import read_current
            from uuvkit.scene.geodesy.frame import LocalFrame

            return read_current(path, frame=LocalFrame(latitude=54.33, longitude=10.15))
        from uuvkit.export.formats import read_mission

        found = read_mission(path)
        if not bool(np.isfinite(found.altitude).all()):
            raise AssertionError("accepted a mission with a non-finite altitude")
        return found
    except UuvkitError as exc:
        raise exc.with_source(str(path)) from None


def check_one(data: bytes) -> None:
    """Feed one input to its loader; raise (a crash) unless it loads or is refused properly."""
    from uuvkit.errors import UuvkitError

    target, suffix = target_of(data)
    path = _FOLDER / f"input{suffix}"
    path.write_bytes(data[1:])
    try:
        _load(target, path)
    except UuvkitError as exc:
        message = exc.message
        if "\n" in message or "\r" in message:
            raise AssertionError(f"multi-line message: {message!r}") from None
        if len(message) > MAX_MESSAGE:
            raise AssertionError(f"message of {len(message)} characters") from None
        if not message.startswith(f"{path}: "):
            raise AssertionError(f"message does not name the file first: {message!r}") from None


def cap_memory(limit: int = MEMORY_LIMIT) -> None:
    """Cap this process's address space (``resource.setrlimit``): an allocation bomb is then
    a MemoryError, a finding, instead of a machine swapping."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = limit if hard == resource.RLIM_INFINITY else min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))


def main() -> None:
    import atheris

    with atheris.instrument_imports(include=["uuvkit", "tomllib", "json"]):
        import uuvkit.cli.control  # noqa: F401
        import uuvkit.export.formats  # noqa: F401
        import uuvkit.report.results  # noqa: F401
        import uuvkit.scene  # noqa: F401
        import uuvkit.scene.current.reader  # noqa: F401
        import uuvkit.scene.mesh.field  # noqa: F401
        import uuvkit.scene.mesh.reader  # noqa: F401
        import uuvkit.scene.terrain.reader  # noqa: F401
        import uuvkit.simulation.tuning  # noqa: F401
        import uuvkit.vehicle  # noqa: F401
    # the heavy readers' libraries loaded before the cap (their import maps large libraries)
    import netCDF4  # noqa: F401
    import rioxarray  # noqa: F401
    import trimesh  # noqa: F401
    import xarray  # noqa: F401

    cap_memory()
    atheris.Setup(sys.argv, check_one)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
