"""Atomic file output and safe input parsing shared by every stage.

Everything uuvkit writes goes through :func:`atomic_write_bytes` (or its text/JSON wrappers):
the data is written to a temporary file in the same folder, flushed to disk, then renamed over
the target, so a crash or Ctrl-C never leaves a half-written file under the final name.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import tomllib
from collections.abc import Callable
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


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, *, fsync: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + fsync + rename).

    ``fsync=False`` skips the flush to disk (about 4-15 ms): the rename still makes the write
    atomic against a killed process, but not durable across an OS crash; use it only for files
    whose readers detect damage themselves (the experiment runner's checksummed records).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; results are shared like any file
    try:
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
    text = json.dumps(_finite(json.loads(json.dumps(obj, default=_json_default))), indent=indent)
    return atomic_write_text(path, text + "\n", fsync=fsync)


def write_figure(fig: Any, path: str | os.PathLike[str], **savefig_kwargs: Any) -> Path:
    """Save a matplotlib figure atomically (format taken from the file ending)."""
    import io as _io

    buf = _io.BytesIO()
    target = Path(path)
    fig.savefig(buf, format=target.suffix.lstrip(".") or "png", **savefig_kwargs)
    return atomic_write_bytes(target, buf.getvalue())


def _read_bytes(path: str | os.PathLike[str]) -> bytes:
    p = Path(path)
    try:
        size = p.stat().st_size
    except FileNotFoundError:
        raise InvalidInputError("file not found", source=str(p)) from None
    except OSError as exc:
        raise InvalidInputError(f"cannot read: {exc.strerror}", source=str(p)) from None
    if p.is_dir():
        raise InvalidInputError("is a folder, not a file", source=str(p))
    if size > MAX_INPUT_BYTES:
        raise InvalidInputError(
            f"file is {size} bytes, more than the {MAX_INPUT_BYTES} uuvkit reads", source=str(p)
        )
    return p.read_bytes()


def _decode(data: bytes, source: str) -> str:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidInputError(
            f"not UTF-8 text (byte {exc.start}); is it a binary file?", source=source
        ) from None
    if "\x00" in text:
        raise InvalidInputError("contains a NUL byte; is it a binary file?", source=source)
    return text


def read_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Parse a TOML file safely (data only), with a one-line error for any problem."""
    source = str(path)
    text = _decode(_read_bytes(path), source)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidInputError(f"malformed TOML: {exc}", source=source) from None


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not allowed in uuvkit JSON")


def read_json(path: str | os.PathLike[str]) -> Any:
    """Parse a JSON file safely; NaN/Infinity literals and duplicated keys are refused."""
    source = str(path)
    text = _decode(_read_bytes(path), source)

    def no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in pairs:
            if key in out:
                raise ValueError(f"duplicated key {key!r}")
            out[key] = value
        return out

    try:
        return json.loads(text, object_pairs_hook=no_duplicates, parse_constant=_reject_constant)
    except (json.JSONDecodeError, ValueError, RecursionError) as exc:
        raise InvalidInputError(f"malformed JSON: {exc}", source=source) from None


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
