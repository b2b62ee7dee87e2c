"""Global optimisers behind one interface: ICA (the paper's), PSO, ABC, and the CMA-ES and
differential evolution baselines.

Every algorithm is a function ``name(fun, bounds, *, options=None, max_iterations=None,
max_evaluations=None, seed=0, callback=None) -> OptimizeResult``; :func:`minimize` picks one
by name. Objectives are vectorised: ``fun(X)`` takes ``(n, d)`` points and returns ``(n,)``
costs. See ``docs/optimizers.md`` for the algorithms, their defaults and why.

Only numpy is imported here; scipy (for ``de``) and ``cma`` (for ``cmaes``) load when used.
"""

from __future__ import annotations

from uuvkit.optimize.baselines import CMAESOptions, DEOptions, cmaes, de
from uuvkit.optimize.bee_colony import ABCOptions, abc
from uuvkit.optimize.dispatch import ALGORITHMS, minimize
from uuvkit.optimize.imperialist import ICAOptions, ica
from uuvkit.optimize.particle_swarm import PSOOptions, pso
from uuvkit.optimize.result import OptimizeResult, Progress
from uuvkit.optimize.task import DEFAULT_MAX_ITERATIONS, Task, parse_bounds

__all__ = [
    "ALGORITHMS",
    "DEFAULT_MAX_ITERATIONS",
    "ABCOptions",
    "CMAESOptions",
    "DEOptions",
    "ICAOptions",
    "OptimizeResult",
    "PSOOptions",
    "Progress",
    "Task",
    "abc",
    "cmaes",
    "de",
    "ica",
    "minimize",
    "parse_bounds",
    "pso",
]
