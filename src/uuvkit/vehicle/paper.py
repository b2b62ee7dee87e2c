"""The paper's form of the equations of motion, M(q) q'' + C(q, q') + G(q) = H(q) U (eq. 30).

The paper writes the dynamics in q = [x, y, z, theta(yaw), phi(pitch), psi(roll)] (eq. 6) from
Lagrange's equations. uuvkit integrates the equivalent body-frame form
(:mod:`uuvkit.vehicle.model`), ``M_b nu' + n(nu) + g(eta) = B U``, and derives eq. 30 from it
through the velocity Jacobian J(q) with nu = J(q) q'::

    J(q) = blockdiag(R^T, W(roll, pitch)) @ P

where R is eq. 2, W maps Euler rates [roll', pitch', yaw'] to body rates [p, q, r] (the inverse
of :func:`uuvkit.frames.euler_rate_matrix`) and P the permutation from the paper's order to ours.
Then nu' = J q'' + J' q', and multiplying the body equations by J^T (the virtual work of a body
wrench tau is tau . J dq, so its generalised force is J^T tau, eq. 13-29) gives::

    M(q)       = J^T M_b J                                     (rigid body + added mass)
    C(q, q')   = J^T (M_b J' q' + C(nu) nu + D(nu) nu)         (Coriolis, centripetal, damping)
    G(q)       = J^T g(eta)                                    (weight and buoyancy)
    H(q)       = J^T B                                         (thrusters)

Lagrange's equations of the kinetic energy 1/2 q'^T M(q) q' give the same M, C and G; the tests
check it with an independent symbolic derivation.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.frames import cross, euler_rate_matrix, rotation_matrix, to_paper_q


class BodyTerms(Protocol):
    """The body-frame terms eq. 30 is built from: what :class:`uuvkit.vehicle.VehicleModel`
    has (named by its members, not imported: the model calls :func:`paper_form`)."""

    @property
    def mass_matrix(self) -> FloatArray:
        """M_b (6, 6): rigid body plus added mass."""
        ...

    def coriolis(self, nu: FloatArray) -> FloatArray:
        """C(nu) nu (6,), N and N m."""
        ...

    def damping(self, nu: FloatArray) -> FloatArray:
        """D(nu) nu (6,), N and N m."""
        ...

    def restoring(self, state: FloatArray) -> FloatArray:
        """g(eta) (6,), N and N m."""
        ...

    def configuration_matrix(self) -> FloatArray:
        """B (6, n)."""
        ...


#: Pose order: ours [x, y, z, roll, pitch, yaw] <-> the paper's [x, y, z, yaw, pitch, roll].
_PAPER_ORDER = np.array([0, 1, 2, 5, 4, 3])


def body_rate_matrix(roll: float, pitch: float) -> FloatArray:
    """W, (3, 3): [p, q, r] = W @ [roll', pitch', yaw'] (inverse of the Euler-rate matrix)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    return np.array([[1.0, 0.0, -sp], [0.0, cr, sr * cp], [0.0, -sr, cr * cp]])


def velocity_jacobian(state: FloatArray) -> FloatArray:
    """J(q), (6, 6): nu = J @ q' with q the paper's generalised coordinates."""
    s = np.asarray(state, dtype=float)
    J = np.zeros((6, 6))
    J[:3, :3] = rotation_matrix(s[3], s[4], s[5]).T
    J[3:, 3:] = body_rate_matrix(s[3], s[4])
    return J[:, _PAPER_ORDER]  # columns follow q: nu = J_ours @ eta' with eta' = q'[order]


def paper_velocity(state: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(q, q'), each (6,), of a state in the paper's order [x, y, z, yaw, pitch, roll]."""
    s = np.asarray(state, dtype=float)
    eta_rate = np.empty(6)
    eta_rate[:3] = rotation_matrix(s[3], s[4], s[5]) @ s[6:9]
    eta_rate[3:] = euler_rate_matrix(s[3], s[4]) @ s[9:12]
    return to_paper_q(s[:6]), to_paper_q(eta_rate)


def jacobian_rate_term(state: FloatArray) -> FloatArray:
    """J' q', (6,), at a state: nu' = J q'' + J' q'."""
    s = np.asarray(state, dtype=float)
    roll, pitch = s[3], s[4]
    v, omega = s[6:9], s[9:12]
    roll_rate, pitch_rate, yaw_rate = euler_rate_matrix(roll, pitch) @ omega
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    out = np.empty(6)
    out[:3] = cross(v, omega)  # (R^T)' = -S(omega) R^T
    out[3] = -cp * pitch_rate * yaw_rate
    out[4] = -sr * roll_rate * pitch_rate + (cr * cp * roll_rate - sr * sp * pitch_rate) * yaw_rate
    out[5] = -cr * roll_rate * pitch_rate - (sr * cp * roll_rate + cr * sp * pitch_rate) * yaw_rate
    return out


def paper_form(
    model: BodyTerms, state: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """M (6, 6), C (6,), G (6,), H (6, n) of eq. 30 at ``state`` (module docstring).

    Units follow q: rows 0-2 are forces (N), rows 3-5 moments (N m) about yaw, pitch and roll.
    """
    s = np.asarray(state, dtype=float)
    nu = s[6:12]
    J = velocity_jacobian(s)
    velocity_terms = (model.mass_matrix @ jacobian_rate_term(s)
                      + model.coriolis(nu) + model.damping(nu))
    M = J.T @ model.mass_matrix @ J
    return 0.5 * (M + M.T), J.T @ velocity_terms, J.T @ model.restoring(s), \
        J.T @ model.configuration_matrix()
