"""Atomic file output and safe input parsing shared by every stage.

Everything uuvkit writes goes through :func:`atomic_write_bytes` (or its text/JSON wrappers):
the data is written to a temporary file in the same folder, flushed to disk, then renamed over
the target, so a crash or Ctrl-C never leaves a half-written file under the final name.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
import tempfile
import tomllib
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from uuvkit.errors import InvalidInputError


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()

#: Largest input file uuvkit reads (bytes); larger ones are refused rather than parsed.
MAX_INPUT_BYTES = 16 * 1024 * 1024
#: Largest result file (``path.json``, ``track.json``) uuvkit reads back. What ``plan`` writes
#: is bounded by its dense samples (``uuvkit.planning.result.MAX_DENSE_SAMPLES`` of at most
#: ``SAMPLE_JSON_BYTES`` each): a 5 km robust plan is 18 MB, any path at most about 27 MB, so
#: every command reads what another wrote (tests check the bound and a long path's round
#: trip). The margin is for track.json's trajectories and hand-made files.
MAX_RESULT_BYTES = 128 * 1024 * 1024
#: Largest TOML file (scene, vehicle) uuvkit reads: a 10 000-obstacle scene is about 1 MB, and
#: a larger file is refused at once instead of after seconds of parsing.
MAX_TOML_BYTES = 2 * 1024 * 1024
#: Deepest nesting of lists/tables accepted in an input file (uuvkit's own files use <= 4).
MAX_NESTING = 64
_INT_MIN, _INT_MAX = -(2**63), 2**63 - 1
_FLOATS = {float}
#: Ending of the temporary files of :func:`atomic_write_bytes`, named
#: ``.<name>.<pid>.<random>.uuvkit.tmp``: the writer's process id says whether it is still
#: running (its file is then not stale), and the ending tells uuvkit's files from a user's.
TEMP_SUFFIX = ".uuvkit.tmp"
_TEMPORARY = re.compile(r"^\..+\.(?P<pid>[0-9]+)\.[A-Za-z0-9_]+\.uuvkit\.tmp$")
_SURROGATE = re.compile("[\ud800-\udfff]")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, *, fsync: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + fsync + rename).

    ``fsync=False`` skips the flush to disk (about 4-15 ms): the rename still makes the write
    atomic against a killed process, but not durable across an OS crash; use it only for files
    whose readers detect damage themselves (the experiment runner's checksummed records).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}.", suffix=TEMP_SUFFIX,
                               dir=target.parent)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; results are shared like any file
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            if fsync:
                os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str, *, fsync: bool = True) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"), fsync=fsync)


def atomic_write_folder(path: str | os.PathLike[str], fill: Callable[[Path], None]) -> Path:
    """Make the folder ``path`` atomically: ``fill(staged)`` writes the folder ``staged`` (not
    existing yet, of the same name, inside a temporary folder beside the target), and only a
    completely written folder is renamed to ``path`` (replacing an older one, which is then
    deleted). A crash, a full disk or an exception leaves the old folder, or none, never a
    partial one (a ROS 2 bag without its ``metadata.yaml``)."""
    import shutil

    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}.",
                                    suffix=TEMP_SUFFIX, dir=target.parent))
    old: Path | None = None
    try:
        fill(scratch / target.name)
        if target.exists() or target.is_symlink():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}.",
                                        suffix=TEMP_SUFFIX, dir=target.parent))
            os.rmdir(old)
            os.replace(target, old)
        os.replace(scratch / target.name, target)
        os.rmdir(scratch)
    except BaseException:
        shutil.rmtree(scratch, ignore_errors=True)
        if old is not None and not target.exists():
            os.replace(old, target)  # put the previous folder back
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True) if old.is_dir() else old.unlink()
    return target


def atomic_write_netcdf(path: str | os.PathLike[str], dataset: Any,
                        encoding: dict[str, Any] | None = None) -> Path:
    """Write an xarray ``dataset`` to ``path`` as NetCDF-4 atomically.

    The netCDF4 engine writes only to a path, so the file is made in a scratch folder and its
    bytes are then written by :func:`atomic_write_bytes`.
    """
    with tempfile.TemporaryDirectory() as scratch:
        staged = Path(scratch) / "data.nc"
        dataset.to_netcdf(staged, engine="netcdf4", encoding=encoding)
        return atomic_write_bytes(path, staged.read_bytes())


def _json_default(obj: Any) -> Any:
    # numpy scalars and arrays, without importing numpy here
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if hasattr(obj, "item"):
        return obj.item()
    raise TypeError(f"cannot write {type(obj).__name__} to JSON")


def _finite(obj: Any) -> Any:
    """Replace non-finite floats by None: JSON has no NaN, and a silent NaN is a lie."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    return obj


def atomic_write_json(
    path: str | os.PathLike[str], obj: Any, *, indent: int | None = 2, fsync: bool = True
) -> Path:
    """Write ``obj`` as JSON atomically; numpy values become lists, NaN/inf become null."""
    compact = json.dumps(obj, default=_json_default)
    if "NaN" in compact or "Infinity" in compact:  # a non-finite float (or such a string)
        text = json.dumps(_finite(json.loads(compact)), indent=indent)
    else:  # nothing to replace: skip the round trip (a third of the time of a track.json)
        text = compact if indent is None else json.dumps(obj, default=_json_default,
                                                         indent=indent)
    return atomic_write_text(path, text + "\n", fsync=fsync)


def csv_text(header: Sequence[str], rows: Iterable[Sequence[float]]) -> str:
    """CSV text: the header line, then one line per row, each number written exactly (``repr``,
    the shortest text that reads back as the same float); ends with a newline.

    Pass a numpy table as ``table.tolist()``: Python floats, formatted without a per-value
    conversion (a 5,600 x 27 trajectory in about a quarter of the time).
    """
    lines = [",".join(header)]
    lines.extend(",".join(map(repr, row)) for row in rows)
    return "\n".join(lines) + "\n"


def write_figure(fig: Any, path: str | os.PathLike[str], **savefig_kwargs: Any) -> Path:
    """Save a matplotlib figure atomically (format taken from the file ending)."""
    import io as _io

    buf = _io.BytesIO()
    target = Path(path)
    fig.savefig(buf, format=target.suffix.lstrip(".") or "png", **savefig_kwargs)
    return atomic_write_bytes(target, buf.getvalue())


def read_bytes(path: str | os.PathLike[str], *, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``, or a one-line InvalidInputError.

    Only regular files are read: a FIFO would block forever and ``/dev/zero`` never ends. The
    size is checked before reading and again while reading (a file may grow in between).
    """
    p = Path(path)
    source = str(p)
    try:
        info = p.stat()
    except FileNotFoundError:
        raise InvalidInputError("file not found", source=source) from None
    except OSError as exc:
        raise InvalidInputError(f"cannot read: {exc.strerror or exc}", source=source) from None
    if stat.S_ISDIR(info.st_mode):
        raise InvalidInputError("is a folder, not a file", source=source)
    if not stat.S_ISREG(info.st_mode):
        raise InvalidInputError("is not a regular file (a device, pipe or socket)", source=source)
    too_big = f"more than the {max_bytes} bytes uuvkit reads from such a file"
    if info.st_size > max_bytes:
        raise InvalidInputError(f"file is {info.st_size} bytes, {too_big}", source=source)
    try:
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InvalidInputError(f"cannot read: {exc.strerror or exc}", source=source) from None
    if len(data) > max_bytes:
        raise InvalidInputError(f"file grew to {too_big}", source=source)
    return data


def decode_text(data: bytes, source: str) -> str:
    """``data`` as UTF-8 text without NUL bytes, or an InvalidInputError naming ``source``.

    A UTF-8 byte-order mark (as some Windows editors write) is dropped; UTF-16 is named.
    """
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise InvalidInputError("not UTF-8 but UTF-16 text (byte-order mark); save it as UTF-8",
                                source=source)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InvalidInputError(
            f"not UTF-8 text (byte {exc.start}); is it a binary file?", source=source
        ) from None
    if "\x00" in text:
        raise InvalidInputError("contains a NUL byte; is it a binary file?", source=source)
    return text


def read_text(path: str | os.PathLike[str], *, max_bytes: int = MAX_INPUT_BYTES) -> str:
    """A UTF-8 text file of at most ``max_bytes`` (see :func:`read_bytes`, :func:`decode_text`)."""
    return decode_text(read_bytes(path, max_bytes=max_bytes), str(path))


def _field_name(path: tuple[str | int, ...]) -> str | None:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out or None


def check_data(obj: Any, source: str, *, max_depth: int = MAX_NESTING,
               finite: bool = False) -> Any:
    """Refuse parsed data that downstream code could not handle safely; return ``obj``.

    Checked without recursion (so that no nesting can exhaust the stack): nesting deeper than
    ``max_depth`` lists/tables, integers outside the 64-bit range (TOML's; larger ones overflow
    ``float``; in a long table of numbers, only those beyond the float range), strings holding
    lone UTF-16 surrogates (JSON's ``"\\ud800"``, which cannot even be printed) and, with
    ``finite``, numbers that are not finite (JSON's ``1e999`` overflows to infinity). Numbers,
    the bulk of a path's 10^5 knots, are looked at where they stand (a table of them by
    numpy); only containers go on the stack.
    """
    if not isinstance(obj, dict | list):
        _check_leaf(obj, source, (), finite)
        return obj
    stack: list[tuple[Any, int, tuple[str | int, ...]]] = [(obj, 0, ())]
    while stack:
        value, depth, path = stack.pop()
        items: Any = value.items() if isinstance(value, dict) else enumerate(value)
        if depth >= max_depth:
            raise InvalidInputError(f"nested more than {max_depth} levels deep", source=source,
                                    field=_field_name(path))
        for key, item in items:
            if isinstance(key, str):
                _check_string(key, source, path)
            if isinstance(item, dict | list):
                if not (depth + 2 < max_depth and _float_rows(item, finite)) and not (
                        depth + 1 < max_depth and _plain_floats(item, finite)):
                    stack.append((item, depth + 1, (*path, key)))
            elif not isinstance(item, float) or (finite and item - item != 0.0):
                _check_leaf(item, source, (*path, key), finite)  # (inf - inf is NaN)
    return obj


def _plain_floats(value: list[Any] | dict[str, Any], finite: bool) -> bool:
    """Whether ``value`` is a list of floats only (finite ones, with ``finite``), looked at in C
    (a point's coordinates: 10^5 of them in a survey's path.json; a finite sum: all finite)."""
    return (type(value) is list and set(map(type, value)) == _FLOATS
            and (not finite or math.isfinite(sum(value))))


def _float_rows(value: list[Any] | dict[str, Any], finite: bool) -> bool:
    """Whether ``value`` is a long list of rows of numbers (a path's knots or samples), looked
    at by numpy: such a table comes out as one float64 2-D array (an integer in it taken as
    the float it is: only one beyond the float range fails), while strings, None, deeper
    lists or ragged rows come out otherwise (or fail) and are walked."""
    if type(value) is not list or len(value) < 64 or type(value[0]) is not list:
        return False
    import numpy as np

    try:
        table = np.array(value)
    except (ValueError, OverflowError):
        return False
    if table.dtype != np.float64 or table.ndim != 2:
        return False
    return not finite or bool(np.isfinite(table).all())


def _check_leaf(value: Any, source: str, path: tuple[str | int, ...], finite: bool) -> None:
    if finite and isinstance(value, float) and not math.isfinite(value):
        raise InvalidInputError(f"malformed JSON: a number out of the floating-point range "
                                f"(read as {value})",
                                source=source, field=_field_name(path))
    if isinstance(value, int) and not isinstance(value, bool) and not (
            _INT_MIN <= value <= _INT_MAX):
        raise InvalidInputError("integer out of the 64-bit range", source=source,
                                field=_field_name(path))
    if isinstance(value, str):
        _check_string(value, source, path)


def _check_string(text: str, source: str, path: tuple[str | int, ...]) -> None:
    if _SURROGATE.search(text):
        raise InvalidInputError("holds a lone UTF-16 surrogate (an invalid \\u escape)",
                                source=source, field=_field_name(path))


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text safely (data only); any problem is an InvalidInputError naming ``source``.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidInputError(f"malformed TOML: {exc}", source=source) from None
    except RecursionError:
        raise InvalidInputError(f"malformed TOML: nested more than {MAX_NESTING} levels deep",
                                source=source) from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise InvalidInputError(f"malformed TOML: {exc}", source=source) from None
    return check_data(data, source)


def read_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Parse a TOML file safely (data only), with a one-line error for any problem.

    Files over :data:`MAX_TOML_BYTES` are refused unread (scenes and vehicles are small, and
    ``tomllib`` parses about 1 MB/s).
    """
    return parse_toml(read_text(path, max_bytes=MAX_TOML_BYTES), str(path))


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not allowed in uuvkit JSON")


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"duplicated key {key[:80]!r}")
        out[key] = value
    return out


def parse_json(text: str, source: str) -> Any:
    """Parse JSON text safely: NaN/Infinity literals, numbers that overflow to infinity,
    duplicated keys and the problems of :func:`check_data` are refused, naming ``source``."""
    try:
        # floats parsed by json's C scanner (a Python hook per number took 0.2 s on a
        # survey path): an overflow to infinity is refused by check_data, naming the field
        data = json.loads(text, object_pairs_hook=_no_duplicates,
                          parse_constant=_reject_constant)
    except RecursionError:
        raise InvalidInputError(f"malformed JSON: nested more than {MAX_NESTING} levels deep",
                                source=source) from None
    except (json.JSONDecodeError, ValueError) as exc:
        raise InvalidInputError(f"malformed JSON: {exc}", source=source) from None
    return check_data(data, source, finite=True)


def read_json(path: str | os.PathLike[str], *, max_bytes: int = MAX_INPUT_BYTES) -> Any:
    """Parse a JSON file safely (see :func:`parse_json`); at most ``max_bytes``
    (:data:`MAX_INPUT_BYTES`; :data:`MAX_RESULT_BYTES` for uuvkit's own results)."""
    return parse_json(read_text(path, max_bytes=max_bytes), str(path))


def load_with_source(
    path: str | os.PathLike[str], parse: Callable[[dict[str, Any]], Any]
) -> Any:
    """Read a TOML file and build an object from it, naming the file in any error."""
    from uuvkit.errors import UuvkitError

    data = read_toml(path)
    try:
        return parse(data)
    except UuvkitError as exc:
        raise exc.with_source(str(path)) from None


#: The marker file that says which kind of uuvkit result an output folder holds (every writer
#: of a folder marks it: the commands, and the experiment runner with kind "experiment").
OUTPUT_MARKER = ".uuvkit-output.json"
OUTPUT_FORMAT = "uuvkit.output"
#: Entries an output folder may hold besides results without being "other files".
_HOUSEKEEPING = frozenset({OUTPUT_MARKER, ".lock", ".DS_Store"})


def _is_temporary(name: str) -> bool:
    """A temporary file of :func:`atomic_write_bytes` (``.<name>.<pid>.<random>.uuvkit.tmp``);
    a user's own ``.backup.tmp`` is not one."""
    return _TEMPORARY.match(name) is not None


def _writer_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # a process of another user: alive
        return True
    return True


def remove_stale_temporaries(folder: Path) -> None:
    """Delete the temporary files of :func:`atomic_write_bytes` whose writer has died (a
    killed run). Nothing else is touched: not a user's ``.x.tmp``, not the temporary file of
    another uuvkit process writing into the same folder right now."""
    for entry in folder.iterdir():
        found = _TEMPORARY.match(entry.name)
        if found is None or int(found["pid"]) == os.getpid() or _writer_alive(int(found["pid"])):
            continue
        if entry.is_symlink():
            continue
        if entry.is_dir():  # a folder of atomic_write_folder
            import shutil

            shutil.rmtree(entry, ignore_errors=True)
        elif entry.is_file():
            entry.unlink(missing_ok=True)


def check_output_dir(out: str | os.PathLike[str], kind: str, *, force: bool = False) -> None:
    """Refuse an output folder that holds something other than ``kind`` results (read-only).

    Accepted: a folder that does not exist yet, an empty one, or one whose
    :data:`OUTPUT_MARKER` names ``kind`` (rerunning a command into its own folder). Refused
    with :class:`~uuvkit.errors.ResultsConflictError`, unless ``force``: a folder marked with
    another kind (an experiment runner's folder is marked "experiment"), or a folder of other
    files. A path that is a
    file is always refused (:class:`~uuvkit.errors.InvalidInputError`).
    """
    from uuvkit.errors import ResultsConflictError

    folder = Path(out)
    source = str(folder)
    check_writable(folder)
    if not folder.exists():
        return
    hint = f"use another --out folder, or --force to write {kind} results into it anyway"
    marker = folder / OUTPUT_MARKER
    problem: str | None = None
    if marker.exists():
        try:
            held = read_json(marker)
        except InvalidInputError as exc:
            held, problem = None, f"its {OUTPUT_MARKER} is unreadable ({exc.problem})"
        if problem is None:
            there = held.get("kind") if isinstance(held, dict) else None
            if not isinstance(held, dict) or held.get("format") != OUTPUT_FORMAT or not isinstance(
                    there, str):
                problem = f"its {OUTPUT_MARKER} is not a uuvkit output marker"
            elif there != kind:
                problem = f"holds uuvkit {there} results, not {kind} results"
    else:
        others = sorted(e.name for e in folder.iterdir()
                        if e.name not in _HOUSEKEEPING and not _is_temporary(e.name))
        if others:
            shown = ", ".join(others[:3]) + (f" and {len(others) - 3} more" if len(others) > 3
                                             else "")
            problem = f"holds other files ({shown}) that uuvkit did not write"
    if problem is not None and not force:
        raise ResultsConflictError(f"{problem}; {hint}", source=source)


def check_writable(folder: Path) -> None:
    """Refuse an output folder that could not be written, before any work is done: a path
    that is (or is below) a file, or a folder (or, when it does not exist yet, the nearest
    folder above it) that this process may not write to (permissions, a read-only disk)."""
    source = str(folder)
    existing = folder
    while not existing.exists() and existing != existing.parent:
        if existing.is_symlink():  # a dangling link: mkdir would fail on it
            raise InvalidInputError("is a broken symbolic link", source=source)
        existing = existing.parent
    if not existing.is_dir():
        where = "is a file" if existing == folder else f"is below the file {existing}"
        raise InvalidInputError(f"{where}; --out must be a folder", source=source)
    try:  # a real probe: os.access ignores read-only mounts for some callers (root)
        fd, probe = tempfile.mkstemp(prefix=f".probe.{os.getpid()}.", suffix=TEMP_SUFFIX,
                                     dir=existing)
    except OSError as exc:
        raise InvalidInputError(f"cannot write into {existing}: {exc.strerror or exc}",
                                source=source) from None
    os.close(fd)
    os.unlink(probe)


def prepare_output_dir(out: str | os.PathLike[str], kind: str, force: bool = False) -> Path:
    """Claim ``out`` for ``kind`` results: check it (:func:`check_output_dir`), create it,
    delete temporaries a killed writer left there, and write the :data:`OUTPUT_MARKER`.

    Call it once the inputs are validated, just before the first result is written, so that a
    refused input leaves no folder behind.

    Returns
    -------
    Path
        The folder.
    """
    check_output_dir(out, kind, force=force)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(folder)
    return mark_output_dir(folder, kind)


def mark_output_dir(out: str | os.PathLike[str], kind: str) -> Path:
    """Write the :data:`OUTPUT_MARKER` saying ``out`` holds ``kind`` results (no checks: see
    :func:`prepare_output_dir`); returns the folder."""
    folder = Path(out)
    atomic_write_json(folder / OUTPUT_MARKER, {"format": OUTPUT_FORMAT, "version": 1,
                                                "kind": kind})
    return folder
