"""Certified collision check of a cubic-spline path: proof, not sampling.

A path checked at 100 samples can cut an obstacle between them (``docs/robust.md``: one
polished to 11.205 m cut the hole's rim of env 3). This module proves a curve clear, or finds
where it is not.

The argument: the field is a :class:`~uuvkit.scene.field.DistanceField` whose guarantee says it
is L-Lipschitz and never above the true distance (L = 1 for an exact distance, such as the union
of primitives), so along a curve piece f([k_a, k_b]) whose speed is at most v_max,

    d(f(k)) >= max(d_a - L (k - k_a) v_max, d_b - L (k_b - k) v_max)
            >= (d_a + d_b - L (k_b - k_a) v_max) / 2.

A field that declares no usable guarantee (an estimate) is refused.

Each spline piece is a cubic, so its derivative is a quadratic per axis and ``v_max`` over any
interval is bounded exactly (endpoints and vertex of each quadratic). A piece whose bound exceeds
the margin is certified; a piece with an end inside the margin is a counter-example; any other
piece is split in two and checked again. The result is a certificate up to floating-point rounding.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.scene.field import DistanceField, evaluate, require_certifiable

if TYPE_CHECKING:
    from uuvkit.planning.spline import SplinePath


@dataclass(frozen=True)
class Certificate:
    """Outcome of :func:`certify_curve`.

    Attributes
    ----------
    clear
        True when every point of the curve is proven farther than ``margin`` from every obstacle.
    margin
        The margin that was checked, m.
    lower_bound
        A proven lower bound of the signed distance along the whole curve, m (``-inf`` when a
        counter-example was found).
    min_sampled
        The smallest signed distance seen at any evaluated point, m.
    worst_parameter
        Curve parameter k of that point.
    evaluations
        Points at which the distance was evaluated.
    """

    clear: bool
    margin: float
    lower_bound: float
    min_sampled: float
    worst_parameter: float
    evaluations: int


def _speed_bound(coeffs: FloatArray, breaks: FloatArray, ka: FloatArray,
                 kb: FloatArray) -> FloatArray:
    """Upper bound of |f'(k)| on each [ka, kb] (inside one polynomial piece each).

    ``coeffs`` are the curve's piece coefficients, shape (4, pieces, 3), highest first
    (:meth:`uuvkit.planning.spline.SplinePath.piece_coefficients`).
    """
    piece = np.clip(np.searchsorted(breaks, 0.5 * (ka + kb), side="right") - 1, 0,
                    coeffs.shape[1] - 1)
    c3, c2, c1 = coeffs[0, piece], coeffs[1, piece], coeffs[2, piece]  # (m, 3)
    a = (ka - breaks[piece])[:, None]
    b = (kb - breaks[piece])[:, None]

    def deriv(x: FloatArray) -> FloatArray:
        return (3.0 * c3 * x + 2.0 * c2) * x + c1

    peak = np.maximum(np.abs(deriv(a)), np.abs(deriv(b)))
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = -c2 / (3.0 * c3)
    inside = np.isfinite(vertex) & (vertex > a) & (vertex < b)
    peak = np.where(inside, np.maximum(peak, np.abs(deriv(np.where(inside, vertex, a)))), peak)
    return np.sqrt(np.sum(peak * peak, axis=1)) * (1.0 + 1e-12)


def certify_curve(
    knots: FloatArray | SplinePath,
    distance: DistanceField,
    *,
    margin: float = 0.0,
    initial_pieces: int = 512,
    max_splits: int = 40,
    max_evaluations: int = 2_000_000,
) -> Certificate:
    """Prove that the not-a-knot cubic spline through ``knots`` keeps ``distance > margin``.

    Parameters
    ----------
    knots
        (n, 3) points the spline passes through at uniform parameters 0 .. 1 (eq. 59-61), or
        that spline (a :class:`~uuvkit.planning.spline.SplinePath`) already built.
    distance
        The field to keep clear of (obstacles and bounds): a
        :class:`~uuvkit.scene.field.DistanceField` whose guarantee is exact or a Lipschitz lower
        bound (an estimate raises ``ParameterError``). Evaluated through its ``__call__`` when
        it has one (the compiled form), else its ``signed_distance``.
    margin
        Required clearance, m.
    initial_pieces
        Uniform pieces in k to start from (each further split halves a piece).
    max_splits, max_evaluations
        Limits of the refinement. A curve that touches the margin exactly cannot be certified;
        it is then reported not clear (the check is conservative).

    Returns
    -------
    Certificate
        ``clear`` (proven ``> margin`` along the whole curve), the proven ``lower_bound`` (m),
        the smallest sampled distance and where it is.
    """
    from uuvkit.planning.spline import as_spline_path

    lipschitz = require_certifiable(distance).lipschitz
    curve = as_spline_path(knots)
    knots = curve.knots
    spline = curve.position
    coeffs, breaks = curve.piece_coefficients()

    # pieces never straddle a knot, so each lies in one cubic
    sub = max(1, int(np.ceil(initial_pieces / (knots.shape[0] - 1))))
    edges = np.unique(np.concatenate([np.linspace(b0, b1, sub + 1)
                                      for b0, b1 in zip(breaks[:-1], breaks[1:], strict=True)]))
    ka, kb = edges[:-1], edges[1:]
    d_edges = evaluate(distance, spline(edges))
    da, db = d_edges[:-1], d_edges[1:]
    evaluations = edges.size
    lowest = float(np.min(d_edges))
    worst = float(edges[np.argmin(d_edges)])
    bound = np.inf
    for _ in range(max_splits + 1):
        if np.min(np.minimum(da, db)) <= margin:
            return Certificate(False, margin, -np.inf, lowest, worst, evaluations)
        piece_bound = 0.5 * (da + db - lipschitz * (kb - ka)
                             * _speed_bound(coeffs, breaks, ka, kb))
        done = piece_bound > margin
        if np.any(done):
            bound = min(bound, float(np.min(piece_bound[done])))
        if np.all(done):
            return Certificate(True, margin, bound, lowest, worst, evaluations)
        ka, kb, da, db = ka[~done], kb[~done], da[~done], db[~done]
        if evaluations + ka.size > max_evaluations:
            break
        mid = 0.5 * (ka + kb)
        dm = evaluate(distance, spline(mid))
        evaluations += mid.size
        if float(np.min(dm)) < lowest:
            lowest = float(np.min(dm))
            worst = float(mid[np.argmin(dm)])
        ka, kb = np.concatenate([ka, mid]), np.concatenate([mid, kb])
        da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
    return Certificate(False, margin, -np.inf, lowest, worst, evaluations)  # undecided
