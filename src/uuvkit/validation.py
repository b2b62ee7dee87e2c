"""The one set of value checks behind every parameter and file field in uuvkit.

Each stage raises its own error type (``SceneError``, ``VehicleError``, ``ParameterError``, ...)
with a message naming the field: the error class is a parameter of every check, the checks
themselves live here once. The vocabulary:

* :func:`real`: a finite real number (numpy's too; not a bool), optionally within a range;
* :func:`integer`: an integer (not a bool), optionally within a range;
* :func:`vector`: a fixed-length list of finite reals, as a tuple of floats;
* :func:`finite_vector`: the same as a float array (for arrays handed to the kernels);
* :func:`choice`: one of a fixed set of values;
* :func:`check_keys`: a mapping with its required keys and no unknown one.

Messages read ``must be > 0, got -1.0``; the error names the field (``obstacles[1].radius``),
and the loaders put the file in front (:meth:`uuvkit.errors.UuvkitError.with_source`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from uuvkit.errors import InvalidInputError

T = TypeVar("T")


def describe(value: Any, *, mapping: str = "a table") -> str:
    """Short description of a value of the wrong type, for an error message.

    ``mapping`` names a dict in the words of its file format (TOML "a table", JSON "an object").
    """
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"string {value[:40]!r}"
    if isinstance(value, Mapping):
        return mapping
    if isinstance(value, list | tuple):
        return f"a list of {len(value)}"
    return type(value).__name__


def _range_text(low: float, high: float, low_open: bool, high_open: bool) -> str:
    if math.isinf(low):
        return f"{'<' if high_open else '<='} {high:g}"
    if math.isinf(high):
        return f"{'>' if low_open else '>='} {low:g}"
    return f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"


def real(value: Any, field: str | None, error: type[InvalidInputError] = InvalidInputError, *,
         low: float = -math.inf, high: float = math.inf, low_open: bool = False,
         high_open: bool = False, allow_inf: bool = False, mapping: str = "a table") -> float:
    """``value`` as a float: a real number (numpy's too), not a bool, not NaN, in the range.

    Parameters
    ----------
    low, high, low_open, high_open
        The accepted interval (closed by default; ``low_open`` makes it ``> low``).
    allow_inf
        Accept ``+-inf`` (when the range admits it): a limit that may be absent.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"must be a number, got {describe(value, mapping=mapping)}", field=field)
    number = float(value)
    if math.isnan(number) or (math.isinf(number) and not allow_inf):
        raise error(f"must be finite, got {number}", field=field)
    too_low = number <= low if low_open else number < low
    too_high = number >= high if high_open else number > high
    if too_low or too_high:
        raise error(f"must be {_range_text(low, high, low_open, high_open)}, got {number}",
                    field=field)
    return number


def finite_real(value: Any, field: str | None, error: type[InvalidInputError] = InvalidInputError,
                *, mapping: str = "a table") -> float:
    """``value`` as a finite float: :func:`real` with no range."""
    return real(value, field, error, mapping=mapping)


def at_least(value: float, minimum: float, field: str | None,
             error: type[InvalidInputError] = InvalidInputError, *, strict: bool = False) -> float:
    """``value`` itself when ``>= minimum`` (``> minimum`` if ``strict``), else an error."""
    if value <= minimum if strict else value < minimum:
        raise error(f"must be {'>' if strict else '>='} {minimum:g}, got {value:g}", field=field)
    return value


def boolean(value: Any, field: str | None,
            error: type[InvalidInputError] = InvalidInputError) -> bool:
    """``value`` when it is a bool (true or false in TOML and JSON; not 0 or 1)."""
    if not isinstance(value, bool):
        raise error(f"must be true or false, got {value!r}", field=field)
    return value


def integer(value: Any, field: str | None, error: type[InvalidInputError] = InvalidInputError,
            *, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int: an integer (numpy's too), not a bool, within ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"must be an integer, got {describe(value)}", field=field)
    number = int(value)
    if low is not None and number < low:
        raise error(f"must be >= {low}, got {number}", field=field)
    if high is not None and number > high:
        raise error(f"must be <= {high}, got {number}", field=field)
    return number


def vector(value: Any, length: int, field: str, error: type[InvalidInputError] = InvalidInputError,
           *, low: float = -math.inf) -> tuple[float, ...]:
    """``value`` (a list, tuple or 1-D array of ``length`` reals) as a tuple of finite floats,
    each ``>= low``; an entry's error names it (``center[1]``)."""
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise error(f"must be a list of {length} numbers, got shape {value.shape}",
                        field=field)
        value = value.tolist()
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence):
        raise error(f"must be a list of {length} numbers, got {describe(value)}", field=field)
    if len(value) != length:
        raise error(f"must be a list of {length} numbers, got {len(value)}", field=field)
    return tuple(real(item, f"{field}[{i}]", error, low=low) for i, item in enumerate(value))


def finite_vector(value: Any, length: int, field: str | None,
                  error: type[InvalidInputError] = InvalidInputError) -> NDArray[np.float64]:
    """``value`` as a float array of shape ``(length,)`` with every entry finite."""
    array = np.asarray(value, dtype=float)
    if array.shape != (length,):
        raise error(f"must have shape ({length},), got {array.shape}", field=field)
    if not np.all(np.isfinite(array)):
        raise error("must be finite", field=field)
    return array


def choice(value: T, options: Iterable[T], field: str | None,
           error: type[InvalidInputError] = InvalidInputError) -> T:
    """``value`` itself when it is one of ``options``, else an error listing them."""
    allowed = tuple(options)
    if isinstance(value, bool) or value not in allowed:
        raise error(f"must be one of {', '.join(map(str, allowed))}, got {value!r}", field=field)
    return value


def check_keys(data: Any, required: Iterable[str], optional: Iterable[str] = (), *,
               error: type[InvalidInputError] = InvalidInputError, prefix: str = "",
               what: str = "it") -> dict[str, Any]:
    """A copy of ``data`` after checking it is a mapping with every required key and no other.

    Parameters
    ----------
    required, optional
        The keys, in the order the message lists them.
    prefix
        Dotted field in front of a key in the error (``bounds`` gives ``bounds.min``).
    what
        How the message names the table (``"a sphere"``, ``"a thruster"``).
    """
    if not isinstance(data, Mapping):
        raise error(f"must be a table, got {describe(data)}", field=prefix or None)
    required = tuple(required)
    allowed = required + tuple(k for k in optional if k not in required)
    for key in data:
        if key not in allowed:
            raise error(f"unknown field; {what} takes {', '.join(allowed)}",
                        field=f"{prefix}.{key}" if prefix else str(key))
    for key in required:
        if key not in data:
            raise error(f"missing; {what} needs {', '.join(required)}",
                        field=f"{prefix}.{key}" if prefix else key)
    return dict(data)


def format_version(data: dict[str, Any], supported: int, source: str | None,
                   error: type[InvalidInputError] = InvalidInputError) -> int:
    """The ``version`` of a uuvkit document: absent (read as 1, as hand-written files are) or
    an integer from 1 to ``supported``. A later version is refused, not read as if it were
    this one (its fields may mean something else)."""
    version = data.get("version", 1)
    if isinstance(version, bool) or not isinstance(version, int) or not (
            1 <= version <= supported):
        raise error(f"this uuvkit reads versions 1 to {supported}, got {version!r}; a newer "
                    "uuvkit wrote it?", source=source, field="version")
    return version


def renamed_keyword(value: Any, old: Any, function: str, *, name: str = "vehicle",
                    old_name: str = "model",
                    error: type[InvalidInputError] = InvalidInputError) -> Any:
    """``value`` of the keyword ``name``, or the value given under its old name ``old_name``
    with a :class:`DeprecationWarning` (kept one release: docs/simulation.md). Both given is
    refused (which one was meant?)."""
    if old is None:
        return value
    import warnings

    warnings.warn(f"{function}({old_name}=) is deprecated: use {name}= (one name for it across "
                  "uuvkit)",
                  DeprecationWarning, stacklevel=3)
    if value is not None:
        raise error(f"give {name}= only ({old_name}= is its deprecated name)", field=old_name)
    return old
