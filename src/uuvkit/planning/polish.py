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

- **Travel time** (the time objective, issue 16): with a
  :class:`~uuvkit.planning.travel.TravelModel` the length is replaced by ``V x T`` of the curve
  sampled at ``TIME_SAMPLES_PER_KNOT`` uniform parameters per knot interval (the optimiser's
  slowness on the chords), its gradient by forward differences, all 3 n + 1 curves evaluated
  as one population (the field's gradient is not needed; the truncation error, about
  ``TIME_STEP`` x the curvature of the objective, is far below SLSQP's tolerance).

At the optimum the curve touches ``d = margin`` at some samples; between samples it may dip a
little lower, which is why robust mode polishes at an internal margin above the one it certifies.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.planning.graded import PlanningField
from uuvkit.planning.spline import spline_matrix

if TYPE_CHECKING:
    from uuvkit.planning.travel import TravelModel

#: An objective of the polish: ``x (3 n,)`` -> (value, gradient ``(3 n,)``).
Objective = Callable[[FloatArray], tuple[float, FloatArray]]

#: Gauss-Legendre nodes per quadrature sub-interval, and sub-intervals per knot interval.
_GAUSS_NODES = 8
_SUBINTERVALS = 4
#: Weight (1/m^2) of ``int depth^2 ds`` in the penalty descent that precedes SLSQP from an
#: infeasible start (depth below twice the margin; ds approximated by the chord / samples).
PUSH_WEIGHT = 2.5e4
#: Chords per knot interval of the travel-time objective of the polish.
TIME_SAMPLES_PER_KNOT = 24
#: Step of its forward differences, m.
TIME_STEP = 1e-5


@dataclass(frozen=True, kw_only=True)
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


@dataclass(frozen=True, eq=False)
class PathEnergy:
    """The polish objective of a spline through start, n control points and goal.

    ``J = a L + bending * int kappa^2 ds + uniformity * (int |f'|^2 dk - L^2) / L`` (m), all by
    Gauss-Legendre quadrature in k (8 nodes on 4 sub-intervals of every knot interval), with its
    exact gradient in the point-major control points ``x (3 n,)``.

    Parameters
    ----------
    n_control_points
        n.
    start, goal
        ``(3,)`` end points, m.
    bending
        Weight of the elastic energy, m.
    uniformity
        Weight of the speed-uniformity term (>= 0 by Cauchy-Schwarz, 0 at constant speed).
    length_weight
        a (1: the length; 0 when the travel time replaces it).
    """

    n_control_points: int
    start: FloatArray
    goal: FloatArray
    bending: float = 0.0
    uniformity: float = 0.0
    length_weight: float = 1.0
    _weights: FloatArray = dataclasses.field(init=False, repr=False)
    _first: FloatArray = dataclasses.field(init=False, repr=False)
    _first_ends: FloatArray = dataclasses.field(init=False, repr=False)
    _second: FloatArray = dataclasses.field(init=False, repr=False)
    _second_ends: FloatArray = dataclasses.field(init=False, repr=False)

    def __post_init__(self) -> None:
        n_knots = self.n_control_points + 2
        params, weights = _quadrature(n_knots)
        first = spline_matrix(n_knots, params, 1)
        second = spline_matrix(n_knots, params, 2)
        start = np.asarray(self.start, dtype=np.float64)
        goal = np.asarray(self.goal, dtype=np.float64)
        object.__setattr__(self, "_weights", weights)
        object.__setattr__(self, "_first", first[:, 1:-1])
        object.__setattr__(self, "_first_ends",
                           np.outer(first[:, 0], start) + np.outer(first[:, -1], goal))
        object.__setattr__(self, "_second", second[:, 1:-1])
        object.__setattr__(self, "_second_ends",
                           np.outer(second[:, 0], start) + np.outer(second[:, -1], goal))

    def length(self, x: FloatArray) -> float:
        """Arc length L (m) of the curve of ``x``."""
        derivative = self._first @ np.reshape(x, (-1, 3)) + self._first_ends
        return float(self._weights @ np.linalg.norm(derivative, axis=1))

    def value_and_gradient(self, x: FloatArray) -> tuple[float, FloatArray]:
        """J (m) and dJ/dx ``(3 n,)``."""
        points = np.reshape(x, (-1, 3))
        weights = self._weights[:, None]
        derivative = self._first @ points + self._first_ends  # (q, 3)
        speed = np.maximum(np.linalg.norm(derivative, axis=1), 1e-12)
        unit = derivative / speed[:, None]
        total = float(self._weights @ speed)
        value = self.length_weight * total
        grad_first = self.length_weight * weights * unit  # dL / df'
        grad_second = np.zeros_like(derivative)
        if self.uniformity != 0.0:
            # (E - L^2) / L with E = int |f'|^2 dk: dE/df' = 2 w f', dL/df' = w f' / |f'|
            energy = float(self._weights @ (speed * speed))
            value += self.uniformity * (energy / total - total)
            grad_first = grad_first + self.uniformity * (
                2.0 * weights * derivative / total - (energy / total**2 + 1.0) * weights * unit)
        if self.bending != 0.0:
            # int kappa^2 ds = sum_q w_q kappa_q^2 |f'_q|, by the product rule
            bend, bend_first, bend_second = curvature_squared(
                derivative, self._second @ points + self._second_ends)
            value += self.bending * float(self._weights @ (bend * speed))
            grad_first = grad_first + self.bending * weights * (
                bend_first * speed[:, None] + bend[:, None] * unit)
            grad_second = self.bending * weights * bend_second * speed[:, None]
        gradient = self._first.T @ grad_first + self._second.T @ grad_second
        return value, gradient.ravel()


@dataclass(frozen=True, eq=False)
class _Curve:
    """The spline through start, n control points and goal, as affine maps of the points."""

    n: int
    start: FloatArray
    goal: FloatArray

    def affine(self, k: FloatArray, order: int) -> tuple[FloatArray, FloatArray]:
        """f^(order)(k) = inner @ points + ends: the inner-knot matrix and the ends' part."""
        matrix = spline_matrix(self.n + 2, k, order)
        return matrix[:, 1:-1], (np.outer(matrix[:, 0], self.start)
                                 + np.outer(matrix[:, -1], self.goal))


def _timed_objective(curve: _Curve, shaping: Objective, travel: TravelModel) -> Objective:
    """``V x T`` (m) of the curve on ``TIME_SAMPLES_PER_KNOT`` chords per knot interval plus
    ``shaping`` (bending and uniformity), with the gradient by forward differences, all
    ``3 n + 1`` curves evaluated as one population."""
    n = curve.n
    time_inner, time_ends = curve.affine(np.linspace(0.0, 1.0, TIME_SAMPLES_PER_KNOT
                                                     * (n + 1) + 1), 0)
    steps = np.vstack([np.zeros(3 * n), TIME_STEP * np.eye(3 * n)])

    def timed(x: FloatArray) -> tuple[float, FloatArray]:
        curves = (x[None] + steps).reshape(-1, n, 3)
        polylines = np.einsum("qi,pij->pqj", time_inner, curves) + time_ends
        cost = travel.chords(polylines).cost()
        value, gradient = shaping(x)
        change = (cost[1:] - cost[0]) / TIME_STEP
        return value + float(cost[0]), gradient + change

    return timed


def clearance_constraint(field: PlanningField, curve: _Curve, k: FloatArray,
                         margin: float) -> dict[str, Any]:
    """SLSQP's ``d(f(k_j)) - margin >= 0`` at the parameters ``k``, with its Jacobian."""
    inner, ends = curve.affine(k, 0)
    n = curve.n
    cache: dict[str, Any] = {}

    def evaluate(x: FloatArray) -> tuple[FloatArray, FloatArray]:
        key = x.tobytes()
        if cache.get("key") != key:
            d, gradient = field.value_and_gradient(inner @ x.reshape(n, 3) + ends)
            jacobian = (inner[:, :, None] * gradient[:, None, :]).reshape(-1, 3 * n)
            cache.update(key=key, value=d - margin, jacobian=jacobian)
        return cache["value"], cache["jacobian"]

    return {"type": "ineq", "fun": lambda x: evaluate(x)[0], "jac": lambda x: evaluate(x)[1]}


def curvature_constraint(curve: _Curve, k: FloatArray, limit: float) -> dict[str, Any]:
    """SLSQP's ``limit^2 - kappa^2 >= 0`` at the parameters ``k``, with its Jacobian."""
    first_inner, first_ends = curve.affine(k, 1)
    second_inner, second_ends = curve.affine(k, 2)
    n = curve.n

    def evaluate(x: FloatArray) -> tuple[FloatArray, FloatArray]:
        points = x.reshape(n, 3)
        value, grad_first, grad_second = curvature_squared(
            first_inner @ points + first_ends, second_inner @ points + second_ends)
        jacobian = (first_inner[:, :, None] * grad_first[:, None, :]
                    + second_inner[:, :, None] * grad_second[:, None, :])
        return limit**2 - value, -jacobian.reshape(-1, 3 * n)

    return {"type": "ineq", "fun": lambda x: evaluate(x)[0], "jac": lambda x: evaluate(x)[1]}


def _push_out(field: PlanningField, curve: _Curve, objective: Objective, x: FloatArray,
              box: list[tuple[float, float]], uniform: FloatArray, margin: float,
              max_iterations: int) -> tuple[FloatArray, int]:
    """From an infeasible start, a smooth quadratic-penalty descent out of the obstacles
    (L-BFGS-B): SLSQP's linearised constraints are inconsistent deep inside thin walls."""
    from scipy.optimize import minimize

    n = curve.n
    uniform_inner, uniform_ends = curve.affine(uniform, 0)
    push = PUSH_WEIGHT * float(np.linalg.norm(curve.goal - curve.start)) / uniform.size  # x ds

    def pushed(x: FloatArray) -> tuple[float, FloatArray]:
        value, gradient = objective(x)
        d, grad_d = field.value_and_gradient(uniform_inner @ x.reshape(n, 3) + uniform_ends)
        depth = np.maximum(0.0, 2.0 * margin - d)
        value += push * float(depth @ depth)
        gradient = gradient - 2.0 * push * (
            uniform_inner.T @ (depth[:, None] * grad_d)).ravel()
        return value, gradient

    pre = minimize(pushed, x, jac=True, method="L-BFGS-B", bounds=box,
                   options={"maxiter": max_iterations})
    return pre.x, int(pre.nit)


@dataclass(frozen=True, eq=False)
class _DenseCheck:
    """The curve at many parameters ``k``: where it dips below the margin or bends beyond the
    limit between the constraint samples (the next round constrains there)."""

    n: int
    k: FloatArray
    position: tuple[FloatArray, FloatArray]
    first: tuple[FloatArray, FloatArray]
    second: tuple[FloatArray, FloatArray]

    @classmethod
    def of(cls, curve: _Curve, samples: int) -> _DenseCheck:
        """``samples`` uniform parameters strictly inside (0, 1)."""
        k = np.linspace(0.0, 1.0, samples + 2)[1:-1]
        return cls(curve.n, k, curve.affine(k, 0), curve.affine(k, 1), curve.affine(k, 2))

    def distances(self, field: PlanningField, x: FloatArray) -> FloatArray:
        inner, ends = self.position
        return np.asarray(field(inner @ x.reshape(self.n, 3) + ends), dtype=np.float64)

    def peaks(self, values: FloatArray, keep: NDArray[np.bool_]) -> FloatArray:
        """Parameters of the samples that are local maxima of ``values`` and kept."""
        middle = values[1:-1]
        peak = (middle >= values[:-2]) & (middle >= values[2:]) & keep[1:-1]
        return self.k[np.flatnonzero(peak) + 1]

    def curvature(self, x: FloatArray) -> FloatArray:
        points = x.reshape(self.n, 3)
        (first, first_ends), (second, second_ends) = self.first, self.second
        bend, _, _ = curvature_squared(first @ points + first_ends,
                                       second @ points + second_ends)
        return bend


def polish(
    field: PlanningField,
    control_points: FloatArray,
    *,
    margin: float,
    constraint_samples: int,
    max_curvature: float | None = None,
    curvature_samples: int | None = None,
    bending: float = 0.0,
    uniformity: float = 0.0,
    trust_radius: float | None = None,
    max_iterations: int = 40,
    refinements: int = 3,
    dense_samples: int = 2048,
    band: float = 0.3,
    travel: TravelModel | None = None,
) -> PolishResult:
    """Shorten the spline through start, ``control_points (n, 3)`` and goal, keeping d >= margin.

    Parameters
    ----------
    field, control_points
        Planning field (its scene gives start, goal and the box); initial points, m (kept).
    margin, constraint_samples, band
        Clearance (m) kept at ``constraint_samples`` uniform parameters in (0, 1); a round
        imposes it only where the curve is within ``band`` (m) of ``margin`` at its start.
    max_curvature, curvature_samples
        Largest curvature allowed, 1/m (None: no limit), at ``curvature_samples`` uniform
        parameters (default: a quarter of ``constraint_samples``).
    bending, uniformity
        Weights of the elastic energy ``int kappa^2 ds`` (m; keeps near-cusps away between the
        curvature samples) and of ``(int |f'|^2 dk - L^2) / L`` (zero exactly at constant
        parameter speed, by Cauchy-Schwarz; keeps the speed from dropping to zero, where the
        curvature of a spline blows up, for example at the start).
    trust_radius
        Points stay within this distance (m, per axis) of their start (None: the box only).
    max_iterations, refinements, dense_samples
        SLSQP iterations per round; extra rounds: after each the curve is checked at
        ``dense_samples`` parameters, and the local minima of d below ``0.8 margin`` (dips
        between samples, most at sharp edges such as a hole's rim) and the local maxima of the
        curvature above ``1.05 max_curvature`` join the constraints.
    travel
        None: shorten the curve. A travel model: minimise ``V x T`` instead (module docstring).

    Returns
    -------
    PolishResult
        The polished control points, their length and whether the dense check passed.
    """
    scene = field.scene
    n = control_points.shape[0]
    curve = _Curve(n, np.asarray(scene.start, dtype=np.float64),
                   np.asarray(scene.goal, dtype=np.float64))
    energy = PathEnergy(n, curve.start, curve.goal, bending=bending, uniformity=uniformity,
                        length_weight=1.0 if travel is None else 0.0)
    objective: Objective = energy.value_and_gradient if travel is None else \
        _timed_objective(curve, energy.value_and_gradient, travel)
    lower = np.tile(np.asarray(scene.bounds_min, dtype=np.float64), n)
    upper = np.tile(np.asarray(scene.bounds_max, dtype=np.float64), n)
    x = np.clip(np.asarray(control_points, dtype=np.float64).ravel(), lower, upper)
    if trust_radius is not None:
        lower = np.maximum(lower, x - trust_radius)
        upper = np.minimum(upper, x + trust_radius)
    box = list(zip(lower, upper, strict=True))
    uniform = np.linspace(0.0, 1.0, constraint_samples + 2)[1:-1]
    bend_k = np.linspace(0.0, 1.0, (curvature_samples or max(2, constraint_samples // 4)) + 2)
    dense = _DenseCheck.of(curve, dense_samples)
    iterations = 0
    if float(np.min(dense.distances(field, x))) < margin:
        pushed, iterations = _push_out(field, curve, objective, x, box, uniform, margin,
                                       max_iterations)
        x = np.clip(pushed, lower, upper)
    x, more, message = _rounds(field, curve, objective, x, (lower, upper), dense, uniform,
                               bend_k[1:-1], margin=margin, band=band,
                               max_curvature=max_curvature, max_iterations=max_iterations,
                               refinements=refinements)
    return PolishResult(control_points=x.reshape(n, 3), length=energy.length(x),
                        feasible=bool(np.min(dense.distances(field, x)) >= 0.5 * margin),
                        iterations=iterations + more, message=message)


def _rounds(field: PlanningField, curve: _Curve, objective: Objective, x: FloatArray,
            limits: tuple[FloatArray, FloatArray], dense: _DenseCheck, uniform: FloatArray,
            bend_k: FloatArray, *, margin: float, band: float, max_curvature: float | None,
            max_iterations: int, refinements: int) -> tuple[FloatArray, int, str]:
    """SLSQP rounds: each constrains the nearly active uniform samples and the dips and sharp
    bends the dense check found after the round before. Returns ``x``, iterations, message."""
    from scipy.optimize import minimize

    lower, upper = limits
    box = list(zip(lower, upper, strict=True))
    uniform_inner, uniform_ends = curve.affine(uniform, 0)
    extra_k = np.empty(0)
    iterations, message = 0, ""
    for _ in range(refinements + 1):
        near = uniform_inner @ x.reshape(curve.n, 3) + uniform_ends
        active = uniform[field(near) < margin + band]
        constraints = []
        clearance_k = np.unique(np.concatenate([active, extra_k]))
        if clearance_k.size:
            constraints.append(clearance_constraint(field, curve, clearance_k, margin))
        if max_curvature is not None:
            constraints.append(curvature_constraint(curve, bend_k, float(max_curvature)))
        result = minimize(objective, x, jac=True, method="SLSQP", bounds=box,
                          constraints=constraints,
                          options={"maxiter": max_iterations, "ftol": 1e-9})
        x = np.clip(result.x, lower, upper)
        iterations += int(result.nit)
        message = str(result.message)
        distances = dense.distances(field, x)
        deep = dense.peaks(-distances, distances < 0.8 * margin)
        sharp = np.empty(0)
        if max_curvature is not None:
            bend = dense.curvature(x)
            sharp = dense.peaks(bend, bend > (1.05 * max_curvature) ** 2)
        if deep.size == 0 and sharp.size == 0:
            break
        extra_k = np.concatenate([extra_k, deep])
        bend_k = np.unique(np.concatenate([bend_k, sharp]))
    return x, iterations, message
