"""Validation of scene fields: one place that turns user values into floats and 3-vectors.

Every check raises :class:`uuvkit.errors.SceneError` naming the field it was given, so that an
obstacle can say ``radius: must be > 0, got -1.0`` and the scene loader can put
``obstacles[1].`` in front (:meth:`uuvkit.errors.UuvkitError.with_prefix`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from uuvkit import validation
from uuvkit.errors import SceneError

Vector3 = tuple[float, float, float]


def describe(value: Any) -> str:
    """Short description of a value of the wrong type, for an error message."""
    return validation.describe(value)


def as_float(value: Any, field: str) -> float:
    """A finite real number (int or float, not bool) as ``float``."""
    return validation.real(value, field, SceneError)


def positive(value: Any, field: str) -> float:
    """A finite number > 0."""
    return validation.real(value, field, SceneError, low=0.0, low_open=True)


def non_negative(value: Any, field: str) -> float:
    """A finite number >= 0."""
    return validation.real(value, field, SceneError, low=0.0)


def as_vector3(value: Any, field: str) -> Vector3:
    """Three finite numbers (a list, tuple or array of length 3) as a tuple of floats."""
    x, y, z = validation.vector(value, 3, field, SceneError)
    return (x, y, z)


def corners(low: Any, high: Any, low_field: str, high_field: str) -> tuple[Vector3, Vector3]:
    """Two opposite corners of a non-empty axis-aligned box: ``low < high`` in every axis."""
    lower = as_vector3(low, low_field)
    upper = as_vector3(high, high_field)
    for i in range(3):
        if not lower[i] < upper[i]:
            raise SceneError(
                f"must be > {low_field} in every axis, got {high_field}[{i}] = {upper[i]} "
                f"<= {low_field}[{i}] = {lower[i]}",
                field=high_field,
            )
    return lower, upper


def nonzero_vector3(value: Any, field: str) -> Vector3:
    """A 3-vector that is not zero (a direction)."""
    vector = as_vector3(value, field)
    if math.hypot(*vector) == 0.0:
        raise SceneError("must not be the zero vector", field=field)
    return vector


def as_name(value: Any, field: str) -> str:
    """A non-empty one-line string."""
    if not isinstance(value, str):
        raise SceneError(f"must be a string, got {describe(value)}", field=field)
    if not value.strip() or "\n" in value:
        raise SceneError("must be a non-empty single-line string", field=field)
    return value


def as_text(value: Any, field: str) -> str:
    """Any string (may be empty)."""
    if not isinstance(value, str):
        raise SceneError(f"must be a string, got {describe(value)}", field=field)
    return value


def as_path(value: Any, field: str) -> str:
    """A file path (a ``Path`` or a non-empty one-line string) as ``str``."""
    if isinstance(value, Path):
        return str(value)
    if not isinstance(value, str) or not value.strip() or "\n" in value:
        raise SceneError("must be a file path (a non-empty string)", field=field)
    return value
