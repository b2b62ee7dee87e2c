"""A survey-sized ``path.json``: the input of the long-path export bench and of issue 27's case
(``tests/hardening/test_issue27_cases.py``)."""

from __future__ import annotations

from typing import Any

import numpy as np


def survey_document(knots: int) -> dict[str, Any]:
    """A path.json (version 1) of ``knots`` knots: 100 lines of 900 m, 9 m apart, flown back and
    forth at 20 m depth (91 km, knots 0.9 m apart for 10^5), a sphere on the seabed, the
    scene's origin at 54.33 N 10.15 E."""
    t = np.linspace(0.0, 1.0, knots) * 100
    row = np.clip(np.floor(t), 0, 99)
    along = np.where(row % 2 == 0, t - row, 1.0 - (t - row))
    points = np.column_stack([50.0 + 900.0 * along, 50.0 + 9.0 * row, np.full(knots, -20.0)])
    scene = {"name": "survey", "start": points[0].tolist(), "goal": points[-1].tolist(),
             "bounds": {"min": [0.0, 0.0, -40.0], "max": [1000.0, 1000.0, 0.0]},
             "origin": {"latitude": 54.33, "longitude": 10.15},
             "obstacles": [{"type": "sphere", "center": [500.0, 500.0, -35.0],
                            "radius": 5.0}]}
    return {"format": "uuvkit.path", "version": 1, "scene": scene, "algorithm": "survey",
            "seed": 0, "knots": points.tolist(), "samples": points[::10].tolist()}
