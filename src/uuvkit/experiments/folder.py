"""An experiment's result folder: its manifest, its lock, and which runs it already holds.

The manifest ``experiment.json`` names the experiment, the master seed and a hash of the whole
set of runs. A command whose runs differ from the folder's is refused
(:class:`~uuvkit.errors.ResultsConflictError`) unless forced; forcing keeps the records that
are still valid for the new command and moves every other record to ``stale/<time>/``.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from uuvkit.errors import InvalidInputError, ResultsConflictError
from uuvkit.experiments.records import (
    RECORD_FORMAT,
    RunSpec,
    canonical_json,
    read_record,
    record_path,
    runs_dir,
    sha256_hex,
    utc_now,
)
from uuvkit.io import atomic_write_json, check_output_dir, mark_output_dir, read_json

#: The manifest of a runner's folder; the folder is also marked as holding kind "experiment"
#: results (:data:`uuvkit.io.OUTPUT_MARKER`), which is how the commands recognise it.
MANIFEST = "experiment.json"
OUTPUT_KIND = "experiment"
STALE = "stale"


def build_manifest(experiment: str, specs: Sequence[RunSpec], master_seed: int) -> dict[str, Any]:
    """The manifest describing ``specs`` (``keys`` in run order, the hash over the set)."""
    keys = [spec.key for spec in specs]
    values: dict[str, set[str]] = {}
    for spec in specs:
        for name, value in spec.params.items():
            values.setdefault(name, set()).add(canonical_json(value))
    return {
        "format": RECORD_FORMAT,
        "experiment": experiment,
        "master_seed": master_seed,
        "parameter_set_hash": sha256_hex(canonical_json(sorted(keys))),
        "runs": len(keys),
        "parameters": {name: sorted(v) for name, v in sorted(values.items())},
        "keys": keys,
    }


def manifest_differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """What differs between the folder's manifest ``old`` and the command's ``new``, in words."""
    if old.get("experiment") != new["experiment"]:
        return [f"it holds experiment {old.get('experiment')!r}, not {new['experiment']!r}"]
    diffs = []
    if old.get("master_seed") != new["master_seed"]:
        diffs.append(f"master seed {old.get('master_seed')} there, {new['master_seed']} here")
    old_values = old.get("parameters") or {}
    for name in sorted(set(old_values) | set(new["parameters"])):
        there, here = old_values.get(name, []), new["parameters"].get(name, [])
        if there != here:
            diffs.append(f"{name}: {_short(there)} there, {_short(here)} here")
    if old.get("runs") != new["runs"]:
        diffs.append(f"{old.get('runs')} runs there, {new['runs']} here")
    if not diffs and old.get("parameter_set_hash") != new["parameter_set_hash"]:
        diffs.append("the same values in a different combination of runs")
    return diffs


def _short(values: list[str], width: int = 60) -> str:
    text = "[" + ", ".join(values) + "]" if values else "(absent)"
    return text if len(text) <= width else text[: width - 4] + "...]"


def check_manifest(out_dir: Path, new: dict[str, Any], *, force: bool) -> dict[str, Any] | None:
    """Compare the folder's manifest with ``new``; refuse a mismatch unless ``force``.

    Returns the folder's manifest (None if there was none or it was unreadable and forced).
    """
    path = out_dir / MANIFEST
    if not path.exists():
        # a new experiment folder: refuse one holding another command's results or other files
        check_output_dir(out_dir, OUTPUT_KIND, force=force)
        return None
    try:
        old = read_json(path)
    except InvalidInputError as exc:
        if force:
            return None
        raise ResultsConflictError(
            f"its {MANIFEST} is unreadable ({exc.problem}); use --force to start it afresh",
            source=str(out_dir),
        ) from None
    if not isinstance(old, dict):
        old = {}
    diffs = [] if old.get("format") == RECORD_FORMAT else ["an unknown folder format"]
    diffs += manifest_differences(old, new)
    if diffs and not force:
        raise ResultsConflictError(
            "holds results of a different parameter set (" + "; ".join(diffs) + "); use "
            f"another folder, or --force to keep the matching runs and move the others to "
            f"{out_dir / STALE}/",
            source=str(out_dir),
        )
    return old


def write_manifest(out_dir: Path, manifest: dict[str, Any], old: dict[str, Any] | None) -> None:
    """Write the manifest, keeping the creation time of the folder's previous one, and mark the
    folder as an experiment's."""
    created = (old or {}).get("created") or utc_now()
    atomic_write_json(out_dir / MANIFEST, {**manifest, "created": created})
    mark_output_dir(out_dir, OUTPUT_KIND)


def scan(
    out_dir: Path, specs: Sequence[RunSpec], seeds: Sequence[int]
) -> dict[str, dict[str, Any] | None]:
    """The intact record of each spec whose seed matches (None where there is none)."""
    found: dict[str, dict[str, Any] | None] = {}
    for spec, seed in zip(specs, seeds, strict=True):
        path = record_path(out_dir, spec.key)
        record = read_record(path) if path.exists() else None
        found[spec.key] = record if record is not None and record.get("seed") == seed else None
    return found


def move_stale(out_dir: Path, keep: set[str]) -> int:
    """Move every record file whose key is not in ``keep`` to ``stale/<time>/``; count them."""
    folder = runs_dir(out_dir)
    if not folder.is_dir():
        return 0
    stale = [p for p in sorted(folder.glob("*.json")) if p.stem not in keep]
    if stale:
        (out_dir / STALE).mkdir(exist_ok=True)
        stamp = utc_now().replace(":", "").replace("+0000", "Z")
        target = Path(tempfile.mkdtemp(prefix=f"{stamp}-", dir=out_dir / STALE))
        for path in stale:
            os.replace(path, target / path.name)
    return len(stale)


def remove_temporaries(out_dir: Path) -> None:
    """Delete half-written temporary files left by a killed run (never a finished record)."""
    from uuvkit.io import remove_stale_temporaries

    folder = runs_dir(out_dir)
    if folder.is_dir():
        remove_stale_temporaries(folder)


@contextmanager
def folder_lock(out_dir: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``out_dir`` so that two runners never write into it at once.

    The lock (``flock`` on ``out_dir/.lock``) disappears with the process, even on SIGKILL.
    On a file system without locks (or without ``fcntl``) the folder is used unlocked.
    """
    try:
        import fcntl
    except ImportError:  # Windows: no advisory locks; the folder is used unlocked
        yield
        return
    fd = os.open(out_dir / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ResultsConflictError(
                "another uuvkit run is writing into this folder; wait for it or use another",
                source=str(out_dir),
            ) from None
        except OSError:
            pass  # no lock support on this file system
        yield
    finally:
        os.close(fd)
