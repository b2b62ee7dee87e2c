"""Compiled (numba) controller kernels, for use inside compiled closed-loop simulations.

Loading this module imports numba (without an ahead-of-time build: :mod:`uuvkit.jit`);
``import uuvkit.control`` does not. The kernels read a
controller as ``(kind, packed)`` = ``(params.kind_code, params.packed())`` laid out as
:mod:`uuvkit.control.layout` says, and are tested against the plain definition
(:mod:`uuvkit.control.fuzzy`, :func:`uuvkit.control.tracking_error`).

Two exact facts keep the fuzzy kernels cheap:

- with the product t-norm the 49 rules of Table 1 collapse to 13 consequent levels T_-6..T_6:
  level m fires with ``sum_{i+j=m} mu_A_i mu_B_j``, the convolution of the two membership
  vectors (for an interval type-2 rule base the same holds for the lower and the upper firing,
  since centre-of-sets depends on the rules of one level only through their summed firing);
- the levels are sorted once, when ``packed()`` is built, so the exact type reduction is one
  pass over the 14 switch points for each end, with running sums.

Public kernels (all ``@njit(cache=True)``):

- ``tracking_error(state (12,), reference (12,)) -> (error (6,), rate (6,))``
- ``pid_channel(packed, channel, error, rate, integral) -> float``
- ``t1_channel(packed, channel, error, rate) -> float``
- ``it2_channel(packed, channel, error, rate) -> float``
- ``controller_output(kind, packed, error (6,), rate (6,), integral (6,)) -> tau (6,)``
- ``channel_outputs(kind, packed, channel, errors (n,), rates (n,), integrals (n,)) -> (n,)``
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from uuvkit import frames
from uuvkit.control import error_transform as _transform
from uuvkit.control import layout
from uuvkit.jit import njit

# Let compiled code call the plain scalar-style helpers, compiling the very same source.
for _helper in (
    frames.rotation_matrix,
    frames.axis_angle_from_rotation,
    _transform.body_rates_from_euler_rates,
    _transform.inverse_left_jacobian_times,
):
    register_jitable(_helper)

#: Compiled :func:`uuvkit.control.tracking_error` (no input checks).
tracking_error = njit(cache=True)(_transform.tracking_error_core)

_N = layout.N_MEMBERSHIPS
_LEVELS = layout.N_LEVELS


@njit(cache=True)
def _normalised(value: float, gain: float) -> float:
    """clip(gain * value, -1, 1): the saturated normalised input (Figure 10); NaN stays NaN."""
    x = gain * value
    if x > 1.0:
        return 1.0
    if x < -1.0:
        return -1.0
    return x


@njit(cache=True)
def _memberships(o: float, packed: np.ndarray, widths: int, out: np.ndarray) -> None:
    """Grades of the 7 MFs at ``o`` (eq. 40), widths read from ``packed[widths:widths + 7]``."""
    centres = layout.CENTRES
    out[0] = 1.0 / (1.0 + math.exp(packed[widths] * (o - packed[centres])))
    for i in range(1, _N - 1):
        d = o - packed[centres + i]
        out[i] = math.exp(-packed[widths + i] * d * d)
    last = _N - 1
    out[last] = 1.0 / (1.0 + math.exp(-packed[widths + last] * (o - packed[centres + last])))


@njit(cache=True)
def _level_firing(mu_a: np.ndarray, mu_b: np.ndarray, out: np.ndarray) -> float:
    """Firing of the 13 levels, ``out[i + j] += mu_a[i] mu_b[j]`` (eq. 42); returns the total."""
    for m in range(_LEVELS):
        out[m] = 0.0
    for i in range(_N):
        for j in range(_N):
            out[i + j] += mu_a[i] * mu_b[j]
    total = 0.0
    for m in range(_LEVELS):
        total += out[m]
    return total


@njit(cache=True)
def _equal_weight_mean(packed: np.ndarray, levels: int) -> float:
    """Mean consequent of the 49 rules (level m holds 7 - |m| rules): the all-zero answer."""
    total = 0.0
    for m in range(_LEVELS):
        total += (_N - abs(m - (_N - 1))) * packed[levels + m]
    return total / (_N * _N)


@njit(cache=True)
def _switch_extreme(packed: np.ndarray, levels: int, lower: np.ndarray, upper: np.ndarray,
                    from_top: bool) -> float:
    """Exact end of the centre-of-sets interval (eq. 45) over ascending consequents.

    Left end (``from_top`` False): the minimum over switch points that fire the lowest levels
    at their upper strength; right end (True): the maximum, firing the highest levels at their
    upper strength. Switch points with zero total firing are skipped; the caller guarantees
    that some upper firing is positive.
    """
    num = 0.0
    den = 0.0
    for m in range(_LEVELS):
        num += packed[levels + m] * lower[m]
        den += lower[m]
    best = -math.inf if from_top else math.inf
    if den > 0.0:
        best = num / den
    for step in range(_LEVELS):
        m = _LEVELS - 1 - step if from_top else step
        extra = upper[m] - lower[m]
        num += packed[levels + m] * extra
        den += extra
        if den > 0.0:
            value = num / den
            best = max(best, value) if from_top else min(best, value)
    return best


@njit(cache=True)
def pid_channel(packed: np.ndarray, channel: int, error: float, rate: float,
                integral: float) -> float:
    """tau = kp e + ki int(e) dt + kd e' of one channel (packed PID layout)."""
    return (packed[layout.PID_KP + channel] * error + packed[layout.PID_KI + channel] * integral
            + packed[layout.PID_KD + channel] * rate)


#: Scratch space of one fuzzy evaluation: two membership vectors and two level-firing vectors.
_WORK = 2 * _N + 2 * _LEVELS


@njit(cache=True)
def _level_firing_of(packed: np.ndarray, channel: int, error: float, rate: float, widths: int,
                     work: np.ndarray, firing: np.ndarray) -> float:
    """Normalise, fuzzify with the MFs at ``packed[widths:]`` and fire the 13 levels (eq. 42)."""
    mu_a, mu_b = work[:_N], work[_N:2 * _N]
    _memberships(_normalised(error, packed[layout.INPUT_GAINS + channel]), packed, widths, mu_a)
    _memberships(_normalised(rate, packed[layout.RATE_GAINS + channel]), packed, widths, mu_b)
    return _level_firing(mu_a, mu_b, firing)


@njit(cache=True)
def _t1(packed: np.ndarray, channel: int, error: float, rate: float, work: np.ndarray) -> float:
    firing = work[2 * _N:2 * _N + _LEVELS]
    total = _level_firing_of(packed, channel, error, rate, layout.UPPER_WIDTHS, work, firing)
    if math.isnan(total):  # a NaN input must reach the caller's divergence check
        return math.nan
    if total > 0.0:
        num = 0.0
        for m in range(_LEVELS):
            num += firing[m] * packed[layout.LEFT_LEVELS + m]
        u = num / total  # eq. 41
    else:
        u = _equal_weight_mean(packed, layout.LEFT_LEVELS)
    return packed[layout.OUTPUT_GAINS + channel] * u


@njit(cache=True)
def _it2(packed: np.ndarray, channel: int, error: float, rate: float, work: np.ndarray) -> float:
    upper = work[2 * _N:2 * _N + _LEVELS]
    lower = work[2 * _N + _LEVELS:2 * _N + 2 * _LEVELS]
    # eq. 44: the firing interval of each level, from the upper and from the lower MFs
    total = _level_firing_of(packed, channel, error, rate, layout.UPPER_WIDTHS, work, upper)
    _level_firing_of(packed, channel, error, rate, layout.LOWER_WIDTHS, work, lower)
    if math.isnan(total):  # a NaN input must reach the caller's divergence check
        return math.nan
    if total > 0.0:
        u_left = _switch_extreme(packed, layout.LEFT_LEVELS, lower, upper, False)
        u_right = _switch_extreme(packed, layout.RIGHT_LEVELS, lower, upper, True)
    else:
        u_left = _equal_weight_mean(packed, layout.LEFT_LEVELS)
        u_right = _equal_weight_mean(packed, layout.RIGHT_LEVELS)
    return packed[layout.OUTPUT_GAINS + channel] * 0.5 * (u_left + u_right)  # eq. 46


@njit(cache=True)
def t1_channel(packed: np.ndarray, channel: int, error: float, rate: float) -> float:
    """Type-1 fuzzy command of one channel (eq. 40-42): upper MFs and left levels of ``packed``."""
    return _t1(packed, channel, error, rate, np.empty(_WORK))


@njit(cache=True)
def it2_channel(packed: np.ndarray, channel: int, error: float, rate: float) -> float:
    """Interval type-2 fuzzy command of one channel (eq. 43-46)."""
    return _it2(packed, channel, error, rate, np.empty(_WORK))


@njit(cache=True)
def _channel(kind: int, packed: np.ndarray, channel: int, error: float, rate: float,
             integral: float, work: np.ndarray) -> float:
    if kind == layout.KIND_IT2:
        return _it2(packed, channel, error, rate, work)
    if kind == layout.KIND_T1:
        return _t1(packed, channel, error, rate, work)
    if kind == layout.KIND_PID:
        return pid_channel(packed, channel, error, rate, integral)
    raise ValueError("unknown controller kind")


@njit(cache=True)
def controller_output(kind: int, packed: np.ndarray, error: np.ndarray, rate: np.ndarray,
                      integral: np.ndarray) -> np.ndarray:
    """Commands (6,) of the six channels, N and N m (see :mod:`uuvkit.control.layout`).

    Parameters
    ----------
    kind
        ``layout.KIND_PID``, ``KIND_T1`` or ``KIND_IT2``.
    packed
        ``params.packed()``.
    error, rate, integral
        (6,) channel errors (m, rad), rates (m/s, rad/s) and error integrals (m s, rad s; only
        the PID reads them).
    """
    out = np.empty(layout.N_CHANNELS)
    work = np.empty(_WORK)
    for c in range(layout.N_CHANNELS):
        out[c] = _channel(kind, packed, c, error[c], rate[c], integral[c], work)
    return out


@njit(cache=True)
def channel_outputs(kind: int, packed: np.ndarray, channel: int, errors: np.ndarray,
                    rates: np.ndarray, integrals: np.ndarray) -> np.ndarray:
    """Commands (n,) of one channel for a batch of n inputs."""
    out = np.empty(errors.shape[0])
    work = np.empty(_WORK)
    for k in range(errors.shape[0]):
        out[k] = _channel(kind, packed, channel, errors[k], rates[k], integrals[k], work)
    return out
