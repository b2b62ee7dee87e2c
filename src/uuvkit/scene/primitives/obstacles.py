"""Obstacles as exact signed-distance primitives.

Each obstacle is a frozen dataclass whose :meth:`~Obstacle.signed_distance` maps points of shape
``(..., 3)`` (m, world frame) to the Euclidean distance to its surface, shape ``(...)``: positive
outside, negative inside, zero on the surface. The distances are exact (not bounds), inside and
outside, so they can serve as clearances.

Cylinders and disks are solids of revolution whose meridian section is a rectangle in the
(radial, axial) half-plane; the nearest surface point of a point lies in its own meridian
half-plane, so their 3-D distance is the 2-D rectangle distance there (:func:`annulus_slab_sd`).

Every obstacle also packs itself into a type code and :data:`PARAM_WIDTH` floats
(:meth:`~Obstacle.packed`) for the compiled kernels of :mod:`uuvkit.scene.kernels`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError, SceneError
from uuvkit.scene.checks import (
    Vector3,
    as_vector3,
    corners,
    non_negative,
    nonzero_vector3,
    positive,
)

#: Packed type code of a sphere: params = [cx, cy, cz, radius, 0...].
SPHERE_CODE = 0
#: Packed type code of a solid of revolution with a rectangular meridian section (cylinder,
#: disk): params = [cx, cy, cz, ux, uy, uz (unit axis), inner radius, outer radius, half length].
AXISYMMETRIC_CODE = 1
#: Packed type code of an axis-aligned box: params = [cx, cy, cz, hx, hy, hz (half sizes), 0...].
BOX_CODE = 2
#: Number of floats per packed obstacle.
PARAM_WIDTH = 9


def as_points(points: ArrayLike) -> FloatArray:
    """Points as a float array of shape ``(..., 3)``; refuse any other shape."""
    array = np.asarray(points, dtype=np.float64)
    if array.ndim == 0 or array.shape[-1] != 3:
        raise ParameterError(f"must have shape (..., 3), got {array.shape}", field="points")
    return array


def annulus_slab_sd(
    radial: FloatArray, axial: FloatArray, inner: float, outer: float, half_length: float
) -> FloatArray:
    """Signed distance to ``inner <= radial <= outer, |axial| <= half_length`` in a meridian plane.

    ``inner = 0`` means no hole: the axis is then inside the solid, not a surface.
    ``half_length = inf`` gives an infinite cylinder (or tube).
    """
    radial_gap = radial - outer
    if inner > 0.0:
        radial_gap = np.maximum(inner - radial, radial_gap)
    axial_gap = np.abs(axial) - half_length
    outside = np.hypot(np.maximum(radial_gap, 0.0), np.maximum(axial_gap, 0.0))
    inside = np.minimum(np.maximum(radial_gap, axial_gap), 0.0)
    return outside + inside


def _unit(vector: Vector3) -> FloatArray:
    """The unit vector along a non-zero finite ``vector``, of any magnitude.

    Scaled by its largest component first: the squares of ``[0, 0, 1e-200]`` underflow to 0
    (and of ``1e200`` overflow to inf), and the plain quotient would be NaN or 0, an obstacle
    that silently drops out of every distance.
    """
    array = np.asarray(vector, dtype=np.float64)
    array = array / np.max(np.abs(array))
    return array / np.linalg.norm(array)


def _unit_axis(vector: Vector3, field: str) -> Vector3:
    """``vector`` checked to give a finite unit axis (returned as given, for equality)."""
    unit = _unit(vector)
    if not (np.all(np.isfinite(unit)) and abs(float(np.linalg.norm(unit)) - 1.0) < 1e-12):
        raise SceneError(f"has no finite direction, got {list(vector)}", field=field)
    return vector


def _meridian(points: FloatArray, center: Vector3, axis: Vector3) -> tuple[FloatArray, FloatArray]:
    """(radial, axial) coordinates of points about the line through ``center`` along ``axis``."""
    unit = _unit(axis)
    offset = points - np.asarray(center)
    axial = offset @ unit
    # the perpendicular part explicitly, not sqrt(|d|^2 - a^2), which cancels far along the axis
    radial = np.linalg.norm(offset - axial[..., None] * unit, axis=-1)
    return radial, axial


class Obstacle:
    """Base of the obstacle primitives (no fields of its own)."""

    #: The obstacle's ``type`` in scene files.
    kind: ClassVar[str] = ""

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """Signed distance (m) from points ``(..., 3)`` to the surface, shape ``(...)``."""
        raise NotImplementedError

    def packed(self) -> tuple[int, tuple[float, ...]]:
        """Type code and :data:`PARAM_WIDTH` parameters for the compiled kernels."""
        raise NotImplementedError


def _pad(values: tuple[float, ...]) -> tuple[float, ...]:
    return values + (0.0,) * (PARAM_WIDTH - len(values))


@dataclass(frozen=True)
class Sphere(Obstacle):
    """A solid ball.

    Parameters
    ----------
    center
        Centre (m), 3 numbers.
    radius
        Radius (m), > 0.
    """

    center: Vector3
    radius: float
    kind: ClassVar[str] = "sphere"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_vector3(self.center, "center"))
        object.__setattr__(self, "radius", positive(self.radius, "radius"))

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        array = as_points(points)
        return np.linalg.norm(array - np.asarray(self.center), axis=-1) - self.radius

    def packed(self) -> tuple[int, tuple[float, ...]]:
        return SPHERE_CODE, _pad((*self.center, self.radius))


@dataclass(frozen=True)
class Cylinder(Obstacle):
    """A solid circular cylinder, infinite unless ``length`` is set.

    Parameters
    ----------
    center
        A point of the axis (m); for a capped cylinder, the middle of its axis.
    radius
        Radius (m), > 0.
    axis
        Direction of the axis (any length, not zero); default vertical ``(0, 0, 1)``.
    length
        Length (m) along the axis, > 0, centred at ``center``; ``None`` for an infinite cylinder.
    """

    center: Vector3
    radius: float
    axis: Vector3 = (0.0, 0.0, 1.0)
    length: float | None = None
    kind: ClassVar[str] = "cylinder"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_vector3(self.center, "center"))
        object.__setattr__(self, "radius", positive(self.radius, "radius"))
        object.__setattr__(self, "axis", _unit_axis(nonzero_vector3(self.axis, "axis"), "axis"))
        if self.length is not None:
            object.__setattr__(self, "length", positive(self.length, "length"))

    @property
    def half_length(self) -> float:
        """Half the length (m); ``inf`` for an infinite cylinder."""
        return math.inf if self.length is None else 0.5 * self.length

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        radial, axial = _meridian(as_points(points), self.center, self.axis)
        return annulus_slab_sd(radial, axial, 0.0, self.radius, self.half_length)

    def packed(self) -> tuple[int, tuple[float, ...]]:
        unit = tuple(_unit(self.axis).tolist())
        return AXISYMMETRIC_CODE, (*self.center, *unit, 0.0, self.radius, self.half_length)


@dataclass(frozen=True)
class Box(Obstacle):
    """A solid axis-aligned box ``min <= p <= max``.

    Parameters
    ----------
    min, max
        Opposite corners (m), ``min < max`` in every axis.
    """

    min: Vector3
    max: Vector3
    kind: ClassVar[str] = "box"

    def __post_init__(self) -> None:
        low, high = corners(self.min, self.max, "min", "max")
        object.__setattr__(self, "min", low)
        object.__setattr__(self, "max", high)

    @property
    def center(self) -> Vector3:
        """Centre (m)."""
        # halves first: a + b overflows for corners near the float range, a / 2 + b / 2 cannot
        x, y, z = (0.5 * a + 0.5 * b for a, b in zip(self.min, self.max, strict=True))
        return (x, y, z)

    @property
    def half_size(self) -> Vector3:
        """Half the side lengths (m)."""
        x, y, z = (0.5 * b - 0.5 * a for a, b in zip(self.min, self.max, strict=True))
        return (x, y, z)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        array = as_points(points)
        gap = np.abs(array - np.asarray(self.center)) - np.asarray(self.half_size)
        outside = np.linalg.norm(np.maximum(gap, 0.0), axis=-1)
        inside = np.minimum(gap.max(axis=-1), 0.0)
        return outside + inside

    def packed(self) -> tuple[int, tuple[float, ...]]:
        return BOX_CODE, _pad((*self.center, *self.half_size))


@dataclass(frozen=True)
class Disk(Obstacle):
    """A solid disk (a slab normal to ``axis``), optionally with a central round hole.

    The solid is ``hole_radius <= radial <= radius`` and ``|axial| <= thickness / 2`` about the
    line through ``center`` along ``axis``. The paper's env-3 wall (eq. 84) is one.

    Parameters
    ----------
    center
        Centre (m) of the disk, half-way through its thickness.
    axis
        Normal of the disk (any length, not zero).
    thickness
        Thickness (m) along the axis, > 0.
    radius
        Outer radius (m), > hole_radius.
    hole_radius
        Radius (m) of the central hole, >= 0; 0 for none.
    """

    center: Vector3
    axis: Vector3
    thickness: float
    radius: float
    hole_radius: float = 0.0
    kind: ClassVar[str] = "disk"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_vector3(self.center, "center"))
        object.__setattr__(self, "axis", _unit_axis(nonzero_vector3(self.axis, "axis"), "axis"))
        object.__setattr__(self, "thickness", positive(self.thickness, "thickness"))
        object.__setattr__(self, "radius", positive(self.radius, "radius"))
        hole = non_negative(self.hole_radius, "hole_radius")
        if hole >= self.radius:
            raise SceneError(
                f"must be < radius = {self.radius}, got {hole}", field="hole_radius"
            )
        object.__setattr__(self, "hole_radius", hole)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        radial, axial = _meridian(as_points(points), self.center, self.axis)
        return annulus_slab_sd(radial, axial, self.hole_radius, self.radius, 0.5 * self.thickness)

    def packed(self) -> tuple[int, tuple[float, ...]]:
        unit = tuple(_unit(self.axis).tolist())
        return AXISYMMETRIC_CODE, (
            *self.center, *unit, self.hole_radius, self.radius, 0.5 * self.thickness
        )


#: Obstacle classes by their ``type`` in scene files.
OBSTACLE_TYPES: dict[str, type[Obstacle]] = {
    cls.kind: cls for cls in (Sphere, Cylinder, Box, Disk)
}


def obstacle_fields(cls: type[Obstacle]) -> dict[str, Any]:
    """The fields of an obstacle class: name -> default (``REQUIRED`` when there is none)."""
    import dataclasses

    out: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        out[f.name] = REQUIRED if f.default is dataclasses.MISSING else f.default
    return out


#: Marker of a field without a default in :func:`obstacle_fields`.
REQUIRED = object()
