"""The one set of value checks behind every parameter and file field in uuvkit.

Each stage raises its own error type (``SceneError``, ``VehicleError``, ``ParameterError``, ...)
with a message naming the field; the checks themselves live here once.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uuvkit.errors import InvalidInputError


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


def finite_real(value: Any, field: str | None, error: type[InvalidInputError] = InvalidInputError,
                *, mapping: str = "a table") -> float:
    """``value`` as a finite float: a real number (numpy's too), not a bool, not NaN or inf."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"must be a number, got {describe(value, mapping=mapping)}", field=field)
    number = float(value)
    if not math.isfinite(number):
        raise error(f"must be finite, got {number}", field=field)
    return number


def at_least(value: float, minimum: float, field: str | None,
             error: type[InvalidInputError] = InvalidInputError, *, strict: bool = False) -> float:
    """``value`` itself when ``>= minimum`` (``> minimum`` if ``strict``), else an error."""
    if value <= minimum if strict else value < minimum:
        raise error(f"must be {'>' if strict else '>='} {minimum:g}, got {value:g}", field=field)
    return value


def finite_vector(value: Any, length: int, field: str | None,
                  error: type[InvalidInputError] = InvalidInputError) -> NDArray[np.float64]:
    """``value`` as a float array of shape ``(length,)`` with every entry finite."""
    array = np.asarray(value, dtype=float)
    if array.shape != (length,):
        raise error(f"must have shape ({length},), got {array.shape}", field=field)
    if not np.all(np.isfinite(array)):
        raise error("must be finite", field=field)
    return array
