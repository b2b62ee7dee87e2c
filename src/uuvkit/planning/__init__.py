"""Path planning: spline paths (eq. 59-61) and the paper's cost (eq. 63-67), plan() and its result;
ground speed and travel time through a current (issue 16).

Names load on first use, so ``import uuvkit.planning`` stays cheap::

    from uuvkit.planning import PaperCost, SplinePath, path_samples
"""

from __future__ import annotations

from uuvkit._lazy import lazy_exports

#: Public name -> module that defines it (loaded on first access).
_EXPORTS = {
    "SplinePath": "uuvkit.planning.spline",
    "path_samples": "uuvkit.planning.spline",
    "sample_planes": "uuvkit.planning.spline",
    "spline_matrix": "uuvkit.planning.spline",
    "sample_matrix": "uuvkit.planning.spline",
    "PaperCost": "uuvkit.planning.cost",
    "COLLISION_PENALTY": "uuvkit.planning.cost",
    "plan": "uuvkit.planning.planner",
    "PlanResult": "uuvkit.planning.result",
    "check_path": "uuvkit.planning.result",
    "certify_curve": "uuvkit.planning.certify",
    "TravelModel": "uuvkit.planning.travel",
    "travel_report": "uuvkit.planning.travel",
    "Certificate": "uuvkit.planning.certify",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("uuvkit.planning", _EXPORTS, globals())
