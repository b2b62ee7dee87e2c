"""An independent derivation of the equations of motion: the paper's Lagrange equations (eq. 5-6)
with generalised forces from virtual works (eq. 13-18, 24-26, 28), derived with SymPy in the
paper's coordinates q = [x, y, z, yaw, pitch, roll], evaluated at random states and compared with
the body-frame Newton-Euler model (``derivative``) and with its ``paper_form``.

Nothing here uses uuvkit's frames or model code: R is rebuilt from eq. 2, the body angular
velocity from the chain of frames A3 -> A2 -> A1 -> B of the paper's figure 3, and the kinetic
energy is that of eq. 5 (with the centre of mass at P_G) plus the added-mass energy
1/2 nu^T M_a nu.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
import sympy as sp

from uuvkit.vehicle import Thruster, VehicleModel, VehicleParams, preset_params

#: The symbolic derivation takes a few seconds of CPU.
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("sympy-lagrange")]

N_SAMPLES = 120
RELATIVE = 1e-9


def _rz(a: Any) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def _ry(a: Any) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def _rx(a: Any) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


@pytest.fixture(scope="module")
def lagrange() -> dict[str, Callable[..., Any]]:
    """Lambdified pieces of the Lagrange equations; arguments (q, q', params...)."""
    q = sp.symbols("x y z yaw pitch roll")
    qd = sp.symbols("xd yd zd yawd pitchd rolld")
    yaw, pitch, roll = q[3], q[4], q[5]
    m, g = sp.symbols("m g")
    i00, i11, i22, i01, i02, i12 = sp.symbols("i00 i11 i22 i01 i02 i12")
    inertia = sp.Matrix([[i00, i01, i02], [i01, i11, i12], [i02, i12, i22]])
    p_g = sp.Matrix(sp.symbols("xg yg zg"))
    added = sp.symbols("ma0:6")
    params = [m, g, i00, i11, i22, i01, i02, i12, *p_g, *added]

    R = _rz(yaw) * _ry(pitch) * _rx(roll)  # eq. 2
    # body angular velocity: each Euler rate about its own axis, expressed in {B}
    omega_b = (_rx(roll).T * _ry(pitch).T * sp.Matrix([0, 0, qd[3]])
               + _rx(roll).T * sp.Matrix([0, qd[4], 0]) + sp.Matrix([qd[5], 0, 0]))
    omega_e = R * omega_b
    v_e = sp.Matrix(qd[:3])
    v_g = v_e + omega_e.cross(R * p_g)  # eq. 3
    nu = sp.Matrix.vstack(R.T * v_e, omega_b)  # eq. 23
    half = sp.Rational(1, 2)
    kinetic = (half * m * (v_g.T * v_g)[0] + half * (omega_b.T * inertia * omega_b)[0]
               + half * sum(added[i] * nu[i] ** 2 for i in range(6)))  # eq. 5 + added mass
    potential = m * g * (q[2] + (R * p_g)[2])  # eq. 5: m g h_G, z up

    dk_dqd = sp.Matrix([kinetic.diff(v) for v in qd])
    mass = dk_dqd.jacobian(qd)
    # d/dt dT/dq' - M q'' - dT/dq: the velocity terms of Lagrange's equations (eq. 6)
    kinetic_rest = dk_dqd.jacobian(q) * sp.Matrix(qd) - sp.Matrix([kinetic.diff(v) for v in q])
    gravity = sp.Matrix([potential.diff(v) for v in q])
    jac_nu = nu.jacobian(qd)  # nu = jac_nu q' (depends on q only)
    nu_rate_term = nu.jacobian(q) * sp.Matrix(qd)  # nu' = jac_nu q'' + this

    args = [*q, *qd, *params]

    def fn(expr: Any) -> Callable[..., Any]:
        return sp.lambdify(args, expr, modules="numpy", cse=True)

    # Virtual work of thruster k (eq. 13-18): F_k ((R^T (dP + dA x (R P_k)))^T d_k); the virtual
    # rotation dA is omega_e with q' replaced by dq, so the generalised force is d(power)/dq'.
    @functools.cache
    def thruster_matrix(thrusters: tuple[Thruster, ...]) -> Callable[..., Any]:
        forces = sp.symbols(f"F0:{len(thrusters)}")
        power = sum(
            (f * (R.T * (v_e + omega_e.cross(R * sp.Matrix(t.position)))).dot(
                sp.Matrix(t.direction)) for f, t in zip(forces, thrusters, strict=True)),
            sp.Integer(0),
        )
        return fn(sp.Matrix([power.diff(v) for v in qd]).jacobian(forces))

    return {
        "mass": fn(mass),
        "kinetic_rest": fn(kinetic_rest),
        "gravity": fn(gravity),
        "jac_nu": fn(jac_nu),
        "nu_rate_term": fn(nu_rate_term),
        "thruster_matrix": thruster_matrix,
    }


def _param_values(p: VehicleParams) -> list[float]:
    inertia = np.array(p.inertia)
    return [p.mass, p.gravity, inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1],
            inertia[0, 2], inertia[1, 2], *p.center_of_mass, *p.added_mass]


def _lagrange_solution(lagrange: dict[str, Any], p: VehicleParams, q: np.ndarray,
                       qd: np.ndarray, thrusts: np.ndarray) -> dict[str, np.ndarray]:
    """q'', nu', and the terms of eq. 30, from the symbolic Lagrange equations."""
    args = [*q, *qd, *_param_values(p)]
    mass = np.array(lagrange["mass"](*args), dtype=float)
    jac = np.array(lagrange["jac_nu"](*args), dtype=float)
    nu = jac @ qd
    # Hydrodynamic drag (eq. 24-25) through its virtual work (eq. 26): Q = jac^T T_D
    drag = -(np.array(p.linear_damping) + np.array(p.quadratic_damping) * np.abs(nu)) * nu
    H = np.array(lagrange["thruster_matrix"](p.thrusters)(*args), dtype=float)
    buoyancy = np.array([0.0, 0.0, p.buoyancy, 0.0, 0.0, 0.0])  # eq. 28: F_Vw dz
    C = np.ravel(lagrange["kinetic_rest"](*args)) - jac.T @ drag
    G = np.ravel(lagrange["gravity"](*args)) - buoyancy
    qdd = np.linalg.solve(mass, H @ thrusts - C - G)
    nu_dot = jac @ qdd + np.ravel(lagrange["nu_rate_term"](*args))
    return {"M": mass, "C": C, "G": G, "H": H, "qdd": qdd, "nu": nu, "nu_dot": nu_dot}


def _assert_relative(actual: np.ndarray, expected: np.ndarray, what: str) -> None:
    scale = float(np.max(np.abs(expected)))
    error = float(np.max(np.abs(np.asarray(actual) - expected)))
    assert error <= RELATIVE * scale, f"{what}: error {error:.3g} vs scale {scale:.3g}"


def _offset_params() -> VehicleParams:
    """mUUV-WJ-1 with the centre of mass off the centre of volume and a full inertia tensor."""
    return dataclasses.replace(
        preset_params("mUUV-WJ-1"),
        center_of_mass=(0.004, -0.003, -0.012),
        inertia=((0.0121, 0.0006, -0.0004), (0.0006, 0.0160, 0.0003), (-0.0004, 0.0003, 0.0253)),
        volume=0.0024,
    )


def _samples(seed: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(N_SAMPLES):
        q = np.concatenate([rng.uniform(-20.0, 20.0, 3), rng.uniform(-np.pi, np.pi, 1),
                            rng.uniform(-1.3, 1.3, 1), rng.uniform(-np.pi, np.pi, 1)])
        qd = np.concatenate([rng.uniform(-1.0, 1.0, 3), rng.uniform(-2.0, 2.0, 3)])
        out.append((q, qd, rng.uniform(-3.0, 3.0, 6)))
    return out


@pytest.mark.parametrize("which", ["preset", "offset_centre_of_mass"])
def test_lagrange_equations_agree_with_newton_euler(lagrange: dict[str, Any],
                                                   which: str) -> None:
    params = preset_params("mUUV-WJ-1") if which == "preset" else _offset_params()
    model = VehicleModel(params)
    for q, qd, thrusts in _samples(seed=7 if which == "preset" else 8):
        expected = _lagrange_solution(lagrange, params, q, qd, thrusts)
        state = np.concatenate([q[:3], [q[5], q[4], q[3]], expected["nu"]])
        rate = model.derivative(state, thrusts)
        _assert_relative(rate[6:], expected["nu_dot"], "body acceleration nu'")
        _assert_relative(rate[:6], qd[[0, 1, 2, 5, 4, 3]], "pose rates")


def test_paper_form_matches_the_lagrange_terms(lagrange: dict[str, Any]) -> None:
    params = _offset_params()
    model = VehicleModel(params)
    for q, qd, thrusts in _samples(seed=9)[:40]:
        expected = _lagrange_solution(lagrange, params, q, qd, thrusts)
        state = np.concatenate([q[:3], [q[5], q[4], q[3]], expected["nu"]])
        M, C, G, H = model.paper_form(state)
        for name, value in (("M", M), ("C", C), ("G", G), ("H", H)):
            _assert_relative(value, expected[name], name)
