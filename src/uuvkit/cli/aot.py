"""Build the ahead-of-time kernels: ``python -m uuvkit.cli.aot`` (``make venv`` runs it).

The kernels marked ``@njit(..., ahead_of_time=True)`` (:mod:`uuvkit.jit`) are compiled by
numba's ahead-of-time compiler (``numba.pycc``) into the extension module
``uuvkit._aot_kernels`` beside the package's sources, with a manifest
``uuvkit/_aot_kernels.json`` naming the sources, numba and numpy it was built from and each
kernel's compiled signatures.

Which signatures: the ones a workload calls the marked kernels with, run here under numba's JIT
(:data:`WORKLOAD`: the plans of every preset scene in paper and robust mode, what ``uuvkit plan``
and the reproduction run most). numba records each signature a dispatcher compiles, so the build
compiles exactly the argument types the planner passes, and a kernel called with others is
served by the JIT as before.

Why ``numba.pycc``, which numba marks "pending deprecation": it compiles the same numba
functions, so there is one definition of each kernel, its tests apply to both, and the numbers
are the same bit for bit. The alternatives are a second implementation (C, Cython) of every
kernel the planner runs, or numba's start-up (0.5 s) in every command. If a numba release drops
pycc the build fails loudly here and :mod:`uuvkit.jit` serves everything by the JIT, as it does
without a build.

The module and its manifest are written atomically (the module compiled in a temporary folder
and renamed, then the manifest: an interrupted build leaves no manifest that claims a module
it does not describe, and a stale manifest is refused by its digest).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.metadata
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit import jit
from uuvkit.cli.main import INTERNAL_ERROR_EXIT, USER_ERROR_EXIT
from uuvkit.io import atomic_write_json

#: (preset, mode) plans run to record the signatures (default options of ``uuvkit plan``).
WORKLOAD = tuple((scene, mode) for scene in ("open-water", "two-cylinders", "holed-wall")
                 for mode in ("paper", "robust"))


def _kernel_modules(root: Path = jit.PACKAGE_DIR) -> list[str]:
    """Every module that declares a kernel ahead of time (by its text: importing is the
    point of this list)."""
    names = []
    for path in sorted(root.rglob("*.py")):
        if "ahead_of_time=True" in path.read_text() and path.name != "jit.py":
            names.append(".".join(("uuvkit", *path.relative_to(root).with_suffix("").parts)))
    return names


def arg_spec(numba_type: Any) -> jit.ArgSpec | None:
    """The argument check of one numba type, or None for a type the build does not export
    (anything but float64/int64/bool scalars, numpy Generators and plain arrays of them)."""
    from numba.core import types

    if isinstance(numba_type, types.Array):
        dtype = numba_type.dtype
        if not isinstance(dtype, (types.Float, types.Integer, types.Boolean)):
            return None
        if numba_type.layout not in ("C", "A"):
            return None
        return jit.ArgSpec(kind="array", dtype=np.dtype(str(dtype)).name, ndim=numba_type.ndim,
                           contiguous=numba_type.layout == "C",
                           readonly=not numba_type.mutable, aligned=numba_type.aligned)
    if numba_type == types.float64:
        return jit.ArgSpec(kind="float64")
    if numba_type == types.int64:
        return jit.ArgSpec(kind="int64")
    if numba_type == types.boolean:
        return jit.ArgSpec(kind="bool")
    if isinstance(numba_type, types.NumPyRandomGeneratorType):
        return jit.ArgSpec(kind="generator")
    return None


def run_workload() -> None:
    """Plan every :data:`WORKLOAD` case under the JIT (their kernels record their types), then
    export a long path (:func:`export_workload`)."""
    import uuvkit

    for scene, mode in WORKLOAD:
        uuvkit.plan(scene, mode=mode)
    export_workload()


def export_workload() -> None:
    """Waypoints of a lawnmower of more than ``BANDED_KNOTS`` knots in open water, through the
    calls ``uuvkit export`` makes: the spline's banded moments and the waypoint search, with
    the argument types export passes them (a survey path is such a path)."""
    from uuvkit.export.waypoints import certified_waypoints
    from uuvkit.planning.spline import BANDED_KNOTS, SplinePath
    from uuvkit.scene import preset

    scene = preset("open-water")
    t = np.linspace(0.0, 1.0, 2 * BANDED_KNOTS)
    lines = 1.0 + 9.0 * (0.5 - 0.5 * np.cos(6.0 * np.pi * t))  # three sweeps east and back
    knots = np.column_stack([lines, -8.0 + 20.0 * t, np.full(t.size, -10.0)])
    certified_waypoints(SplinePath(knots), scene.field(), clearance=0.0)


def _distribution_path(name: str) -> str:
    """The installed distribution's metadata folder (``numba-0.68.1.dist-info``): it is there
    exactly while that version is installed, and checking costs no import."""
    distribution = importlib.metadata.distribution(name)
    folder = (Path(str(distribution.locate_file(""))).resolve()
              / f"{distribution.metadata['Name']}-{distribution.version}.dist-info")
    if not folder.is_dir():
        raise RuntimeError(f"uuvkit.cli.aot: {name}'s metadata is not at {folder}")
    return str(folder)


def build(out_dir: Path = jit.PACKAGE_DIR, *, verbose: bool = True) -> dict[str, Any]:
    """Compile the marked kernels for the workload's signatures into ``out_dir``.

    Returns
    -------
    manifest
        What was written to ``_aot_kernels.json``: digest, requirements, exports.
    """
    from numba.pycc import CC

    if jit.served() is not None:
        raise RuntimeError("uuvkit.cli.aot: kernels are served ahead of time in this process "
                           "already; run the build as its own process")
    start = time.perf_counter()
    for module in _kernel_modules():
        importlib.import_module(module)
    run_workload()
    extension = jit.AOT_MODULE.rsplit(".", 1)[1]
    cc = CC(extension)
    cc.verbose = False
    exports: dict[str, list[dict[str, Any]]] = {}
    for dispatcher in jit.MARKED:
        name = jit.qualified_name(dispatcher.py_func)
        for k, argtypes in enumerate(dispatcher.signatures):
            specs = [arg_spec(t) for t in argtypes]
            if any(spec is None for spec in specs):
                print(f"uuvkit.cli.aot: {name}{argtypes} has a type the build does not check; "
                      "left to the JIT", file=sys.stderr)
                continue
            symbol = f"{name.replace('.', '__')}__{k}"
            cc.export(symbol, dispatcher.overloads[argtypes].signature)(dispatcher.py_func)
            exports.setdefault(name, []).append(
                {"symbol": symbol, "args": [spec.to_json() for spec in specs if spec]})
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=".aot-build-") as tmp:
        cc.output_dir = tmp
        cc.compile()
        built = Path(tmp) / Path(cc.output_file).name
        manifest = {
            "format": jit.MANIFEST_FORMAT,
            "digest": jit.source_digest(),
            "numpy": np.__version__,
            "requires": [_distribution_path("numba"), _distribution_path("numpy")],
            "module": built.name,
            "module_sha256": hashlib.sha256(built.read_bytes()).hexdigest(),
            "exports": exports,
        }
        target = out_dir / built.name
        os.replace(built, target)
    atomic_write_json(out_dir / jit.MANIFEST.name, manifest)
    if verbose:
        count = sum(len(v) for v in exports.values())
        print(f"uuvkit.cli.aot: {count} signatures of {len(exports)} kernels compiled ahead of "
              f"time into {target.name} in {time.perf_counter() - start:.1f} s")
    return manifest


def clean(out_dir: Path = jit.PACKAGE_DIR) -> None:
    """Remove a build (its manifest first: the module alone is never loaded)."""
    (out_dir / jit.MANIFEST.name).unlink(missing_ok=True)
    for path in out_dir.glob(jit.AOT_MODULE.rsplit(".", 1)[1] + ".*"):
        if path.is_dir():
            shutil.rmtree(path)
        else:
            path.unlink()


USAGE = "usage: python -m uuvkit.cli.aot [--clean]"


def main(argv: list[str]) -> int:
    """Build (no arguments) or remove (``--clean``) the ahead-of-time kernels; the exit code.

    0 on success, 2 for an argument it does not take, 70 (the CLI's internal error) if the build
    fails: one line on stderr for each, after what numba and the compiler printed.
    """
    if argv not in ([], ["--clean"]):
        print(f"uuvkit.cli.aot: unknown argument {' '.join(argv)!r} ({USAGE})", file=sys.stderr)
        return USER_ERROR_EXIT
    if argv:
        clean()
        return 0
    # before any kernel module is imported: the build runs every kernel under numba's JIT,
    # whose dispatchers record their signatures (and whose cache warms for what follows)
    os.environ[jit.ENVIRONMENT_SWITCH] = "0"
    try:
        build()
    except Exception as error:  # the compiler's own output is above; this says what failed
        print(f"uuvkit.cli.aot: the build failed: {type(error).__name__}: {error}",
              file=sys.stderr)
        return INTERNAL_ERROR_EXIT
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
