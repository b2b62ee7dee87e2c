"""Planning as a pipeline: each step a function that can be tested and replaced.

Robust mode (:func:`run_robust`, docs/robust.md) runs the steps of :class:`RobustSteps`:

1. ``seed`` (:func:`seed_step`): the roadmap's routes fitted with n and n + k control points.
2. ``global_search`` (:func:`global_search_step`): the optimiser on the graded cost.
3. ``polish`` (:func:`polish_step`): SLSQP on a curve, then ``certify``, the margin tightened
   until it certifies; ``candidates`` (:func:`candidates_step`) polishes the seeds, the
   objective's own candidates and the global curve.
4. ``certify`` (:func:`certify_step`): the whole-curve certificate (:mod:`.certify`).
5. ``select`` (:func:`select_step`): the objective's best certified candidate.
6. ``report`` (:func:`report_step`): the :class:`~uuvkit.planning.result.PlanResult`.

Paper mode (:func:`run_paper`) is ``global_search`` on the paper's cost, ``certify`` (the dense
check) and ``report``. What "best" means comes from the request's
:class:`~uuvkit.planning.objective.Objective`. A step is replaced with
``dataclasses.replace(RobustSteps(), global_search=mine)``; the steps share one
:class:`RobustContext`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import InfeasibleError, ParameterError
from uuvkit.planning.records import (
    CandidateSummary,
    Mode,
    RoadmapSummary,
    RobustReport,
    ShortestPath,
    Timings,
)
from uuvkit.planning.request import PlanRequest
from uuvkit.planning.result import DENSE_SPACING, PlanResult
from uuvkit.planning.robust_options import TIMING_SAMPLES, Candidate, RobustOptions

if TYPE_CHECKING:
    from uuvkit.optimize import OptimizeResult
    from uuvkit.planning.certify import Certificate
    from uuvkit.planning.graded import PlanningField
    from uuvkit.planning.objective import Objective
    from uuvkit.planning.seeding import RoadmapResult
    from uuvkit.planning.travel import TravelModel
    from uuvkit.scene import Scene


@contextmanager
def small_blas() -> Iterator[None]:
    """One BLAS thread inside: the polish's SLSQP works on matrices of a few hundred entries,
    where a multithreaded BLAS spends more time waking threads than computing, and loses
    several times over as soon as another process uses a core (docs/benchmarks.md)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield


@dataclass(frozen=True, kw_only=True)
class Seeds:
    """What :func:`seed_step` found: the roadmap, its shortest route fitted with every
    control-point count, and (with a search model) the fastest corridors' seeds, each
    ``(source, (n, 3))``."""

    roadmap: RoadmapResult
    shortest: list[tuple[str, FloatArray]]
    fastest: list[tuple[str, FloatArray]]


@dataclass(frozen=True, kw_only=True, eq=False)
class RobustContext:
    """What every step of a robust plan sees.

    Attributes
    ----------
    request
        The plan's request.
    options
        Robust mode's settings.
    field
        The planning field (obstacles grown by the extra clearance, and the bounds).
    timed
        The objective's search model (:meth:`Objective.search_model`; None: the length).
    steps
        The steps in use.
    timings
        Wall time of the steps so far, s (filled as they run).
    """

    request: PlanRequest
    options: RobustOptions
    field: PlanningField
    timed: TravelModel | None
    steps: RobustSteps
    timings: dict[str, float]

    @property
    def scene(self) -> Scene:
        """The scene planned in."""
        return self.request.scene

    @property
    def travel(self) -> TravelModel | None:
        """The request's travel model (the reported times; None without a speed)."""
        return self.request.travel

    @property
    def objective(self) -> Objective:
        """What the path minimises."""
        return self.request.objective

    def polish_candidate(self, source: str, points: FloatArray,
                         travel: TravelModel | None = None,
                         timed: TravelModel | None = None) -> Candidate:
        """``points`` polished (on ``V x T`` with ``travel``, else on the length) and
        certified by the ``polish`` step; its time reported in ``timed`` (or ``travel``)."""
        return self.steps.polish(self, source, points, travel, timed)


def travel_time(travel: TravelModel | None, knots: FloatArray) -> float:
    """True travel time (s, inf where infeasible) of the spline through ``knots``, on
    ``TIMING_SAMPLES`` chords uniform in the parameter (the midpoint rule's error is below
    1e-6 relative on the examples; the winner is timed again on its dense samples)."""
    from uuvkit.planning.spline import SplinePath

    if travel is None:
        return math.inf
    points = SplinePath(knots).position(np.linspace(0.0, 1.0, TIMING_SAMPLES + 1))
    return float(travel.chords(points).travel_time()[0])


def certify_step(ctx: RobustContext, knots: FloatArray) -> Certificate:
    """The whole-curve certificate of ``knots`` in the planning field (d > 0 everywhere)."""
    from uuvkit.planning.certify import certify_curve

    return certify_curve(knots, ctx.field, margin=0.0)


def polish_step(ctx: RobustContext, source: str, points: FloatArray,
                travel: TravelModel | None = None, timed: TravelModel | None = None
                ) -> Candidate:
    """Polish ``points`` (n, 3) (on ``V x T`` with ``travel``, else on the length) and certify;
    tighten the margin (then drop the curvature limit) until the curve certifies. ``timed``
    (or ``travel``): the model its travel time is reported in."""
    from uuvkit.planning.polish import polish

    robust, scene = ctx.options, ctx.scene
    attempts = [(robust.internal_margin * 2.0**i, robust.max_curvature)
                for i in range(robust.tighten + 1)]
    if robust.max_curvature is not None:
        attempts.append((robust.internal_margin, None))
    iterations = 0
    candidate: Candidate | None = None
    for margin, bend in attempts:
        result = polish(ctx.field, points, margin=margin, max_curvature=bend,
                        bending=robust.bending, uniformity=robust.uniformity,
                        trust_radius=robust.trust_radius,
                        constraint_samples=robust.constraint_samples_per_knot * (len(points) + 1),
                        max_iterations=robust.polish_iterations, travel=travel)
        iterations += result.iterations
        knots = np.vstack([scene.start, result.control_points, scene.goal])
        certificate = ctx.steps.certify(ctx, knots)
        candidate = Candidate(source, knots, result.length, certificate.clear,
                              certificate.lower_bound, margin, bend, iterations,
                              travel_time(travel or timed, knots),
                              "length" if travel is None else "time")
        if certificate.clear:
            break
        points = result.control_points
    assert candidate is not None
    return candidate


def seed_step(ctx: RobustContext) -> Seeds:
    """The roadmap's shortest route fitted with n and ``n + k`` control points for each k of
    ``extra_control_points`` and, with a search model (the time objective), the fastest
    corridors of the lattice search in time (:func:`uuvkit.planning.time_search.time_seeds`,
    its wall time in ``timings["time_search_s"]``)."""
    from uuvkit.planning.seeding import fit_control_points, roadmap_search

    tick = time.perf_counter()
    roadmap = roadmap_search(ctx.field, ctx.options.roadmap)
    ctx.timings["roadmap_s"] = time.perf_counter() - tick
    n = ctx.request.control_points
    counts = (n, *(n + k for k in ctx.options.extra_control_points))
    shortest = [] if roadmap.route is None else [
        (f"roadmap, {m} control points", fit_control_points(roadmap.route, m)) for m in counts]
    fastest: list[tuple[str, FloatArray]] = []
    if ctx.timed is not None:
        from uuvkit.planning.time_search import time_seeds

        tick = time.perf_counter()
        fastest = time_seeds(ctx.field, ctx.timed, counts, ctx.options.time_search)
        ctx.timings["time_search_s"] = time.perf_counter() - tick
    return Seeds(roadmap=roadmap, shortest=shortest, fastest=fastest)


def global_search_step(ctx: RobustContext) -> OptimizeResult:
    """The request's optimiser on the graded cost (length, or ``V x T`` on the search model's
    snapshot of the field at the start time), ``global_evaluations`` unless the budget says."""
    import dataclasses

    from uuvkit.optimize import Budget, lookup, minimize
    from uuvkit.planning.graded import GradedCost

    request, timed = ctx.request, ctx.timed
    cost = GradedCost(ctx.field, n_control_points=request.control_points,
                      samples=request.samples, margin=ctx.options.internal_margin,
                      travel=None if timed is None else dataclasses.replace(timed, sweeps=0))
    given = request.budget if request.budget is not None else Budget()
    budget = Budget(max_iterations=given.max_iterations,
                    max_evaluations=given.max_evaluations or ctx.options.global_evaluations)
    options = request.options if request.options is not None \
        else lookup(request.algorithm).default_options(request.population)
    return minimize(cost, cost.bounds, algorithm=request.algorithm, options=options,
                    budget=budget, seed=request.seed, callback=request.callback)


def candidates_step(ctx: RobustContext, seeds: Seeds, search: OptimizeResult
                    ) -> list[Candidate]:
    """Every polished, checked candidate: the roadmap seeds polished on length (their time
    reported), the objective's own, and the global curve unless its cost is far off."""
    candidates = [ctx.polish_candidate(source, points, None, ctx.travel)
                  for source, points in seeds.shortest]
    shortest = min((c for c in candidates if c.certified), key=lambda c: c.length,
                   default=None)
    candidates += ctx.objective.more_candidates(ctx, seeds.fastest, candidates, shortest)
    reference = ctx.objective.reference_cost(ctx, candidates, shortest)
    if search.fun < ctx.objective.global_ratio * reference:
        n = ctx.request.control_points
        candidates.append(ctx.polish_candidate(
            f"{ctx.request.algorithm}, {n} control points", search.x.reshape(n, 3),
            ctx.timed, ctx.travel))
    return candidates


def select_step(ctx: RobustContext, candidates: list[Candidate]) -> Candidate:
    """The objective's best admissible candidate; without one, the one nearest to clear."""
    admissible = ctx.objective.admissible(ctx, candidates)
    if admissible:
        return min(admissible, key=ctx.objective.score)
    return max(candidates, key=lambda c: c.lower_bound)


def _summary(c: Candidate) -> CandidateSummary:
    return CandidateSummary(
        source=c.source, objective=c.objective, length=c.length,
        travel_time_s=c.travel_time if math.isfinite(c.travel_time) else None,
        certified=c.certified, proven_min_margin_m=c.lower_bound if c.certified else None,
        internal_margin_m=c.margin, max_curvature_limit=c.max_curvature,
        polish_iterations=c.polish_iterations)


def robust_report(ctx: RobustContext, seeds: Seeds, search: OptimizeResult,
                  candidates: list[Candidate], best: Candidate, wall: float) -> RobustReport:
    """Robust mode's report on the winner: smoothness, roadmap, candidates, timings and, with
    a speed, the shortest certified roadmap candidate (for the time comparison)."""
    from uuvkit.planning.robust_options import CRUISE_SPEED, smoothness
    from uuvkit.planning.spline import SplinePath

    route = seeds.roadmap.route
    # the shortest of the length-polished roadmap seeds (the candidates' first entries)
    shortest = min((c for c in candidates[:len(seeds.shortest)] if c.certified),
                   key=lambda c: c.length, default=None)
    travel = ctx.travel
    return RobustReport(
        winner=best.source, internal_margin_m=best.margin,
        control_points_used=int(best.knots.shape[0] - 2),
        smoothness=smoothness(best.knots, travel.speed if travel is not None else CRUISE_SPEED),
        roadmap=RoadmapSummary(
            found=route is not None, cell_size=seeds.roadmap.cell_size,
            cells=seeds.roadmap.cells, attempts=seeds.roadmap.attempts,
            message=seeds.roadmap.message,
            length=(float(np.sum(np.linalg.norm(np.diff(route, axis=0), axis=1)))
                    if route is not None else None)),
        global_search_cost=float(search.fun),
        candidates=tuple(_summary(c) for c in candidates),
        timings=Timings(**ctx.timings, total_s=wall),
        shortest_path=None if travel is None or shortest is None else ShortestPath(
            length_m=float(SplinePath(shortest.knots).length),
            travel_time_s=shortest.travel_time if math.isfinite(shortest.travel_time) else None,
            knots=shortest.knots))


def report_step(ctx: RobustContext, seeds: Seeds, search: OptimizeResult,
                candidates: list[Candidate], best: Candidate, began: float) -> PlanResult:
    """The :class:`PlanResult` of the winner: certification, the robust report, the dense
    samples (the travel figures are added by :func:`uuvkit.planning.planner.finish`)."""
    from uuvkit.planning.records import Certification
    from uuvkit.planning.spline import SplinePath

    scene, request = ctx.scene, ctx.request
    path = SplinePath(best.knots)
    dense = path.resample(DENSE_SPACING)
    wall = time.perf_counter() - began
    report = robust_report(ctx, seeds, search, candidates, best, wall)
    certification = Certification(
        certified=bool(best.certified), scene_clearance_m=float(scene.clearance),
        extra_clearance_m=request.clearance,
        proven_min_margin_m=(request.clearance + best.lower_bound) if best.certified else None,
        measured_min_margin_m=float(np.min(scene.field()(dense))))
    roadmap = seeds.roadmap
    return PlanResult(
        scene=scene, algorithm=request.algorithm, seed=int(request.seed), mode=Mode.ROBUST,
        iterations=int(search.nit), nfev=int(search.nfev),
        cost=ctx.objective.cost(best),
        length=float(path.length), certification=certification,
        control_points=best.knots[1:-1], knots=best.knots, samples=dense,
        history=np.asarray(search.history, dtype=float), wall_time_s=wall, robust=report,
        status=search.status,
        message=(search.message if roadmap.route is not None
                 else f"{search.message}; {roadmap.message}"),
        empires_history=search.empires_history)


@dataclass(frozen=True)
class RobustSteps:
    """The steps of robust mode, each replaceable (module docstring): a step is called with
    the :class:`RobustContext` first, as the default functions are."""

    seed: Callable[[RobustContext], Seeds] = seed_step
    global_search: Callable[[RobustContext], OptimizeResult] = global_search_step
    polish: Callable[..., Candidate] = polish_step
    certify: Callable[[RobustContext, FloatArray], Certificate] = certify_step
    candidates: Callable[[RobustContext, Seeds, OptimizeResult], list[Candidate]] = \
        candidates_step
    select: Callable[[RobustContext, list[Candidate]], Candidate] = select_step
    report: Callable[..., PlanResult] = report_step


def _check_ends(field_: PlanningField, scene: Scene, clearance: float) -> None:
    """The start and the goal must be clear of the grown obstacles and inside the bounds."""
    for label in ("start", "goal"):
        point = np.asarray(getattr(scene, label), dtype=np.float64)
        if float(field_(point)) <= 0.0:
            gap = float(field_.obstacle_distance(point))
            where = (f"{gap:.6g} m from the nearest obstacle, within the clearance {clearance} m"
                     if gap <= clearance else "on the bounds")
            raise InfeasibleError(f"{label} is {where}", field=label)


def robust_context(request: PlanRequest, steps: RobustSteps | None = None) -> RobustContext:
    """The context of a robust plan: the request checked, its planning field built."""
    import dataclasses

    from uuvkit.planning.graded import PlanningField

    clearance = validation.real(request.clearance, "clearance", ParameterError, low=0.0)
    validation.integer(request.control_points, "control_points", ParameterError, low=1)
    request = dataclasses.replace(request, clearance=clearance)
    timed = request.objective.search_model(request.travel)
    field_ = PlanningField(request.scene, clearance)
    _check_ends(field_, request.scene, clearance)
    return RobustContext(request=request, options=request.robust or RobustOptions(),
                         field=field_, timed=timed, steps=steps or RobustSteps(), timings={})


def run_robust(request: PlanRequest, steps: RobustSteps | None = None) -> PlanResult:
    """Robust mode: the steps of ``steps`` (default :class:`RobustSteps`) on ``request``."""
    began = time.perf_counter()
    ctx = robust_context(request, steps)
    steps, timings = ctx.steps, ctx.timings

    seeds = steps.seed(ctx)
    tick = time.perf_counter()
    search = steps.global_search(ctx)
    timings["global_search_s"] = time.perf_counter() - tick
    tick = time.perf_counter()
    with small_blas():
        candidates = steps.candidates(ctx, seeds, search)
    timings["polish_and_certify_s"] = time.perf_counter() - tick
    best = steps.select(ctx, candidates)
    return steps.report(ctx, seeds, search, candidates, best, began)


def plan_robust(scene: Scene, *, objective: Any = "length", travel: TravelModel | None = None,
                steps: RobustSteps | None = None, **settings: Any) -> PlanResult:
    """Robust mode on a resolved ``scene``: :func:`run_robust` of a :class:`PlanRequest` of
    ``settings`` (its fields: ``algorithm``, ``budget``, ``clearance``, ``robust``, ...).

    Returns
    -------
    PlanResult
        ``mode = "robust"``, without the travel figures and the vehicle record that
        :func:`uuvkit.plan` adds (:func:`uuvkit.planning.planner.finish`).
    """
    from uuvkit.planning.objective import resolve_objective

    goal = resolve_objective(objective)
    request = PlanRequest(scene=scene, mode=Mode.ROBUST, objective=goal, travel=travel,
                          **settings)
    return run_robust(request, steps)


def run_paper(request: PlanRequest) -> PlanResult:
    """Paper mode: eq. 63-67 minimised exactly (global search), then the whole curve checked
    (certify) and the result reported."""
    from uuvkit.optimize import lookup, minimize
    from uuvkit.optimize.task import as_budget
    from uuvkit.planning.cost import PaperCost
    from uuvkit.planning.result import check_path

    budget = as_budget(request.budget)
    start = time.perf_counter()
    cost = PaperCost(request.scene, n_control_points=request.control_points,
                     samples=request.samples)
    options = request.options if request.options is not None \
        else lookup(request.algorithm).default_options(request.population)
    result = minimize(cost, cost.bounds, algorithm=request.algorithm, options=options,
                      budget=budget, seed=request.seed, callback=request.callback)
    knots = cost.knots(result.x)
    checked = check_path(request.scene, knots, margin=0.0)
    return PlanResult(
        scene=request.scene, algorithm=request.algorithm, seed=int(request.seed),
        mode=Mode.PAPER, iterations=int(result.nit), nfev=int(result.nfev),
        cost=float(result.fun), length=checked.length, certification=checked.certification,
        control_points=knots[1:-1], knots=knots, samples=checked.samples,
        history=np.asarray(result.history, dtype=float),
        wall_time_s=time.perf_counter() - start, status=result.status,
        message=result.message, empires_history=result.empires_history)
