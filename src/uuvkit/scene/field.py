"""Distance fields: the one interface through which planners see the world.

A scene is made of distance fields. A field maps points ``(..., 3)`` (m, world frame) to a signed
distance ``(...)`` (m): positive in free water, negative inside solid matter (or outside the
operating box). Every field declares what its value means, as OMPL's validity checkers declare
what their clearance means:

* ``Guarantee.exact()``: the Euclidean signed distance to the surface (1-Lipschitz);
* ``Guarantee.lower_bound(L)``: in free water the value never exceeds the Euclidean distance to
  the solid, and it is L-Lipschitz (a seabed grid's vertical gap over sqrt(1 + slope^2) is one);
* ``Guarantee.estimate()``: a value of the right sign with no bound (a sampled or learned
  field); it can steer a planner, never certify a path.

Certification (:func:`uuvkit.planning.certify.certify_curve`) accepts only fields whose guarantee
it can use: along a curve of speed at most v, an L-Lipschitz lower bound f satisfies
``f(c(k)) >= f(c(k_a)) - L v (k - k_a)``, and the true distance is at least f.

Each field has a vectorised numpy :meth:`~DistanceField.signed_distance` (the readable
definition) and a compiled form, :meth:`~DistanceField.compiled`: plain arrays that the numba
kernels of :mod:`uuvkit.scene.kernels` read (:func:`uuvkit.scene.kernels.field_planes`). The
compiled kernels are tested against the numpy definition.

A scene's own field, the primitives' union and the operating box with its solids, is
:class:`uuvkit.scene.scene_field.SceneField` (what :meth:`uuvkit.scene.Scene.field` returns).
New kinds of solid (a seabed grid, a mesh) are new fields with their own guarantee and compiled
arrays; the planners do not change.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.arrays import FloatArray
from uuvkit.errors import NumericalError, ParameterError

GuaranteeKind = Literal["exact", "lower_bound", "estimate"]


@dataclass(frozen=True, kw_only=True)
class Guarantee:
    """What a field's value means.

    Attributes
    ----------
    kind
        ``"exact"`` (the Euclidean signed distance), ``"lower_bound"`` (never above the Euclidean
        distance in free water) or ``"estimate"`` (the right sign only).
    lipschitz
        L with ``|f(p) - f(q)| <= L |p - q|`` (dimensionless); 1 for an exact distance, ``inf``
        when unknown.
    """

    kind: GuaranteeKind
    lipschitz: float

    def __post_init__(self) -> None:
        if self.kind not in ("exact", "lower_bound", "estimate"):
            raise ParameterError(f"must be 'exact', 'lower_bound' or 'estimate', got "
                                 f"{self.kind!r}", field="kind")
        if math.isnan(self.lipschitz) or self.lipschitz <= 0.0:
            raise ParameterError(f"must be > 0, got {self.lipschitz}", field="lipschitz")
        if self.kind == "exact" and self.lipschitz != 1.0:
            raise ParameterError("an exact distance is 1-Lipschitz", field="lipschitz")

    @classmethod
    def exact(cls) -> Guarantee:
        """The Euclidean signed distance."""
        return cls(kind="exact", lipschitz=1.0)

    @classmethod
    def lower_bound(cls, lipschitz: float) -> Guarantee:
        """A lower bound of the Euclidean distance, ``lipschitz``-Lipschitz."""
        return cls(kind="lower_bound", lipschitz=float(lipschitz))

    @classmethod
    def estimate(cls) -> Guarantee:
        """The right sign, nothing more: not usable for certification."""
        return cls(kind="estimate", lipschitz=math.inf)

    @property
    def certifiable(self) -> bool:
        """True when a positive value proves clearance and the Lipschitz constant is known."""
        return self.kind != "estimate" and math.isfinite(self.lipschitz)

    def union(self, other: Guarantee) -> Guarantee:
        """The guarantee of ``min(f, g)``: exact only if both are, else the weaker of the two.

        The minimum of L1- and L2-Lipschitz functions is max(L1, L2)-Lipschitz, and the minimum
        of lower bounds of the distances to two solids is a lower bound of the distance to their
        union.
        """
        if "estimate" in (self.kind, other.kind):
            return Guarantee.estimate()
        if self.kind == other.kind == "exact":
            return Guarantee.exact()
        return Guarantee.lower_bound(max(self.lipschitz, other.lipschitz))


class CompiledSolid(Protocol):
    """A solid's compiled arrays: a ``NamedTuple`` whose last field is its ``kind``, the name
    under which :mod:`uuvkit.scene.solids` registers its kernels."""

    @property
    def kind(self) -> str:
        """The registered kind (``"terrain"``, ``"mesh"``, ...)."""
        ...

    def __iter__(self) -> Iterator[Any]:
        """The fields, ``kind`` last."""
        ...


class CompiledField(NamedTuple):
    """A field as plain arrays for the compiled kernels of :mod:`uuvkit.scene.kernels`.

    The value at p is ``min(min_q sd_q(p) - clearance, box(p))`` with ``box`` the inside-box gap
    when ``box`` is set (else ``+inf``).

    Attributes
    ----------
    codes
        ``(m,)`` int64 obstacle type codes
        (:data:`uuvkit.scene.primitives.obstacles.SPHERE_CODE`, ...).
    params
        ``(m, PARAM_WIDTH)`` float64 obstacle parameters (see :meth:`Obstacle.packed`).
    clearance
        Margin (m) subtracted from every obstacle distance (not from the box's).
    lower, upper
        ``(3,)`` float64 corners of the operating box (m).
    box
        Whether the box is part of the field (for the collision test OF of eq. 62 the box is
        always a limit).
    solids
        The compiled forms of further solids (``CompiledTerrain``, ``CompiledMesh``, and
        ``CompiledPrimitives`` when a scene has :data:`~uuvkit.scene.primitives.index.INDEX_MIN`
        primitives or more: those with a finite extent are then indexed there instead of
        ``codes``/``params``; each has a ``kind``), whose values minus ``clearance`` enter the
        minimum too. Each kind has its own
        kernel, called once per batch of points (:func:`uuvkit.scene.kernels.solids_min`), so
        a scene of primitives alone runs the primitive kernels unchanged.
    """

    codes: NDArray[np.int64]
    params: FloatArray
    clearance: float
    lower: FloatArray
    upper: FloatArray
    box: bool = True
    solids: tuple[CompiledSolid, ...] = ()


@runtime_checkable
class DistanceField(Protocol):
    """What a planner or a certificate may know of the world: a signed distance and its meaning."""

    @property
    def guarantee(self) -> Guarantee:
        """What the value means (exact, or a lower bound with its Lipschitz constant)."""
        ...

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """Signed distance (m) at points ``(..., 3)`` -> ``(...)``; > 0 in free water."""
        ...

    def compiled(self) -> CompiledField:
        """The field as arrays for the compiled kernels."""
        ...


@runtime_checkable
class SolidField(Protocol):
    """One solid of a scene (a seabed, a mesh, land) as a distance field: a guarantee and a
    numpy definition as a :class:`DistanceField` has, but compiled into one
    :class:`CompiledSolid` (not a whole :class:`CompiledField`)."""

    @property
    def guarantee(self) -> Guarantee:
        """What the value means."""
        ...

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """Signed distance (m) at points ``(..., 3)`` -> ``(...)`` (numpy definition)."""
        ...

    def __call__(self, points: ArrayLike) -> FloatArray:
        """The field at points ``(..., 3)`` through its compiled kernel (same values)."""
        ...

    def compiled(self) -> CompiledSolid:
        """The solid's arrays for its kind's kernels."""
        ...


def box_gap(points: FloatArray, lower: ArrayLike, upper: ArrayLike) -> FloatArray:
    """Inside-box gap (m): the distance to the nearest face inside, negative outside.

    Inside the box this is the exact distance to its boundary; outside it is minus the largest
    excess over a face, which has the right sign and is never above the distance back in.
    """
    low = np.asarray(lower, dtype=np.float64)
    high = np.asarray(upper, dtype=np.float64)
    return np.minimum(np.min(points - low, axis=-1), np.min(high - points, axis=-1))


#: Step of the central differences of :func:`value_and_gradient`, m.
GRADIENT_STEP = 1e-6


def no_nan(values: FloatArray, points: ArrayLike) -> FloatArray:
    """``values`` unless a distance (or a point it was asked at) is NaN: then a
    :class:`~uuvkit.errors.NumericalError`. A NaN fails every comparison, so a clearance test
    would pass it as safe; it is never returned silently."""
    if np.isnan(values).any():
        where = np.unravel_index(int(np.flatnonzero(np.isnan(values))[0]), values.shape)
        point = np.asarray(points, dtype=np.float64)[where]
        raise NumericalError(f"the distance at point {point.tolist()} is NaN", field="distance")
    return values


def evaluate(field: DistanceField, points: ArrayLike) -> FloatArray:
    """The field at points ``(..., 3)``: through its compiled ``__call__`` when it has one (the
    same numbers as ``signed_distance``, tested with each field), else the numpy definition.
    A NaN distance raises :class:`~uuvkit.errors.NumericalError` (:func:`no_nan`)."""
    function = field if callable(field) else field.signed_distance
    return no_nan(np.asarray(function(points), dtype=np.float64), points)


def value_and_gradient(field: DistanceField, points: ArrayLike,
                       step: float = GRADIENT_STEP) -> tuple[FloatArray, FloatArray]:
    """The field ``(m,)`` and its gradient ``(m, 3)`` (central differences, one batched
    evaluation of 7 m points) at points ``(m, 3)``."""
    array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    # point by point (m, 7, 3): the 7 points of one stencil are neighbours in the batch, which
    # the mesh kernel uses to bound its search; each value is the same in any order
    offsets = np.concatenate([np.zeros((1, 3)), step * np.eye(3), -step * np.eye(3)])
    values = evaluate(field, array[:, None, :] + offsets[None])  # (m, 7)
    return values[:, 0], (values[:, 1:4] - values[:, 4:7]) / (2.0 * step)


def require_certifiable(distance: object, field_name: str = "distance") -> Guarantee:
    """The guarantee of ``distance`` if a certificate can use it, else a ``ParameterError``."""
    guarantee = getattr(distance, "guarantee", None)
    if not isinstance(guarantee, Guarantee):
        raise ParameterError("a certificate needs a DistanceField that declares its guarantee "
                             f"(got {type(distance).__name__})", field=field_name)
    if not guarantee.certifiable:
        raise ParameterError(f"a {guarantee.kind} field with Lipschitz constant "
                             f"{guarantee.lipschitz} cannot certify a path", field=field_name)
    return guarantee
