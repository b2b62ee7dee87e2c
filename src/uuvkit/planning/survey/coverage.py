"""The coverage of a survey path (the definition of docs/survey.md) on a grid.

A seabed point p of the surveyable area is covered when some path point q has altitude
``a(q) = q_z - h(q_x, q_y)`` in ``[A - T, A + T]`` and ``|p - (q_x, q_y)| <= a(q) tan(fov / 2)``.
The estimator tests the centres of a square grid (step at most a quarter of the line spacing)
that fall inside the area against path samples close enough that their discs miss under a tenth
of a step of the swath's edge (:func:`sample_spacing`): each
sample in the band marks the centres within its radius (a k-d tree ball query). Coverage is the
covered centres over the centres inside; each centre stands for ``step^2`` of area.

The error of the path's sampling: between two samples s apart the union of their discs misses
at most ``r - sqrt(r^2 - s^2 / 4) ~ s^2 / 8 r`` of the swath's edge (under a millimetre at the
steps used); the grid's own error is that of the midpoint rule on the area's indicator,
``O(step x perimeter of the covered set)``, which the Monte Carlo test bounds.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from uuvkit.arrays import BoolArray, FloatArray

#: Most grid centres (a guard: 4 M centres of 16 bytes is 64 MB).
MAX_CENTRES = 4_000_000


@dataclass(frozen=True)
class CoverageMap:
    """The coverage grid of a survey.

    Attributes
    ----------
    x0, y0
        The centre of cell (0, 0), m (local frame).
    step
        Grid step, m.
    inside
        ``(ny, nx)`` True for centres inside the surveyable area (row j is y0 + j step).
    covered
        ``(ny, nx)`` True for inside centres that the path covers.
    """

    x0: float
    y0: float
    step: float
    inside: BoolArray
    covered: BoolArray

    @property
    def coverage(self) -> float:
        """Covered centres / centres inside (0 when none is inside)."""
        total = int(np.count_nonzero(self.inside))
        return float(np.count_nonzero(self.covered)) / total if total else 0.0

    @property
    def covered_area_m2(self) -> float:
        """Covered centres times the cell area, m^2."""
        return float(np.count_nonzero(self.covered)) * self.step**2

    def to_json(self) -> dict[str, object]:
        """The grid as JSON: origin, step, shape and the rows as strings of ``.`` (outside),
        ``0`` (not covered) and ``1`` (covered), row 0 the southernmost."""
        code = np.where(self.covered, "1", np.where(self.inside, "0", "."))
        return {"x0_m": self.x0, "y0_m": self.y0, "step_m": self.step,
                "shape": list(self.inside.shape), "coverage": self.coverage,
                "rows": ["".join(row) for row in code]}


def grid_shape(bounds: tuple[float, float, float, float], step: float) -> tuple[int, int]:
    """``(nx, ny)``: the cells of side ``step`` (m) that cover the box ``(x0, y0, x1, y1)``."""
    x0, y0, x1, y1 = bounds
    return max(1, math.ceil((x1 - x0) / step)), max(1, math.ceil((y1 - y0) / step))


def grid_centres(region: object, step: float) -> tuple[float, float, BoolArray]:
    """Origin and inside mask of the grid of ``step`` over ``region``'s bounding box."""
    import shapely

    from uuvkit.errors import ParameterError

    x0, y0, _, _ = region.bounds  # type: ignore[attr-defined]
    nx, ny = grid_shape(region.bounds, step)  # type: ignore[attr-defined]
    if nx * ny > MAX_CENTRES:
        raise ParameterError(f"the coverage grid would have {nx * ny} cells (more than "
                             f"{MAX_CENTRES}): a larger altitude or a smaller area",
                             field="altitude")
    cx, cy = x0 + (np.arange(nx) + 0.5) * step, y0 + (np.arange(ny) + 0.5) * step
    gx, gy = np.meshgrid(cx, cy)
    inside = shapely.contains_xy(region, gx, gy)
    return float(cx[0]), float(cy[0]), np.asarray(inside, dtype=bool)


def footprint_radii(samples: FloatArray, height: Callable[[FloatArray, FloatArray], FloatArray],
                    altitude: float, tolerance: float, fov_deg: float) -> FloatArray:
    """``(m,)`` the seen radius ``a tan(fov / 2)`` of each sample, NaN outside the band."""
    a = samples[:, 2] - np.asarray(height(samples[:, 0], samples[:, 1]), dtype=np.float64)
    band = (a >= altitude - tolerance) & (a <= altitude + tolerance)
    return np.where(band, a * math.tan(math.radians(fov_deg) / 2.0), np.nan)


def coverage_map(region: object, samples: FloatArray,
                 height: Callable[[FloatArray, FloatArray], FloatArray], *, altitude: float,
                 tolerance: float, fov_deg: float, step: float) -> CoverageMap:
    """The coverage grid of the path ``samples (m, 3)`` over ``region`` (module docstring).

    ``samples`` must be close enough for the accuracy wanted (module docstring).
    """
    from scipy.spatial import cKDTree

    x0, y0, inside = grid_centres(region, step)
    covered = np.zeros_like(inside)
    radii = footprint_radii(samples, height, altitude, tolerance, fov_deg)
    seen = np.isfinite(radii)
    rows, cols = np.nonzero(inside)
    if rows.size and np.any(seen):
        centres = np.column_stack([x0 + cols * step, y0 + rows * step])
        tree = cKDTree(centres)
        hits = tree.query_ball_point(samples[seen, :2], radii[seen], return_sorted=False)
        marked = np.unique(np.concatenate([np.asarray(h, dtype=np.int64) for h in hits]))
        covered[rows[marked], cols[marked]] = True
    return CoverageMap(x0=x0, y0=y0, step=step, inside=inside, covered=covered)


def sample_spacing(step: float, altitude: float, tolerance: float, fov_deg: float) -> float:
    """Spacing of the path samples the coverage is measured with, m.

    Two discs of radius r whose centres are s apart miss at most ``s^2 / (8 r)`` of the
    swath's edge between them (module docstring); with r at least ``(A - T) tan(fov / 2)``
    the spacing ``sqrt(0.8 step r)`` keeps that under a tenth of the grid step, and half the
    radius or step / 2, whichever is larger, bounds it.
    """
    radius = (altitude - tolerance) * float(np.tan(np.radians(fov_deg) / 2.0))
    return float(min(max(step / 2.0, np.sqrt(0.8 * step * radius)), max(step / 2.0,
                                                                          radius / 2.0)))
