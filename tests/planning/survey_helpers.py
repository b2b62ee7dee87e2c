"""Small survey scenes written by the tests: a seabed grid (ESRI ASCII) and optional pilings."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from tests.scene.seabed_helpers import write_asc

Seabed = Callable[[np.ndarray, np.ndarray], np.ndarray]


def survey_scene(folder: Path, seabed: Seabed, *, size: tuple[float, float] = (60.0, 40.0),
                 cell: float = 1.0, floor: float = -40.0, clearance: float = 0.0,
                 obstacles: str = "", name: str = "survey.toml") -> Path:
    """A scene over x in [0, size[0]], y in [0, size[1]] with the seabed ``seabed(x, y)``; the
    grid reaches 5 m beyond the bounds."""
    x = np.arange(-5.0, size[0] + 5.0 + cell / 2, cell)
    y = np.arange(-5.0, size[1] + 5.0 + cell / 2, cell)
    gx, gy = np.meshgrid(x, y)
    grid = write_asc(folder / "seabed.asc", x, y, seabed(gx, gy), center=True)
    top = float(np.max(seabed(gx, gy)))
    text = (f'name = "survey"\nstart = [1.0, 1.0, {top + 1.0}]\ngoal = [2.0, 1.0, {top + 1.0}]\n'
            f"clearance = {clearance}\n[bounds]\nmin = [0.0, 0.0, {floor}]\n"
            f"max = [{size[0]}, {size[1]}, 0.0]\n[terrain]\nfile = \"{grid.name}\"\n{obstacles}")
    path = folder / name
    path.write_text(text)
    return path


def flat(depth: float) -> Seabed:
    """A flat seabed ``depth`` m down."""
    return lambda x, y: np.full_like(np.asarray(x, dtype=float), -depth)


def slope(z0: float, gradient: float) -> Seabed:
    """``z0 + gradient x``."""
    return lambda x, y: z0 + gradient * np.asarray(x, dtype=float)
