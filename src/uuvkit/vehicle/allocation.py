"""Thruster configuration matrix and thrust allocation (eq. 7-18, 37-38).

The configuration matrix B (6 x n) maps the thrust vector (N, eq. 31) to the body wrench
[X, Y, Z, K, M, N] (N, N m) at the origin of {B}: thruster i at P_i pushing along d_i adds the
column [d_i; P_i x d_i] (a water jet gives no reaction torque, eq. 7-12).

Allocation turns six generalised commands [surge, sway, heave, roll, pitch, yaw] into thrusts,
``thrusts = A @ command``, so that ``B @ A = diag(gains)``: each command produces a wrench on its
own axis only, ``gains[k] * command[k]``, positive for a positive command.

``method="paper"`` is eq. 37, U = A_37^T T_HU, with Mr = 1/2 |x_ZR / x_ZFR| (eq. 38; 0.5 for
mUUV-WJ-1 with the rear jet at x = -0.11 m). Two rows of eq. 37 as printed give a wrench of the
wrong sign in our frames (z up, y = z x x) and are negated:

====== ===================================== ===================== ===========================
 axis   row of eq. 37 (on XR XL Y ZR ZFR ZFL)  wrench per unit       for mUUV-WJ-1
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
Eq. 37 is used only when the layout makes ``B @ A`` diagonal with positive entries (checked to a
relative 1e-12); otherwise, and for ``method="pinv"``, A is the pseudo-inverse of B and the gains
are 1: the command is the wrench itself (N, N m), met exactly when B has full row rank and in the
least-squares sense otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from uuvkit.errors import ParameterError
from uuvkit.vehicle.params import Thruster

FloatArray = NDArray[np.float64]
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


@dataclass(frozen=True, eq=False)
class Allocation:
    """A linear thrust allocation: ``thrusts = matrix @ command``, ``B @ matrix = diag(gains)``.

    Attributes
    ----------
    method
        ``"paper"`` (eq. 37-38) or ``"pinv"``.
    matrix
        (n, 6) command -> thrusts, N per unit command.
    gains
        (6,) wrench per unit command on each axis [N, N, N, N m, N m, N m] (exact for "paper";
        ones for "pinv").
    """

    method: Literal["paper", "pinv"]
    matrix: FloatArray
    gains: FloatArray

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
    return _frozen(Allocation("paper", A, gains))


def pinv_allocation(thrusters: Sequence[Thruster]) -> Allocation:
    """Pseudo-inverse of the configuration matrix: the command is the wrench (N, N m)."""
    inverse = np.asarray(np.linalg.pinv(configuration_matrix(thrusters)), dtype=np.float64)
    return _frozen(Allocation("pinv", inverse, np.ones(6)))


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
    allocation.gains.flags.writeable = False
    return allocation
