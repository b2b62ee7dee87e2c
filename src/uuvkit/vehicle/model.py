"""The 6-DOF vehicle model in body-frame Newton-Euler form.

State (12,): ``[x, y, z, roll, pitch, yaw, u, v, w, p, q, r]``: world position (m, z up), Z-Y-X
Euler angles (rad), body linear (m/s) and angular (rad/s) velocity nu. Thrusts (n,): eq. 31, N.

Equations of motion (the same physics as the paper's Lagrange form, eq. 5-30)::

    [x y z]'              = R(roll, pitch, yaw) @ nu[:3]                          # eq. 2
    [roll pitch yaw]'     = T(roll, pitch) @ nu[3:]
    (M_RB + M_A) nu' + C(nu) nu + D(nu) nu + g(eta) = B @ thrusts

* M_RB = [[m I, -m S(P_G)], [m S(P_G), I_G - m S(P_G)^2]]: rigid body about the origin of {B}
  with the centre of mass at P_G (kinetic energy of eq. 5).
* M_A = diag(added_mass) (eq. 20-21), acting at the origin of {B}.
* C(nu) nu = [w x p1; w x p2 + v x p1] with [p1; p2] = (M_RB + M_A) nu, v = nu[:3], w = nu[3:]:
  Kirchhoff's equations for the kinetic energy 1/2 nu^T (M_RB + M_A) nu, which is C_RB + C_A
  (Fossen's forms; C_A for a diagonal M_A replaces the garbled eq. 22). nu^T C(nu) nu = 0.
* D(nu) = diag(linear_damping + quadratic_damping * |nu|) on all six axes (eq. 24-25).
* g(eta) = -[f_W + f_B; P_G x f_W]: weight f_W = R^T [0, 0, -m g] at P_G and buoyancy
  f_B = R^T [0, 0, rho g V] at the origin of {B} (eq. 27-28), both in body axes.
* B: thruster configuration matrix (:mod:`uuvkit.vehicle.allocation`).

Ocean current (Fossen 2011, sec. 10.3). A current of world velocity v_c (m/s, irrotational)
is nu_c = [R^T v_c; 0] in body axes; the water-relative velocity is nu_r = nu - nu_c. Rigid-body
terms act on nu, hydrodynamic ones (added mass, its Coriolis, damping) on nu_r::

    M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = B @ thrusts

so ``(M_RB + M_A) nu' = B u - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta) + M_A nu_c'``
with ``nu_c' = [-omega x R^T v_c + R^T v_c'; 0]``. The current is held constant in the world
over each integration call (v_c' = 0): a slowly varying current is a table of values held over
each control sample, and the impulse M_A dv_c of its small jumps between samples is neglected.
The rotational part -omega x R^T v_c is kept: with it, and P_G = 0, a constant current is exactly
Galilean (the still-water motion, carried along at v_c; tested). The pressure-gradient
(Froude-Krylov) force rho V v_c' of an accelerating current is neglected likewise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, VehicleError
from uuvkit.frames import cross, euler_rate_matrix, rotation_matrix, skew
from uuvkit.vehicle.allocation import (
    Allocation,
    AllocationMethod,
    Allocator,
    Authority,
    Saturation,
    authority,
    axis_limits,
    configuration_matrix,
    make_allocation,
)
from uuvkit.vehicle.allocators import allocator_factory
from uuvkit.vehicle.params import VehicleParams


class PackedModel(NamedTuple):
    """The constants of a model as plain float arrays, for the numba kernels.

    Attributes
    ----------
    mass_matrix
        (6, 6) M_RB + M_A, kg and kg m^2.
    inverse_mass_matrix
        (6, 6) its inverse.
    configuration
        (6, n) thruster configuration matrix B.
    linear_damping, quadratic_damping
        (6,) diagonal damping coefficients (eq. 25).
    center_of_mass
        (3,) P_G in {B}, m.
    weight, buoyancy
        (1,) arrays: W = m g and B = rho g V, N.
    added_mass
        (6,) diagonal of M_A (eq. 21), kg and kg m^2: the part of the mass matrix that acts on
        the water-relative velocity in a current.
    """

    mass_matrix: FloatArray
    inverse_mass_matrix: FloatArray
    configuration: FloatArray
    linear_damping: FloatArray
    quadratic_damping: FloatArray
    center_of_mass: FloatArray
    weight: FloatArray
    buoyancy: FloatArray
    added_mass: FloatArray


def kirchhoff(mass_matrix: FloatArray, nu: FloatArray) -> FloatArray:
    """C(nu) nu of the kinetic energy 1/2 nu^T M nu, (6,): [w x p1; w x p2 + v x p1], p = M nu.

    Linear in M: ``kirchhoff(M_RB, nu) + kirchhoff(M_A, nu)`` is C_RB + C_A (Fossen's forms).
    """
    momentum = mass_matrix @ nu
    out = np.empty(6)
    out[:3] = cross(nu[3:], momentum[:3])
    out[3:] = cross(nu[3:], momentum[3:]) + cross(nu[:3], momentum[:3])
    return out


def rigid_body_mass_matrix(params: VehicleParams) -> FloatArray:
    """M_RB, (6, 6), about the origin of {B} with the centre of mass at P_G."""
    S = skew(np.array(params.center_of_mass))
    m = params.mass
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * S
    M[3:, :3] = m * S
    M[3:, 3:] = np.array(params.inertia) - m * S @ S  # parallel-axis theorem
    return M


def _readonly(array: FloatArray) -> FloatArray:
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class VehicleModel:
    """A vehicle's equations of motion (module docstring), built from its parameters.

    Parameters
    ----------
    params
        The vehicle.

    Attributes
    ----------
    rigid_body_mass_matrix, added_mass_matrix, mass_matrix
        (6, 6) M_RB, M_A and their sum, kg and kg m^2.
    authority
        What the thrusters can push: rank of B, the controllable axes, the null directions
        (:func:`uuvkit.vehicle.allocation.authority`).
    allocation
        The default ("auto") linear allocation tau -> thrusts: eq. 37-38 with unit channel
        gains for a layout it decouples, else pinv(B); ``B @ A = I`` when B has full rank.

    All arrays are read-only; no method modifies its inputs.
    """

    params: VehicleParams
    rigid_body_mass_matrix: FloatArray = field(init=False, repr=False)
    added_mass_matrix: FloatArray = field(init=False, repr=False)
    mass_matrix: FloatArray = field(init=False, repr=False)
    inverse_mass_matrix: FloatArray = field(init=False, repr=False)
    authority: Authority = field(init=False, repr=False)
    allocation: Allocation = field(init=False, repr=False)
    _configuration: FloatArray = field(init=False, repr=False)
    _linear_damping: FloatArray = field(init=False, repr=False)
    _quadratic_damping: FloatArray = field(init=False, repr=False)
    _center_of_mass: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.params, VehicleParams):
            raise InvalidInputError(
                f"must be VehicleParams, got {type(self.params).__name__}", field="params"
            )
        put = object.__setattr__
        M_RB = rigid_body_mass_matrix(self.params)
        M_A = np.diag(np.array(self.params.added_mass))
        put(self, "rigid_body_mass_matrix", _readonly(M_RB))
        put(self, "added_mass_matrix", _readonly(M_A))
        put(self, "mass_matrix", _readonly(M_RB + M_A))
        inverse = np.asarray(np.linalg.inv(M_RB + M_A), dtype=np.float64)
        put(self, "inverse_mass_matrix", _readonly(inverse))
        put(self, "_configuration", _readonly(configuration_matrix(self.params.thrusters)))
        put(self, "authority", authority(self.params.thrusters))
        if self.authority.rank == 0:
            raise VehicleError("the thrusters have no authority in any direction",
                               field="thrusters")
        put(self, "allocation", make_allocation(self.params.thrusters, "auto"))
        put(self, "_linear_damping", _readonly(np.array(self.params.linear_damping)))
        put(self, "_quadratic_damping", _readonly(np.array(self.params.quadratic_damping)))
        put(self, "_center_of_mass", _readonly(np.array(self.params.center_of_mass)))

    @property
    def n_thrusters(self) -> int:
        """Number of thrusters n (6 for mUUV-WJ-1)."""
        return len(self.params.thrusters)

    @property
    def name(self) -> str:
        """The vehicle's name (``params.name``)."""
        return self.params.name

    def configuration_matrix(self) -> FloatArray:
        """B, (6, n): the body wrench [X, Y, Z, K, M, N] (N, N m) per newton of each thruster,
        column i = [d_i; P_i x d_i] (eq. 13-18). Read-only."""
        return self._configuration

    # -- the terms of the equations of motion, for one state -------------------------------

    def coriolis(self, nu: FloatArray) -> FloatArray:
        """C(nu) nu, (6,): rigid-body plus added-mass Coriolis and centripetal terms."""
        return kirchhoff(self.mass_matrix, np.asarray(nu, dtype=float))

    def current_in_body(self, state: FloatArray, current: FloatArray) -> FloatArray:
        """nu_c = [R^T v_c; 0], (6,): a world current v_c (3,), m/s, in body axes."""
        s = np.asarray(state, dtype=float)
        R = rotation_matrix(s[3], s[4], s[5])
        out = np.zeros(6)
        out[:3] = R.T @ np.asarray(current, dtype=float)
        return out

    def damping(self, nu: FloatArray) -> FloatArray:
        """D(nu) nu, (6,), N and N m (eq. 24-25)."""
        nu = np.asarray(nu, dtype=float)
        return (self._linear_damping + self._quadratic_damping * np.abs(nu)) * nu

    def restoring(self, state: FloatArray) -> FloatArray:
        """g(eta), (6,): minus the body wrench of weight (at P_G) and buoyancy (at the origin)."""
        s = np.asarray(state, dtype=float)
        up = rotation_matrix(s[3], s[4], s[5])[2, :]  # world z in body axes: R^T e_z
        f_weight = -self.params.weight * up
        f_buoyancy = self.params.buoyancy * up  # eq. 27
        out = np.empty(6)
        out[:3] = -(f_weight + f_buoyancy)
        out[3:] = -cross(self._center_of_mass, f_weight)
        return out

    def body_acceleration(self, state: FloatArray, thrusts: FloatArray,
                          current: FloatArray | None = None) -> FloatArray:
        """nu', (6,): M^-1 (B u - C(nu) nu - D(nu) nu - g(eta)), in still water.

        With a world ``current`` v_c (3,), m/s, constant in time: M^-1 (B u - C_RB(nu) nu
        - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta) + M_A nu_c'), nu_r = nu - nu_c,
        nu_c' = [-omega x R^T v_c; 0] (module docstring).
        """
        s = np.asarray(state, dtype=float)
        nu = s[6:]
        thrust_force = self._configuration @ np.asarray(thrusts, dtype=float)
        if current is None:
            force = thrust_force - self.coriolis(nu) - self.damping(nu) - self.restoring(s)
            return self.inverse_mass_matrix @ force
        nu_c = self.current_in_body(s, current)
        nu_r = nu - nu_c
        nu_c_rate = np.zeros(6)
        nu_c_rate[:3] = -cross(nu[3:], nu_c[:3])  # d/dt (R^T v_c) for a constant v_c
        force = (thrust_force - kirchhoff(self.rigid_body_mass_matrix, nu)
                 - kirchhoff(self.added_mass_matrix, nu_r) - self.damping(nu_r)
                 - self.restoring(s) + self.added_mass_matrix @ nu_c_rate)
        return self.inverse_mass_matrix @ force

    # -- public API -------------------------------------------------------------------------

    def derivative(self, state: FloatArray, thrusts: FloatArray,
                   current: FloatArray | None = None) -> FloatArray:
        """d(state)/dt.

        Parameters
        ----------
        state
            (12,) or (k, 12) ``[x, y, z, roll, pitch, yaw, u, v, w, p, q, r]`` (m, rad, m/s,
            rad/s).
        thrusts
            (n,) or (k, n) thrusts of eq. 31, N; a single (n,) row applies to a whole batch.
        current
            (3,) world velocity of the water, m/s (default None: still water); constant in time
            and space, irrotational (module docstring).

        Returns
        -------
        (12,) or (k, 12): ``[x', y', z', roll', pitch', yaw', u', v', w', p', q', r']``.
        A batch is a plain loop; use :mod:`uuvkit.vehicle.kernels` for speed.
        """
        s = np.asarray(state, dtype=float)
        f = np.asarray(thrusts, dtype=float)
        if s.shape[-1:] != (12,) or s.ndim > 2:
            raise InvalidInputError(f"must have shape (12,) or (k, 12), got {s.shape}",
                                    field="state")
        if f.shape[-1:] != (self.n_thrusters,) or f.ndim > 2:
            raise InvalidInputError(
                f"must have shape ({self.n_thrusters},) or (k, {self.n_thrusters}), "
                f"got {f.shape}", field="thrusts")
        if s.ndim == 2:
            f = np.broadcast_to(f, (s.shape[0], self.n_thrusters))
            return np.array([self.derivative(si, fi, current)
                             for si, fi in zip(s, f, strict=True)])
        if f.ndim == 2:
            raise InvalidInputError("a batch of thrusts needs a batch of states",
                                    field="thrusts")
        if current is not None:
            current = np.asarray(current, dtype=float)
            if current.shape != (3,) or not np.all(np.isfinite(current)):
                raise InvalidInputError(f"must be 3 finite numbers (m/s), got {current!r}",
                                        field="current")
        out = np.empty(12)
        out[:3] = rotation_matrix(s[3], s[4], s[5]) @ s[6:9]  # eq. 2
        out[3:6] = euler_rate_matrix(s[3], s[4]) @ s[9:12]
        out[6:] = self.body_acceleration(s, f, current)
        return out

    def kinetic_energy(self, state: FloatArray) -> float:
        """1/2 nu^T (M_RB + M_A) nu, J: rigid body plus added mass."""
        nu = np.asarray(state, dtype=float)[6:12]
        return float(0.5 * nu @ self.mass_matrix @ nu)

    def paper_form(
        self, state: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """M(q), C(q, q'), G(q), H(q) of eq. 30 in the paper's q = [x, y, z, yaw, pitch, roll].

        ``M @ q'' + C + G = H @ thrusts`` holds along every trajectory of :meth:`derivative`.
        See :func:`uuvkit.vehicle.paper.paper_form`.
        """
        from uuvkit.vehicle.paper import paper_form

        return paper_form(self, state)

    def allocate(self, tau: FloatArray, method: AllocationMethod = "auto") -> FloatArray:
        """Thrusts (n,) or (k, n), N, for the generalised force tau (6,) or (k, 6), ignoring
        the thrusters' limits.

        tau = [X, Y, Z, K, M, N] in N and N m; the thrusts achieve exactly that wrench when B has
        full row rank (``"paper"``: eq. 37-38 with unit channel gains; ``"pinv"``: pinv(B);
        ``"auto"``, the default: "paper" where eq. 37 decouples the layout, else "pinv"). For
        the limits, use :meth:`allocator`. See :mod:`uuvkit.vehicle.allocation`.
        """
        allocation = (self.allocation if method == "auto"
                      else make_allocation(self.params.thrusters, method))
        return allocation(tau)

    def thrust_bounds(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper), each (n,): the thrust range of each thruster, N
        (``[-max_reverse_thrust, max_forward_thrust]``)."""
        return (np.array(self.params.thrust_lower, dtype=np.float64),
                np.array(self.params.thrust_upper, dtype=np.float64))

    def axis_limits(self) -> FloatArray:
        """(6, 2) [most negative, most positive] of each axis of tau alone within the thrust
        limits, N or N m; (0, 0) on an axis that is off
        (:func:`uuvkit.vehicle.allocation.axis_limits`)."""
        return axis_limits(self.params.thrusters, *self.thrust_bounds(),
                           self.authority.controllable)

    def thrust_time_constants(self) -> FloatArray:
        """(n,) first-order time constant of each thruster, s (0: instantaneous)."""
        return np.array([t.time_constant for t in self.params.thrusters], dtype=np.float64)

    def allocator(self, *, saturation: Saturation | str = "auto",
                  limit: float = math.inf) -> Allocator:
        """The allocator tau -> thrusts within this vehicle's limits, tightened to ``+-limit`` N.

        ``saturation``: ``"scale"`` or ``"clip"``
        (:class:`uuvkit.vehicle.allocation.SaturatingAllocator`), ``"constrained"``
        (:class:`uuvkit.vehicle.allocation.ConstrainedAllocator`), or ``"auto"`` (default): the
        vehicle's own ``params.allocator``; or any name of :mod:`uuvkit.vehicle.allocators`.
        """
        mode = self.params.allocator if saturation == "auto" else saturation
        make = allocator_factory(mode)  # an unknown name: an error naming the known ones
        lower, upper = self.thrust_bounds()
        lower, upper = np.maximum(lower, -limit), np.minimum(upper, limit)
        return make(self, lower, upper)  # type: ignore[no-any-return]

    def packed(self) -> PackedModel:
        """The constants as plain arrays for :mod:`uuvkit.vehicle.kernels` (fresh copies)."""
        p = self.params
        return PackedModel(
            mass_matrix=np.array(self.mass_matrix),
            inverse_mass_matrix=np.array(self.inverse_mass_matrix),
            configuration=np.ascontiguousarray(self._configuration),
            linear_damping=np.array(p.linear_damping),
            quadratic_damping=np.array(p.quadratic_damping),
            center_of_mass=np.array(p.center_of_mass),
            weight=np.array([p.weight]),
            buoyancy=np.array([p.buoyancy]),
            added_mass=np.array(p.added_mass),
        )
