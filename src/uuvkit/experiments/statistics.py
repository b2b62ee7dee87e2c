"""Statistics of an optimiser comparison: tests, effect sizes and anytime views.

The recipe of the benchmarking literature (Derrac et al. 2011; Bartz-Beielstein et al. 2020;
COCO, IOHprofiler) for ``k`` contenders run on the same ``n`` paired seeds (blocks):

- :func:`friedman`: does any contender differ? (``scipy.stats.friedmanchisquare``, k >= 3).
- :func:`wilcoxon_paired` and :func:`holm`: which pairs differ, with the family-wise error
  kept at ``alpha`` by Holm's step-down correction.
- :func:`a12`: how large is the difference (Vargha-Delaney A12, with :func:`a12_magnitude`).
- :func:`success_rate` (the paper's PR), :func:`performance_ratios` and
  :func:`performance_profile` (Dolan and More 2002), :func:`ecdf_of_targets` (the fraction of
  (run, target) pairs reached against evaluations, as COCO and IOHprofiler draw it).

Every function takes plain arrays; costs are minimised. scipy loads on first use.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.errors import InvalidInputError

FloatArray = NDArray[np.float64]

#: Vargha and Delaney's (2000) thresholds of |A12 - 0.5| (small, medium, large) as A12 values.
A12_THRESHOLDS = (0.56, 0.64, 0.71)


def _vector(values: ArrayLike, name: str) -> FloatArray:
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 1 or array.size == 0:
        raise InvalidInputError(f"must be a non-empty 1-D array, got shape {array.shape}",
                                field=name)
    if not np.isfinite(array).all():
        raise InvalidInputError("must be finite", field=name)
    return array


def _blocks(samples: Mapping[str, ArrayLike]) -> tuple[list[str], FloatArray]:
    names = list(samples)
    if not names:
        raise InvalidInputError("must hold at least one contender", field="samples")
    columns = [_vector(samples[n], f"samples[{n}]") for n in names]
    sizes = {c.size for c in columns}
    if len(sizes) != 1:
        raise InvalidInputError(f"paired samples must have one length, got {sorted(sizes)}",
                                field="samples")
    return names, np.column_stack(columns)


# --------------------------------------------------------------------------- tests
@dataclass(frozen=True, kw_only=True)
class FriedmanResult:
    """Friedman's test of ``k`` contenders over ``n`` blocks.

    Attributes
    ----------
    statistic, pvalue
        scipy's chi-square statistic (tie-corrected) and its p-value; ``pvalue`` is 1 when
        every block ties.
    mean_ranks
        Mean rank of each contender (1 = lowest cost), by name.
    blocks
        Number of blocks (paired seeds) ``n``.
    """

    statistic: float
    pvalue: float
    mean_ranks: dict[str, float]
    blocks: int


def friedman(samples: Mapping[str, ArrayLike]) -> FriedmanResult:
    """Friedman's rank test across contenders on paired blocks.

    Parameters
    ----------
    samples
        Contender name -> costs ``(n,)``; entry ``i`` of every contender comes from block
        (seed) ``i``. At least 3 contenders and 2 blocks.

    Raises
    ------
    InvalidInputError
        Fewer than 3 contenders or 2 blocks, unequal lengths, non-finite costs.
    """
    from scipy import stats

    names, table = _blocks(samples)
    if len(names) < 3:
        raise InvalidInputError(f"needs at least 3 contenders, got {len(names)}",
                                field="samples")
    if table.shape[0] < 2:
        raise InvalidInputError(f"needs at least 2 blocks, got {table.shape[0]}",
                                field="samples")
    ranks = stats.rankdata(table, axis=1)
    mean_ranks = {n: float(r) for n, r in zip(names, ranks.mean(axis=0), strict=True)}
    if np.all(table == table[:, :1]):
        return FriedmanResult(statistic=0.0, pvalue=1.0, mean_ranks=mean_ranks,
                              blocks=table.shape[0])
    statistic, pvalue = stats.friedmanchisquare(*table.T)
    return FriedmanResult(statistic=float(statistic), pvalue=float(pvalue),
                          mean_ranks=mean_ranks, blocks=table.shape[0])


def wilcoxon_paired(x: ArrayLike, y: ArrayLike) -> tuple[float, float]:
    """Two-sided Wilcoxon signed-rank test of paired costs ``x`` and ``y``.

    Returns ``(statistic, pvalue)`` from ``scipy.stats.wilcoxon`` (zero differences dropped,
    Wilcoxon's rule); ``(0.0, 1.0)`` when every difference is zero.
    """
    from scipy import stats

    a, b = _vector(x, "x"), _vector(y, "y")
    if a.size != b.size:
        raise InvalidInputError(f"paired samples must have one length, got {a.size} and "
                                f"{b.size}", field="y")
    if np.all(a == b):
        return 0.0, 1.0
    result = stats.wilcoxon(a, b, zero_method="wilcox", alternative="two-sided")
    return float(result.statistic), float(result.pvalue)


def smallest_wilcoxon_p(pairs: int) -> float:
    """The smallest two-sided p-value the exact Wilcoxon signed-rank test can give with
    ``pairs`` non-zero paired differences: every difference of one sign, 2 / 2^n (5 pairs:
    0.0625, so no 5-seed comparison can reach 0.05)."""
    if pairs < 1:
        return 1.0
    return min(1.0, 2.0 / 2.0 ** pairs)


def can_reach_significance(pairs: int, comparisons: int, alpha: float) -> bool:
    """Whether a family of ``comparisons`` Wilcoxon tests on ``pairs`` pairs, Holm-corrected,
    can reject at ``alpha`` at all: its smallest adjusted p is ``comparisons`` times
    :func:`smallest_wilcoxon_p` (Holm's first step)."""
    return max(comparisons, 1) * smallest_wilcoxon_p(pairs) <= alpha


def holm(pvalues: ArrayLike) -> FloatArray:
    """Holm's step-down adjusted p-values (family-wise error control), in the input order.

    ``p_(i)`` sorted ascending becomes ``max_{j <= i} min(1, (m - j + 1) p_(j))``; reject the
    hypotheses whose adjusted p-value is at most ``alpha``.
    """
    p = np.asarray(pvalues, dtype=np.float64)
    if p.ndim != 1:
        raise InvalidInputError(f"must be a 1-D array, got shape {p.shape}", field="pvalues")
    if p.size == 0:
        return p.copy()
    if not np.all((p >= 0.0) & (p <= 1.0)):
        raise InvalidInputError("must lie in [0, 1]", field="pvalues")
    m = p.size
    order = np.argsort(p, kind="stable")
    scaled = np.minimum(1.0, (m - np.arange(m)) * p[order])
    adjusted = np.empty(m)
    adjusted[order] = np.maximum.accumulate(scaled)
    return adjusted


# --------------------------------------------------------------------------- effect size
def a12(x: ArrayLike, y: ArrayLike) -> float:
    """Vargha-Delaney A12: ``P(X > Y) + P(X = Y) / 2`` over all pairs of the two samples.

    For costs, ``a12(other, ica)`` is the probability that a run of ICA is better (lower)
    than a run of the other; 0.5 means no difference. The samples need not be paired.
    """
    a, b = _vector(x, "x"), _vector(y, "y")
    greater = np.sum(a[:, None] > b[None, :])
    equal = np.sum(a[:, None] == b[None, :])
    return float((greater + 0.5 * equal) / (a.size * b.size))


def a12_magnitude(value: float) -> str:
    """Vargha and Delaney's label of an A12: negligible, small, medium or large."""
    distance = 0.5 + abs(float(value) - 0.5)
    small, medium, large = A12_THRESHOLDS
    if distance < small:
        return "negligible"
    if distance < medium:
        return "small"
    if distance < large:
        return "medium"
    return "large"


# --------------------------------------------------------------------------- comparisons
@dataclass(frozen=True, kw_only=True)
class PairwiseResult:
    """One Wilcoxon comparison of two contenders on paired seeds.

    Attributes
    ----------
    first, second
        The contenders' names.
    statistic, pvalue
        Wilcoxon's statistic and raw two-sided p-value.
    pvalue_holm
        The p-value after Holm's correction over the family of comparisons.
    a12
        ``P(cost of first < cost of second) + ties / 2``: above 0.5 favours ``first``.
    magnitude
        :func:`a12_magnitude` of ``a12``.
    significant
        ``pvalue_holm <= alpha``.
    better
        The name of the contender with the lower median cost when ``significant``, else None.
    """

    first: str
    second: str
    statistic: float
    pvalue: float
    pvalue_holm: float
    a12: float
    magnitude: str
    significant: bool
    better: str | None


def compare_pairs(samples: Mapping[str, ArrayLike], pairs: Sequence[tuple[str, str]], *,
                  alpha: float = 0.05) -> list[PairwiseResult]:
    """Wilcoxon signed-rank tests of ``pairs`` of contenders, Holm-corrected as one family.

    Parameters
    ----------
    samples
        Contender -> paired costs ``(n,)`` (entry ``i`` from seed ``i``).
    pairs
        ``(first, second)`` names to compare.
    alpha
        Family-wise significance level, in (0, 1).
    """
    if not 0.0 < alpha < 1.0:
        raise InvalidInputError(f"must be in (0, 1), got {alpha}", field="alpha")
    names, table = _blocks(samples)
    column = {n: table[:, i] for i, n in enumerate(names)}
    for first, second in pairs:
        for name in (first, second):
            if name not in column:
                raise InvalidInputError(f"unknown contender {name!r}", field="pairs")
    raw = [wilcoxon_paired(column[a], column[b]) for a, b in pairs]
    adjusted = holm([p for _, p in raw])
    out = []
    for (first, second), (stat, p), p_holm in zip(pairs, raw, adjusted, strict=True):
        effect = a12(column[second], column[first])
        significant = bool(p_holm <= alpha)
        better = None
        if significant:
            better = first if np.median(column[first]) < np.median(column[second]) else second
            if np.median(column[first]) == np.median(column[second]):
                better = first if effect > 0.5 else second
        out.append(PairwiseResult(first=first, second=second, statistic=stat, pvalue=p,
                                  pvalue_holm=float(p_holm), a12=effect,
                                  magnitude=a12_magnitude(effect), significant=significant,
                                  better=better))
    return out


# --------------------------------------------------------------------------- PR, profiles
def success_rate(costs: ArrayLike, best: float, tolerance: float = 0.10) -> float:
    """The paper's PR: the fraction of ``costs`` within ``tolerance`` of ``best``
    (``c <= best + tolerance |best|``)."""
    c = _vector(costs, "costs")
    return float(np.mean(c <= best + tolerance * abs(float(best))))


def performance_ratios(costs: Mapping[str, ArrayLike]) -> dict[str, FloatArray]:
    """Dolan-More performance ratios ``r_{p,s} = c_{p,s} / min_s c_{p,s}`` per problem ``p``.

    Parameters
    ----------
    costs
        Contender -> costs ``(n_problems,)`` (all > 0; a problem is an environment x seed
        or any paired instance).
    """
    names, table = _blocks(costs)
    if np.any(table <= 0.0):
        raise InvalidInputError("costs must be > 0 for performance ratios", field="costs")
    best = table.min(axis=1, keepdims=True)
    return {n: table[:, i] / best[:, 0] for i, n in enumerate(names)}


def performance_profile(ratios: ArrayLike, taus: ArrayLike) -> FloatArray:
    """``rho(tau)``: the fraction of problems whose performance ratio is at most ``tau``."""
    r = _vector(ratios, "ratios")
    t = np.asarray(taus, dtype=np.float64)
    return np.mean(r[None, :] <= t.reshape(-1)[:, None], axis=1).reshape(t.shape)


def best_so_far_at(nfev_history: ArrayLike, history: ArrayLike,
                   evaluations: ArrayLike) -> FloatArray:
    """The best cost a run had reached after each count of ``evaluations``.

    ``history[i]`` is the best cost after ``nfev_history[i]`` evaluations (non-decreasing
    counts); before the first entry the value is ``inf``.
    """
    counts = np.asarray(nfev_history, dtype=np.float64)
    best = np.minimum.accumulate(np.asarray(history, dtype=np.float64))
    if counts.shape != best.shape or counts.ndim != 1:
        raise InvalidInputError("nfev_history and history must be 1-D of one length",
                                field="history")
    e = np.asarray(evaluations, dtype=np.float64)
    index = np.searchsorted(counts, e, side="right") - 1
    out = np.where(index >= 0, best[np.clip(index, 0, None)], math.inf)
    return np.asarray(out, dtype=np.float64)


def ecdf_of_targets(curves: ArrayLike, targets: ArrayLike) -> FloatArray:
    """The anytime ECDF (COCO / IOHprofiler): at each evaluation count, the fraction of
    (run, target) pairs whose target the run has reached (best-so-far ``<= target``).

    Parameters
    ----------
    curves
        Best-so-far cost of each run at each evaluation count, ``(runs, points)``
        (:func:`best_so_far_at` for each run on one grid).
    targets
        Cost targets ``(t,)``.

    Returns
    -------
    ecdf
        ``(points,)``, non-decreasing along a non-increasing best-so-far, in [0, 1].
    """
    c = np.asarray(curves, dtype=np.float64)
    t = np.asarray(targets, dtype=np.float64).reshape(-1)
    if c.ndim != 2 or c.size == 0 or t.size == 0:
        raise InvalidInputError("curves must be (runs, points) and targets non-empty",
                                field="curves")
    reached = c[:, :, None] <= t[None, None, :]
    return np.asarray(reached.mean(axis=(0, 2)), dtype=np.float64)


def log_targets(best: float, worst: float, count: int = 20) -> FloatArray:
    """``count`` cost targets spaced evenly in ``log(cost - best + eps)`` between the best
    cost any run reached (the hardest target) and ``worst`` (the easiest)."""
    if count < 1:
        raise InvalidInputError(f"must be >= 1, got {count}", field="count")
    if not (math.isfinite(best) and math.isfinite(worst)):
        raise InvalidInputError("best and worst must be finite", field="best")
    if worst <= best:
        return np.full(count, float(best))
    scale = max(abs(best), 1e-12) * 1e-6
    gaps = np.geomspace(scale, worst - best, count)
    return np.asarray(best + np.concatenate([[0.0], gaps[1:]]), dtype=np.float64)


def summary(costs: ArrayLike) -> dict[str, Any]:
    """best, mean, median, worst and std (ddof 1; 0 for one run) of ``costs``."""
    c = _vector(costs, "costs")
    return {"best": float(c.min()), "mean": float(c.mean()), "median": float(np.median(c)),
            "worst": float(c.max()), "std": float(c.std(ddof=1)) if c.size > 1 else 0.0}
