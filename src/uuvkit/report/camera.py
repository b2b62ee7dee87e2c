"""Where a 3-D view looks from, and how much it stretches depth.

A view's box keeps the true horizontal proportions; its height is the true one times the
**vertical exaggeration** (a few metres of relief over 200 m look flat at 1:1, as on a chart
section). :func:`auto_exaggeration` picks the factor from :data:`EXAGGERATIONS` that makes
the box's height about :data:`TARGET_HEIGHT` of its width (never below 1), and
:func:`exaggeration_menu` gives the reader buttons to change it.

The camera looks at the box's centre from :data:`EYE_DIRECTION` (the -x, -y, +z side, so
that x grows from left to right), at :data:`EYE_DISTANCE` (plotly's box units, in which the
box's longest side is 1): far enough that the whole box -- start, goal and every path inside
the bounds -- is in the frame for any window at least as wide as it is tall.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray

#: The vertical exaggerations offered (and chosen from).
EXAGGERATIONS = (1, 2, 5, 10, 20, 50)
#: Box height / box width the automatic exaggeration aims at (at most).
TARGET_HEIGHT = 0.3
EYE_DIRECTION = (-1.0, -1.6, 0.9)
EYE_DISTANCE = 2.1


def auto_exaggeration(lower: FloatArray, upper: FloatArray) -> int:
    """The largest factor of :data:`EXAGGERATIONS` that keeps the box's height <=
    :data:`TARGET_HEIGHT` of its longest horizontal side (1 when it is already tall)."""
    extent = np.asarray(upper, dtype=float) - np.asarray(lower, dtype=float)
    ratio = extent[2] / max(extent[0], extent[1])
    fitting = [f for f in EXAGGERATIONS if f * ratio <= TARGET_HEIGHT]
    return max(fitting) if fitting else 1


def aspect_ratio(lower: FloatArray, upper: FloatArray, exaggeration: float) -> dict[str, float]:
    """plotly's ``scene.aspectratio``: true horizontal proportions (longest side 1), height
    times ``exaggeration``."""
    extent = np.asarray(upper, dtype=float) - np.asarray(lower, dtype=float)
    side = max(extent[0], extent[1])
    return {"x": float(extent[0] / side), "y": float(extent[1] / side),
            "z": float(extent[2] / side * exaggeration)}


def camera(distance: float = EYE_DISTANCE) -> dict[str, Any]:
    """plotly's ``scene.camera``: from :data:`EYE_DIRECTION` at ``distance``, at the centre."""
    d = np.asarray(EYE_DIRECTION, dtype=float)
    eye = d / np.linalg.norm(d) * distance
    return {"eye": dict(zip("xyz", map(float, eye), strict=True)),
            "center": {"x": 0.0, "y": 0.0, "z": 0.0}, "up": {"x": 0.0, "y": 0.0, "z": 1.0}}


def exaggeration_menu(lower: FloatArray, upper: FloatArray, chosen: int) -> list[dict[str, Any]]:
    """A row of buttons ("depth x1", "x2", ...) that set the vertical exaggeration."""
    buttons = [{"label": f"depth \u00d7{f}", "method": "relayout",
                "args": [{"scene.aspectmode": "manual",
                          "scene.aspectratio": aspect_ratio(lower, upper, f)}]}
               for f in EXAGGERATIONS]
    return [{"type": "buttons", "direction": "right", "showactive": True,
             "active": EXAGGERATIONS.index(chosen) if chosen in EXAGGERATIONS else 0,
             "buttons": buttons, "x": 0.0, "xanchor": "left", "y": 1.0, "yanchor": "bottom",
             "pad": {"t": 2, "b": 2}, "font": {"size": 11}}]
