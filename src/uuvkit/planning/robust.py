"""Robust planning mode (issue 7): near-shortest, certified collision-free, smooth spline paths.

``uuvkit.plan(scene, mode="robust")`` runs, in order:

1. **Topology.** A shortest route on a projected-grid roadmap of free water
   (:mod:`uuvkit.planning.seeding`), fitted by a spline with n and n + 2 control points. This
   finds the hole of env 3 that the paper's 0/1 penalty hides from every metaheuristic.
2. **Global search.** The chosen optimiser (ICA by default) minimises the length plus the graded
   penalty (:mod:`uuvkit.planning.graded`) over the whole box with a small budget; its best curve
   is one more candidate (the one that counts when the roadmap misses a gap finer than its grid).
3. **Polish.** Each candidate is shortened by SLSQP under clearance constraints at an internal
   margin ``internal_margin`` above the requested one (:mod:`uuvkit.planning.polish`): the
   optimum touches the margin, so polishing at exactly the certified margin could not certify.
4. **Certificate.** :func:`uuvkit.planning.certify.certify_curve` proves the whole curve keeps
   ``d > 0`` in the planning field (obstacles grown by ``clearance``, and the bounds). A candidate
   that does not certify is polished again with the internal margin doubled (``tighten`` times).
5. The shortest certified candidate wins; its smoothness is reported in ``PlanResult.robust``.

**The time objective** (``objective="time"``, issue 16): the vehicle moves at ``speed`` through
the water in the scene's current (:mod:`uuvkit.planning.travel`). A time-dependent lattice
search over the depth layers (:mod:`uuvkit.planning.time_search`) gives up to three distinct
fastest corridors, the global search minimises ``V x T`` plus the same collision
penalty, and the candidates are polished on ``V x T`` (the length-polished ones as well: the
shortest path is reported for comparison, with its travel time in the same field). The fastest
certified, feasible candidate wins, length-polished ones included (never slower than the
shortest path); the certificate is the same.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import InfeasibleError, ParameterError
from uuvkit.optimize import AlgorithmOptions, Budget, lookup
from uuvkit.planning.records import (
    CandidateSummary,
    Certification,
    Mode,
    RoadmapSummary,
    RobustReport,
    ShortestPath,
    Smoothness,
    Timings,
)
from uuvkit.planning.result import DENSE_SPACING, PlanResult
from uuvkit.planning.seeding import RoadmapOptions
from uuvkit.planning.time_search import TimeSearchOptions, time_seeds
from uuvkit.planning.travel import SEARCH_SWEEPS, TravelModel
from uuvkit.scene import Scene

#: Cruise speed V_d of the paper (section 5), m/s: the turn rate reported is V_d x curvature.
CRUISE_SPEED = 0.2
#: The global optimiser's best curve is polished when its cost is below this many times the
#: shortest certified roadmap curve (a detour costing 1.5 x is not worth the polish time).
GLOBAL_CANDIDATE_RATIO = 1.25
#: The same for the time objective (on V x T): there the lattice corridors already bring
#: the topology, and a polish on time costs 10-20 times one on length.
GLOBAL_TIME_RATIO = 1.1
#: Chords on which each candidate's travel time is measured.
TIMING_SAMPLES = 4000
#: Curve parameters per knot interval at which the curvature is evaluated for the report.
CURVATURE_SAMPLES_PER_KNOT = 400


@dataclass(frozen=True, kw_only=True)
class RobustOptions:
    """Settings of robust mode (every value is uuvkit's choice; the paper has no such mode).

    Attributes
    ----------
    internal_margin
        Extra clearance (m) the polish keeps above the requested one, so that its optimum, which
        touches the constraints, certifies. 1 cm costs about 0.01-0.02 m of length in env 2-3.
    bending
        Weight (m) of the elastic energy ``int kappa^2 ds`` the polish adds to the length. The
        shortest spline imitates the corners of the shortest polyline with near-cusps (measured
        in env 3 with 7 control points: curvature up to 10^5 1/m); 0.01 m keeps the curvature
        near 1/m there for a few millimetres of length.
    uniformity
        Weight of the parameter-speed uniformity term of the polish (see
        :func:`uuvkit.planning.polish.polish`): without it a 5-point spline can start at almost
        zero speed, with a curvature of 10^4 1/m over the first millimetre (measured on a
        tilted holed disk). 0.003 costs under 1 mm of length on the presets.
    trust_radius
        Control points move at most this far per axis in a polish, m (None: anywhere in the box).
    max_curvature
        Optional hard curvature limit of the polish, 1/m (None: none; 1.0 means a turn radius
        of at least 1 m, 0.2 rad/s at V_d). A candidate that cannot certify with it is polished
        once more without it.
    global_evaluations
        Evaluation budget of the global optimiser when the caller gives none (``max_evaluations``
        of :func:`uuvkit.plan`): enough for a rough curve, small next to the 1 s target.
    extra_control_points
        Also try ``control_points + k`` for each k here (the issue: "try 5, then 7").
    constraint_samples_per_knot
        Clearance constraints per knot interval in the polish.
    polish_iterations
        SLSQP iterations per polish round.
    tighten
        Times a candidate that fails the certificate is polished again, margin doubled.
    roadmap
        Resolution of the topology roadmap.
    time_search
        The time objective's lattice search for the fastest corridors
        (:mod:`uuvkit.planning.time_search`).
    """

    internal_margin: float = 0.01
    bending: float = 0.01
    uniformity: float = 0.003
    trust_radius: float | None = 2.0
    max_curvature: float | None = None
    global_evaluations: int = 3000
    extra_control_points: tuple[int, ...] = (2,)
    constraint_samples_per_knot: int = 40
    polish_iterations: int = 40
    tighten: int = 3
    roadmap: RoadmapOptions = field(default_factory=RoadmapOptions)
    time_search: TimeSearchOptions = field(default_factory=TimeSearchOptions)

    def __post_init__(self) -> None:
        margin = self.internal_margin
        if not (isinstance(margin, int | float) and math.isfinite(margin) and margin > 0):
            raise ParameterError(f"must be a finite number > 0, got {margin!r}",
                                 field="internal_margin")
        for name in ("bending", "uniformity"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ParameterError(f"must be a finite number >= 0, got {value!r}", field=name)
        trust = self.trust_radius
        if trust is not None and not (isinstance(trust, int | float) and math.isfinite(trust)
                                      and trust > 0):
            raise ParameterError(f"must be None or a finite number > 0, got {trust!r}",
                                 field="trust_radius")
        bend = self.max_curvature
        if bend is not None and not (isinstance(bend, int | float) and math.isfinite(bend)
                                     and bend > 0):
            raise ParameterError(f"must be None or a finite number > 0, got {bend!r}",
                                 field="max_curvature")
        for name in ("global_evaluations", "constraint_samples_per_knot", "polish_iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"must be an integer >= 1, got {value!r}", field=name)
        if isinstance(self.tighten, bool) or not isinstance(self.tighten, int) or self.tighten < 0:
            raise ParameterError(f"must be an integer >= 0, got {self.tighten!r}", field="tighten")
        extra = tuple(self.extra_control_points)
        if any(isinstance(k, bool) or not isinstance(k, int) or k < 1 for k in extra):
            raise ParameterError(f"must be integers >= 1, got {extra!r}",
                                 field="extra_control_points")
        object.__setattr__(self, "extra_control_points", extra)


@dataclass(frozen=True)
class Candidate:
    """One polished, checked curve of robust mode.

    ``travel_time`` is its travel time (s; inf when infeasible or without a speed) and
    ``objective`` what its polish minimised (``length`` or ``time``).
    """

    source: str
    knots: FloatArray
    length: float
    certified: bool
    lower_bound: float
    margin: float
    max_curvature: float | None
    polish_iterations: int
    travel_time: float = math.inf
    objective: str = "length"


def smoothness(knots: FloatArray, speed: float = CRUISE_SPEED) -> Smoothness:
    """Maximum curvature (1/m) of the spline through ``knots`` and the turn rate at ``speed``.

    The curvature ``|f' x f''| / |f'|^3`` is sampled at :data:`CURVATURE_SAMPLES_PER_KNOT`
    parameters per knot interval (knots included, where f''' jumps but f'' is continuous);
    a vehicle moving at ``speed`` along the curve turns at ``speed x curvature`` rad/s.

    Returns
    -------
    Smoothness
        The peak curvature, where it is, the smallest turn radius and the turn rate.
    """
    from uuvkit.planning.spline import SplinePath

    path = SplinePath(knots)
    k = np.linspace(0.0, 1.0, CURVATURE_SAMPLES_PER_KNOT * (knots.shape[0] - 1) + 1)
    curvature = path.curvature(k)
    worst = int(np.argmax(curvature))
    peak = float(curvature[worst])
    return Smoothness(max_curvature=peak, max_curvature_parameter=float(k[worst]),
                      min_turn_radius=1.0 / peak if peak > 0 else None,
                      turn_speed_m_s=float(speed), max_turn_rate=float(speed) * peak)


def _summary(c: Candidate) -> CandidateSummary:
    return CandidateSummary(
        source=c.source, objective=c.objective, length=c.length,
        travel_time_s=c.travel_time if math.isfinite(c.travel_time) else None,
        certified=c.certified, proven_min_margin_m=c.lower_bound if c.certified else None,
        internal_margin_m=c.margin, max_curvature_limit=c.max_curvature,
        polish_iterations=c.polish_iterations)


def _check_clearance(clearance: Any) -> float:
    return validation.real(clearance, "clearance", ParameterError, low=0.0)


def _travel_time(travel: TravelModel | None, knots: FloatArray) -> float:
    """True travel time (s, inf where infeasible) of the spline through ``knots``, on
    ``TIMING_SAMPLES`` chords uniform in the parameter (the midpoint rule's error is below
    1e-6 relative on the examples; the winner is timed again on its dense samples)."""
    from uuvkit.planning.spline import SplinePath

    if travel is None:
        return math.inf
    points = SplinePath(knots).position(np.linspace(0.0, 1.0, TIMING_SAMPLES + 1))
    return float(travel.chords(points).travel_time()[0])


def _polish_and_certify(field_: Any, source: str, points: FloatArray,
                        robust: RobustOptions, travel: TravelModel | None = None,
                        timed: TravelModel | None = None) -> Candidate:
    """Polish ``points`` (n, 3) (on ``V x T`` with ``travel``, else on the length) and certify;
    tighten the margin (then drop the curvature limit) until the curve certifies. ``timed``
    (or ``travel``): the model its travel time is reported in."""
    from uuvkit.planning.certify import certify_curve
    from uuvkit.planning.polish import polish

    scene = field_.scene
    attempts = [(robust.internal_margin * 2.0**i, robust.max_curvature)
                for i in range(robust.tighten + 1)]
    if robust.max_curvature is not None:
        attempts.append((robust.internal_margin, None))
    iterations = 0
    candidate: Candidate | None = None
    for margin, bend in attempts:
        result = polish(field_, points, margin=margin, max_curvature=bend,
                        bending=robust.bending, uniformity=robust.uniformity,
                        trust_radius=robust.trust_radius,
                        constraint_samples=robust.constraint_samples_per_knot * (len(points) + 1),
                        max_iterations=robust.polish_iterations, travel=travel)
        iterations += result.iterations
        knots = np.vstack([scene.start, result.control_points, scene.goal])
        certificate = certify_curve(knots, field_, margin=0.0)
        candidate = Candidate(source, knots, result.length, certificate.clear,
                              certificate.lower_bound, margin, bend, iterations,
                              _travel_time(travel or timed, knots),
                              "length" if travel is None else "time")
        if certificate.clear:
            break
        points = result.control_points
    assert candidate is not None
    return candidate


def _infeasible_message(travel: TravelModel, scene: Scene, best: Candidate) -> str:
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


def plan_robust(
    scene: Scene,
    *,
    algorithm: str = "ica",
    budget: Budget | None = None,
    population: int | None = None,
    control_points: int = 5,
    samples: int = 100,
    seed: int = 0,
    clearance: float = 0.0,
    options: AlgorithmOptions | None = None,
    callback: Callable[[Any], Any] | None = None,
    robust: RobustOptions | None = None,
    travel: TravelModel | None = None,
    objective: str = "length",
) -> PlanResult:
    """Plan a near-shortest (or near-fastest) spline path, certified to keep ``clearance``.

    Parameters
    ----------
    scene
        A resolved :class:`uuvkit.scene.Scene`.
    algorithm, options, population, seed, callback
        The global optimiser of step 2 and its settings (as :func:`uuvkit.plan`).
    budget
        Its :class:`uuvkit.optimize.Budget`; without an evaluation limit,
        ``robust.global_evaluations``.
    control_points
        n of eq. 59-61 for the global search; the roadmap seed is also fitted with n + 2 (see
        ``RobustOptions.extra_control_points``) and the shortest certified curve is kept.
    samples
        nop of the graded cost in the global search.
    clearance
        Safety margin around every obstacle, m (added to the scene's own); the bounds are kept
        as they are.
    robust
        Settings of this mode (:class:`RobustOptions`).
    travel
        The vehicle's speed through the water and the current
        (:class:`uuvkit.planning.travel.TravelModel`): with ``objective="time"`` the path of
        least travel time is planned; with ``"length"`` the shortest path's travel time is
        reported. None: no travel figures (``objective`` must be ``"length"``).
    objective
        ``"length"`` or ``"time"``.

    Returns
    -------
    PlanResult
        ``mode = "robust"``; ``certification`` is the certificate (``proven_min_margin_m``:
        a proven lower bound of the margin beyond the scene's clearance, m); ``robust`` holds
        the smoothness (``max_curvature`` 1/m, ``max_turn_rate`` rad/s at ``turn_speed_m_s``),
        the roadmap, the candidates tried and the timings. With ``objective="time"`` ``cost`` is
        the travel time (s).

    Raises
    ------
    InfeasibleError
        With the time objective, when no candidate can be held against the current
        (field ``speed``: "no feasible path at V = ...").
    """
    from uuvkit.optimize import minimize
    from uuvkit.planning.graded import GradedCost, PlanningField
    from uuvkit.planning.seeding import fit_control_points, roadmap_search
    from uuvkit.planning.spline import SplinePath

    began = time.perf_counter()
    robust = robust if robust is not None else RobustOptions()
    clearance = _check_clearance(clearance)
    validation.integer(control_points, "control_points", ParameterError, low=1)
    validation.choice(objective, ("length", "time"), "objective", ParameterError)
    if objective == "time" and travel is None:
        raise ParameterError("the time objective needs the speed through the water",
                             field="speed")
    # the polish sweeps a time-varying field SEARCH_SWEEPS times after the snapshot at the
    # start (a smooth, bounded objective), the global search takes the snapshot only; the
    # reported times are swept to TIME_TOLERANCE
    timed = dataclasses.replace(travel, sweeps=SEARCH_SWEEPS) \
        if objective == "time" and travel is not None else None
    field_ = PlanningField(scene, clearance)
    for label in ("start", "goal"):
        point = np.asarray(getattr(scene, label), dtype=np.float64)
        if float(field_(point)) <= 0.0:
            gap = float(field_.obstacle_distance(point))
            where = (f"{gap:.6g} m from the nearest obstacle, within the clearance {clearance} m"
                     if gap <= clearance else "on the bounds")
            raise InfeasibleError(f"{label} is {where}", field=label)
    timings: dict[str, float] = {}

    tick = time.perf_counter()
    roadmap = roadmap_search(field_, robust.roadmap)
    route = roadmap.route
    timings["roadmap_s"] = time.perf_counter() - tick
    counts = (control_points, *(control_points + k for k in robust.extra_control_points))
    seeds: list[tuple[str, FloatArray]] = []
    if route is not None:
        for n in counts:
            seeds.append((f"roadmap, {n} control points", fit_control_points(route, n)))
    fast_seeds: list[tuple[str, FloatArray]] = []
    if timed is not None:
        tick = time.perf_counter()
        fast_seeds = time_seeds(field_, timed, counts, robust.time_search)
        timings["time_search_s"] = time.perf_counter() - tick

    tick = time.perf_counter()
    cost = GradedCost(field_, n_control_points=control_points, samples=samples,
                      margin=robust.internal_margin,
                      travel=None if timed is None else dataclasses.replace(timed, sweeps=0))
    given = budget if budget is not None else Budget()
    budget = Budget(max_iterations=given.max_iterations,
                    max_evaluations=given.max_evaluations or robust.global_evaluations)
    search = minimize(cost, cost.bounds, algorithm=algorithm,
                      options=options if options is not None
                      else lookup(algorithm).default_options(population),
                      budget=budget, seed=seed, callback=callback)
    timings["global_search_s"] = time.perf_counter() - tick

    tick = time.perf_counter()
    candidates = [_polish_and_certify(field_, source, points, robust, timed=travel)
                  for source, points in seeds]
    shortest_candidate = min((c for c in candidates if c.certified), key=lambda c: c.length,
                             default=None)
    if timed is None:
        shortest = shortest_candidate.length if shortest_candidate is not None else math.inf

        def score(c: Candidate) -> float:
            return c.length
    else:
        # the lattice corridors are polished on time (else the length-polished curves)
        candidates += [_polish_and_certify(field_, source, points, robust, timed)
                       for source, points in fast_seeds] or [
            _polish_and_certify(field_, f"{c.source}, then polished for time", c.knots[1:-1],
                                robust, timed) for c in list(candidates)]
        fastest = min((c.travel_time for c in candidates if c.certified), default=math.inf)
        # the shortest path polished on time too, when it is nearly as fast already (in a
        # gentle current the fastest path is near the shortest, another local optimum than
        # the lattice corridors')
        if shortest_candidate is not None and \
                shortest_candidate.travel_time < GLOBAL_TIME_RATIO * fastest:
            candidates.append(_polish_and_certify(
                field_, f"{shortest_candidate.source}, then polished for time",
                shortest_candidate.knots[1:-1], robust, timed))
        shortest = min((timed.speed * c.travel_time for c in candidates if c.certified),
                       default=math.inf)

        def score(c: Candidate) -> float:
            # every candidate competes on its travel time: the result is never slower than
            # the shortest path
            return c.travel_time

    # the global candidate is polished unless its cost (length + penalty) is far off already
    ratio = GLOBAL_CANDIDATE_RATIO if timed is None else GLOBAL_TIME_RATIO
    if search.fun < ratio * shortest:
        candidates.append(_polish_and_certify(
            field_, f"{algorithm}, {control_points} control points",
            search.x.reshape(control_points, 3), robust, timed, travel))
    timings["polish_and_certify_s"] = time.perf_counter() - tick
    certified = [c for c in candidates if c.certified]
    if timed is not None:
        timely = [c for c in certified if math.isfinite(c.travel_time)]
        if not timely and candidates:
            best = min((c for c in candidates if c.objective == "time"),
                       key=lambda c: c.lower_bound if not c.certified else 0.0,
                       default=candidates[0])
            raise InfeasibleError(_infeasible_message(timed, scene, best), field="speed")
        certified = timely
    best = min(certified, key=score) if certified else \
        max(candidates, key=lambda c: c.lower_bound)

    path = SplinePath(best.knots)
    dense = path.resample(DENSE_SPACING)
    report = smoothness(best.knots, travel.speed if travel is not None else CRUISE_SPEED)
    wall = time.perf_counter() - began
    robust_report = RobustReport(
        winner=best.source, internal_margin_m=best.margin,
        control_points_used=int(best.knots.shape[0] - 2), smoothness=report,
        roadmap=RoadmapSummary(
            found=route is not None, cell_size=roadmap.cell_size, cells=roadmap.cells,
            attempts=roadmap.attempts, message=roadmap.message,
            length=(float(np.sum(np.linalg.norm(np.diff(route, axis=0), axis=1)))
                    if route is not None else None)),
        global_search_cost=float(search.fun),
        candidates=tuple(_summary(c) for c in candidates),
        timings=Timings(**timings, total_s=wall),
        shortest_path=None if travel is None or shortest_candidate is None else ShortestPath(
            length_m=float(SplinePath(shortest_candidate.knots).length),
            travel_time_s=(shortest_candidate.travel_time
                           if math.isfinite(shortest_candidate.travel_time) else None),
            knots=shortest_candidate.knots))
    certification = Certification(
        certified=bool(best.certified), scene_clearance_m=float(scene.clearance),
        extra_clearance_m=clearance,
        proven_min_margin_m=(clearance + best.lower_bound) if best.certified else None,
        measured_min_margin_m=float(np.min(scene.field()(dense))))
    return PlanResult(
        scene=scene,
        algorithm=algorithm,
        seed=int(seed),
        mode=Mode.ROBUST,
        iterations=int(search.nit),
        nfev=int(search.nfev),
        cost=float(best.travel_time if timed is not None else best.length),
        length=float(path.length),
        certification=certification,
        control_points=best.knots[1:-1],
        knots=best.knots,
        samples=dense,
        history=np.asarray(search.history, dtype=float),
        wall_time_s=wall,
        robust=robust_report,
        status=search.status,
        message=search.message if route is not None else f"{search.message}; {roadmap.message}",
        empires_history=search.empires_history,
    )
