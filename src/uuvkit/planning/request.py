"""One planning request, shared by the paper and the robust planner (:class:`PlanRequest`).

:func:`uuvkit.plan` checks its keyword arguments once, here (:func:`build_request`), and hands
the request to the pipeline of its mode (:mod:`uuvkit.planning.pipeline`): the two planners no
longer repeat the arguments, and a step sees the one object.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from uuvkit import validation
from uuvkit.errors import ParameterError
from uuvkit.planning.objective import LENGTH, Objective, resolve_objective
from uuvkit.planning.records import Mode

if TYPE_CHECKING:
    from uuvkit.optimize import AlgorithmOptions, Budget
    from uuvkit.planning.robust_options import RobustOptions
    from uuvkit.planning.travel import TravelModel
    from uuvkit.scene import Scene

#: Largest n (control points) and nop (samples) plan() accepts: the paper uses 5 and 100; the
#: spline's matrices grow as n^2 and nop (n + 2), so absurd values would exhaust memory.
MAX_CONTROL_POINTS = 100
MAX_SAMPLES = 10_000


@dataclass(frozen=True, kw_only=True, eq=False)
class PlanRequest:
    """What to plan and how: the checked arguments of :func:`uuvkit.plan`.

    Attributes
    ----------
    scene
        The resolved scene.
    mode
        :class:`~uuvkit.planning.records.Mode` (paper or robust).
    objective
        What the path minimises (:class:`~uuvkit.planning.objective.Objective`).
    algorithm, budget, population, options, seed, callback
        The optimiser (paper mode: the whole search; robust mode: the global search).
    control_points, samples
        n of eq. 59-61 and nop of the sampled cost.
    clearance
        Extra clearance around every obstacle, m (robust mode; added to the scene's own).
    travel
        The speed through the water and the current (None: no speed was given).
    vehicle
        Whose plan it is (a preset name, a vehicle file, a model or None: the default).
    robust
        Robust mode's settings (None: :class:`~uuvkit.planning.robust.RobustOptions()`).
    """

    scene: Scene
    mode: Mode = Mode.PAPER
    objective: Objective = LENGTH
    algorithm: str = "ica"
    budget: Budget | None = None
    population: int | None = None
    options: AlgorithmOptions | None = None
    seed: int = 0
    callback: Callable[[Any], Any] | None = None
    control_points: int = 5
    samples: int = 100
    clearance: float = 0.0
    travel: TravelModel | None = None
    vehicle: Any = None
    robust: RobustOptions | None = None


def _travel_model(scene: Scene, speed: float | None, start_time: float | str
                  ) -> TravelModel | None:
    """The travel model of ``speed`` (m/s through the water) in the scene's current."""
    from uuvkit.planning.travel import TravelModel, start_seconds

    if speed is None:
        return None
    through = validation.real(speed, "speed", ParameterError)
    if through <= 0.0:
        raise ParameterError(f"must be > 0 m/s (the speed through the water), got "
                             f"{through:g}", field="speed")
    current = getattr(scene, "current", None)
    return TravelModel(speed=through, current=current,
                       start_time=start_seconds(current, start_time))


def build_request(scene: Scene | str | os.PathLike[str], *, mode: Any = "paper",
                  objective: Any = "length", speed: float | None = None,
                  start_time: float | str = 0.0, **settings: Any) -> PlanRequest:
    """The :class:`PlanRequest` of :func:`uuvkit.plan`'s arguments, checked (one error each,
    naming the argument); ``settings`` are the request's other fields."""
    from uuvkit.scene import resolve_scene

    for name, limit in (("control_points", MAX_CONTROL_POINTS), ("samples", MAX_SAMPLES)):
        value = settings.get(name)
        if isinstance(value, int | np.integer) and not isinstance(value, bool) and value > limit:
            raise ParameterError(f"must be <= {limit}, got {value}", field=name)
    resolved = resolve_scene(scene)
    goal = resolve_objective(objective)
    if mode not in tuple(Mode):
        raise ParameterError(f"unknown mode {mode!r}; choose paper or robust", field="mode")
    if goal.planner != "uuvkit.plan":
        raise ParameterError(f"the {goal.name} objective is planned by {goal.planner}, not "
                             "from a start to a goal", field="objective")
    if not goal.paper_mode and mode != Mode.ROBUST:
        raise ParameterError(f"the {goal.name} objective needs mode 'robust' (paper mode "
                             "minimises the paper's length cost, eq. 63-67, only)",
                             field="objective")
    if goal.needs_speed and speed is None:
        raise ParameterError(f"the {goal.name} objective needs the speed through the water, "
                             "m/s", field="speed")
    return PlanRequest(scene=resolved, mode=Mode(mode), objective=goal,
                       travel=_travel_model(resolved, speed, start_time), **settings)
