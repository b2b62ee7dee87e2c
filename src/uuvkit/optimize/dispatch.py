"""``minimize``: one entry point for every optimiser, chosen by name."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from uuvkit.errors import ParameterError
from uuvkit.optimize.baselines import CMAESOptions, DEOptions, cmaes, de
from uuvkit.optimize.bee_colony import ABCOptions, abc
from uuvkit.optimize.imperialist import ICAOptions, ica
from uuvkit.optimize.particle_swarm import PSOOptions, pso
from uuvkit.optimize.result import OptimizeResult
from uuvkit.optimize.task import Callback, Objective, Seed

#: Every algorithm by name: (function, its options class).
ALGORITHMS: dict[str, tuple[Callable[..., OptimizeResult], type]] = {
    "ica": (ica, ICAOptions),
    "pso": (pso, PSOOptions),
    "abc": (abc, ABCOptions),
    "cmaes": (cmaes, CMAESOptions),
    "de": (de, DEOptions),
}


def minimize(
    fun: Objective,
    bounds: Any,
    algorithm: str = "ica",
    *,
    options: Any = None,
    max_iterations: int | None = None,
    max_evaluations: int | None = None,
    seed: Seed = 0,
    callback: Callback | None = None,
) -> OptimizeResult:
    """Minimise ``fun`` over ``bounds`` with the named algorithm.

    Parameters
    ----------
    algorithm
        ``"ica"``, ``"pso"``, ``"abc"``, ``"cmaes"`` or ``"de"``.
    options
        The algorithm's options dataclass (``ICAOptions`` for ``"ica"``, ...), or None for its
        defaults.

    The other parameters are those of :func:`uuvkit.optimize.ica`.

    Raises
    ------
    ParameterError
        An unknown algorithm, or options of another algorithm.
    """
    if algorithm not in ALGORITHMS:
        raise ParameterError(
            f"unknown algorithm {algorithm!r}; choose one of {', '.join(ALGORITHMS)}",
            field="algorithm",
        )
    run, options_type = ALGORITHMS[algorithm]
    if options is not None and not isinstance(options, options_type):
        raise ParameterError(
            f"{algorithm} takes {options_type.__name__}, got {type(options).__name__}",
            field="options",
        )
    return run(
        fun,
        bounds,
        options=options,
        max_iterations=max_iterations,
        max_evaluations=max_evaluations,
        seed=seed,
        callback=callback,
    )
