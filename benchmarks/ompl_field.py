"""OMPL planning against uuvkit's own distance field: validity checks and one seeded run.

The OMPL baseline of the seabed examples (:mod:`benchmarks.bench_planning_seabed`) must search
the very field the robust planner certifies with (:class:`uuvkit.planning.graded.PlanningField`:
the scene's :class:`~uuvkit.scene.field.DistanceField` with the clearance subtracted, and the
bounds), so that the lengths compare like with like. The adapters here are plain functions of
numpy points, testable without OMPL:

* a state is valid when ``d(p) > 0`` (:func:`state_valid`);
* a motion (straight segment) is valid by the field's declared guarantee
  (:func:`segment_clear`): between samples ``p_i`` and ``p_i+1`` a gap ``h`` apart, every point
  of the segment keeps ``d >= (d_i + d_i+1 - L h) / 2`` (L the field's Lipschitz constant, as
  in :mod:`uuvkit.planning.certify`), so the segment is valid when that bound is > 0 for every
  gap. Gaps whose bound fails while both ends are clear are halved (up to ``max_splits``
  times), so a segment that passes close to the clearance is still accepted. A valid segment is
  thus proven clear, not sampled: OMPL's own discrete motion checks are not used.

:func:`solve_once` runs one OMPL planner with one seed in this process (OMPL's RNG can be seeded
once per process only, so callers run each seed in a fresh process), under a budget of CPU
seconds (robust to other load on a shared machine), simplifies the path with
``PathSimplifier.simplifyMax`` and certifies the resulting polyline segment by segment with
uuvkit's certifier (:func:`uuvkit.export.waypoints.certify_leg`, i.e.
:func:`uuvkit.planning.certify.certify_curve` on each straight leg).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any, NoReturn

import numpy as np

#: Spacing (m) of the first samples of a motion check; failing gaps are halved from there.
MOTION_SPACING = 1.0
#: Halvings of a gap before a motion is declared invalid (1 m / 2^16 = 0.015 mm).
MOTION_SPLITS = 16


def state_valid(point: np.ndarray, distance: Callable[[np.ndarray], np.ndarray]) -> bool:
    """A state ``(3,)`` is valid when the field (clearance subtracted, bounds in) is > 0."""
    return bool(np.asarray(distance(np.asarray(point, dtype=np.float64)[None]))[0] > 0.0)


def segment_clear(a: np.ndarray, b: np.ndarray, distance: Callable[[np.ndarray], np.ndarray],
                  lipschitz: float, *, spacing: float = MOTION_SPACING,
                  max_splits: int = MOTION_SPLITS) -> bool:
    """Prove the segment ``a``-``b`` keeps ``distance > 0``, or say it cannot.

    Parameters
    ----------
    a, b
        ``(3,)`` ends of the segment, m.
    distance
        The field ``(m, 3) -> (m,)`` (m), an L-Lipschitz lower bound of the clearance left.
    lipschitz
        L of the field's guarantee (dimensionless, >= the true constant).
    spacing
        Spacing of the first samples, m.
    max_splits
        Times a gap whose bound fails (both ends clear) is halved before giving up.

    Returns
    -------
    bool
        True only when every gap ``h`` between neighbouring samples at distances ``d_i``,
        ``d_i+1`` has ``(d_i + d_i+1 - L h) / 2 > 0``: then no point of the segment is within
        the clearance. False when a sample is inside or the splits run out.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    pieces = max(1, int(np.ceil(length / spacing)))
    t = np.linspace(0.0, 1.0, pieces + 1)
    values = np.asarray(distance(a + t[:, None] * (b - a)), dtype=np.float64)
    if np.any(values <= 0.0):
        return False
    ta, tb, da, db = t[:-1], t[1:], values[:-1], values[1:]
    for _ in range(max_splits + 1):
        open_ = da + db - lipschitz * (tb - ta) * length <= 0.0
        if not np.any(open_):
            return True
        ta, tb, da, db = ta[open_], tb[open_], da[open_], db[open_]
        mid = 0.5 * (ta + tb)
        dm = np.asarray(distance(a + mid[:, None] * (b - a)), dtype=np.float64)
        if np.any(dm <= 0.0):
            return False
        ta, tb = np.concatenate([ta, mid]), np.concatenate([mid, tb])
        da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
    return False


def certify_polyline_legs(points: np.ndarray, field: Any) -> tuple[bool, float]:
    """uuvkit's certificate of a polyline ``(m, 3)``: every leg by
    :func:`uuvkit.export.waypoints.certify_leg`. Returns (all clear, the smallest proven lower
    bound of the field along the legs, m; ``-inf`` when a leg is not clear)."""
    from uuvkit.export.waypoints import certify_leg

    bounds = [certify_leg(p, q, field) for p, q in zip(points[:-1], points[1:], strict=True)]
    clear = all(ok for ok, _ in bounds)
    return clear, (min(bound for _, bound in bounds) if clear else -np.inf)


def _as_point(state: Any) -> np.ndarray:
    return np.array([state[0], state[1], state[2]], dtype=np.float64)


def solve_once(scene: Any, field: Any, planner: str, seed: int, seconds: float, *,
               certified_motions: bool = True, cpu_clock: bool = True) -> dict[str, Any]:
    """One OMPL run in this process: planner ``planner`` (an ``ompl.geometric`` class name),
    RNG seed ``seed + 1`` (OMPL refuses 0), a budget of ``seconds``.

    Parameters
    ----------
    scene
        The :class:`uuvkit.scene.Scene` (bounds, start, goal).
    field
        Its planning field (clearance subtracted, bounds in): states need ``field > 0``.
    certified_motions
        True: motions are checked by :func:`segment_clear` with the field's Lipschitz constant;
        False: OMPL's own discrete checks at its default resolution (sampled, uncertified).
    cpu_clock
        True: the budget is CPU seconds of this process (``time.process_time``); False: OMPL's
        wall-clock ``solve(seconds)``.

    Returns
    -------
    dict
        ``solved``, ``raw_length`` (the planner's path, m), ``length`` (simplified, m),
        ``vertices``, ``points`` (the simplified polyline), ``cpu_time``/``wall_time`` (s,
        planning and simplification), ``motion_checks``.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    from uuvkit.scene.field import require_certifiable

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed + 1)
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for axis in range(3):
        bounds.setLow(axis, float(scene.bounds_min[axis]))
        bounds.setHigh(axis, float(scene.bounds_max[axis]))
    space.setBounds(bounds)
    info = ob.SpaceInformation(space)
    info.setStateValidityChecker(lambda state: state_valid(_as_point(state), field))
    checks = [0]
    if certified_motions:
        lipschitz = require_certifiable(field).lipschitz

        class FieldMotionValidator(ob.MotionValidator):  # type: ignore[misc]
            """Motions proven clear by the field's Lipschitz bound (module docstring)."""

            def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 (OMPL's name)
                checks[0] += 1
                return segment_clear(_as_point(s1), _as_point(s2), field, lipschitz)

        validator = FieldMotionValidator(info)
        info.setMotionValidator(validator)
    info.setup()
    start, goal = space.allocState(), space.allocState()
    for axis in range(3):
        start[axis], goal[axis] = float(scene.start[axis]), float(scene.goal[axis])
    problem = ob.ProblemDefinition(info)
    problem.setStartAndGoalStates(start, goal)
    problem.setOptimizationObjective(ob.PathLengthOptimizationObjective(info))
    algorithm = getattr(og, planner)(info)
    algorithm.setProblemDefinition(problem)
    algorithm.setup()
    cpu, wall = time.process_time(), time.perf_counter()
    if cpu_clock:
        deadline = cpu + seconds
        algorithm.solve(ob.PlannerTerminationCondition(lambda: time.process_time() > deadline))
    else:
        algorithm.solve(seconds)
    record: dict[str, Any] = {"planner": planner, "seed": int(seed), "seconds": float(seconds),
                              "clock": "cpu" if cpu_clock else "wall"}
    if not problem.hasExactSolution():
        return {**record, "solved": False, "raw_length": float("nan"), "length": float("nan"),
                "cpu_time": time.process_time() - cpu, "wall_time": time.perf_counter() - wall,
                "motion_checks": checks[0]}
    path = problem.getSolutionPath()
    raw_length = float(path.length())
    og.PathSimplifier(info).simplifyMax(path)
    points = np.array([_as_point(path.getState(i)) for i in range(path.getStateCount())])
    return {**record, "solved": True, "raw_length": raw_length, "length": float(path.length()),
            "vertices": int(points.shape[0]), "points": points.tolist(),
            "cpu_time": time.process_time() - cpu, "wall_time": time.perf_counter() - wall,
            "motion_checks": checks[0]}


def run_worker(module: str, *arguments: object) -> dict[str, Any]:
    """``python -m module --ompl-worker arguments...`` in a fresh process (OMPL's RNG is
    seeded once per process): the JSON record it prints last."""
    completed = subprocess.run(
        [sys.executable, "-m", module, "--ompl-worker", *map(str, arguments)],
        capture_output=True, text=True, check=False, env=os.environ.copy())
    lines = [line for line in completed.stdout.splitlines() if line.startswith("{")]
    if not lines:
        raise RuntimeError(f"OMPL worker failed: {completed.stderr[-500:]}")
    record: dict[str, Any] = json.loads(lines[-1])
    return record


def answer_worker(record: dict[str, Any]) -> NoReturn:
    """Print a worker's record for :func:`run_worker` and leave at once."""
    print(json.dumps(record), flush=True)
    os._exit(0)  # skip nanobind's leak report at interpreter exit
