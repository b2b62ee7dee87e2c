"""Run identities, seeds, and the checksummed run records of an experiment folder.

A run is identified by its experiment name, its parameters (a JSON-able dict) and its index
(the repetition number among runs with the same parameters). Its *key* is a stable hash of
those three, so the same run has the same key, the same seed and the same record file whatever
the order in which runs are listed or executed::

    out_dir/
      experiment.json        the folder's manifest (experiment, master seed, parameter-set hash)
      runs/<key>.json        one record per finished run (ok or failed), with its own checksum

Records are plain JSON; :func:`load_records` reads them back (skipping damaged ones) and
:func:`records_table` flattens them into rows for CSV tables.
"""

from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import io as _stdio
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.io import _finite, _json_default, read_json

#: Version of the record and manifest layout written by this module.
RECORD_FORMAT = 1

#: Hex digits of the sha256 kept in a run key (128 bits: no collision in any real sweep).
KEY_LENGTH = 32

#: Record fields that differ between otherwise identical runs (when, where, how long);
#: tables compared for determinism leave them out.
VOLATILE_FIELDS = ("wall_time_s", "finished", "host", "pid", "uuvkit_version")

#: Largest seed handed to a run function: 63 bits, so it fits a signed 64-bit integer
#: (numba kernels, C code) as well as ``numpy.random.default_rng``.
SEED_BITS = 63


# --------------------------------------------------------------------------- canonical JSON


def to_json_value(obj: Any, *, what: str = "value", allow_nan: bool = True) -> Any:
    """Return ``obj`` as plain JSON data (dicts, lists, str, int, float, bool, None).

    numpy scalars and arrays become numbers and lists and tuples become lists. Non-finite
    floats become None (JSON has no NaN) if ``allow_nan``, else they are refused. Anything
    else raises :class:`ParameterError` naming ``what``.
    """
    try:
        text = json.dumps(obj, default=_json_default, allow_nan=allow_nan)
    except (TypeError, ValueError) as exc:
        problem = str(exc) if allow_nan or "JSON compliant" not in str(exc) else "NaN or inf"
        raise ParameterError(
            f"must be JSON data (dicts, lists, finite numbers, text): {problem}", field=what
        ) from None
    return _finite(json.loads(text))


def canonical_json(obj: Any) -> str:
    """The one text of JSON data used for hashing: sorted keys, no spaces, no NaN."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def sha256_hex(text: str) -> str:
    """sha256 of UTF-8 ``text``, as 64 hex digits."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def utc_now() -> str:
    """The current UTC time, ISO 8601 to the second."""
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()


def params_hash(params: Mapping[str, Any]) -> str:
    """Hash of a run's parameters alone (64 hex digits)."""
    return sha256_hex(canonical_json(params))


# --------------------------------------------------------------------------- run identity


@dataclass(frozen=True, eq=False)
class RunSpec:
    """One run of an experiment.

    Parameters
    ----------
    experiment
        The experiment's name (``"table6"``).
    params
        The run's parameters, JSON data with text keys. A normalised copy is kept (tuples
        become lists, numpy values plain numbers); the caller's dict is not touched.
    index
        Repetition number (>= 0) distinguishing runs with the same parameters.
    """

    experiment: str
    params: dict[str, Any]
    index: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.experiment, str) or not self.experiment.strip():
            raise ParameterError(f"must be a non-empty name, got {self.experiment!r}",
                                 field="experiment")
        if not isinstance(self.params, Mapping):
            raise ParameterError(f"must be a dict, got {type(self.params).__name__}",
                                 field="params")
        bad = [k for k in self.params if not isinstance(k, str)]
        if bad:
            raise ParameterError(f"keys must be text, got {bad[0]!r}", field="params")
        if isinstance(self.index, bool) or not isinstance(self.index, int) or self.index < 0:
            raise ParameterError(f"must be an integer >= 0, got {self.index!r}", field="index")
        normal = to_json_value(dict(self.params), what="params", allow_nan=False)
        object.__setattr__(self, "params", normal)

    @cached_property
    def key(self) -> str:
        """Stable identity: sha256 of canonical JSON of experiment, params and index."""
        identity = {"experiment": self.experiment, "params": self.params, "index": self.index}
        return sha256_hex(canonical_json(identity))[:KEY_LENGTH]

    def seed(self, master_seed: int) -> int:
        """The run's seed, derived from ``master_seed`` and the run's key alone."""
        return derive_seed(master_seed, self.key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, RunSpec) and other.key == self.key

    def __hash__(self) -> int:
        return hash(self.key)


def make_specs(
    experiment: str, params_list: Iterable[Mapping[str, Any]], *, repeats: int = 1
) -> list[RunSpec]:
    """Runs for every parameter set in ``params_list``, each repeated ``repeats`` times.

    The order is parameter set by parameter set, index 0 .. repeats-1 within each; the same
    parameter set listed twice would give the same runs twice and is refused by the runner.
    """
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ParameterError(f"must be an integer >= 1, got {repeats!r}", field="repeats")
    return [RunSpec(experiment, dict(p), i) for p in params_list for i in range(repeats)]


def derive_seed(master_seed: int, key: str) -> int:
    """Seed of the run with ``key``: ``SeedSequence(master_seed, spawn_key=<key words>)``.

    The spawn key is the run key read as four 32-bit words, so the seed depends on the run's
    identity only, never on how many workers there are or in what order runs finish.
    """
    import numpy as np

    check_master_seed(master_seed)
    words = tuple(int(key[i:i + 8], 16) for i in range(0, KEY_LENGTH, 8))
    sequence = np.random.SeedSequence(master_seed, spawn_key=words)
    return int(sequence.generate_state(1, dtype=np.uint64)[0]) >> (64 - SEED_BITS)


def check_master_seed(master_seed: int) -> None:
    """Refuse a master seed that is not an integer >= 0."""
    if isinstance(master_seed, bool) or not isinstance(master_seed, int) or master_seed < 0:
        raise ParameterError(f"must be an integer >= 0, got {master_seed!r}",
                             field="master_seed")


# --------------------------------------------------------------------------- records


def seal(record: Mapping[str, Any]) -> dict[str, Any]:
    """Return ``record`` as JSON data with its ``checksum`` (sha256 of the rest) added."""
    body = to_json_value({k: v for k, v in record.items() if k != "checksum"}, what="record")
    body["checksum"] = sha256_hex(canonical_json(body))
    return body


def is_sealed(record: Any) -> bool:
    """True if ``record`` is a dict whose checksum matches its content."""
    if not isinstance(record, dict) or not isinstance(record.get("checksum"), str):
        return False
    body = {k: v for k, v in record.items() if k != "checksum"}
    try:
        return sha256_hex(canonical_json(body)) == record["checksum"]
    except ValueError:
        return False


def runs_dir(out_dir: str | Path) -> Path:
    """The folder holding one record per run."""
    return Path(out_dir) / "runs"


def record_path(out_dir: str | Path, key: str) -> Path:
    """Where the record of the run with ``key`` lives."""
    return runs_dir(out_dir) / f"{key}.json"


def read_record(path: Path) -> dict[str, Any] | None:
    """The record at ``path``, or None if it is missing, truncated, corrupt or tampered with.

    Besides the checksum, the file name must be the key recomputed from the record's own
    experiment, params and index, so a record copied under another name is not trusted.
    """
    try:
        record = read_json(path)
    except InvalidInputError:
        return None
    if not is_sealed(record) or record.get("format") != RECORD_FORMAT:
        return None
    try:
        spec = RunSpec(record["experiment"], record["params"], record["index"])
    except (KeyError, ParameterError):
        return None
    if spec.key != record.get("key") or path.stem != spec.key:
        return None
    return record


def is_current(record: Mapping[str, Any] | None, spec: RunSpec, seed: int) -> bool:
    """True if ``record`` is a finished, successful run of ``spec`` with ``seed``."""
    return (
        record is not None
        and record.get("key") == spec.key
        and record.get("seed") == seed
        and record.get("status") == "ok"
    )


def load_records(
    out_dir: str | Path, experiment: str | None = None, *, include_failed: bool = True
) -> list[dict[str, Any]]:
    """Every intact record in ``out_dir`` (damaged ones are left out).

    Records come in the order of the runs in the folder's manifest (the order of the last
    command that ran into it), then any others sorted by key.

    Parameters
    ----------
    out_dir
        An experiment folder written by :func:`uuvkit.experiments.run_experiment`.
    experiment
        Keep only records of this experiment.
    include_failed
        Keep records of runs that raised (``status == "failed"``).

    Returns
    -------
    list of dict
        The records (each a run's parameters, result, status and provenance), in that order.
    """
    folder = runs_dir(out_dir)
    if not folder.is_dir():
        return []
    records = {}
    for path in sorted(folder.glob("*.json")):
        record = read_record(path)
        if record is None:
            continue
        if experiment is not None and record["experiment"] != experiment:
            continue
        if not include_failed and record["status"] != "ok":
            continue
        records[record["key"]] = record
    order = manifest_order(out_dir)
    rank = {key: i for i, key in enumerate(order)}
    return sorted(records.values(), key=lambda r: (rank.get(r["key"], len(rank)), r["key"]))


def manifest_order(out_dir: str | Path) -> list[str]:
    """Run keys in the order the folder's manifest lists them (empty if there is none)."""
    path = Path(out_dir) / "experiment.json"
    if not path.is_file():
        return []
    try:
        manifest = read_json(path)
    except InvalidInputError:
        return []
    keys = manifest.get("keys") if isinstance(manifest, dict) else None
    return [k for k in keys if isinstance(k, str)] if isinstance(keys, list) else []


# --------------------------------------------------------------------------- tables

_META_COLUMNS = ("experiment", "index", "key", "seed", "status", "error")


def records_table(
    records: Sequence[Mapping[str, Any]],
    *,
    volatile: bool = True,
    lists: bool = False,
) -> list[dict[str, Any]]:
    """Flatten records into table rows (one dict per record, columns in first-seen order).

    Columns: ``experiment, index, key, seed, status, error``, then the parameters, then the
    result, then (if ``volatile``) the timing and provenance fields of :data:`VOLATILE_FIELDS`.
    Nested dicts become dotted columns (``vehicle.mass``). A result column whose name is
    already taken by a meta or parameter column is prefixed ``result.``.

    Parameters
    ----------
    records
        Records as returned by the runner or :func:`load_records`.
    volatile
        Include wall time, finish time, host, process and version (set False to compare
        tables for determinism).
    lists
        Include list values as JSON text (otherwise list-valued fields are left out, e.g. a
        convergence history that belongs in its own file).

    Returns
    -------
    list of dict
        One row per record, column name -> value (the columns that record has).
    """
    rows = []
    for record in records:
        row: dict[str, Any] = {name: record.get(name) for name in _META_COLUMNS}
        _flatten(record.get("params") or {}, "", row, lists)
        result_cols: dict[str, Any] = {}
        _flatten(record.get("result") or {}, "", result_cols, lists)
        for name, value in result_cols.items():
            row[f"result.{name}" if name in row else name] = value
        if volatile:
            for name in VOLATILE_FIELDS:
                row[name] = record.get(name)
        rows.append(row)
    return rows


def _flatten(data: Mapping[str, Any], prefix: str, out: dict[str, Any], lists: bool) -> None:
    for name, value in data.items():
        column = f"{prefix}{name}"
        if isinstance(value, Mapping):
            _flatten(value, f"{column}.", out, lists)
        elif isinstance(value, list):
            if lists:
                out[column] = json.dumps(value, separators=(",", ":"))
        else:
            out[column] = value


def table_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    """Rows as CSV text: the union of their columns in first-seen order, blanks for missing.

    Floats are written with ``repr`` (shortest text that reads back to the same number), so
    two runs with equal numbers give byte-identical files.
    """
    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    buffer = _stdio.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in columns])
    return buffer.getvalue()


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)
