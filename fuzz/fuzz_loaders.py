"""Coverage-guided fuzzing of uuvkit's input loaders with atheris (libFuzzer).

Every input is one file handed to a real loader, chosen by its first byte (the seeds in
``fuzz/corpus/`` start with the letter):

``s``  a scene TOML (``uuvkit.scene.load_scene``, as ``scene check`` and ``plan`` read it)
``v``  a vehicle TOML (``load_vehicle`` and the ``VehicleModel`` built from it)
``p``  a ``path.json`` (what ``uuvkit track`` and ``uuvkit view`` read)
``c``  a controller ``params.json`` (``uuvkit track --params``)

Any other first byte picks one of them by its value. The oracle (:func:`check_one`): a loader
either returns or raises a :class:`uuvkit.errors.UuvkitError` whose message is one line of
bounded length naming the file; anything else (a ``KeyError``, a ``RecursionError``, a NaN
accepted as a size, a multi-line message) is a crash. ``tests/hardening/test_fuzz_crashes.py``
replays every file kept in ``fuzz/crashes/`` through the same oracle.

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

TARGETS = {ord("s"): "scene", ord("v"): "vehicle", ord("p"): "path", ord("c"): "params"}
SUFFIX = {"scene": ".toml", "vehicle": ".toml", "path": ".json", "params": ".json"}
#: longest message an input may earn (errors cut the problem text at 2000 characters)
MAX_MESSAGE = 4000

#: where inputs are written (run.sh names one it deletes: libFuzzer exits without atexit)
_FOLDER = Path(os.environ.get("UUVKIT_FUZZ_TMP") or tempfile.mkdtemp(
    prefix="uuvkit-fuzz-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None))
if "UUVKIT_FUZZ_TMP" not in os.environ:
    atexit.register(shutil.rmtree, _FOLDER, ignore_errors=True)


def target_of(data: bytes) -> str:
    """The loader an input goes to (by its first byte)."""
    if not data:
        return "scene"
    return TARGETS.get(data[0], list(SUFFIX)[data[0] % len(SUFFIX)])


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
    from uuvkit.simulation.tuning import load_params

    return load_params(path)


def check_one(data: bytes) -> None:
    """Feed one input to its loader; raise (a crash) unless it loads or is refused properly."""
    from uuvkit.errors import UuvkitError

    target = target_of(data)
    path = _FOLDER / f"input{SUFFIX[target]}"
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


def main() -> None:
    import atheris

    with atheris.instrument_imports(include=["uuvkit", "tomllib", "json"]):
        import uuvkit.cli.control  # noqa: F401
        import uuvkit.report.results  # noqa: F401
        import uuvkit.scene  # noqa: F401
        import uuvkit.simulation.tuning  # noqa: F401
        import uuvkit.vehicle  # noqa: F401
    atheris.Setup(sys.argv, check_one)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
