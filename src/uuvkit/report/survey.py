"""The coverage map of a survey (PNG): the surveyable area's grid, covered and not, with the
path's horizontal track and the gaps."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.report.figures import _pyplot, _save


def coverage_figure(result: Any, path: str | Path, *, title: str = "") -> Path:
    """Write the coverage map of a :class:`~uuvkit.planning.survey.SurveyResult` to ``path``.

    Grey: outside the surveyable area (footprints, outside the polygon); green: covered;
    red: surveyable but not covered. The track is drawn thin, gaps thick.
    """
    plt = _pyplot()
    grid = result.coverage_map
    ny, nx = grid.inside.shape
    image = np.full((ny, nx, 3), 0.85)
    image[grid.inside] = (0.9, 0.35, 0.3)
    image[grid.covered] = (0.35, 0.7, 0.4)
    half = 0.5 * grid.step
    extent = (grid.x0 - half, grid.x0 + (nx - 0.5) * grid.step,
              grid.y0 - half, grid.y0 + (ny - 0.5) * grid.step)
    fig, ax = plt.subplots(figsize=(8, 8 * max(0.3, min(2.0, ny / max(nx, 1)))))
    ax.imshow(image, origin="lower", extent=extent, interpolation="nearest")
    track = np.asarray(result.path.samples)
    if track.size:
        ax.plot(track[:, 0], track[:, 1], color="black", linewidth=0.4, label="path")
    for j, gap in enumerate(result.gaps):
        ax.plot([gap.start[0], gap.end[0]], [gap.start[1], gap.end[1]], color="orange",
                linewidth=2.5, label="gap (out of the altitude band)" if j == 0 else None)
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    ax.set_aspect("equal")
    ax.set_title(title or f"coverage {result.coverage:.2%} of {result.surveyable_area_m2:.0f} m^2")
    ax.legend(loc="upper right", fontsize=7)
    return _save(fig, path)
