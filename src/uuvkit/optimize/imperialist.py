"""Imperialist Competitive Algorithm as the paper describes it (section 4.4, eq. 71-81).

Atashpaz-Gargari and Lucas (2007). One iteration (a *decade*) is: assimilation of every
colony (eq. 75), optional revolution, evaluation of the moved colonies, swap of colony and
imperialist, total cost (eq. 76), optional union of similar empires, imperialistic competition
(eq. 77-81) and elimination of empires left without colony. It evaluates one point per colony
per decade: ``countries - empires`` points (90 to 99 with the defaults).
The operators live in :mod:`uuvkit.optimize.empires`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np

from uuvkit import validation
from uuvkit.errors import ParameterError
from uuvkit.optimize import empires as ops
from uuvkit.optimize._validate import MAX_POPULATION, check_choice, check_float, check_int
from uuvkit.optimize.result import OptimizeResult
from uuvkit.optimize.task import Budget, Callback, Objective, Seed, Task, make_rng


@dataclass(frozen=True, kw_only=True)
class ICAOptions:
    """Parameters of the ICA. The paper's Table 5 is lost; these are uuvkit's choices.

    Attributes
    ----------
    countries
        Population size ``N_pop`` (default 100: about 100 evaluations per decade, the same
        budget per iteration as PSO's 100 particles and ABC's 2 x 50 bees).
    imperialists
        Initial number of empires ``N_imp`` (default 10, the 10 % common in the ICA literature;
        Atashpaz-Gargari's code uses 8 of 200). ``1 <= imperialists < countries``.
    beta
        Assimilation coefficient: a colony advances ``x ~ U(0, beta d)`` (eq. 75). Default 2,
        the paper's and the original's; the paper asks for ``beta > 1`` so that colonies can
        overshoot their imperialist and search around it. Must be > 0.
    gamma
        Maximum deviation angle (rad), ``theta ~ U(-gamma, gamma)`` (eq. 75). Default pi/4, the
        value the paper calls usual. ``0 <= gamma < pi/2``.
    zeta
        Weight of the colonies' mean cost in an empire's total cost (eq. 76). Default 0.1
        ("a positive value smaller than one"; the original code uses 0.02). ``0 <= zeta < 1``.
    revolution_rate
        Fraction of each empire's colonies re-drawn at random every decade (the original
        algorithm's revolution, which the paper does not mention). Default 0 (paper mode);
        the original uses 0.3. ``0 <= revolution_rate <= 1``.
    revolution_damping
        Factor applied to the revolution rate each decade, before it is used (original: 0.99).
    competition_probability
        Probability that the competition takes place in a decade. Default 1 (the paper: "at each
        step"); the original code competes with probability 0.11.
    power_margin
        Normalisation of the imperialists' costs when colonies are first shared out:
        ``C_n = c_n - max c - power_margin |max c|``. Default 0, eq. 72 exactly (the weakest
        imperialist then receives no colony and is eliminated in the first decade); 0.3 gives
        the original's ``1.3 max c - c``.
    uniting_threshold
        Two empires unite when their imperialists are closer than this fraction of the
        diagonal of the bounds. Default 0 (off, as in the paper); the original uses 0.02.
    normalisation
        What eq. 72-74 (the initial shares) and eq. 77-78 (the possession probabilities)
        normalise: ``"cost"`` (default, the paper: the costs themselves), ``"rank"`` (their
        ranks, 0 = best) or ``"log"`` (``sign(c) log(1 + |c|)``). Under the paper's 10^10
        collision penalty, ``"cost"`` gives a collision-free imperialist all the colonies at
        once and the other empires die in the first decade; ``"rank"`` depends only on the
        order of the costs, so the competition goes on (see docs/optimizers.md).
    stop_when_one_empire
        End the run when a single empire is left (original option; default False, so the last
        empire keeps assimilating until the budget is spent).
    """

    countries: int = 100
    imperialists: int = 10
    beta: float = 2.0
    gamma: float = math.pi / 4
    zeta: float = 0.1
    revolution_rate: float = 0.0
    revolution_damping: float = 0.99
    competition_probability: float = 1.0
    power_margin: float = 0.0
    uniting_threshold: float = 0.0
    normalisation: Literal["cost", "rank", "log"] = "cost"
    stop_when_one_empire: bool = False

    def __post_init__(self) -> None:
        owner = "ica"
        check_int(owner, "countries", self.countries, minimum=2, maximum=MAX_POPULATION)
        check_int(owner, "imperialists", self.imperialists, minimum=1)
        if self.imperialists >= self.countries:
            raise ParameterError(
                f"must be < countries ({self.countries}) so that some colonies exist, "
                f"got {self.imperialists}",
                field="ica.imperialists",
            )
        check_float(owner, "beta", self.beta, low=0.0, low_open=True)
        check_float(owner, "gamma", self.gamma, low=0.0, high=math.pi / 2, high_open=True)
        check_float(owner, "zeta", self.zeta, low=0.0, high=1.0, high_open=True)
        check_float(owner, "revolution_rate", self.revolution_rate, low=0.0, high=1.0)
        check_float(
            owner, "revolution_damping", self.revolution_damping, low=0.0, high=1.0, low_open=True
        )
        check_float(
            owner,
            "competition_probability",
            self.competition_probability,
            low=0.0,
            high=1.0,
            low_open=True,
        )
        check_float(owner, "power_margin", self.power_margin, low=0.0)
        check_float(owner, "uniting_threshold", self.uniting_threshold, low=0.0)
        check_choice(owner, "normalisation", self.normalisation, ops.NORMALISATIONS)
        validation.boolean(self.stop_when_one_empire, "ica.stop_when_one_empire", ParameterError)

    def with_population(self, n: int) -> ICAOptions:
        """These options with ``n`` countries, the empires capped at a tenth of them
        (``min(imperialists, max(1, n // 10))``)."""
        check_int("ica", "countries", n, minimum=2, maximum=MAX_POPULATION)
        return replace(self, countries=n, imperialists=min(self.imperialists, max(1, n // 10)))

    @classmethod
    def paper(cls, **overrides: Any) -> ICAOptions:
        """The paper's ICA, eq. 72-81 as written (the defaults; ``overrides`` replace fields)."""
        return cls(**overrides)

    @classmethod
    def rank(cls, **overrides: Any) -> ICAOptions:
        """The paper's operators with eq. 72-74 and 77-78 applied to the ranks of the costs
        (``normalisation="rank"``): the shares and possession probabilities no longer depend
        on the size of a collision penalty (lowest mean cost in env 2; see
        docs/optimizers.md)."""
        return cls(**{"normalisation": "rank", **overrides})

    @classmethod
    def log(cls, **overrides: Any) -> ICAOptions:
        """The paper's operators with eq. 72-74 and 77-78 applied to ``sign(c) log(1 + |c|)``
        and the original's power margin 0.3 (without the margin, the log of the paper's
        costs still gives the one collision-free imperialist every colony)."""
        return cls(**{"normalisation": "log", "power_margin": 0.3, **overrides})

    @classmethod
    def revolution(cls, **overrides: Any) -> ICAOptions:
        """The paper's operators plus the original code's revolution (rate 0.3 damped by
        0.99 per decade)."""
        return cls(**{"revolution_rate": 0.3, "revolution_damping": 0.99, **overrides})

    @classmethod
    def variant(cls, name: str, **overrides: Any) -> ICAOptions:
        """The named variant of :data:`ICA_VARIANTS` (``"best"``: :data:`BEST_ICA_VARIANT`)."""
        if name == "best":
            name = BEST_ICA_VARIANT
        if name not in ICA_VARIANTS:
            raise ParameterError(
                f"unknown ICA variant {name!r}; choose one of best, {', '.join(ICA_VARIANTS)}",
                field="ica.variant",
            )
        constructor: Any = getattr(cls, name)
        result: ICAOptions = constructor(**overrides)
        return result

    @classmethod
    def best(cls, **overrides: Any) -> ICAOptions:
        """The variant that did best over 25 seeds in env 2 and env 3 with the paper's cost and
        budget (:data:`BEST_ICA_VARIANT`; numbers in docs/optimizers.md)."""
        return cls.variant(BEST_ICA_VARIANT, **overrides)

    @classmethod
    def original(cls, **overrides: Any) -> ICAOptions:
        """The settings of Atashpaz-Gargari's published code on top of the paper's operators:
        revolution 0.3 damped by 0.99, competition with probability 0.11, power margin 0.3,
        uniting threshold 0.02, zeta 0.02 (``overrides`` replace any field)."""
        values: dict[str, Any] = {
            "revolution_rate": 0.3,
            "revolution_damping": 0.99,
            "competition_probability": 0.11,
            "power_margin": 0.3,
            "uniting_threshold": 0.02,
            "zeta": 0.02,
        }
        values.update(overrides)
        return cls(**values)


#: The named ICA variants (``ICAOptions.variant(name)``): the paper's eq. 72-81, the original
#: code's settings, rank and log normalisation of eq. 72-74 and 77-78, and the revolution.
ICA_VARIANTS = ("paper", "original", "rank", "log", "revolution")
#: The variant :meth:`ICAOptions.best` gives, measured in env 2 and env 3 (25 seeds, 1000
#: decades, the paper's cost; docs/optimizers.md): the lowest mean cost in env 3 and within 1 %
#: of the lowest in env 2, with every run collision-free in both.
BEST_ICA_VARIANT = "original"


def ica(
    fun: Objective,
    bounds: Any,
    *,
    options: ICAOptions | None = None,
    budget: Budget | None = None,
    seed: Seed = 0,
    callback: Callback | None = None,
) -> OptimizeResult:
    """Minimise ``fun`` over ``bounds`` with the Imperialist Competitive Algorithm.

    Parameters
    ----------
    fun
        Vectorised objective: ``(n, d)`` points to ``(n,)`` finite costs.
    bounds
        ``(lower, upper)``, arrays of shape ``(d,)``
        (see :func:`uuvkit.optimize.task.parse_bounds`).
    options
        :class:`ICAOptions` (defaults: the paper's operators, 100 countries, 10 empires).
    budget
        When to stop (:class:`~uuvkit.optimize.Budget`): decades (the paper runs 1000) and/or
        evaluations (the initial 100 countries included; the last decade is truncated so that
        the limit is never exceeded). None: 1000 decades.
    seed
        Seed of the run's one random generator: the same seed gives the same result.
    callback
        Called with a :class:`~uuvkit.optimize.result.Progress` after each decade; returning
        True stops the run.

    Returns
    -------
    OptimizeResult
    """
    opts = options if options is not None else ICAOptions()
    task = Task(
        fun,
        bounds,
        algorithm="ica",
        budget=budget,
        callback=callback,
    )
    return _run(task, opts, seed, compiled=True)


def _run(task: Task, opts: ICAOptions, seed: Seed, *, compiled: bool) -> OptimizeResult:
    """The ICA loop; ``compiled`` runs each decade with the numba kernels of
    :mod:`uuvkit.optimize._ica_kernels`, else with the plain definitions of
    :mod:`uuvkit.optimize.empires` (the same result bit for bit, up to ``normalisation="log"``).
    """
    task.require_initial(opts.countries, "countries")
    rng = make_rng(seed)
    lower, upper = task.lower, task.upper
    countries = task.random_points(rng, opts.countries)
    costs = task.evaluate(countries)
    task.start()
    state = ops.create_empires(
        countries, costs, opts.imperialists, rng, power_margin=opts.power_margin,
        normalisation=opts.normalisation,
    )
    settings = ops.DecadeSettings(
        beta=opts.beta,
        gamma=opts.gamma,
        zeta=opts.zeta,
        competition_probability=opts.competition_probability,
        normalisation=opts.normalisation,
        unite_distance=opts.uniting_threshold * float(np.linalg.norm(task.span)),
        revolution=opts.revolution_rate > 0.0,
        lower=lower,
        upper=upper,
    )
    if compiled:
        empires_history, message = _compiled_decades(task, opts, rng, state, settings)
    else:
        empires_history, message = _plain_decades(task, opts, rng, state, settings)
    return task.result(seed, message, empires_history=empires_history)


def _plain_decades(
    task: Task, opts: ICAOptions, rng: np.random.Generator, state: ops.Empires,
    settings: ops.DecadeSettings,
) -> tuple[list[int], str | None]:
    """The decades with the plain definitions; returns the empires' history and the message."""
    n, d = state.positions.shape
    empires_history = [state.n_empires]
    rate = opts.revolution_rate
    row = ops.DRAW_CHUNK
    while not task.done:
        if row == ops.DRAW_CHUNK:
            uniform, tan_theta, side = ops.draw_decades(rng, ops.DRAW_CHUNK, n, d, settings)
            row = 0
        if rate > 0.0:
            rate *= opts.revolution_damping
        index, moved = ops.advance_decade(
            state, uniform[row], tan_theta[row], side[row], rate, settings
        )
        new_costs = task.evaluate(moved)
        state = ops.settle_decade(state, index, moved, new_costs, uniform[row], settings)
        row += 1
        empires_history.append(state.n_empires)
        task.end_iteration()
        if opts.stop_when_one_empire and state.n_empires == 1:
            return empires_history, "one empire left"
    return empires_history, None


def _compiled_decades(
    task: Task, opts: ICAOptions, rng: np.random.Generator, state: ops.Empires,
    settings: ops.DecadeSettings,
) -> tuple[list[int], str | None]:
    """The decades of :func:`_plain_decades` with the kernels of
    :mod:`uuvkit.optimize._ica_kernels`, the same steps in the same order except that a
    decade's settling and the next decade's advance run in one call, after the task has
    recorded the decade (which the settling does not change)."""
    from uuvkit.optimize import _ica_kernels as kern

    code = kern.NORMALISATION_CODES[opts.normalisation]
    n, d = state.positions.shape
    k = state.n_empires
    empires_history = [k]
    positions = np.ascontiguousarray(state.positions)
    costs = state.costs.copy()
    empire = state.empire.copy()
    rulers = np.zeros(n, dtype=np.int64)
    rulers[:k] = state.imperialists
    index = np.empty(n, dtype=np.int64)  # the colonies moved and their positions, reused
    moved = np.empty((n, d))
    lower, upper = settings.lower, settings.upper
    zeta, unite, compete = (settings.zeta, settings.unite_distance,
                            settings.competition_probability)
    stop_at_one = opts.stop_when_one_empire
    rate = opts.revolution_rate
    if task.done:
        return empires_history, None
    # the first decade's advance; then each call settles a decade and advances the next
    uniform, tan_theta, side = kern.draw_decades(rng, ops.DRAW_CHUNK, n, d, settings)
    row = 0
    if rate > 0.0:
        rate *= opts.revolution_damping
    step = functools.partial(kern.step_kernel, positions, costs, empire, rulers)
    no_costs = costs[:0]  # the first call settles nothing (the same argument types: one kernel)
    step(k, index, moved, no_costs, uniform[row], uniform, tan_theta, side, row, opts.beta,
         lower, upper, rate, zeta, unite, compete, code, stop_at_one, False, True)
    while True:
        new_costs = task.evaluate(moved[: n - k], inside=True)  # the kernel clipped them
        settle_uniform = uniform[row]
        row += 1
        task.end_iteration()
        if task.done:
            k = step(k, index, moved, new_costs, settle_uniform, uniform, tan_theta, side, 0,
                     opts.beta, lower, upper, rate, zeta, unite, compete, code, stop_at_one,
                     True, False)
            empires_history.append(k)
            return empires_history, ("one empire left" if stop_at_one and k == 1 else None)
        if row == ops.DRAW_CHUNK:
            uniform, tan_theta, side = kern.draw_decades(rng, ops.DRAW_CHUNK, n, d, settings)
            row = 0
        if rate > 0.0:
            rate *= opts.revolution_damping
        k = step(k, index, moved, new_costs, settle_uniform, uniform, tan_theta, side, row,
                 opts.beta, lower, upper, rate, zeta, unite, compete, code, stop_at_one, True,
                 True)
        empires_history.append(k)
        if stop_at_one and k == 1:
            return empires_history, "one empire left"
