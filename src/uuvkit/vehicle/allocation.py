"""Thruster configuration matrix and thrust allocation (eq. 7-18, 37-38).

The configuration matrix B (6 x n) maps the thrust vector (N, eq. 31) to the body wrench
tau = [X, Y, Z, K, M, N] (N, N m) at the origin of {B}: thruster i at P_i pushing along d_i adds
the column [d_i; P_i x d_i] (a water jet gives no reaction torque, eq. 7-12).

Controllers output the generalised force tau in physical units (N, N m). Allocation turns it into
thrusts, ``thrusts = A @ tau``, with ``B @ A = I`` whenever B has full row rank: the achieved
wrench is the commanded one. :class:`Allocator` then brings the thrusts within each thruster's
limits (:class:`SaturatingAllocator`).

``method="paper"`` is eq. 37, U = A_37^T T_HU, with Mr = 1/2 |x_ZR / x_ZFR| (eq. 38; 0.5 for
mUUV-WJ-1 with the rear jet at x = -0.11 m), with unit channel gains: eq. 37 as printed gives the
wrench ``diag(g) T_HU`` (the table), so we use ``A_37 diag(1/g)``, which for a square,
invertible B is B^-1. Two rows of eq. 37 as printed give a wrench of the wrong sign in our frames
(z up, y = z x x) and are negated:

====== ===================================== ===================== ===========================
 axis   row of eq. 37 (on XR XL Y ZR ZFR ZFL)  wrench per unit (g)   for mUUV-WJ-1
====== ===================================== ===================== ===========================
 surge  [1, 1, 0, 0, 0, 0]                    X = 2                 2 N
 sway   [0, 0, 1, 0, 0, 0]                    Y = 1                 1 N
 heave  [0, 0, 0, 1, Mr, Mr]                  Z = 1 + 2 Mr          2 N
 roll   [0, 0, 0, 0, +1, -1]  (printed -1, 1) K = 2 y_ZFR           0.13 N m
 pitch  [0, 0, 0, 1, -Mr, -Mr]                M = -x_ZR + 2 Mr x_ZF 0.22 N m (nose down)
 yaw    [-1, 1, 0, 0, 0, 0]   (printed 1, -1) N = 2 y_XR            0.11 N m
====== ===================================== ===================== ===========================

The printed roll row pushes up the front jet at y < 0 (ZFL), which rolls the vehicle about -x_B;
the printed yaw row pushes harder on the surge jet at y > 0 (XR), which yaws it about -z_B.
Eq. 37 is used only when the layout makes ``B @ A_37`` diagonal with positive entries (checked to
a relative 1e-12); otherwise, and for ``method="pinv"``, A is the pseudo-inverse of B restricted
to the controllable axes (below): the wrench is met exactly on them when it is within reach.

Authority (:func:`authority`). B is scaled to ``S^-1 B`` with ``S = diag(1, 1, 1, L, L, L)``, L
the RMS distance of the thrusters from the origin (m): a moment in N m counts as the force
that gives it at the lever arm L. Its rank (singular values above 1e-9 of the largest) says how
many independent directions the thrusters can push; the left singular vectors beyond the rank
are the directions without authority (``null_directions``, in wrench units [N, N, N, N m, N m,
N m], each normalised). The controllable axes are chosen greedily in the order surge, sway, heave,
yaw, roll, pitch: an axis is kept when its row of ``S^-1 B`` adds to the rank of the rows kept so
far. The others are *off*: no allocator tries to produce a wrench on them (their tau is masked),
and the controllers' channels on them have no effect (BlueROV2: pitch, which its horizontal
thrusters 8.5 cm below the centre of buoyancy only couple to surge).

Constrained allocation (:class:`ConstrainedAllocator`, ``saturation="constrained"``): the thrusts
solve the bounded least-squares problem ::

    minimise   || W (B f - tau) ||^2 + eps || P f ||^2    subject to  lower <= f <= upper

with ``W = diag(p / s)``, s = (1 N, 1 N, 1 N, L, L, L), the priority p = :data:`PRIORITY` (1 on
the forces, 2 on the moments: attitude first, since a wrong attitude turns every thrust; 0 on an
axis that is off), ``P = I - (W B)^+ (W B)`` the projector on the thrust vectors that give no
wrench (the null space of W B: 2 dimensions for BlueROV2-Heavy's 8 thrusters) and
``eps`` = :data:`REGULARIZATION` (1e-5). The second term only acts in that null space: among the
thrust vectors that give the same wrench it prefers the smallest, which makes the solution unique
for any number of thrusters, and it leaves the wrench alone. So:

* when the minimum-norm allocation ``(W B)^+ W tau`` is within the limits, it is the solution
  (exactly, no bias): the wrench is tau on every controllable axis;
* when tau is within reach only by using the null space (some thruster at a limit), the wrench
  is tau up to a relative ~eps (the price of a null-space thrust of the same size);
* when tau is out of reach, the wrench is the reachable one closest to tau in the norm
  ``||W .||``: moments first, then forces; nothing on an axis that is off.

eps is as small as keeps the problem well conditioned: the null-space part of the solution moves
by (rounding of the wrench residual) / eps, 1e-16 x |W B| |r| / eps, which stays below 1e-9 of
the thrusts even for commands 100 times out of reach. The definition
(:meth:`ConstrainedAllocator.allocate`) is scipy's ``lsq_linear`` (bounded-variable least
squares); the closed loop runs an exact active-set solver compiled with numba
(:func:`uuvkit.vehicle.allocation_kernels.allocate_into`), tested to agree to 1e-9.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.vehicle.params import Thruster

AllocationMethod = Literal["auto", "paper", "pinv"]

#: Off-diagonal entries of B @ A smaller than this (relative) count as zero.
DECOUPLING_TOLERANCE = 1e-12


def configuration_matrix(thrusters: Sequence[Thruster]) -> FloatArray:
    """B, (6, n): body wrench [X, Y, Z, K, M, N] = B @ thrusts (eq. 13-18)."""
    B = np.empty((6, len(thrusters)))
    for i, thruster in enumerate(thrusters):
        direction = np.array(thruster.direction)
        B[:3, i] = direction
        B[3:, i] = np.cross(np.array(thruster.position), direction)
    return B


def eq37_matrix(mr: float) -> FloatArray:
    """A with thrusts = A @ command: eq. 37 (transposed, as printed) with our roll and yaw signs."""
    rows = np.array([
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],  # surge
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],  # sway
        [0.0, 0.0, 0.0, 1.0, mr, mr],  # heave
        [0.0, 0.0, 0.0, 0.0, 1.0, -1.0],  # roll (eq. 37 prints -1, 1)
        [0.0, 0.0, 0.0, 1.0, -mr, -mr],  # pitch
        [-1.0, 1.0, 0.0, 0.0, 0.0, 0.0],  # yaw (eq. 37 prints 1, -1)
    ])
    return rows.T  # eq. 37: U = A^T T_HU


@dataclass(frozen=True, kw_only=True, eq=False)
class Allocation:
    """A linear thrust allocation: ``thrusts = matrix @ tau``, ``B @ matrix = I`` (full rank).

    Attributes
    ----------
    method
        ``"paper"`` (eq. 37-38 with unit channel gains) or ``"pinv"``.
    matrix
        (n, 6) generalised force tau [N, N, N, N m, N m, N m] -> thrusts, N.
    eq37_gains
        (6,) the wrench per unit command of eq. 37 as printed on each axis [N, N, N, N m, N m,
        N m] (``"paper"``; ones for ``"pinv"``): the channel scalings our allocation divides out.
    """

    method: Literal["paper", "pinv"]
    matrix: FloatArray
    eq37_gains: FloatArray

    def __call__(self, command: FloatArray) -> FloatArray:
        """Thrusts (n,) or (k, n), N, for a command (6,) or (k, 6); the input is not modified."""
        c = np.asarray(command, dtype=float)
        if c.shape[-1:] != (6,):
            raise ParameterError(f"a command has 6 entries, got shape {c.shape}", field="tau")
        return c @ self.matrix.T


def paper_allocation(thrusters: Sequence[Thruster]) -> Allocation | None:
    """Eq. 37-38 for a layout that it decouples, else None."""
    if len(thrusters) != 6:
        return None
    x_rear = thrusters[3].position[0]
    x_front = thrusters[4].position[0]
    if x_front == 0.0:
        return None
    mr = 0.5 * abs(x_rear / x_front)  # eq. 38
    A = eq37_matrix(mr)
    product = configuration_matrix(thrusters) @ A
    gains = np.diag(product).copy()
    off = product - np.diag(gains)
    if np.any(gains <= 0.0) or np.max(np.abs(off)) > DECOUPLING_TOLERANCE * np.max(gains):
        return None
    # unit channel gains: tau [N, N m] in, the same wrench out
    return _frozen(Allocation(method="paper", matrix=A / gains[None, :], eq37_gains=gains))


def pinv_allocation(thrusters: Sequence[Thruster]) -> Allocation:
    """Pseudo-inverse of the configuration matrix on the controllable axes: the command is the
    wrench (N, N m); tau on an axis without authority is ignored (:func:`authority`)."""
    B = configuration_matrix(thrusters)
    on = np.array(authority(thrusters).controllable)
    inverse = np.zeros((B.shape[1], 6))
    inverse[:, on] = np.linalg.pinv(B[on, :])
    return _frozen(Allocation(method="pinv", matrix=inverse, eq37_gains=np.ones(6)))


def make_allocation(thrusters: Sequence[Thruster], method: AllocationMethod) -> Allocation:
    """The allocation for ``method``: "paper" (eq. 37, error if the layout does not suit it),
    "pinv", or "auto" (eq. 37 where it decouples the layout, else the pseudo-inverse)."""
    if method == "pinv":
        return pinv_allocation(thrusters)
    if method not in ("auto", "paper"):
        raise ParameterError(f"must be 'auto', 'paper' or 'pinv', got {method!r}",
                             field="method")
    paper = paper_allocation(thrusters)
    if paper is not None:
        return paper
    if method == "paper":
        raise ParameterError(
            "eq. 37 does not decouple this thruster layout; use method='pinv'", field="method"
        )
    return pinv_allocation(thrusters)


def _frozen(allocation: Allocation) -> Allocation:
    allocation.matrix.flags.writeable = False
    allocation.eq37_gains.flags.writeable = False
    return allocation


# -- authority: which wrench directions the thrusters can push ------------------------------

#: The six axes of tau, in order.
AXES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
#: The order in which axes are kept when B lacks rank (the rest are off).
KEEP_ORDER = (0, 1, 2, 5, 3, 4)
#: Singular values of S^-1 B below this fraction of the largest count as zero.
RANK_TOLERANCE = 1e-9


def lever_arm(thrusters: Sequence[Thruster]) -> float:
    """L, m: the RMS distance of the thrusters from the origin of {B} (1 m if all sit there)."""
    positions = np.array([t.position for t in thrusters], dtype=float).reshape(-1, 3)
    arm = float(np.sqrt(np.mean(np.sum(positions**2, axis=1)))) if positions.size else 0.0
    return arm if arm > 0.0 else 1.0


def wrench_scale(thrusters: Sequence[Thruster]) -> FloatArray:
    """s = (1, 1, 1, L, L, L): each axis of tau in equivalent newtons (m per N for moments)."""
    arm = lever_arm(thrusters)
    return np.array([1.0, 1.0, 1.0, arm, arm, arm])


class Authority(NamedTuple):
    """What the thrusters can push (module docstring).

    Attributes
    ----------
    rank
        Rank of B (independent wrench directions, 0..6).
    controllable
        (6,) per axis of tau: True when its channel is on.
    null_directions
        (6 - rank, 6) unit wrench directions [N, N, N, N m, N m, N m] no thrust produces, the
        largest entry of each positive.
    """

    rank: int
    controllable: tuple[bool, ...]
    null_directions: FloatArray

    @property
    def off_axes(self) -> tuple[str, ...]:
        """Names of the axes whose channel is off (``("pitch",)`` for BlueROV2)."""
        return tuple(AXES[i] for i in range(6) if not self.controllable[i])


def authority(thrusters: Sequence[Thruster]) -> Authority:
    """Rank, controllable axes and null directions of a thruster layout (module docstring)."""
    B = configuration_matrix(thrusters)
    scale = wrench_scale(thrusters)
    scaled = B / scale[:, None]
    U, singular, _ = np.linalg.svd(scaled)
    top = float(singular[0]) if singular.size else 0.0
    rank = int(np.sum(singular > RANK_TOLERANCE * top)) if top > 0.0 else 0
    null = []
    for column in U[:, rank:].T:
        direction = column / scale  # (d/s)^T B = d^T S^-1 B = 0
        direction = direction / np.linalg.norm(direction)
        if direction[int(np.argmax(np.abs(direction)))] < 0.0:
            direction = -direction
        direction[np.abs(direction) < 1e-12] = 0.0
        null.append(direction)
    kept: list[int] = []
    for axis in KEEP_ORDER:
        trial = scaled[[*kept, axis], :]
        s = np.linalg.svd(trial, compute_uv=False)
        if int(np.sum(s > RANK_TOLERANCE * max(top, 1e-300))) == len(kept) + 1:
            kept.append(axis)
    controllable = tuple(i in kept for i in range(6))
    nulls = np.array(null, dtype=np.float64).reshape(-1, 6)
    nulls.flags.writeable = False
    return Authority(rank=rank, controllable=controllable, null_directions=nulls)


def axis_limits(thrusters: Sequence[Thruster], lower: ArrayLike, upper: ArrayLike,
                controllable: Sequence[bool]) -> FloatArray:
    """The range of each axis of tau on its own, within the thrusters' limits.

    For axis a, the extremes of tau_a = (B f)_a over the thrusts ``lower <= f <= upper`` that
    give zero on every other controllable axis (the axes that are off are free: no allocator
    controls them): two linear programmes (scipy's HiGHS).

    Returns
    -------
    (6, 2) array of [most negative, most positive] per axis, N (surge, sway, heave) or N m
    (roll, pitch, yaw); ``-inf``/``inf`` where the limits do not bound it, (0, 0) on an axis
    that is off.
    """
    from scipy.optimize import linprog

    B = configuration_matrix(thrusters)
    bounds = [(None if np.isinf(lo) else float(lo), None if np.isinf(hi) else float(hi))
              for lo, hi in zip(np.asarray(lower, float), np.asarray(upper, float), strict=True)]
    out = np.zeros((6, 2))
    for axis in range(6):
        if not controllable[axis]:
            continue
        others = [r for r in range(6) if r != axis and controllable[r]]
        for j, sign in enumerate((-1.0, 1.0)):
            res = linprog(-sign * B[axis], A_eq=B[others] if others else None,
                          b_eq=np.zeros(len(others)) if others else None, bounds=bounds,
                          method="highs")
            if res.status == 3:  # unbounded: no finite limit on this side
                out[axis, j] = sign * np.inf
            else:
                out[axis, j] = float(B[axis] @ res.x)
    return out


# -- allocators: tau -> thrusts within the thrusters' limits --------------------------------

Saturation = Literal["auto", "scale", "clip", "constrained"]
#: The saturation modes (``"auto"``: the vehicle's own ``allocator``).
SATURATIONS = ("auto", "scale", "clip", "constrained")
#: Kind codes of :class:`CompiledAllocator`
#: (read by :func:`uuvkit.vehicle.allocation_kernels.allocate_into`).
SCALE_CODE = 0
CLIP_CODE = 1
CONSTRAINED_CODE = 2
#: Priority p of each axis of tau in the constrained allocation (module docstring).
PRIORITY = (1.0, 1.0, 1.0, 2.0, 2.0, 2.0)
#: eps of the constrained allocation: the weight of ||P f||^2 (module docstring).
REGULARIZATION = 1e-5
#: Layout of a constrained :class:`CompiledAllocator`'s ``matrix`` (n, 18 + n): columns [0, 6)
#: the minimum-norm solution f = K tau = (W B)^+ W tau, [6, 12) (W B)^T, [12, 18) on row 0 only
#: the weights diag(W), and [18, 18 + n) sqrt(eps) P (symmetric).
CONSTRAINED_GAIN = 0
CONSTRAINED_ROWS = 6
CONSTRAINED_WEIGHTS = 12
CONSTRAINED_NULL = 18


class CompiledAllocator(NamedTuple):
    """An allocator as plain arrays for the compiled closed loop.

    Attributes
    ----------
    kind
        :data:`SCALE_CODE`, :data:`CLIP_CODE` or :data:`CONSTRAINED_CODE`.
    matrix
        (n, 6) tau -> unconstrained thrusts (SCALE, CLIP), or the packed constrained problem
        (n, 18 + n; layout above).
    lower, upper
        (n,) thrust limits of each thruster, N (``lower <= 0 <= upper``).
    """

    kind: int
    matrix: FloatArray
    lower: FloatArray
    upper: FloatArray


@runtime_checkable
class Allocator(Protocol):
    """Maps the generalised force tau (6,) [N, N, N, N m, N m, N m] to thrusts (n,) within limits.

    The closed loop runs the compiled form; :meth:`allocate` is the readable definition the
    kernels are tested against.
    """

    @property
    def lower(self) -> FloatArray:
        """(n,) lowest thrust of each thruster, N (<= 0)."""
        ...

    @property
    def upper(self) -> FloatArray:
        """(n,) highest thrust of each thruster, N (>= 0)."""
        ...

    def allocate(self, tau: ArrayLike) -> FloatArray:
        """Thrusts (n,) for tau (6,)."""
        ...

    def compiled(self) -> CompiledAllocator:
        """The arrays the compiled closed loop reads."""
        ...


@dataclass(frozen=True, kw_only=True, eq=False)
class SaturatingAllocator:
    """``thrusts = sat(A @ tau)``: the linear allocation, then brought within the limits.

    ``saturation="scale"`` (default) multiplies the whole thrust vector by the largest factor in
    (0, 1] that puts every thruster within ``[lower, upper]``: the wrench keeps the direction the
    controller asked for, only shorter. ``"clip"`` clips each thruster on its own (the wrench
    direction changes). When tau is feasible for the linear map, the achieved wrench is tau.

    Parameters
    ----------
    allocation
        The linear map (:func:`make_allocation`).
    lower, upper
        (n,) thrust limits, N, ``lower <= 0 <= upper`` (``-inf``/``inf``: none).
    saturation
        ``"scale"`` or ``"clip"``.
    """

    allocation: Allocation
    lower: FloatArray
    upper: FloatArray
    saturation: Saturation = "scale"

    def __post_init__(self) -> None:
        n = self.allocation.matrix.shape[0]
        lower = np.array(self.lower, dtype=np.float64).reshape(-1)
        upper = np.array(self.upper, dtype=np.float64).reshape(-1)
        if lower.shape != (n,) or upper.shape != (n,):
            raise ParameterError(f"thrust limits need {n} entries, got {lower.shape} and "
                                 f"{upper.shape}", field="thrust_limits")
        if self.saturation not in ("scale", "clip"):
            raise ParameterError(f"must be 'scale' or 'clip', got {self.saturation!r}",
                                 field="saturation")
        _check_limits(lower, upper)
        object.__setattr__(self, "lower", _readonly(lower))
        object.__setattr__(self, "upper", _readonly(upper))

    def allocate(self, tau: ArrayLike) -> FloatArray:
        """Thrusts (n,) within the limits for tau (6,), N (module docstring)."""
        command = np.asarray(self.allocation(np.asarray(tau, dtype=np.float64)), dtype=float)
        if self.saturation == "scale":
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                ratio = np.where(command > self.upper, self.upper / command,
                                 np.where(command < self.lower, self.lower / command, 1.0))
            command = command * min(1.0, float(np.min(ratio, initial=1.0)))
        return np.clip(command, self.lower, self.upper)

    def compiled(self) -> CompiledAllocator:
        """Arrays for :func:`uuvkit.vehicle.allocation_kernels.allocate_into`."""
        return CompiledAllocator(
            kind=SCALE_CODE if self.saturation == "scale" else CLIP_CODE,
            matrix=np.ascontiguousarray(self.allocation.matrix, dtype=np.float64),
            lower=np.array(self.lower), upper=np.array(self.upper))


def _check_limits(lower: FloatArray, upper: FloatArray) -> None:
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower > 0.0) \
            or np.any(upper < 0.0) or np.any(lower >= upper):
        raise ParameterError("must satisfy lower <= 0 <= upper and lower < upper for every "
                             "thruster", field="thrust_limits")


@dataclass(frozen=True, kw_only=True, eq=False)
class ConstrainedAllocator:
    """Bounded least-squares allocation (module docstring): the thrusts within
    ``[lower, upper]`` whose wrench is tau, or the reachable wrench closest to it.

    Parameters
    ----------
    configuration
        (6, n) B, the wrench [N, N, N, N m, N m, N m] per newton of each thruster.
    lower, upper
        (n,) thrust limits, N, ``lower <= 0 <= upper``, ``lower < upper`` (+-inf: none).
    weights
        (6,) diag(W) of the wrench error: p / s, in 1/N (forces) and 1/(N m) (moments), >= 0;
        0 switches an axis off (:func:`constrained_allocator` builds it from the vehicle).
    regularization
        eps > 0, the weight of ||P f||^2, P the projector on the null space of W B.
    """

    configuration: FloatArray
    lower: FloatArray
    upper: FloatArray
    weights: FloatArray
    regularization: float = REGULARIZATION

    def __post_init__(self) -> None:
        B = np.array(self.configuration, dtype=np.float64)
        if B.ndim != 2 or B.shape[0] != 6 or B.shape[1] < 1 or not np.all(np.isfinite(B)):
            raise ParameterError(f"must be a finite (6, n) matrix, got shape {B.shape}",
                                 field="configuration")
        n = B.shape[1]
        lower = np.array(self.lower, dtype=np.float64).reshape(-1)
        upper = np.array(self.upper, dtype=np.float64).reshape(-1)
        if lower.shape != (n,) or upper.shape != (n,):
            raise ParameterError(f"thrust limits need {n} entries, got {lower.shape} and "
                                 f"{upper.shape}", field="thrust_limits")
        _check_limits(lower, upper)
        weights = np.array(self.weights, dtype=np.float64).reshape(-1)
        if weights.shape != (6,) or not np.all(np.isfinite(weights)) or np.any(weights < 0.0) \
                or not np.any(weights > 0.0):
            raise ParameterError("must be 6 finite numbers >= 0, not all 0", field="weights")
        if not (np.isfinite(self.regularization) and self.regularization > 0.0):
            raise ParameterError(f"must be > 0, got {self.regularization}",
                                 field="regularization")
        put = object.__setattr__
        put(self, "configuration", _readonly(B))
        put(self, "lower", _readonly(lower))
        put(self, "upper", _readonly(upper))
        put(self, "weights", _readonly(weights))
        put(self, "regularization", float(self.regularization))

    @property
    def saturation(self) -> str:
        """``"constrained"``."""
        return "constrained"

    def problem(self, tau: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """The stacked least-squares problem (A (6 + n, n), b (6 + n,)) of tau (6,):
        ``||A f - b||^2`` is the objective of the module docstring."""
        t = np.asarray(tau, dtype=np.float64).reshape(-1)
        if t.shape != (6,):
            raise ParameterError(f"a command has 6 entries, got shape {t.shape}", field="tau")
        n = self.configuration.shape[1]
        A = np.vstack([self.weighted(), np.sqrt(self.regularization) * self.null_projector()])
        b = np.concatenate([self.weights * t, np.zeros(n)])
        return A, b

    def weighted(self) -> FloatArray:
        """(6, n) W B."""
        return np.asarray(self.weights[:, None] * self.configuration, dtype=np.float64)

    def null_projector(self) -> FloatArray:
        """(n, n) P = I - (W B)^+ (W B): the projector on the thrusts that give no wrench."""
        WB = self.weighted()
        n = WB.shape[1]
        P = np.eye(n) - np.linalg.pinv(WB) @ WB
        return np.asarray(0.5 * (P + P.T), dtype=np.float64)

    def cost(self, tau: ArrayLike, thrusts: ArrayLike) -> float:
        """The objective ||W (B f - tau)||^2 + eps ||f||^2 at ``thrusts``."""
        A, b = self.problem(tau)
        r = A @ np.asarray(thrusts, dtype=np.float64) - b
        return float(r @ r)

    def allocate(self, tau: ArrayLike) -> FloatArray:
        """Thrusts (n,), N: the definition, by scipy's bounded-variable least squares."""
        from scipy.optimize import lsq_linear

        A, b = self.problem(tau)
        result = lsq_linear(A, b, bounds=(self.lower, self.upper), method="bvls", tol=1e-14,
                            max_iter=1000)
        return np.clip(np.asarray(result.x, dtype=np.float64), self.lower, self.upper)

    def compiled(self) -> CompiledAllocator:
        """The packed problem for :func:`uuvkit.vehicle.allocation_kernels.allocate_into`."""
        WB = self.weighted()
        n = WB.shape[1]
        matrix = np.zeros((n, CONSTRAINED_NULL + n))
        # no bounds: the null-space term vanishes at the minimum-norm least-squares solution
        matrix[:, CONSTRAINED_GAIN:CONSTRAINED_GAIN + 6] = np.linalg.pinv(WB) * self.weights
        matrix[:, CONSTRAINED_ROWS:CONSTRAINED_ROWS + 6] = WB.T
        matrix[0, CONSTRAINED_WEIGHTS:CONSTRAINED_WEIGHTS + 6] = self.weights
        matrix[:, CONSTRAINED_NULL:] = np.sqrt(self.regularization) * self.null_projector()
        return CompiledAllocator(kind=CONSTRAINED_CODE, matrix=np.ascontiguousarray(matrix),
                                 lower=np.array(self.lower), upper=np.array(self.upper))


def scale_allocator(vehicle: Any, lower: ArrayLike, upper: ArrayLike) -> SaturatingAllocator:
    """The ``"scale"`` allocator of a vehicle (:mod:`uuvkit.vehicle.allocators`)."""
    return SaturatingAllocator(allocation=vehicle.allocation,
                               lower=np.asarray(lower, dtype=np.float64),
                               upper=np.asarray(upper, dtype=np.float64), saturation="scale")


def clip_allocator(vehicle: Any, lower: ArrayLike, upper: ArrayLike) -> SaturatingAllocator:
    """The ``"clip"`` allocator of a vehicle (:mod:`uuvkit.vehicle.allocators`)."""
    return SaturatingAllocator(allocation=vehicle.allocation,
                               lower=np.asarray(lower, dtype=np.float64),
                               upper=np.asarray(upper, dtype=np.float64), saturation="clip")


def constrained_allocator_of(vehicle: Any, lower: ArrayLike,
                             upper: ArrayLike) -> ConstrainedAllocator:
    """The ``"constrained"`` allocator of a vehicle (:mod:`uuvkit.vehicle.allocators`)."""
    return constrained_allocator(vehicle.params.thrusters, lower, upper)


def constrained_allocator(thrusters: Sequence[Thruster], lower: ArrayLike, upper: ArrayLike, *,
                          priority: Sequence[float] = PRIORITY,
                          regularization: float = REGULARIZATION) -> ConstrainedAllocator:
    """The constrained allocator of a thruster layout: W = diag(p / s), 0 on the axes without
    authority (:func:`authority`, :func:`wrench_scale`)."""
    p = np.array(priority, dtype=np.float64)
    on = np.array(authority(thrusters).controllable)
    weights = np.where(on, p, 0.0) / wrench_scale(thrusters)
    return ConstrainedAllocator(configuration=configuration_matrix(thrusters),
                                lower=np.asarray(lower, dtype=np.float64),
                                upper=np.asarray(upper, dtype=np.float64), weights=weights,
                                regularization=regularization)


def _readonly(array: FloatArray) -> FloatArray:
    array.flags.writeable = False
    return array
