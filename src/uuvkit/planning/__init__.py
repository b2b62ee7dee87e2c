"""Path planning: spline paths (eq. 59-61) and the paper's cost (eq. 63-67) (issue 3).

Names load on first use, so ``import uuvkit.planning`` stays cheap::

    from uuvkit.planning import PaperCost, SplinePath, path_samples
"""

from __future__ import annotations

import importlib
from typing import Any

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
    "PlanResult": "uuvkit.planning.planner",
    "certify_curve": "uuvkit.planning.certify",
    "Certificate": "uuvkit.planning.certify",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'uuvkit.planning' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
