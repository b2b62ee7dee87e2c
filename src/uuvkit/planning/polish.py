"""Local polish of a spline path: the shortest curve that keeps ``d >= margin`` (SLSQP).

Variables: the n control points (3 n, point-major, inside the search box). The spline is linear
in its knots (:func:`uuvkit.planning.spline.spline_matrix`), so both functions below have exact,
cheap gradients:

- **Length** by Gauss-Legendre quadrature of the speed, ``L = sum_q w_q |f'(k_q)|`` (the arc
  length of eq. 63-64 in the limit nop -> inf), with ``dL/dK = B1^T (w f' / |f'|)``, ``B1`` the
  first-derivative spline matrix at the nodes.
- **Clearance** constraints ``d(f(k_j)) - margin >= 0`` at ``constraint_samples`` parameters
  strictly between the ends, with Jacobian ``grad d(f(k_j)) B(k_j)`` (``grad d`` by central
  differences of the 1-Lipschitz field).

- **Curvature** (optional) ``kappa_max^2 - kappa^2 >= 0`` at the same samples, with
  ``kappa^2 = |f' x f''|^2 / |f'|^6`` and its exact gradient (:func:`curvature_squared`). Without
  it the shortest spline imitates the corners of the shortest polyline by slowing its parameter
  speed to almost zero there: a near-cusp of curvature in the thousands of 1/m.

At the optimum the curve touches ``d = margin`` at some samples; between samples it may dip a
little lower, which is why robust mode polishes at an internal margin above the one it certifies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uuvkit.planning.graded import PlanningField
from uuvkit.planning.spline import spline_matrix

FloatArray = NDArray[np.float64]

#: Gauss-Legendre nodes per quadrature sub-interval, and sub-intervals per knot interval.
_GAUSS_NODES = 8
_SUBINTERVALS = 4


@dataclass(frozen=True)
class PolishResult:
    """Outcome of :func:`polish`.

    Attributes
    ----------
    control_points
        ``(n, 3)`` polished control points, m.
    length
        Quadrature length of the polished curve, m.
    feasible
        True when the dense check keeps ``d >= margin / 2`` everywhere (not a proof).
    iterations
        SLSQP iterations, all rounds.
    message
        SLSQP's exit message.
    """

    control_points: FloatArray
    length: float
    feasible: bool
    iterations: int
    message: str


def _quadrature(n_knots: int) -> tuple[FloatArray, FloatArray]:
    """Gauss-Legendre nodes and weights on [0, 1], no node spanning a knot."""
    nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_NODES)
    edges = np.linspace(0.0, 1.0, (n_knots - 1) * _SUBINTERVALS + 1)
    mid, half = 0.5 * (edges[:-1] + edges[1:]), 0.5 * np.diff(edges)
    return ((mid[:, None] + half[:, None] * nodes).ravel(),
            (half[:, None] * weights).ravel())


def spline_length(knots: FloatArray) -> float:
    """Arc length (m) of the spline through ``knots (N, 3)`` by the quadrature of :func:`polish`."""
    params, weights = _quadrature(knots.shape[0])
    speed = np.linalg.norm(spline_matrix(knots.shape[0], params, 1) @ knots, axis=1)
    return float(weights @ speed)


def curvature_squared(first: FloatArray, second: FloatArray
                      ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Squared curvature ``|a x b|^2 / |a|^6`` (1/m^2) and its gradients in a and b.

    ``first`` (a) and ``second`` (b) are the curve's first and second derivatives ``(m, 3)``
    with respect to any parameter; ``|a x b|^2 = |a|^2 |b|^2 - (a . b)^2``. Returns
    ``kappa^2 (m,)``, ``d kappa^2 / d a (m, 3)``, ``d kappa^2 / d b (m, 3)``.
    """
    aa = np.einsum("ij,ij->i", first, first)
    bb = np.einsum("ij,ij->i", second, second)
    ab = np.einsum("ij,ij->i", first, second)
    cross = np.maximum(aa * bb - ab * ab, 0.0)
    inv6 = 1.0 / np.maximum(aa, 1e-300) ** 3
    value = cross * inv6
    grad_first = (2.0 * (bb[:, None] * first - ab[:, None] * second)
                  - 6.0 * (cross / np.maximum(aa, 1e-300))[:, None] * first) * inv6[:, None]
    grad_second = 2.0 * (aa[:, None] * second - ab[:, None] * first) * inv6[:, None]
    return value, grad_first, grad_second


def polish(
    field: PlanningField,
    control_points: FloatArray,
    *,
    margin: float,
    constraint_samples: int,
    max_curvature: float | None = None,
    max_iterations: int = 40,
    refinements: int = 3,
    dense_samples: int = 2048,
) -> PolishResult:
    """Shorten the spline through start, ``control_points (n, 3)`` and goal, keeping d >= margin.

    Parameters
    ----------
    field
        Planning field (its scene gives start, goal and the box).
    control_points
        Initial control points, m; not modified.
    margin
        Clearance kept at the constraint samples, m.
    constraint_samples
        Number of uniformly spaced parameters in (0, 1) where the constraints are imposed.
    max_curvature
        Largest curvature allowed at those samples, 1/m (None: no limit).
    max_iterations
        SLSQP iteration limit per round.
    refinements
        Extra rounds: after each, the curve is checked at ``dense_samples`` parameters and the
        local minima of d found below ``0.8 margin`` join the clearance parameters (the curve
        may dip between constraint samples, most at sharp edges such as a hole's rim).
    dense_samples
        Parameters of that check.
    """
    from scipy.optimize import minimize

    scene = field.scene
    start = np.asarray(scene.start, dtype=np.float64)
    goal = np.asarray(scene.goal, dtype=np.float64)
    n = control_points.shape[0]
    n_knots = n + 2

    def affine(k: FloatArray, order: int) -> tuple[FloatArray, FloatArray]:
        """f^(order)(k) = inner @ points + ends: the inner-knot matrix and the ends' part."""
        matrix = spline_matrix(n_knots, k, order)
        return matrix[:, 1:-1], np.outer(matrix[:, 0], start) + np.outer(matrix[:, -1], goal)

    params, weights = _quadrature(n_knots)
    speed_inner, speed_ends = affine(params, 1)

    def length_and_gradient(x: FloatArray) -> tuple[float, FloatArray]:
        derivative = speed_inner @ x.reshape(n, 3) + speed_ends  # (q, 3)
        speed = np.linalg.norm(derivative, axis=1)
        unit = derivative / np.maximum(speed, 1e-12)[:, None]
        return float(weights @ speed), (speed_inner.T @ (weights[:, None] * unit)).ravel()

    uniform = np.linspace(0.0, 1.0, constraint_samples + 2)[1:-1]
    constraints = []
    if max_curvature is not None:
        first_inner, first_ends = affine(uniform, 1)
        second_inner, second_ends = affine(uniform, 2)
        limit = float(max_curvature) ** 2

        def bend(x: FloatArray) -> tuple[FloatArray, FloatArray]:
            points = x.reshape(n, 3)
            value, grad_first, grad_second = curvature_squared(
                first_inner @ points + first_ends, second_inner @ points + second_ends)
            jacobian = (first_inner[:, :, None] * grad_first[:, None, :]
                        + second_inner[:, :, None] * grad_second[:, None, :])
            return limit - value, -jacobian.reshape(-1, 3 * n)

        constraints.append({"type": "ineq", "fun": lambda x: bend(x)[0],
                            "jac": lambda x: bend(x)[1]})

    lower = np.tile(np.asarray(scene.bounds_min, dtype=np.float64), n)
    upper = np.tile(np.asarray(scene.bounds_max, dtype=np.float64), n)
    box = list(zip(lower, upper, strict=True))
    x = np.clip(np.asarray(control_points, dtype=np.float64).ravel(), lower, upper)
    k = uniform
    dense_k = np.linspace(0.0, 1.0, dense_samples + 2)[1:-1]
    dense_inner, dense_ends = affine(dense_k, 0)
    iterations, message = 0, ""
    for _ in range(refinements + 1):
        inner_values, ends_values = affine(k, 0)
        cache: dict[str, Any] = {}

        def clearance(x: FloatArray, inner_values: FloatArray = inner_values,
                      ends_values: FloatArray = ends_values,
                      cache: dict[str, Any] = cache) -> tuple[FloatArray, FloatArray]:
            key = x.tobytes()
            if cache.get("key") != key:
                points = inner_values @ x.reshape(n, 3) + ends_values
                d, gradient = field.value_and_gradient(points)
                jacobian = (inner_values[:, :, None] * gradient[:, None, :]).reshape(-1, 3 * n)
                cache.update(key=key, d=d - margin, jacobian=jacobian)
            return cache["d"], cache["jacobian"]

        result = minimize(
            length_and_gradient, x, jac=True, method="SLSQP", bounds=box,
            constraints=[{"type": "ineq", "fun": lambda x, c=clearance: c(x)[0],
                          "jac": lambda x, c=clearance: c(x)[1]}, *constraints],
            options={"maxiter": max_iterations, "ftol": 1e-9},
        )
        x = np.clip(result.x, lower, upper)
        iterations += int(result.nit)
        message = str(result.message)
        dense = field(dense_inner @ x.reshape(n, 3) + dense_ends)
        inner = dense[1:-1]
        minima = np.flatnonzero((inner <= dense[:-2]) & (inner <= dense[2:])
                                & (inner < 0.8 * margin)) + 1
        if minima.size == 0:
            break
        k = np.unique(np.concatenate([k, dense_k[minima]]))
    dense = field(dense_inner @ x.reshape(n, 3) + dense_ends)
    return PolishResult(
        control_points=x.reshape(n, 3),
        length=length_and_gradient(x)[0],
        feasible=bool(np.min(dense) >= 0.5 * margin),
        iterations=iterations,
        message=message,
    )
