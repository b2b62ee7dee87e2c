"""Robust planning mode (issue 7): its settings, its candidates and the smoothness report.

``uuvkit.plan(scene, mode="robust")`` runs the steps of :mod:`uuvkit.planning.pipeline`
(docs/robust.md):

1. **Seed (topology).** A shortest route on a projected-grid roadmap of free water
   (:mod:`uuvkit.planning.seeding`), fitted by a spline with n and n + 2 control points. This
   finds the hole of env 3 that the paper's 0/1 penalty hides from every metaheuristic.
2. **Global search.** The chosen optimiser (ICA by default) minimises the length plus the graded
   penalty (:mod:`uuvkit.planning.graded`) over the whole box with a small budget; its best curve
   is one more candidate (the one that counts when the roadmap misses a gap finer than its grid).
3. **Polish.** Each candidate is shortened by SLSQP under clearance constraints at an internal
   margin ``internal_margin`` above the requested one (:mod:`uuvkit.planning.polish`): the
   optimum touches the margin, so polishing at exactly the certified margin could not certify.
4. **Certify.** :func:`uuvkit.planning.certify.certify_curve` proves the whole curve keeps
   ``d > 0`` in the planning field (obstacles grown by ``clearance``, and the bounds). A candidate
   that does not certify is polished again with the internal margin doubled (``tighten`` times).
5. **Select.** The objective's best certified candidate wins (the shortest for ``length``).
6. **Report.** Its smoothness, the roadmap, the candidates and timings: ``PlanResult.robust``.

**The time objective** (``objective="time"``, issue 16,
:class:`uuvkit.planning.objective.TimeObjective`): the vehicle moves at ``speed`` through the
water in the scene's current (:mod:`uuvkit.planning.travel`). A time-dependent lattice search
over the depth layers (:mod:`uuvkit.planning.time_search`) gives up to three distinct fastest
corridors, the global search minimises ``V x T`` plus the same collision penalty, and the
candidates are polished on ``V x T`` (the length-polished ones as well: the shortest
path is reported for comparison, with its travel time in the same field). The fastest
certified, feasible candidate wins, length-polished ones included (never slower than the
shortest path); the certificate is the same.
"""

from __future__ import annotations

from uuvkit.planning.pipeline import plan_robust
from uuvkit.planning.robust_options import (
    CRUISE_SPEED,
    CURVATURE_SAMPLES_PER_KNOT,
    TIMING_SAMPLES,
    Candidate,
    RobustOptions,
    smoothness,
)

__all__ = ["CRUISE_SPEED", "CURVATURE_SAMPLES_PER_KNOT", "TIMING_SAMPLES", "Candidate",
           "RobustOptions", "plan_robust", "smoothness"]
