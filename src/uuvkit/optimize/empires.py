"""The ICA's operators (paper section 4.4, eq. 71-81) as small pure functions over the population.

The whole population lives in one :class:`Empires` value: every country's position and cost,
the empire each country belongs to, and which country rules each empire. Each operator takes
such a value (and a random generator where it draws) and returns a new one, so every step of
the algorithm can be tested alone. Nothing loops over countries: groups are handled with
``bincount`` and ``lexsort`` over an empire label per country.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.optimize._arrays import clip_into, group_starts

IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class Empires:
    """The countries of an ICA run and their empires.

    Attributes
    ----------
    positions
        Country positions, shape ``(n, d)``.
    costs
        Country costs, shape ``(n,)``.
    empire
        Empire label of each country, shape ``(n,)``, values ``0 .. k-1``; an imperialist
        carries the label of the empire it rules.
    imperialists
        Country index of each empire's imperialist, shape ``(k,)``.
    """

    positions: FloatArray
    costs: FloatArray
    empire: IntArray
    imperialists: IntArray

    @property
    def n_empires(self) -> int:
        """Number of empires alive, ``k``."""
        return int(self.imperialists.size)

    @cached_property
    def is_imperialist(self) -> NDArray[np.bool_]:
        """Mask of the imperialists, shape ``(n,)`` (cached: do not modify)."""
        mask = np.zeros(self.costs.size, dtype=bool)
        mask[self.imperialists] = True
        return mask

    @cached_property
    def colonies(self) -> IntArray:
        """Indices of the colonies (every country that is not an imperialist), ascending
        (cached: do not modify)."""
        return np.flatnonzero(~self.is_imperialist)

    def colony_counts(self) -> IntArray:
        """Number of colonies of each empire, shape ``(k,)``."""
        counts = np.bincount(self.empire, minlength=self.n_empires)
        return counts - 1  # each empire's own imperialist carries its label

    def moved(self, index: IntArray, positions: FloatArray, costs: FloatArray) -> Empires:
        """The same empires with countries ``index`` moved to ``positions`` at ``costs``."""
        new_positions = self.positions.copy()
        new_positions[index] = positions
        new_costs = self.costs.copy()
        new_costs[index] = costs
        return replace(self, positions=new_positions, costs=new_costs)


def _round_half_up(values: NDArray[np.floating]) -> IntArray:
    # MATLAB's round (halves away from zero; values here are >= 0), not numpy's round-half-even
    return np.floor(values + 0.5).astype(np.int64)


#: How costs are normalised before eq. 72-74 (shares) and eq. 77-78 (possession): the paper's
#: costs, their ranks, or their signed logarithm (see :func:`power_values`).
NORMALISATIONS = ("cost", "rank", "log")


def average_ranks(values: FloatArray) -> FloatArray:
    """Rank of each value, 0 for the smallest; tied values share the mean of their ranks."""
    values = np.asarray(values, dtype=np.float64)
    order = np.argsort(values, kind="stable")
    ranks = np.empty(values.size)
    ordered = values[order]
    starts = np.flatnonzero(np.r_[True, ordered[1:] != ordered[:-1]])
    sizes = np.diff(np.r_[starts, values.size])
    means = starts + 0.5 * (sizes - 1)
    ranks[order] = np.repeat(means, sizes)
    return ranks


def power_values(costs: FloatArray, normalisation: str = "cost") -> FloatArray:
    """The values eq. 72 and eq. 77 normalise, for each ``normalisation``.

    - ``"cost"``: the costs themselves (the paper);
    - ``"rank"``: their average ranks (0 = best), so that the shares and the possession
      probabilities depend only on the order of the costs, not on their scale: a 10^10
      collision penalty no longer hands every colony to the one collision-free imperialist;
    - ``"log"``: ``sign(c) log(1 + |c|)``, which compresses a 10^10 penalty to about 23 while
      keeping the order (and, for the paper's costs of a few metres, their relative gaps).
    """
    costs = np.asarray(costs, dtype=np.float64)
    if normalisation == "cost":
        return costs
    if normalisation == "rank":
        return average_ranks(costs)
    if normalisation == "log":
        return np.sign(costs) * np.log1p(np.abs(costs))
    raise ValueError(f"unknown normalisation {normalisation!r}")


def colony_shares(
    imperialist_costs: FloatArray,
    n_colonies: int,
    *,
    power_margin: float = 0.0,
    normalisation: str = "cost",
) -> IntArray:
    """Number of colonies each imperialist receives at the start (eq. 72-74).

    Parameters
    ----------
    imperialist_costs
        Costs of the ``k`` imperialists, shape ``(k,)``.
    n_colonies
        Colonies to share out, ``N_col``.
    normalisation
        ``"cost"`` (eq. 72 on the costs, the paper), ``"rank"`` or ``"log"``: eq. 72-74 applied
        to :func:`power_values` of the costs instead.
    power_margin
        0 for the paper's normalisation ``C_n = c_n - max c`` (eq. 72), under which the weakest
        imperialist has zero power and receives no colony; ``m > 0`` for
        ``C_n = c_n - max c - m |max c|``, which with ``m = 0.3`` is Atashpaz-Gargari's
        ``1.3 max c - c`` (``0.7 max c - c`` for a negative maximum).

    Returns
    -------
    shares
        Shape ``(k,)``, non-negative, summing to exactly ``n_colonies``: the rounded shares
        of eq. 74, with a shortfall given to the strongest imperialist and an excess taken
        from the weakest ones first. Equal costs (zero total power) share out evenly.
    """
    costs = np.asarray(imperialist_costs, dtype=np.float64)
    values = power_values(costs, normalisation)
    worst = values.max()
    normalised = values - worst - power_margin * abs(worst)  # eq. 72
    total = normalised.sum()
    if total == 0.0:
        power = np.full(costs.size, 1.0 / costs.size)
    else:
        power = np.abs(normalised / total)  # eq. 73
    shares = _round_half_up(power * n_colonies)  # eq. 74
    surplus = int(shares.sum()) - n_colonies
    if surplus < 0:
        shares[int(np.argmin(costs))] -= surplus
    for i in np.argsort(-costs, kind="stable"):  # weakest first
        if surplus <= 0:
            break
        taken = min(int(shares[i]), surplus)
        shares[i] -= taken
        surplus -= taken
    return shares


def create_empires(
    positions: FloatArray,
    costs: FloatArray,
    n_imperialists: int,
    rng: np.random.Generator,
    *,
    power_margin: float = 0.0,
    normalisation: str = "cost",
) -> Empires:
    """Form the initial empires: the ``n_imperialists`` best countries rule, colonies at random.

    Empire ``e`` is ruled by the ``e``-th best country; its share of the colonies follows
    :func:`colony_shares` and the colonies are drawn at random (a random permutation).
    """
    order = np.argsort(costs, kind="stable")
    imperialists = order[:n_imperialists].astype(np.int64)
    colonies = order[n_imperialists:]
    shares = colony_shares(
        costs[imperialists], colonies.size, power_margin=power_margin, normalisation=normalisation
    )
    empire = np.empty(costs.size, dtype=np.int64)
    empire[imperialists] = np.arange(n_imperialists)
    empire[rng.permutation(colonies)] = np.repeat(np.arange(n_imperialists), shares)
    return Empires(
        positions=positions.copy(), costs=costs.copy(), empire=empire, imperialists=imperialists
    )


def assimilate(
    empires: Empires,
    rng: np.random.Generator,
    *,
    beta: float,
    gamma: float,
    lower: FloatArray,
    upper: FloatArray,
) -> tuple[IntArray, FloatArray]:
    """Move every colony towards its imperialist (eq. 75), drawing from ``rng``.

    Draws ``U(0, 1)`` advances, ``U(0, 1)`` angles and (for ``d > 1``) Gaussian sideways
    directions, one per colony, and calls :func:`assimilate_drawn`.

    Returns
    -------
    index
        The colonies moved, shape ``(m,)`` (all of them, ascending).
    positions
        Their new positions, shape ``(m, d)``.
    """
    m, d = empires.colonies.size, empires.positions.shape[1]
    advance = rng.random(m)
    angle = np.tan(-gamma + (2.0 * gamma) * rng.random(m))
    side = rng.standard_normal((m, d)) if d > 1 else np.empty((0, 0))
    return assimilate_drawn(
        empires, advance, angle, side, beta=beta, lower=lower, upper=upper
    )


def row_dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise dot products, ``(a * b).sum(axis=1)`` (numpy's pairwise sum per row, which the
    compiled decade reproduces bit for bit)."""
    return (a * b).sum(axis=1)


def assimilate_drawn(
    empires: Empires,
    advance: FloatArray,
    tan_theta: FloatArray,
    side: FloatArray,
    *,
    beta: float,
    lower: FloatArray,
    upper: FloatArray,
) -> tuple[IntArray, FloatArray]:
    """Move every colony towards its imperialist (eq. 75), with the random numbers given.

    A colony at distance ``d`` from its imperialist advances ``x = beta u d``,
    ``u ~ U(0, 1)``, along the line towards it and strays sideways by ``x tan(theta)``,
    ``theta ~ U(-gamma, gamma)``, along a random unit direction orthogonal to that line
    (a Gaussian vector with its component along the line removed: uniform on the orthogonal
    sphere). The step thus deviates from the line by the angle ``theta``, as in the 2-D
    picture of Atashpaz-Gargari and Lucas (2007), in any dimension (in 1-D there is no
    orthogonal direction and the deviation is zero). New positions are clipped to the bounds.

    Parameters
    ----------
    advance
        ``u`` of each colony (ascending country index), shape ``(>= m,)``; values in [0, 1).
    tan_theta
        ``tan(theta)`` of each colony, shape ``(>= m,)``.
    side
        Standard Gaussian vectors, shape ``(>= m, d)``; ignored (may be empty) when ``d == 1``.

    Returns
    -------
    index, positions
        As :func:`assimilate`.
    """
    index = empires.colonies
    m = index.size
    here = empires.positions[index]
    towards = empires.positions[empires.imperialists[empires.empire[index]]] - here
    squared = row_dot(towards, towards)
    step = advance[:m] * beta  # eq. 75: x = step * d ~ U(0, beta d)
    moved = here + step[:, None] * towards
    if here.shape[1] > 1:
        gauss = side[:m]
        along = row_dot(gauss, towards) / np.maximum(squared, 1e-300)
        orthogonal = gauss - along[:, None] * towards  # orthogonal to the line
        side_squared = np.maximum(row_dot(orthogonal, orthogonal), 1e-300)
        sideways = step * np.sqrt(squared / side_squared) * tan_theta[:m]  # x tan(theta)
        moved += sideways[:, None] * orthogonal
    return index, clip_into(moved, lower, upper)


def revolve(
    empire_of_moved: IntArray,
    positions: FloatArray,
    rate: float,
    n_empires: int,
    rng: np.random.Generator,
    *,
    lower: FloatArray,
    upper: FloatArray,
) -> FloatArray:
    """Revolution of the original ICA, drawing from ``rng`` (see :func:`revolve_drawn`)."""
    m, d = positions.shape
    return revolve_drawn(
        empire_of_moved, positions, rate, n_empires, rng.random((m,)), rng.random((m, d)),
        lower=lower, upper=upper,
    )


def revolution_counts(counts: IntArray, rate: float) -> IntArray:
    """Colonies that revolt in each empire: ``round(rate * n_colonies)``, halves up."""
    return _round_half_up(rate * counts)


def revolve_drawn(
    empire_of_moved: IntArray,
    positions: FloatArray,
    rate: float,
    n_empires: int,
    keys: FloatArray,
    fresh: FloatArray,
    *,
    lower: FloatArray,
    upper: FloatArray,
) -> FloatArray:
    """Revolution of the original ICA: in each empire, ``round(rate * n_colonies)`` colonies
    chosen at random are re-drawn uniformly in the bounds.

    Parameters
    ----------
    empire_of_moved
        Empire label of each moved colony, shape ``(m,)``.
    positions
        Their positions after assimilation, shape ``(m, d)`` (not modified).
    keys
        ``U(0, 1)`` key of each colony, shape ``(>= m,)``: the colonies of smallest keys in
        each empire revolt.
    fresh
        ``U(0, 1)`` coordinates, shape ``(>= m, d)``: a revolting colony ``j`` moves to
        ``lower + fresh[j] (upper - lower)``.

    Returns
    -------
    positions
        A new ``(m, d)`` array with the revolving rows replaced.
    """
    m = empire_of_moved.size
    order = np.lexsort((keys[:m], empire_of_moved))  # by empire, random within each empire
    counts = np.bincount(empire_of_moved, minlength=n_empires)
    starts = np.cumsum(counts) - counts
    grouped = empire_of_moved[order]
    rank = np.arange(order.size) - starts[grouped]
    chosen = order[rank < revolution_counts(counts, rate)[grouped]]
    out = positions.copy()
    out[chosen] = clip_into(lower + fresh[chosen] * (upper - lower), lower, upper)
    return out


def swap_imperialists(empires: Empires) -> Empires:
    """In each empire the best country becomes the imperialist if it is strictly better.

    A colony that has become better than its imperialist exchanges roles with it (the paper's
    swap); positions stay, only who rules changes. Ties keep the current imperialist.
    """
    is_colony = ~empires.is_imperialist
    order = np.lexsort((is_colony, empires.costs, empires.empire))
    best = order[group_starts(empires.empire[order])].astype(np.int64)
    if np.array_equal(best, empires.imperialists):
        return empires
    return replace(empires, imperialists=best)


def total_costs(empires: Empires, zeta: float) -> FloatArray:
    """Total cost of each empire, ``cost(imperialist) + zeta mean(cost(colonies))`` (eq. 76).

    An empire without colonies has the cost of its imperialist (it is eliminated at the end
    of the decade). Shape ``(k,)``.
    """
    k = empires.n_empires
    imperialist_costs = empires.costs[empires.imperialists]
    sums = np.bincount(empires.empire, weights=empires.costs, minlength=k) - imperialist_costs
    counts = empires.colony_counts()
    mean = np.divide(sums, counts, out=np.zeros(k), where=counts > 0)
    return imperialist_costs + zeta * mean  # eq. 76


def possession_probabilities(total: FloatArray, normalisation: str = "cost") -> FloatArray:
    """Probability of each empire to take the next colony (eq. 77-78).

    ``|NTC_n / sum NTC|`` with ``NTC_n = TC_n - max TC``: the weakest empire gets 0. When all
    total costs are equal the probabilities are equal. ``normalisation`` other than
    ``"cost"`` applies the formula to :func:`power_values` of the total costs.
    """
    values = power_values(total, normalisation)
    normalised = values - values.max()  # eq. 77
    s = normalised.sum()
    if s == 0.0:
        return np.full(total.size, 1.0 / total.size)
    return np.abs(normalised / s)  # eq. 78


def compete(
    empires: Empires, total: FloatArray, rng: np.random.Generator, normalisation: str = "cost"
) -> tuple[Empires, int]:
    """Imperialistic competition (eq. 77-81), drawing ``R`` from ``rng`` (see
    :func:`compete_drawn`; nothing is drawn when one empire is left)."""
    if empires.n_empires == 1:
        return empires, 0
    return compete_drawn(empires, total, rng.random(empires.n_empires), normalisation)


def compete_drawn(
    empires: Empires, total: FloatArray, uniform: FloatArray, normalisation: str = "cost"
) -> tuple[Empires, int]:
    """Imperialistic competition (eq. 77-81): the weakest colony of the weakest empire moves.

    The weakest empire is the one of largest total cost. The host is the index of the largest
    component of ``D = P - R`` (eq. 81), ``P`` the possession probabilities (eq. 79), ``R``
    the first ``k`` values of ``uniform``, ``U(0, 1)`` (eq. 80), the weakest empire itself
    excluded ("joins one of the rest of the empires"). The colony is moved, not copied: the
    population size is unchanged. If the weakest empire has no colony, nothing moves (it is
    eliminated afterwards).

    Returns
    -------
    empires
        The new empires.
    host
        Label of the host empire (the competition's winner).
    """
    k = empires.n_empires
    if k == 1:
        return empires, 0
    weakest = int(np.argmax(total))
    gap = possession_probabilities(total, normalisation) - uniform[:k]  # eq. 79-81: D = P - R
    gap[weakest] = -np.inf
    host = int(np.argmax(gap))
    members = np.flatnonzero((empires.empire == weakest) & ~empires.is_imperialist)
    if members.size == 0:
        return empires, host
    loser = members[int(np.argmax(empires.costs[members]))]
    empire = empires.empire.copy()
    empire[loser] = host
    return replace(empires, empire=empire), host


def _merge(empires: Empires, absorbed: NDArray[np.bool_], into: IntArray) -> Empires:
    """Dissolve the empires of mask ``absorbed``: all their countries (the imperialist
    included, which becomes a colony) join empire ``into[e]``; labels are renumbered."""
    target = np.arange(empires.n_empires)
    target[absorbed] = into[absorbed]
    keep = ~absorbed
    renumber = np.cumsum(keep) - 1
    return replace(
        empires,
        empire=renumber[target[empires.empire]],
        imperialists=empires.imperialists[keep],
    )


def eliminate_empty(empires: Empires, heir: int) -> Empires:
    """Eliminate every empire that has no colony: its imperialist becomes a colony of ``heir``
    (the competition's winner, as in Atashpaz-Gargari's code). ``heir`` itself is kept."""
    empty = empires.colony_counts() == 0
    empty[heir] = False
    if not empty.any():
        return empires
    return _merge(empires, empty, np.full(empires.n_empires, heir))


def unite_similar(empires: Empires, threshold: float) -> Empires:
    """Unite the two closest empires if their imperialists are closer than ``threshold``.

    The weaker imperialist and all its colonies join the stronger empire (one union per
    decade, as in Atashpaz-Gargari's code, which unites the first pair it finds; here the
    closest pair).
    """
    k = empires.n_empires
    if k < 2 or threshold <= 0.0:
        return empires
    rulers = empires.positions[empires.imperialists]
    gaps = np.sqrt(((rulers[:, None, :] - rulers[None, :, :]) ** 2).sum(axis=2))  # pairwise sums
    gaps[np.tril_indices(k)] = np.inf
    i, j = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
    if gaps[i, j] >= threshold:
        return empires
    cost = empires.costs[empires.imperialists]
    strong, weak = (i, j) if cost[i] <= cost[j] else (j, i)
    absorbed = np.zeros(k, dtype=bool)
    absorbed[weak] = True
    return _merge(empires, absorbed, np.full(k, strong))


# ---------------------------------------------------------------- one decade, random numbers given
#: Decades whose random numbers are drawn in one call (:func:`draw_decades`).
DRAW_CHUNK = 32


@dataclass(frozen=True, kw_only=True)
class DecadeSettings:
    """The constants of an ICA run that a decade needs (see :class:`ICAOptions`).

    Attributes
    ----------
    beta, gamma, zeta, competition_probability, normalisation
        As in :class:`uuvkit.optimize.ICAOptions`.
    unite_distance
        Distance below which two imperialists unite (same unit as the positions; 0: never).
    revolution
        True when colonies revolt (a revolution rate > 0): the draws then carry keys and
        fresh coordinates.
    lower, upper
        Bounds, shape ``(d,)``.
    """

    beta: float
    gamma: float
    zeta: float
    competition_probability: float
    normalisation: str
    unite_distance: float
    revolution: bool
    lower: FloatArray
    upper: FloatArray


def draw_width(n: int, d: int, revolution: bool) -> int:
    """Uniform numbers one decade uses: ``3 n + 1``, plus ``n (d + 1)`` with revolution.

    Layout of a decade's row: ``[0, n)`` advances, ``[n, 2n)`` angles (passed on as
    ``tan(theta)``), ``[2n, 3n)`` the competition's ``R``, ``3n`` whether the competition takes
    place, then with revolution ``[3n + 1, 4n + 1)`` keys and ``n d`` fresh coordinates.
    Colony ``j`` (the ``j``-th colony in ascending country index) uses entry ``j`` of each part.
    """
    return 3 * n + 1 + (n * (d + 1) if revolution else 0)


def draw_decades(
    rng: np.random.Generator, decades: int, n: int, d: int, settings: DecadeSettings
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The random numbers of ``decades`` decades of a run with ``n`` countries in ``d`` dims.

    Returns
    -------
    uniform
        ``(decades, draw_width(n, d, revolution))`` values in [0, 1), laid out as
        :func:`draw_width` says.
    tan_theta
        ``(decades, n)``: ``tan(theta)``, ``theta = -gamma + 2 gamma u`` for the angle part
        (computed here, in numpy, so that the compiled and the plain decade use the same
        values).
    side
        ``(decades, n, d)`` standard Gaussian numbers (``(decades, 0, 0)`` when ``d == 1``).
    """
    uniform = rng.random((decades, draw_width(n, d, settings.revolution)))
    side = rng.standard_normal((decades, n, d)) if d > 1 else np.empty((decades, 0, 0))
    return uniform, tan_angles(uniform, n, settings.gamma), side


def tan_angles(uniform: FloatArray, n: int, gamma: float) -> FloatArray:
    """``tan(theta)``, ``theta = -gamma + 2 gamma u``, for the angle part ``[n, 2n)`` of rows
    of :func:`draw_decades`'s ``uniform``, shape ``(decades, n)`` (eq. 75)."""
    return np.tan(-gamma + (2.0 * gamma) * uniform[:, n : 2 * n])  # eq. 75


def advance_decade(
    empires: Empires,
    uniform: FloatArray,
    tan_theta: FloatArray,
    side: FloatArray,
    rate: float,
    settings: DecadeSettings,
) -> tuple[IntArray, FloatArray]:
    """Assimilation (eq. 75) and, when ``rate > 0``, revolution of one decade: the plain
    definition that :func:`uuvkit.optimize._ica_kernels.advance_kernel` compiles.

    ``uniform``, ``tan_theta`` and ``side`` are one decade's rows of :func:`draw_decades`.
    Returns the colonies moved (ascending) and their new positions.
    """
    n, d = empires.positions.shape
    index, moved = assimilate_drawn(
        empires, uniform[:n], tan_theta, side, beta=settings.beta,
        lower=settings.lower, upper=settings.upper,
    )
    if settings.revolution and rate > 0.0:
        start = 3 * n + 1
        fresh = uniform[start + n : start + n + n * d].reshape(n, d)
        moved = revolve_drawn(
            empires.empire[index], moved, rate, empires.n_empires, uniform[start : start + n],
            fresh, lower=settings.lower, upper=settings.upper,
        )
    return index, moved


def settle_decade(
    empires: Empires,
    index: IntArray,
    moved: FloatArray,
    new_costs: FloatArray,
    uniform: FloatArray,
    settings: DecadeSettings,
) -> Empires:
    """The rest of a decade once the moved colonies are evaluated: the plain definition that
    :func:`uuvkit.optimize._ica_kernels.settle_kernel` compiles.

    The first ``new_costs.size`` colonies of ``index`` move (a truncated last batch leaves the
    others where they were), then swap, total cost (eq. 76), union of close empires (if on),
    competition (eq. 77-81, with probability ``competition_probability``) and elimination of
    the empires left without colony.
    """
    n = empires.costs.size
    done = new_costs.size
    state = empires.moved(index[:done], moved[:done], new_costs)
    state = swap_imperialists(state)
    total = total_costs(state, settings.zeta)
    if settings.unite_distance > 0.0:
        united = unite_similar(state, settings.unite_distance)
        if united is not state:
            state = united
            total = total_costs(state, settings.zeta)
    p = settings.competition_probability
    if p >= 1.0 or uniform[3 * n] < p:
        state, heir = compete_drawn(state, total, uniform[2 * n : 3 * n], settings.normalisation)
    else:
        heir = int(np.argmin(total))
    return eliminate_empty(state, heir)
