"""What a path minimises: the :class:`Objective` of the robust pipeline, and its registry.

An objective tells each step of :mod:`uuvkit.planning.pipeline` what "better" means: which
travel model the roadmap, the global search and the polish work on, which extra candidates are
worth polishing, how candidates are scored and what the result's ``cost`` is. Three are built
in: :data:`LENGTH` (the shortest path) and :data:`TIME` (the fastest through the scene's current,
issue 16), which the robust pipeline plans from a start to a goal, and :data:`COVERAGE` (an
area covered, in the least time: :func:`uuvkit.survey`, issue 24), which the survey plans; another
is one subclass and one line in :data:`OBJECTIVES`.
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar, Protocol

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import InfeasibleError, ParameterError
from uuvkit.planning.spline import DENSE_SPACING

if TYPE_CHECKING:
    from uuvkit.planning.robust_options import Candidate
    from uuvkit.planning.travel import TravelModel
    from uuvkit.scene import Scene


class RobustContext(Protocol):
    """What an objective sees of a robust plan
    (:class:`uuvkit.planning.pipeline.RobustContext` is one; a protocol here, so that the
    objectives do not import the pipeline that uses them)."""

    @property
    def scene(self) -> Scene: ...

    @property
    def timed(self) -> TravelModel | None: ...

    def polish_candidate(self, source: str, points: FloatArray,
                         travel: TravelModel | None = None,
                         timed: TravelModel | None = None) -> Candidate: ...

#: The global optimiser's best curve is polished when its cost is below this many times the
#: shortest certified roadmap curve (a detour costing 1.5 x is not worth the polish time).
GLOBAL_CANDIDATE_RATIO = 1.25
#: The same for the time objective (on V x T): there the lattice corridors already bring the
#: topology, and a polish on time costs 10-20 times one on length.
GLOBAL_TIME_RATIO = 1.1


class Objective(ABC):
    """What the robust pipeline minimises (one instance per kind; see :data:`OBJECTIVES`).

    Attributes
    ----------
    name
        Its name in the API, the CLI and ``path.json`` (``objective``).
    needs_speed
        True when it needs the vehicle's speed through the water.
    paper_mode
        True when paper mode (eq. 63-67, a length cost) can minimise it.
    planner
        What plans it: ``"uuvkit.plan"`` (a path from the scene's start to its goal, robust
        mode's pipeline) or another entry point (the coverage objective: ``"uuvkit.survey"``),
        to which :func:`uuvkit.plan` points.
    global_ratio
        The global search's curve is polished when its cost is below this many times
        :meth:`reference_cost`.
    """

    name: ClassVar[str]
    needs_speed: ClassVar[bool] = False
    paper_mode: ClassVar[bool] = False
    planner: ClassVar[str] = "uuvkit.plan"
    global_ratio: ClassVar[float] = GLOBAL_CANDIDATE_RATIO

    def __repr__(self) -> str:
        return f"<objective {self.name}>"

    def search_model(self, travel: TravelModel | None) -> TravelModel | None:
        """The travel model the roadmap, the global search and the polish minimise on (None:
        they minimise the length)."""
        return None

    def more_candidates(self, ctx: RobustContext, fastest: list[tuple[str, FloatArray]],
                        candidates: list[Candidate], shortest: Candidate | None
                        ) -> list[Candidate]:
        """Candidates to polish besides the length-polished roadmap seeds (none); ``fastest``
        are the seeds of the search model's fastest corridors (``(source, (n, 3))``)."""
        return []

    @abstractmethod
    def score(self, candidate: Candidate) -> float:
        """What the selection minimises among certified candidates."""

    @abstractmethod
    def reference_cost(self, ctx: RobustContext, candidates: list[Candidate],
                       shortest: Candidate | None) -> float:
        """The cost (in the global search's units, m) the global curve is compared with."""

    def admissible(self, ctx: RobustContext, candidates: list[Candidate]) -> list[Candidate]:
        """The certified candidates the selection may choose from."""
        return [c for c in candidates if c.certified]

    def cost(self, best: Candidate) -> float:
        """The result's ``cost``."""
        return float(best.length)


class LengthObjective(Objective):
    """The shortest path (the paper's aim; robust mode certifies it)."""

    name = "length"
    paper_mode = True

    def score(self, candidate: Candidate) -> float:
        return candidate.length

    def reference_cost(self, ctx: RobustContext, candidates: list[Candidate],
                       shortest: Candidate | None) -> float:
        return shortest.length if shortest is not None else math.inf


class TimeObjective(Objective):
    """The fastest path at the vehicle's speed through the water in the scene's current."""

    name = "time"
    needs_speed = True
    global_ratio = GLOBAL_TIME_RATIO

    def search_model(self, travel: TravelModel | None) -> TravelModel | None:
        from uuvkit.planning.travel import SEARCH_SWEEPS

        if travel is None:
            raise ParameterError("the time objective needs the speed through the water",
                                 field="speed")
        # the polish sweeps a time-varying field SEARCH_SWEEPS times after the snapshot at the
        # start (a smooth, bounded objective); the reported times are swept to TIME_TOLERANCE
        return dataclasses.replace(travel, sweeps=SEARCH_SWEEPS)

    def more_candidates(self, ctx: RobustContext, fastest: list[tuple[str, FloatArray]],
                        candidates: list[Candidate], shortest: Candidate | None
                        ) -> list[Candidate]:
        # the lattice corridors polished on time (else the length-polished curves)
        polish = ctx.polish_candidate
        timed = ctx.timed
        more = [polish(source, points, timed) for source, points in fastest] or [
            polish(f"{c.source}, then polished for time", c.knots[1:-1], timed)
            for c in list(candidates)]
        quickest = min((c.travel_time for c in candidates + more if c.certified),
                       default=math.inf)
        # the shortest path polished on time too, when it is nearly as fast already (in a
        # gentle current the fastest path is near the shortest, another local optimum than
        # the lattice corridors')
        if shortest is not None and shortest.travel_time < GLOBAL_TIME_RATIO * quickest:
            more.append(polish(f"{shortest.source}, then polished for time",
                               shortest.knots[1:-1], timed))
        return more

    def score(self, candidate: Candidate) -> float:
        # every candidate competes on its travel time, the length-polished ones included
        return candidate.travel_time

    def reference_cost(self, ctx: RobustContext, candidates: list[Candidate],
                       shortest: Candidate | None) -> float:
        assert ctx.timed is not None
        return min((ctx.timed.speed * c.travel_time for c in candidates if c.certified),
                   default=math.inf)

    def admissible(self, ctx: RobustContext, candidates: list[Candidate]) -> list[Candidate]:
        timely = [c for c in candidates if c.certified and math.isfinite(c.travel_time)]
        if not timely and candidates:
            best = min((c for c in candidates if c.objective == "time"),
                       key=lambda c: c.lower_bound if not c.certified else 0.0,
                       default=candidates[0])
            assert ctx.timed is not None
            raise InfeasibleError(infeasible_message(ctx.timed, ctx.scene, best),
                                  field="speed")
        return timely

    def cost(self, best: Candidate) -> float:
        return float(best.travel_time)


def infeasible_message(travel: TravelModel, scene: Scene, best: Candidate) -> str:
    """One line: where the current beats the vehicle (in the box, and along the best path)."""
    from uuvkit.planning.spline import SplinePath
    from uuvkit.planning.travel import travel_report

    lower = np.asarray(scene.bounds_min, dtype=np.float64)
    upper = np.asarray(scene.bounds_max, dtype=np.float64)
    axes = [np.linspace(lower[a], upper[a], 16) for a in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    speeds = np.linalg.norm(travel.snapshot(grid), axis=1)
    share = float(np.mean(speeds >= travel.speed))
    report = travel_report(travel, SplinePath(best.knots).resample(DENSE_SPACING))
    x, y, z = (float(v) + 0.0 for v in report.worst_point)  # + 0.0: no "-0.0"
    return (f"no feasible path at V = {travel.speed:g} m/s: the current exceeds it in "
            f"{share:.0%} of the box (up to {float(np.max(speeds)):.3g} m/s) and along "
            f"{report.infeasible_length_m:.3g} m of the best path found, by up to "
            f"{report.worst_excess_m_s:.3g} m/s near ({x:.1f}, {y:.1f}, {z:.1f}) m")


class CoverageObjective(Objective):
    """An area covered (docs/survey.md): every line of the boustrophedon at the sensor's
    spacing flown, in the least measured travel time in the scene's current.

    :func:`uuvkit.survey` plans it (``path.json``'s ``objective = "coverage"``): each sweep
    angle's layout flies every line of the area, so the coverage does not decide between them
    and the time does (:meth:`best_sweep`); the result's ``cost`` is the travel time, s. It has
    no start and goal, so the point-to-point pipeline does not plan it (:func:`uuvkit.plan`
    refuses it, naming the survey).
    """

    name = "coverage"
    needs_speed = True
    planner = "uuvkit.survey"

    def search_model(self, travel: TravelModel | None) -> TravelModel | None:
        raise ParameterError("the coverage objective is an area's: plan it with uuvkit.survey "
                             "(`uuvkit survey`)", field="objective")

    def score(self, candidate: Candidate) -> float:
        return candidate.travel_time

    def reference_cost(self, ctx: RobustContext, candidates: list[Candidate],
                       shortest: Candidate | None) -> float:
        return math.inf  # no global curve: the survey has no global search

    def cost(self, best: Candidate) -> float:
        return float(best.travel_time)

    def best_sweep(self, sweeps: Sequence[tuple[float, float]]) -> tuple[float, float]:
        """The sweep ``(angle deg, measured travel time s)`` the survey keeps: the fastest (the
        first of equals); every sweep covers the same lines."""
        return min(sweeps, key=lambda sweep: sweep[1])


LENGTH = LengthObjective()
TIME = TimeObjective()
COVERAGE = CoverageObjective()
#: Objective name -> the objective (the API's ``objective`` choices; ``path.json``'s
#: ``objective``). :func:`uuvkit.plan` plans those whose ``planner`` is ``"uuvkit.plan"``.
OBJECTIVES: dict[str, Objective] = {o.name: o for o in (LENGTH, TIME, COVERAGE)}


def resolve_objective(objective: str | Objective) -> Objective:
    """An :class:`Objective` or its name -> the objective (unknown names refused, one line)."""
    from uuvkit import validation

    if isinstance(objective, Objective):
        return objective
    return OBJECTIVES[validation.choice(objective, tuple(OBJECTIVES), "objective",
                                        ParameterError)]
