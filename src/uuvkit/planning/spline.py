"""The path curve of eq. 59-61: a not-a-knot cubic spline through start, control points, goal.

MATLAB's ``spline(i, p, k)`` with the knot parameters ``i = 0, 1/(n+1), ..., n/(n+1), 1``
(eq. 61) and ``k`` in [0, 1]. Each coordinate (x, y, z) is an independent spline of the same
parameter. With fewer than four knots MATLAB (and scipy) fall back to the interpolating
polynomial: a parabola through three knots (n = 1), a line through two (n = 0); so does uuvkit.

Spline values at fixed parameters are **linear** in the knot values: ``f(params) = B @ knots``
with ``B = spline_matrix(n_knots, params)`` of shape ``(len(params), n_knots)``. That matrix is
derived here once from the not-a-knot moment equations (no scipy) and cached, so a whole
population of candidate paths is sampled with one matrix product (:func:`path_samples`).

Moment form (uniform knots t_i = i h, h = 1 / (n_knots - 1), moments M_i = f''(t_i))::

    M_{i-1} + 4 M_i + M_{i+1} = 6 (y_{i-1} - 2 y_i + y_{i+1}) / h^2,   i = 1 .. N-2
    M_0 - 2 M_1 + M_2 = 0,   M_{N-3} - 2 M_{N-2} + M_{N-1} = 0         (not-a-knot: f''' continuous
                                                                        at t_1 and t_{N-2})
    on [t_k, t_k + h], s = t - t_k:
    f = y_k + b_k s + M_k s^2 / 2 + (M_{k+1} - M_k) s^3 / (6 h),
    b_k = (y_{k+1} - y_k) / h - h (2 M_k + M_{k+1}) / 6.

Outside [0, 1] the end polynomials are extended (as MATLAB and scipy do).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray, IntArray
from uuvkit.errors import ParameterError

#: Largest spacing between the dense samples written with a path, m (at most 5 cm).
DENSE_SPACING = 0.02
#: Gauss-Legendre nodes per sub-interval for arc length.
_GAUSS_NODES = 8
#: Sub-intervals per knot interval for arc length and arc-length resampling.
_SUBDIVISIONS = 32
#: Most Gauss nodes in a path's table of arc lengths: a path of more than 16385 knots (a
#: survey's, whose knot intervals are a metre or less) gets fewer sub-intervals per knot
#: interval, at least one (8 nodes on a metre of a smooth cubic are still exact to ~1e-12).
_TABLE_NODES = 1 << 22
#: Newton steps that invert arc length in :meth:`SplinePath.resample_parameters`.
_NEWTON_STEPS = 6
#: A Newton step (in k) below which the inversion has converged: a few ulps of k in [0, 1].
_CONVERGED = 1e-15
#: Pieces integrated (and targets inverted) at once by :meth:`SplinePath._integrate_speed` and
#: :meth:`SplinePath.resample_parameters`: about 30 MB of scratch, whatever the path's length.
_BLOCK = 1 << 16


def knot_parameters(n_knots: int) -> FloatArray:
    """Uniform knot parameters 0, 1/(N-1), ..., 1 (eq. 61), shape ``(n_knots,)``."""
    _check_knot_count(n_knots)
    return np.linspace(0.0, 1.0, n_knots)


def sample_parameters(nop: int) -> FloatArray:
    """The nop sample parameters o_1 = 0, ..., o_nop = 1 of eq. 65, shape ``(nop,)``."""
    if isinstance(nop, bool) or not isinstance(nop, int | np.integer) or nop < 2:
        raise ParameterError(f"must be an integer >= 2, got {nop!r}", field="samples")
    return np.linspace(0.0, 1.0, int(nop))


def _check_knot_count(n_knots: int) -> None:
    if isinstance(n_knots, bool) or not isinstance(n_knots, int | np.integer) or n_knots < 2:
        raise ParameterError(
            f"a spline needs >= 2 knots (start and goal), got {n_knots!r}", field="n_knots"
        )


@functools.cache
def moment_matrix(n_knots: int) -> FloatArray:
    """Matrix ``(N, N)`` mapping knot values to the moments f''(t_i) of the not-a-knot spline."""
    _check_knot_count(n_knots)
    n = int(n_knots)
    h = 1.0 / (n - 1)
    moments: FloatArray
    if n == 2:  # a line
        moments = np.zeros((2, 2))
    elif n == 3:  # a parabola: one constant second derivative
        moments = np.tile(np.array([1.0, -2.0, 1.0]) / h**2, (3, 1))
    else:
        lhs = np.zeros((n, n))
        rhs = np.zeros((n, n))
        lhs[0, :3] = (1.0, -2.0, 1.0)
        lhs[-1, -3:] = (1.0, -2.0, 1.0)
        for i in range(1, n - 1):
            lhs[i, i - 1 : i + 2] = (1.0, 4.0, 1.0)
            rhs[i, i - 1 : i + 2] = np.array([1.0, -2.0, 1.0]) * (6.0 / h**2)
        moments = np.asarray(np.linalg.solve(lhs, rhs), dtype=np.float64)
    moments.setflags(write=False)
    return moments


#: Above this many knots the moments are solved as a banded system (a survey path has 10^3-10^4
#: knots: the dense (N, N) inverse of :func:`moment_matrix` would take O(N^3) time and N^2 memory).
BANDED_KNOTS = 256


def _knot_moments(knots: FloatArray) -> FloatArray:
    """Moments ``(N, 3)`` of the not-a-knot spline through ``knots (N, 3)``.

    The same equations as :func:`moment_matrix` (module docstring); for N > :data:`BANDED_KNOTS`
    solved in O(N) as the tridiagonal system they reduce to
    (:func:`uuvkit.planning.spline_kernels.not_a_knot_moments`).
    """
    n = knots.shape[0]
    if n <= BANDED_KNOTS:
        return moment_matrix(n) @ knots
    from uuvkit.planning.spline_kernels import not_a_knot_moments

    return np.asarray(not_a_knot_moments(np.ascontiguousarray(knots)), dtype=np.float64)


def spline_matrix(n_knots: int, params: ArrayLike, order: int = 0) -> FloatArray:
    """Matrix ``B (len(params), n_knots)`` with ``f^(order)(params) = B @ knot_values``.

    Parameters
    ----------
    n_knots
        Number of knots N = n + 2 (start, n control points, goal), >= 2.
    params
        Curve parameters k (1-D), normally in [0, 1].
    order
        Derivative order with respect to k: 0 (values), 1, 2 or 3.

    Returns
    -------
    ndarray
        ``(len(params), n_knots)``.
    """
    if order not in (0, 1, 2, 3):
        raise ParameterError(f"must be 0, 1, 2 or 3, got {order!r}", field="order")
    t = np.atleast_1d(np.asarray(params, dtype=np.float64))
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise ParameterError("must be a 1-D array of finite numbers", field="params")
    moments = moment_matrix(n_knots)
    n = int(n_knots)
    h = 1.0 / (n - 1)
    segment = np.clip(np.floor(t / h).astype(np.int64), 0, n - 2)
    s = (t - segment * h)[:, None]
    eye = np.eye(n)
    y0, y1 = eye[segment], eye[segment + 1]
    m0, m1 = moments[segment], moments[segment + 1]
    if order == 0:
        slope = (y1 - y0) / h - h * (2.0 * m0 + m1) / 6.0
        return y0 + slope * s + m0 * s**2 / 2.0 + (m1 - m0) * s**3 / (6.0 * h)
    if order == 1:
        slope = (y1 - y0) / h - h * (2.0 * m0 + m1) / 6.0
        return slope + m0 * s + (m1 - m0) * s**2 / (2.0 * h)
    if order == 2:
        return m0 + (m1 - m0) * s / h
    return np.broadcast_to((m1 - m0) / h, (t.size, n)).copy()


@functools.cache
def sample_matrix(n_knots: int, nop: int, order: int = 0) -> FloatArray:
    """Cached (read-only) :func:`spline_matrix` at the nop samples of eq. 65, ``(nop, n_knots)``."""
    matrix = spline_matrix(n_knots, sample_parameters(nop), order)
    matrix.setflags(write=False)
    return matrix


def _as_point(value: ArrayLike, name: str) -> FloatArray:
    point = np.asarray(value, dtype=np.float64)
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise ParameterError(f"must be 3 finite numbers, got shape {point.shape}", field=name)
    return point


def path_samples(
    control_points: ArrayLike, start: ArrayLike, goal: ArrayLike, nop: int = 100
) -> FloatArray:
    """Sample a population of spline paths at the nop parameters of eq. 65.

    Parameters
    ----------
    control_points
        ``(pop, n, 3)`` control points (m) of each candidate, n >= 0.
    start, goal
        ``(3,)`` common end points (m).
    nop
        Samples per path (eq. 65), >= 2.

    Returns
    -------
    ``(pop, nop, 3)`` sample positions (m): a transposed view of :func:`sample_planes`.
    """
    return sample_planes(control_points, start, goal, nop).transpose(2, 0, 1)


def sample_planes(
    control_points: ArrayLike, start: ArrayLike, goal: ArrayLike, nop: int = 100
) -> FloatArray:
    """As :func:`path_samples`, laid out ``(nop, 3, pop)`` (C-contiguous) for compiled kernels.

    ``out[j, d, c]`` is coordinate d of sample j of candidate c: every coordinate of one sample
    of the whole population is a contiguous row. One BLAS product ``B (nop, n + 2) @ K``
    with ``K (n + 2, 3 pop)`` the knot coordinates (start and goal repeated per candidate).
    """
    points = np.asarray(control_points, dtype=np.float64)
    if points.ndim != 3 or points.shape[2] != 3:
        raise ParameterError(
            f"must have shape (pop, n, 3), got {points.shape}", field="control_points"
        )
    matrix = sample_matrix(points.shape[1] + 2, nop)
    return knot_planes(matrix, points, _as_point(start, "start"), _as_point(goal, "goal"))


def knot_planes(matrix: FloatArray, points: FloatArray, start: FloatArray,
                goal: FloatArray) -> FloatArray:
    """The product of :func:`sample_planes` without its checks, for callers that made them once
    (:class:`uuvkit.planning.cost.PaperCost`): ``matrix (m, n + 2)`` (a :func:`sample_matrix`),
    float ``points (pop, n, 3)``, ``start`` and ``goal (3,)`` -> ``(m, 3, pop)``."""
    pop, n = points.shape[0], points.shape[1]
    by_knot = np.empty((n + 2, 3, pop))
    by_knot[0] = start[:, None]
    by_knot[1:-1] = points.transpose(1, 2, 0)
    by_knot[-1] = goal[:, None]
    out: FloatArray = (matrix @ by_knot.reshape(n + 2, 3 * pop)).reshape(len(matrix), 3, pop)
    return out


@dataclass(frozen=True, eq=False)
class SplinePath:
    """A not-a-knot cubic spline path through its knots (start, control points, goal).

    Parameters
    ----------
    knots
        ``(N, 3)`` positions (m), N >= 2, visited at the uniform parameters of eq. 61.
        Stored as a read-only copy.

    The curve parameter k runs from 0 (start) to 1 (goal); derivatives are with respect to k.
    """

    knots: FloatArray
    _moments: FloatArray = field(init=False, repr=False)
    _pieces: tuple[FloatArray, FloatArray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        knots = np.array(self.knots, dtype=np.float64)
        if knots.ndim != 2 or knots.shape[1] != 3 or knots.shape[0] < 2:
            raise ParameterError(f"must have shape (N >= 2, 3), got {knots.shape}", field="knots")
        if not np.all(np.isfinite(knots)):
            raise ParameterError("must be finite", field="knots")
        knots.setflags(write=False)
        moments = _knot_moments(knots)
        moments.setflags(write=False)
        object.__setattr__(self, "knots", knots)
        object.__setattr__(self, "_moments", moments)
        object.__setattr__(self, "_pieces", self.piece_coefficients())

    @classmethod
    def from_points(
        cls, start: ArrayLike, control_points: ArrayLike, goal: ArrayLike
    ) -> SplinePath:
        """Path through ``start (3,)``, ``control_points (n, 3)`` and ``goal (3,)``."""
        middle = np.asarray(control_points, dtype=np.float64).reshape(-1, 3)
        return cls(np.vstack([_as_point(start, "start"), middle, _as_point(goal, "goal")]))

    @property
    def start(self) -> FloatArray:
        """First knot (m)."""
        return self.knots[0]

    @property
    def goal(self) -> FloatArray:
        """Last knot (m)."""
        return self.knots[-1]

    @property
    def control_points(self) -> FloatArray:
        """Inner knots ``(n, 3)`` (m)."""
        return self.knots[1:-1]

    def _evaluate(self, k: ArrayLike, order: int) -> FloatArray:
        """The curve's ``order``-th derivative at ``k`` by Horner's rule on its pieces.

        The same numbers as ``spline_matrix(N, k, order) @ knots`` (tested), without building
        a (len(k), N) matrix: a path is evaluated at 10^5 parameters for its arc length.
        """
        scalar = np.ndim(k) == 0
        t = np.atleast_1d(np.asarray(k, dtype=np.float64)).ravel()
        if not np.all(np.isfinite(t)):
            raise ParameterError("must be a 1-D array of finite numbers", field="params")
        coefficients, breaks = self._pieces
        segment = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, len(breaks) - 2)
        s = (t - breaks[segment])[:, None]
        c3, c2, c1, c0 = (coefficients[j][segment] for j in range(4))
        if order == 0:
            values = ((c3 * s + c2) * s + c1) * s + c0
        elif order == 1:
            values = (3.0 * c3 * s + 2.0 * c2) * s + c1
        elif order == 2:
            values = 6.0 * c3 * s + 2.0 * c2
        else:
            values = np.broadcast_to(6.0 * c3, (t.size, 3)).copy()
        return values[0] if scalar else values.reshape(*np.shape(k), 3)

    def position(self, k: ArrayLike) -> FloatArray:
        """Position (m) at parameters ``k``: scalar -> ``(3,)``, ``(...)`` -> ``(..., 3)``."""
        return self._evaluate(k, 0)

    def piece_coefficients(self) -> tuple[FloatArray, FloatArray]:
        """The cubic of each knot interval: ``(coefficients (4, N - 1, 3), breaks (N,))``.

        On ``[breaks[i], breaks[i + 1]]`` the curve is ``sum_j c[j, i] s^(3 - j)`` with
        ``s = k - breaks[i]`` (highest power first, scipy's ``PPoly`` layout): from the moments,
        c3 = (m1 - m0) / 6h, c2 = m0 / 2, c1 = (y1 - y0) / h - h (2 m0 + m1) / 6, c0 = y0.
        """
        y, m = self.knots, self._moments
        h = 1.0 / (len(y) - 1)
        y0, y1, m0, m1 = y[:-1], y[1:], m[:-1], m[1:]
        coefficients = np.stack([(m1 - m0) / (6.0 * h), m0 / 2.0,
                                 (y1 - y0) / h - h * (2.0 * m0 + m1) / 6.0, y0])
        return coefficients, knot_parameters(len(y))

    def derivative(self, k: ArrayLike, order: int = 1) -> FloatArray:
        """Derivative d^order f / dk^order (m per unit k^order), order 1, 2 or 3."""
        if order not in (1, 2, 3):
            raise ParameterError(f"must be 1, 2 or 3, got {order!r}", field="order")
        return self._evaluate(k, order)

    def speed(self, k: ArrayLike) -> FloatArray:
        """|df/dk| (m per unit k), shape of ``k``."""
        return np.linalg.norm(self.derivative(k, 1), axis=-1)

    def curvature(self, k: ArrayLike) -> FloatArray:
        """Curvature (1/m) ``|f' x f''| / |f'|^3`` at ``k``; ``inf`` where the speed is 0."""
        first = self.derivative(k, 1)
        second = self.derivative(k, 2)
        speed = np.linalg.norm(first, axis=-1)
        bend = np.linalg.norm(np.cross(first, second), axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(speed > 0.0, bend / np.where(speed > 0.0, speed, 1.0) ** 3, np.inf)

    # ------------------------------------------------------------ arc length

    @property
    def _subdivisions(self) -> int:
        """Sub-intervals of every knot interval in the arc-length table."""
        per_interval = _TABLE_NODES // (_GAUSS_NODES * (len(self.knots) - 1))
        return max(1, min(_SUBDIVISIONS, per_interval))

    def _grid(self) -> FloatArray:
        """Parameters splitting every knot interval into equal sub-intervals (no node spans a
        knot, where f''' jumps)."""
        return np.linspace(0.0, 1.0, (len(self.knots) - 1) * self._subdivisions + 1)

    def _integrate_speed(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """Gauss-Legendre integral of the speed over each [a_i, b_i] (one polynomial piece)."""
        nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_NODES)
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        if a.size > _BLOCK:  # in blocks: 8 nodes x 3 coefficients of 10^6 pieces are GBs
            return np.concatenate([self._integrate_speed(a[i:i + _BLOCK], b[i:i + _BLOCK])
                                   for i in range(0, a.size, _BLOCK)])
        k = mid[:, None] + half[:, None] * nodes
        return half * (self.speed(k) @ weights)

    @cached_property
    def _cumulative(self) -> FloatArray:
        """Arc length (m) from the start to every :meth:`_grid` parameter, ``(S (N - 1) + 1,)``.

        Computed once per path (length, arc lengths and resampling all read it). The knots are
        uniform, so the Gauss nodes sit at the same offsets ``s`` within every knot interval
        and f' = 3 c3 s^2 + 2 c2 s + c1 at all of them is one matrix product per block of
        intervals, without a search or a gather.
        """
        nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_NODES)
        coefficients, _ = self._pieces
        sub = self._subdivisions
        intervals = coefficients.shape[1]
        width = 1.0 / (intervals * sub)
        s = ((np.arange(sub)[:, None] + 0.5 * (nodes + 1.0)) * width).ravel()
        basis = np.stack([3.0 * s * s, 2.0 * s, np.ones_like(s)])  # (3, S G)
        slopes = np.ascontiguousarray(coefficients[:3].transpose(1, 2, 0))  # (N - 1, 3, 3)
        block = max(1, _BLOCK // sub)
        pieces = np.empty((intervals, sub))
        for i in range(0, intervals, block):
            first = slopes[i:i + block] @ basis  # (B, 3 axes, S G): f' at every node
            speed = np.sqrt(np.einsum("bas,bas->bs", first, first))
            pieces[i:i + block] = speed.reshape(-1, sub, _GAUSS_NODES) @ weights
        cumulative = np.concatenate([[0.0], np.cumsum(0.5 * width * pieces.ravel())])
        cumulative.setflags(write=False)
        return cumulative

    def _cumulative_length(self) -> tuple[FloatArray, FloatArray]:
        return self._grid(), self._cumulative

    def arc_length(self, k0: float = 0.0, k1: float = 1.0) -> float:
        """Arc length (m) from parameter ``k0`` to ``k1`` (negative if k1 < k0).

        Composite Gauss-Legendre (8 nodes on 32 sub-intervals of every knot interval, fewer
        beyond 16385 knots: :data:`_TABLE_NODES`): relative error below 1e-12 for paths
        without cusps. The whole sub-intervals come from
        the path's table of cumulative lengths; the two partial ones at the ends are
        integrated.
        """
        lo, hi = (float(k0), float(k1)) if k0 <= k1 else (float(k1), float(k0))
        grid, cumulative = self._cumulative_length()
        first = int(np.searchsorted(grid, lo, side="left"))  # first node >= lo
        last = int(np.searchsorted(grid, hi, side="right")) - 1  # last node <= hi
        if first > last:
            total = float(np.sum(self._integrate_speed(np.array([lo]), np.array([hi]))))
        else:
            ends = self._integrate_speed(np.array([lo, grid[last]]), np.array([grid[first], hi]))
            total = float(ends[0] + (cumulative[last] - cumulative[first]) + ends[1])
        return total if k0 <= k1 else -total

    @property
    def length(self) -> float:
        """Arc length (m) of the whole path."""
        return float(self._cumulative[-1])

    def resample_parameters(self, spacing: float) -> FloatArray:
        """Parameters of points equally spaced by arc length, at most ``spacing`` (m) apart.

        Returns ``(m + 1,)`` parameters from 0 to 1 with m = ceil(length / spacing): consecutive
        points are ``length / m <= spacing`` apart along the curve, so also in a straight line.
        """
        if not (isinstance(spacing, int | float) and math.isfinite(spacing) and spacing > 0):
            raise ParameterError(f"must be a finite number > 0, got {spacing!r}", field="spacing")
        grid, cumulative = self._cumulative_length()
        total = cumulative[-1]
        # a hair more intervals so that Newton's last-digit error cannot exceed the spacing
        count = max(1, math.ceil(total / spacing * (1.0 + 1e-9)))
        targets = total * np.arange(count + 1) / count
        # in blocks: Newton's Gauss nodes of a million targets at once held about 1 GB
        k = np.concatenate([self._invert_length(grid, cumulative, targets[i:i + _BLOCK])
                            for i in range(0, targets.size, _BLOCK)])
        k[0], k[-1] = 0.0, 1.0
        return k

    def _invert_length(self, grid: FloatArray, cumulative: FloatArray,
                       targets: FloatArray) -> FloatArray:
        """Parameters at arc lengths ``targets`` (m): Newton on each grid piece.

        Each target stays in its grid piece, so the coefficients of its knot interval are
        gathered once and every step is arithmetic on them (a search and a gather per Gauss
        node per step took a second on a survey path's 10^5 targets)."""
        piece = np.clip(np.searchsorted(cumulative, targets, side="right") - 1, 0, len(grid) - 2)
        a, b = grid[piece], grid[piece + 1]
        segment = piece // self._subdivisions  # the grid piece's knot interval
        coefficients, breaks = self._pieces
        slope = (3.0 * coefficients[0][segment], 2.0 * coefficients[1][segment],
                 coefficients[2][segment])  # f' = (3 c3 s + 2 c2) s + c1, each (M, 3)
        base = breaks[segment][:, None]

        def speed(rows: IntArray, k: FloatArray) -> FloatArray:  # |f'| at k (len(rows), q)
            s = (k - base[rows])[..., None]
            first = ((slope[0][rows, None] * s + slope[1][rows, None]) * s
                     + slope[2][rows, None])
            return np.sqrt(np.einsum("mqa,mqa->mq", first, first))

        nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_NODES)
        span = cumulative[piece + 1] - cumulative[piece]
        with np.errstate(divide="ignore", invalid="ignore"):
            fraction = np.where(span > 0, (targets - cumulative[piece]) / span, 0.0)
        k = a + fraction * (b - a)
        rows = np.arange(k.size)  # the targets not converged yet
        for _ in range(_NEWTON_STEPS):
            start, at = a[rows], k[rows]
            half = 0.5 * (at - start)
            along = half * (speed(rows, (start + half)[:, None] + half[:, None] * nodes)
                            @ weights)
            error = cumulative[piece[rows]] + along - targets[rows]
            rate = speed(rows, at[:, None])[:, 0]
            step = np.divide(error, rate, out=np.zeros_like(error), where=rate > 0)
            k[rows] = np.clip(at - step, start, b[rows])
            rows = rows[np.abs(step) > _CONVERGED]  # quadratic: 2-3 steps for most
            if not rows.size:
                break
        return k

    def resample(self, spacing: float) -> FloatArray:
        """Positions ``(m + 1, 3)`` (m) equally spaced by arc length, at most ``spacing`` apart.

        The first and last rows are exactly the start and the goal.
        """
        points = self.position(self.resample_parameters(spacing))
        points[0], points[-1] = self.knots[0], self.knots[-1]  # not within rounding: exactly
        return points


def as_spline_path(curve: ArrayLike | SplinePath) -> SplinePath:
    """``curve`` itself when it is a :class:`SplinePath`, else the spline through it as knots
    ``(n, 3)``: callers holding the path pass it, and its moments and arc-length table are not
    made again."""
    return curve if isinstance(curve, SplinePath) else SplinePath(
        np.asarray(curve, dtype=np.float64))
