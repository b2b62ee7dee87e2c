"""The optimisation task: objective, bounds, budget, exact evaluation count and best-so-far record.

Every optimiser in :mod:`uuvkit.optimize` drives one :class:`Task`. The task owns the rules
that must be the same for all of them, so that comparisons are fair:

- **Bounds**: every row passed to the objective lies in ``[lower, upper]`` (the task clips each
  batch as a last guard; the optimisers keep their populations inside the bounds themselves).
- **Budget**: one :class:`Budget` value, ``max_iterations`` (iterations as each algorithm's
  paper counts them) and/or ``max_evaluations`` (rows evaluated), passed to every optimiser,
  to :func:`uuvkit.plan` and to the robust planner. The run stops when either is reached. A
  batch that would exceed ``max_evaluations`` is truncated: only its first rows are evaluated,
  and the optimiser treats the others as not moved. With neither given the budget is
  :data:`DEFAULT_MAX_ITERATIONS` iterations, the paper's setting.
- **Counting**: ``nfev`` is the number of rows evaluated, not the number of calls.
- **Checks**: the objective must return an array of shape ``(n,)`` for ``n`` rows (else
  :class:`~uuvkit.errors.ParameterError`) of finite values. A NaN or infinite cost raises
  :class:`~uuvkit.errors.NumericalError` naming the algorithm and the first bad row: treating
  NaN as ``+inf`` would hide a bug in the cost function, and the ICA's normalised costs
  (eq. 72, 77) are undefined with infinite costs. Use a large finite penalty instead (the
  paper's cost adds 10^10).
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.errors import InfeasibleError, NumericalError, ParameterError
from uuvkit.optimize.result import (
    STATUS_BUDGET,
    STATUS_CALLBACK,
    STATUS_CONVERGED,
    OptimizeResult,
    Progress,
)

#: Iterations run when neither ``max_iterations`` nor ``max_evaluations`` is given (the paper's).
DEFAULT_MAX_ITERATIONS = 1000

#: Largest batch that :meth:`Task.clip` clips against bounds repeated per row (see there).
TILED_ROWS = 4096

#: A vectorised objective: ``(n, d)`` candidate points to ``(n,)`` costs.
Objective = Callable[[NDArray[np.float64]], ArrayLike]
#: Called after each iteration; returning ``True`` stops the run.
Callback = Callable[[Progress], bool | None]
#: Seeds accepted by every optimiser.
Seed = int | np.random.SeedSequence


def parse_bounds(bounds: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Read ``bounds`` as ``(lower, upper)`` arrays of shape ``(d,)``.

    Parameters
    ----------
    bounds
        A pair ``(lower, upper)`` of array-likes of shape ``(d,)`` (scipy's ``Bounds`` order), or
        any object with ``lb`` and ``ub`` attributes such as ``scipy.optimize.Bounds``.

    Returns
    -------
    lower, upper : ndarray
        ``(d,)`` float arrays with ``lower < upper``.

    Raises
    ------
    ParameterError
        Wrong shapes, non-finite values, or ``lower >= upper`` in some dimension.
    """
    if hasattr(bounds, "lb") and hasattr(bounds, "ub"):
        pair = (bounds.lb, bounds.ub)
    else:
        try:
            pair = tuple(bounds)
        except TypeError:
            raise ParameterError("must be a pair (lower, upper)", field="bounds") from None
        if len(pair) != 2:
            raise ParameterError(
                f"must be a pair (lower, upper) of arrays, got {len(pair)} items", field="bounds"
            )
    try:
        lower = np.array(pair[0], dtype=np.float64).reshape(-1)
        upper = np.array(pair[1], dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("lower and upper must be arrays of numbers", field="bounds") from None
    if lower.size == 0 or lower.shape != upper.shape:
        raise ParameterError(
            f"lower and upper must have the same non-zero length, got {lower.size} and "
            f"{upper.size}",
            field="bounds",
        )
    if not (np.isfinite(lower).all() and np.isfinite(upper).all()):
        raise ParameterError("must be finite", field="bounds")
    bad = np.flatnonzero(lower >= upper)
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"lower must be < upper, got lower={lower[i]:g} >= upper={upper[i]:g}",
            field=f"bounds[{i}]",
        )
    return lower, upper


def _check_budget(name: str, value: object) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"must be an integer, got {value!r}", field=name)
    if value < 0:
        raise ParameterError(f"must be >= 1, got {value}", field=name)
    if value == 0:
        raise InfeasibleError("a budget of 0 allows no work (must be >= 1)", field=name)
    return int(value)


@dataclass(frozen=True, kw_only=True)
class Budget:
    """When a run stops: the one termination value of every optimiser and planner.

    Attributes
    ----------
    max_iterations
        Iterations to run, as each algorithm's paper counts them (ICA: decades), >= 1.
    max_evaluations
        Objective evaluations (rows) allowed, >= 1; a batch that would exceed it is
        truncated.

    The run stops at whichever is reached first. With neither given (``Budget()``), the
    paper's :data:`DEFAULT_MAX_ITERATIONS` iterations. A budget of 0 raises
    :class:`~uuvkit.errors.InfeasibleError`, a negative or non-integer one
    :class:`~uuvkit.errors.ParameterError` (each naming its field).
    """

    max_iterations: int | None = None
    max_evaluations: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "max_iterations", _check_budget("max_iterations", self.max_iterations)
        )
        object.__setattr__(
            self, "max_evaluations", _check_budget("max_evaluations", self.max_evaluations)
        )

    @classmethod
    def iterations(cls, n: int) -> Budget:
        """``n`` iterations, no evaluation limit."""
        return cls(max_iterations=n)

    @classmethod
    def evaluations(cls, n: int) -> Budget:
        """``n`` objective evaluations, no iteration limit."""
        return cls(max_evaluations=n)

    @property
    def iteration_limit(self) -> int | None:
        """The iteration limit in force (the default when neither limit is given)."""
        if self.max_iterations is None and self.max_evaluations is None:
            return DEFAULT_MAX_ITERATIONS
        return self.max_iterations


def as_budget(budget: Budget | None) -> Budget:
    """``budget`` itself, or the default :class:`Budget` for None; anything else is refused."""
    if budget is None:
        return Budget()
    if not isinstance(budget, Budget):
        raise ParameterError(
            f"must be a uuvkit.optimize.Budget, got {type(budget).__name__}", field="budget"
        )
    return budget


def make_rng(seed: Seed) -> np.random.Generator:
    """The one random generator of a run, built from ``seed`` (an int >= 0 or a SeedSequence)."""
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ParameterError(
            f"must be an integer >= 0 or a numpy SeedSequence, got {seed!r}", field="seed"
        )
    return np.random.default_rng(int(seed))


class Task:
    """Objective, bounds and budget of one run, with exact counting.

    Parameters
    ----------
    fun
        Vectorised objective, ``(n, d)`` -> ``(n,)``.
    bounds
        ``(lower, upper)``, see :func:`parse_bounds`.
    algorithm
        Name used in messages and in the result.
    budget
        When to stop (see :class:`Budget`; None: the paper's 1000 iterations).
    callback
        Called with a :class:`Progress` after each iteration; returning ``True`` stops the run.

    Attributes
    ----------
    lower, upper, span
        Bounds and ``upper - lower``, shape ``(d,)``.
    nfev, nit
        Rows evaluated and iterations completed so far.
    best_x, best_fun
        Best point evaluated so far and its cost.
    """

    def __init__(
        self,
        fun: Objective,
        bounds: Any,
        *,
        algorithm: str,
        budget: Budget | None = None,
        callback: Callback | None = None,
    ) -> None:
        if not callable(fun):
            raise ParameterError(f"must be callable, got {type(fun).__name__}", field="fun")
        self.fun = fun
        self.algorithm = algorithm
        self.lower, self.upper = parse_bounds(bounds)
        self.span = self.upper - self.lower
        self.dim = int(self.lower.size)
        self.budget = as_budget(budget)
        self.max_iterations = self.budget.iteration_limit
        self.max_evaluations = self.budget.max_evaluations
        self.callback = callback
        self.nfev = 0
        self.nit = 0
        self.best_fun = math.inf
        self.best_x = 0.5 * (self.lower + self.upper)
        self._history: list[float] = []
        self._nfev_history: list[int] = []
        self._stopped_by_callback = False
        self._start = time.perf_counter()
        # the bounds repeated over the rows of a batch: clipping a small (n, d) batch against a
        # (d,) row broadcasts, which costs more than the clip itself (grown to the largest batch
        # up to TILED_ROWS; larger batches broadcast, the cost then being the clip's)
        self._rows_lower = self.lower[None, :]
        self._rows_upper = self.upper[None, :]

    # ------------------------------------------------------------------ budget
    def require_initial(self, n: int, what: str) -> None:
        """Refuse a ``max_evaluations`` smaller than the initial population of ``n`` ``what``."""
        if self.max_evaluations is not None and self.max_evaluations < n:
            raise InfeasibleError(
                f"{self.algorithm}: max_evaluations={self.max_evaluations} cannot evaluate the "
                f"initial population of {n} {what}",
                field="max_evaluations",
            )

    def iteration_horizon(self, evaluations_per_iteration: int, initial: int) -> int:
        """Number of iterations the budget allows (for schedules such as PSO's inertia)."""
        horizon = math.inf if self.max_iterations is None else self.max_iterations
        if self.max_evaluations is not None:
            left = max(self.max_evaluations - initial, 0)
            horizon = min(horizon, math.ceil(left / evaluations_per_iteration))
        return max(int(horizon), 1)

    @property
    def done(self) -> bool:
        """True once the iteration or evaluation budget is used up or a callback asked to stop."""
        return (
            self._stopped_by_callback
            or (self.max_iterations is not None and self.nit >= self.max_iterations)
            or (self.max_evaluations is not None and self.nfev >= self.max_evaluations)
        )

    # ------------------------------------------------------------------ geometry
    def clip(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """``points`` clipped into the bounds (a new array)."""
        if np.ndim(points) != 2 or points.shape[1] != self.dim or len(points) > TILED_ROWS:
            return np.minimum(np.maximum(points, self.lower), self.upper)
        rows = points.shape[0]
        if self._rows_lower.shape[0] < rows:
            self._rows_lower = np.tile(self.lower, (rows, 1))
            self._rows_upper = np.tile(self.upper, (rows, 1))
        clipped = np.maximum(points, self._rows_lower[:rows])
        return np.minimum(clipped, self._rows_upper[:rows], out=clipped)

    def random_points(self, rng: np.random.Generator, n: int) -> NDArray[np.float64]:
        """``n`` points drawn uniformly in the bounds, shape ``(n, d)``."""
        return self.clip(self.lower + rng.random((n, self.dim)) * self.span)

    # ------------------------------------------------------------------ evaluation
    def evaluate(
        self, points: NDArray[np.float64], *, inside: bool = False
    ) -> NDArray[np.float64]:
        """Costs of the first rows of ``points`` that the evaluation budget allows.

        Parameters
        ----------
        points
            Candidates, shape ``(n, d)``.
        inside
            True when the caller has clipped every row into the bounds with the same
            ``min(max(x, lower), upper)``: clipping again would return the same values bit for
            bit, so the guard is skipped (the ICA's compiled decade; about 2 us a batch).

        Returns
        -------
        costs
            Shape ``(m,)`` with ``m = min(n, evaluations left)``: rows ``m:`` were not
            evaluated (the batch was truncated; the run ends after this iteration).
        """
        n = points.shape[0]
        m = n
        if self.max_evaluations is not None:
            m = max(min(n, self.max_evaluations - self.nfev), 0)
        if m == 0:
            return np.empty(0)
        batch = points[:m] if inside else self.clip(points[:m])
        # the objective gets its own copy: writing into it cannot alter population or best x
        costs = np.asarray(self.fun(batch.copy()), dtype=np.float64)
        if costs.shape != (m,):
            raise ParameterError(
                f"{self.algorithm}: the objective returned shape {costs.shape} for {m} points; "
                f"it must return one cost per row, shape ({m},)",
                field="fun",
            )
        # a finite sum means that every cost is finite (one reduction); a NaN or infinite sum,
        # or one that overflowed, is looked at cost by cost
        if not math.isfinite(costs.sum()):
            finite = np.isfinite(costs)
            if not finite.all():
                bad = np.flatnonzero(~finite)
                i = int(bad[0])
                raise NumericalError(
                    f"{self.algorithm}: the objective returned {costs[i]} for {bad.size} of "
                    f"{m} points (first: row {i}, x = {np.array2string(batch[i], precision=6)}); "
                    "costs must be finite (use a large finite penalty)",
                    field="fun",
                )
        self.nfev += m
        i = int(costs.argmin())
        if costs[i] < self.best_fun:
            self.best_fun = float(costs[i])
            self.best_x = batch[i].copy()
        return costs

    # ------------------------------------------------------------------ records
    def start(self) -> None:
        """Record the state after the initial population (entry 0 of the history)."""
        self._history.append(self.best_fun)
        self._nfev_history.append(self.nfev)

    @property
    def history_started(self) -> bool:
        """True once :meth:`start` has recorded the initial population."""
        return bool(self._history)

    def end_iteration(self) -> None:
        """Count one completed iteration, record the best cost and call the callback."""
        self.nit += 1
        self._history.append(self.best_fun)
        self._nfev_history.append(self.nfev)
        if self.callback is not None:
            progress = Progress(
                nit=self.nit, nfev=self.nfev, fun=self.best_fun, x=self.best_x.copy()
            )
            if self.callback(progress):
                self._stopped_by_callback = True

    def message(self) -> str:
        """Why the run stopped (or is about to)."""
        if self._stopped_by_callback:
            return "stopped by the callback"
        if self.max_evaluations is not None and self.nfev >= self.max_evaluations:
            return f"maximum number of evaluations reached ({self.max_evaluations})"
        if self.max_iterations is not None and self.nit >= self.max_iterations:
            return f"maximum number of iterations reached ({self.max_iterations})"
        return "stopped"

    def status(self, message: str | None = None) -> int:
        """The result's status: stopped by the callback, by the budget, or (a ``message``
        given by the algorithm) by the algorithm's own stopping rule."""
        if self._stopped_by_callback:
            return STATUS_CALLBACK
        if message is not None:
            return STATUS_CONVERGED
        return STATUS_BUDGET

    def result(
        self, seed: Seed, message: str | None = None, *, empires_history: list[int] | None = None
    ) -> OptimizeResult:
        """The :class:`OptimizeResult` of the run so far (``message``: the algorithm's own
        reason to stop, if any; ``empires_history``: ICA only)."""
        return OptimizeResult(
            x=self.best_x.copy(),
            fun=self.best_fun,
            nfev=self.nfev,
            nit=self.nit,
            history=np.array(self._history, dtype=np.float64),
            nfev_history=np.array(self._nfev_history, dtype=np.int64),
            algorithm=self.algorithm,
            seed=seed,
            wall_time_s=time.perf_counter() - self._start,
            message=message if message is not None and not self._stopped_by_callback
            else self.message(),
            status=self.status(message),
            empires_history=(
                None if empires_history is None else np.array(empires_history, dtype=np.int64)
            ),
        )
