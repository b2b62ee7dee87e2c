"""Compiled (numba) allocation for the closed loop: tau -> thrusts within limits.

The readable definitions are :meth:`uuvkit.vehicle.allocation.SaturatingAllocator.allocate`
(scale, clip) and :meth:`uuvkit.vehicle.allocation.ConstrainedAllocator.allocate` (scipy's
``lsq_linear``); the tests compare each with its kernel. Importing this module imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).

The constrained kernel is an exact primal active-set method for the strictly convex
box-constrained least-squares problem ``min ||A f - b||^2, lower <= f <= upper`` with
``A = [W B; sqrt(eps) P]`` and ``b = [W tau; 0]`` (Nocedal & Wright, *Numerical Optimization*,
2nd ed., Algorithm 16.3, for bounds only):

1. ``f = K tau`` (the unconstrained, minimum-norm solution); if it is within the limits, done:
   this is every sample in which no thruster saturates.
2. Else start from ``clip(f)``, the clipped thrusters fixed at their bound.
3. Solve the least-squares problem in the free thrusters (Householder QR of the free columns of
   A: no normal equations, so the accuracy is that of ``lstsq``). If the solution leaves the
   box, step towards it as far as the box allows, fix the thruster that blocks, and repeat 3.
4. Else every fixed thruster's multiplier (the gradient ``A^T (A f - b)`` pointing out of the
   box) is checked; the most wrong-signed one is freed and 3 repeats; none: optimal.

Each step lowers the strictly convex objective, so no working set repeats and the method ends
at the unique minimiser after finitely many steps (at most a few for n <= 8).
"""

from __future__ import annotations

import numpy as np

from uuvkit.jit import njit
from uuvkit.vehicle.allocation import (
    CONSTRAINED_CODE,
    CONSTRAINED_GAIN,
    CONSTRAINED_NULL,
    CONSTRAINED_ROWS,
    CONSTRAINED_WEIGHTS,
    SCALE_CODE,
)

#: Working-set changes after which the constrained kernel stops (never reached in the tests:
#: each change lowers the objective, and a layout of n thrusters needs about n at most).
MAX_ACTIVE_SET_STEPS = 200


@njit(cache=True)
def _solve_free(Bw, target, null, fixed, f, y):  # type: ignore[no-untyped-def]
    """Least squares in the free thrusters (fixed[i] == 0), the others held at f[i]:
    y[free] = argmin ||A[:, free] y - (b - A[:, fixed] f[fixed])||^2 with A = [Bw; null],
    b = [target; 0], by Householder QR of the (6 + n, k) matrix; y[fixed] = f[fixed]."""
    n = Bw.shape[1]
    free = np.empty(n, dtype=np.int64)
    k = 0
    for i in range(n):
        if fixed[i] == 0:
            free[k] = i
            k += 1
        y[i] = f[i]
    if k == 0:
        return
    rows = 6 + n
    a = np.zeros((rows, k))
    rhs = np.zeros(rows)
    for r in range(6):
        acc = target[r]
        for i in range(n):
            if fixed[i] != 0:
                acc -= Bw[r, i] * f[i]
        rhs[r] = acc
        for j in range(k):
            a[r, j] = Bw[r, free[j]]
    for r in range(n):
        acc = 0.0
        for i in range(n):
            if fixed[i] != 0:
                acc -= null[r, i] * f[i]
        rhs[6 + r] = acc
        for j in range(k):
            a[6 + r, j] = null[r, free[j]]
    # Householder QR, applied to rhs as it goes
    for j in range(k):
        norm = 0.0
        for r in range(j, rows):
            norm += a[r, j] * a[r, j]
        norm = np.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if a[j, j] >= 0.0 else norm
        v0 = a[j, j] - alpha
        # v = [v0, a[j+1:, j]], H = I - 2 v v^T / (v^T v)
        vtv = v0 * v0
        for r in range(j + 1, rows):
            vtv += a[r, j] * a[r, j]
        if vtv == 0.0:
            continue
        for c in range(j + 1, k):
            dot = v0 * a[j, c]
            for r in range(j + 1, rows):
                dot += a[r, j] * a[r, c]
            scale = 2.0 * dot / vtv
            a[j, c] -= scale * v0
            for r in range(j + 1, rows):
                a[r, c] -= scale * a[r, j]
        dot = v0 * rhs[j]
        for r in range(j + 1, rows):
            dot += a[r, j] * rhs[r]
        scale = 2.0 * dot / vtv
        rhs[j] -= scale * v0
        for r in range(j + 1, rows):
            rhs[r] -= scale * a[r, j]
        a[j, j] = alpha
    # back substitution R x = Q^T rhs (R is never singular: [W B; sqrt(eps) P] has full rank)
    x = np.empty(k)
    for j in range(k - 1, -1, -1):
        acc = rhs[j]
        for c in range(j + 1, k):
            acc -= a[j, c] * x[c]
        x[j] = acc / a[j, j]
    for j in range(k):
        y[free[j]] = x[j]


@njit(cache=True)
def constrained_solve_into(matrix, lower, upper, tau, out):  # type: ignore[no-untyped-def]
    """``out`` (n,) = the active-set solution for ``tau`` (module docstring), before the guard
    clip of :func:`constrained_into`: within the limits up to rounding (tested)."""
    n = matrix.shape[0]
    inside = True
    for i in range(n):
        acc = 0.0
        for c in range(6):
            acc += matrix[i, CONSTRAINED_GAIN + c] * tau[c]
        out[i] = acc
        if acc < lower[i] or acc > upper[i]:
            inside = False
    if inside:
        return
    Bw = np.empty((6, n))
    for r in range(6):
        for i in range(n):
            Bw[r, i] = matrix[i, CONSTRAINED_ROWS + r]
    null = np.empty((n, n))
    for r in range(n):
        for i in range(n):
            null[r, i] = matrix[i, CONSTRAINED_NULL + r]
    target = np.empty(6)
    for r in range(6):
        target[r] = matrix[0, CONSTRAINED_WEIGHTS + r] * tau[r]
    fixed = np.zeros(n, dtype=np.int64)  # -1 at lower, +1 at upper, 0 free
    for i in range(n):
        if out[i] <= lower[i]:
            out[i] = lower[i]
            fixed[i] = -1
        elif out[i] >= upper[i]:
            out[i] = upper[i]
            fixed[i] = 1
    y = np.empty(n)
    residual = np.empty(6)
    spread = np.empty(n)
    for _ in range(MAX_ACTIVE_SET_STEPS):
        _solve_free(Bw, target, null, fixed, out, y)
        step = 1.0
        blocking = -1
        for i in range(n):
            if fixed[i] != 0:
                continue
            if y[i] < lower[i]:
                t = (lower[i] - out[i]) / (y[i] - out[i])
                if t < step:
                    step, blocking = t, i
            elif y[i] > upper[i]:
                t = (upper[i] - out[i]) / (y[i] - out[i])
                if t < step:
                    step, blocking = t, i
        if blocking >= 0:
            for i in range(n):
                if fixed[i] == 0:
                    out[i] += step * (y[i] - out[i])
            if y[blocking] < lower[blocking]:
                out[blocking] = lower[blocking]
                fixed[blocking] = -1
            else:
                out[blocking] = upper[blocking]
                fixed[blocking] = 1
            continue
        for i in range(n):
            out[i] = y[i]
        # multipliers of the fixed thrusters: g = A^T (A f - b)
        scale = 0.0
        for r in range(6):
            acc = -target[r]
            for i in range(n):
                acc += Bw[r, i] * out[i]
            residual[r] = acc
            scale += abs(target[r])
        size = 0.0
        for r in range(n):
            acc = 0.0
            for i in range(n):
                acc += null[r, i] * out[i]
            spread[r] = acc
            size += abs(out[r])
        worst = -1
        worst_value = 0.0
        for i in range(n):
            if fixed[i] == 0:
                continue
            g = 0.0
            column = 0.0
            for r in range(6):
                g += Bw[r, i] * residual[r]
                column += abs(Bw[r, i])
            for r in range(n):
                g += null[r, i] * spread[r]
            tolerance = 1e-13 * (column * (scale + column * size) + size + 1e-300)
            violation = -g if fixed[i] < 0 else g  # at lower it must be g >= 0
            if violation > tolerance and violation > worst_value:
                worst, worst_value = i, violation
        if worst < 0:
            break
        fixed[worst] = 0


@njit(cache=True)
def clip_into(lower, upper, out):  # type: ignore[no-untyped-def]
    """``out`` clipped to ``[lower, upper]`` in place."""
    for i in range(out.shape[0]):
        if out[i] > upper[i]:
            out[i] = upper[i]
        elif out[i] < lower[i]:
            out[i] = lower[i]


@njit(cache=True)
def constrained_into(matrix, lower, upper, tau, out):  # type: ignore[no-untyped-def]
    """``out`` (n,) = the constrained allocation of ``tau`` (module docstring); ``matrix`` is
    the packed problem of :meth:`uuvkit.vehicle.allocation.ConstrainedAllocator.compiled`."""
    constrained_solve_into(matrix, lower, upper, tau, out)
    clip_into(lower, upper, out)  # a guard against rounding: a no-op on a solution inside


@njit(cache=True)
def allocate_unclipped_into(kind, matrix, lower, upper, tau, out):  # type: ignore[no-untyped-def]
    """``out`` (n,) = thrusts for ``tau`` (6,) before the final clip of :func:`allocate_into`:
    CONSTRAINED_CODE the active-set solution, SCALE_CODE ``matrix @ tau`` scaled as a whole by
    the largest factor in (0, 1] that puts every thruster in ``[lower, upper]``, CLIP_CODE
    ``matrix @ tau`` (whose clip is the whole saturation)."""
    if kind == CONSTRAINED_CODE:
        constrained_solve_into(matrix, lower, upper, tau, out)
        return
    n = matrix.shape[0]
    for i in range(n):
        acc = 0.0
        for c in range(6):
            acc += matrix[i, c] * tau[c]
        out[i] = acc
    if kind == SCALE_CODE:
        factor = 1.0
        for i in range(n):
            if out[i] > upper[i]:
                factor = min(factor, upper[i] / out[i])
            elif out[i] < lower[i]:
                factor = min(factor, lower[i] / out[i])
        if factor < 1.0:
            for i in range(n):
                out[i] *= factor


@njit(cache=True)
def allocate_into(kind, matrix, lower, upper, tau, out):  # type: ignore[no-untyped-def]
    """``out`` (n,) = thrusts for ``tau`` (6,) under a :class:`CompiledAllocator`'s arrays:
    :func:`allocate_unclipped_into`, then clipped (for SCALE_CODE and CONSTRAINED_CODE a guard
    against rounding, for CLIP_CODE the whole saturation)."""
    allocate_unclipped_into(kind, matrix, lower, upper, tau, out)
    clip_into(lower, upper, out)
