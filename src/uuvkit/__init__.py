"""uuvkit: plan and track 3-D paths of unmanned underwater vehicles.

The pipeline, one subpackage per stage (data flows one way)::

    scene -> planning (+ optimize) -> guidance -> control -> vehicle -> simulation
          -> experiments -> report,   with the CLI on top.

The main entry points are at the top and load their stage on first use, so ``import uuvkit``
stays cheap (no numba, scipy or plotting)::

    uuvkit.plan(scene, ...)          # uuvkit.planning.plan: a path through a scene
    uuvkit.track(path, "it2", ...)   # uuvkit.simulation.track_path: follow it in closed loop
    uuvkit.simulate(model, ...)      # uuvkit.simulation.simulate: one closed loop
    uuvkit.tune("it2", ...)          # uuvkit.simulation.tune: Nelder-Mead tuning (Table 4)
    uuvkit.survey(scene, area, ...)  # uuvkit.planning.survey: certified coverage of an area
    uuvkit.fly(mission, scene=...)   # uuvkit.experiments.flight.fly: a mission flown (LOS)
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_SUBMODULES = {
    "errors", "frames", "io", "validation", "registry", "vehicle", "scene", "planning",
    "optimize", "guidance", "control", "export", "simulation", "experiments", "report", "cli",
}
#: Top-level name -> (module, attribute), imported on first access.
_SHORTCUTS = {
    "plan": ("uuvkit.planning.planner", "plan"),
    "track": ("uuvkit.simulation.tracking", "track_path"),
    "simulate": ("uuvkit.simulation.closed_loop", "simulate"),
    "tune": ("uuvkit.simulation.tuning", "tune"),
    "survey": ("uuvkit.planning.survey.plan", "survey"),
    "fly": ("uuvkit.experiments.flight", "fly"),
    "STATE_NAMES": ("uuvkit.frames", "STATE_NAMES"),
    "THRUST_NAMES": ("uuvkit.frames", "THRUST_NAMES"),
}


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f"uuvkit.{name}")
    if name in _SHORTCUTS:
        module, attr = _SHORTCUTS[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'uuvkit' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_SUBMODULES, *_SHORTCUTS])
