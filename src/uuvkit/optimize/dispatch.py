"""The one registry of optimisers (:data:`ALGORITHMS`) and ``minimize``, which picks one by name.

The CLI's choices, :func:`uuvkit.plan`, the robust planner and the experiments all read the
names from :data:`ALGORITHMS` (and the paper's three from :data:`PAPER_ALGORITHMS`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from uuvkit.errors import ParameterError
from uuvkit.optimize.baselines import CMAESOptions, DEOptions, cmaes, de
from uuvkit.optimize.bee_colony import ABCOptions, abc
from uuvkit.optimize.imperialist import ICAOptions, ica
from uuvkit.optimize.particle_swarm import PSOOptions, pso
from uuvkit.optimize.result import OptimizeResult
from uuvkit.optimize.task import Budget, Callback, Objective, Seed, as_budget

#: The options object of any registered algorithm.
AlgorithmOptions = ICAOptions | PSOOptions | ABCOptions | CMAESOptions | DEOptions


@dataclass(frozen=True, kw_only=True)
class Algorithm:
    """One entry of the registry.

    Attributes
    ----------
    name
        Its name (``"ica"``, ...), as the CLI and ``minimize`` take it.
    run
        The function ``run(fun, bounds, *, options, budget, seed, callback)``.
    options
        Its options class (each has ``with_population(n)``).
    title
        Human-readable name.
    in_paper
        True for the three algorithms the paper compares (ICA, PSO, ABC).
    """

    name: str
    run: Callable[..., OptimizeResult]
    options: type
    title: str
    in_paper: bool

    def default_options(self, population: int | None = None) -> Any:
        """Its default options, with the population set to ``population`` when given."""
        options = self.options()
        return options if population is None else options.with_population(population)


#: Every algorithm by name.
ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm(name="ica", run=ica, options=ICAOptions,
                  title="imperialist competitive algorithm", in_paper=True),
        Algorithm(name="pso", run=pso, options=PSOOptions,
                  title="particle swarm optimisation", in_paper=True),
        Algorithm(name="abc", run=abc, options=ABCOptions,
                  title="artificial bee colony", in_paper=True),
        Algorithm(name="cmaes", run=cmaes, options=CMAESOptions, title="CMA-ES (baseline)",
                  in_paper=False),
        Algorithm(name="de", run=de, options=DEOptions,
                  title="differential evolution (baseline)", in_paper=False),
    )
}
#: The algorithms the paper compares (Table 6, Fig. 14), in its order.
PAPER_ALGORITHMS: tuple[str, ...] = tuple(a.name for a in ALGORITHMS.values() if a.in_paper)


def lookup(name: str) -> Algorithm:
    """The registry entry ``name``; a ParameterError naming the choices if there is none."""
    if name not in ALGORITHMS:
        raise ParameterError(
            f"unknown algorithm {name!r}; choose one of {', '.join(ALGORITHMS)}",
            field="algorithm",
        )
    return ALGORITHMS[name]


def minimize(
    fun: Objective,
    bounds: Any,
    algorithm: str = "ica",
    *,
    options: Any = None,
    budget: Budget | None = None,
    seed: Seed = 0,
    callback: Callback | None = None,
) -> OptimizeResult:
    """Minimise ``fun`` over ``bounds`` with the named algorithm.

    Parameters
    ----------
    algorithm
        A name of :data:`ALGORITHMS`: ``"ica"``, ``"pso"``, ``"abc"``, ``"cmaes"`` or ``"de"``.
    options
        The algorithm's options dataclass (``ICAOptions`` for ``"ica"``, ...), or None for its
        defaults.
    budget
        When to stop (:class:`~uuvkit.optimize.Budget`; None: 1000 iterations).

    The other parameters are those of :func:`uuvkit.optimize.ica`.

    Returns
    -------
    OptimizeResult
        The best point ``x`` (d,), its cost ``fun``, the iterations and evaluations used and the
        history of the best cost.

    Raises
    ------
    ParameterError
        An unknown algorithm, or options of another algorithm.
    """
    entry = lookup(algorithm)
    if options is not None and not isinstance(options, entry.options):
        raise ParameterError(
            f"{algorithm} takes {entry.options.__name__}, got {type(options).__name__}",
            field="options",
        )
    return entry.run(
        fun,
        bounds,
        options=options,
        budget=as_budget(budget),
        seed=seed,
        callback=callback,
    )
