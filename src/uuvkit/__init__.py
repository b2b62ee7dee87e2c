"""uuvkit: plan and track 3-D paths of unmanned underwater vehicles.

The pipeline, one subpackage per stage (data flows one way)::

    scene -> planning (+ optimize) -> guidance -> control -> vehicle -> simulation
          -> experiments -> report,   with the CLI on top.

``import uuvkit`` is cheap: subpackages, numba and plotting load on first use.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_SUBMODULES = {
    "errors", "frames", "io", "vehicle", "scene", "planning", "optimize", "guidance",
    "control", "simulation", "experiments", "report", "cli",
}
_SHORTCUTS = {"plan": ("uuvkit.planning", "plan")}


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f"uuvkit.{name}")
    if name in _SHORTCUTS:
        module, attr = _SHORTCUTS[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'uuvkit' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_SUBMODULES, *_SHORTCUTS])
