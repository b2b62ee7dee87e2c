"""Survey lines: the spacing from the sensor footprint, and the boustrophedon decomposition of
the surveyable region into cells of parallel lines at a sweep angle.

Spacing (docs/survey.md): a sensor of full across-track angle ``fov`` at altitude A sees a swath
``W = 2 A tan(fov / 2)``; lines ``w = W (1 - overlap)`` apart overlap by ``overlap W``.

Decomposition: the region is turned so that the lines run along x'; the lines are the
horizontal lines ``y' = y0 + (k + 1/2) H / n`` with ``n = ceil(H / w)`` (H the region's extent
across the lines: the spacing is at most w, and the outermost lines lie half a spacing inside).
Each line meets the region in intervals. A *cell* is a maximal run of consecutive lines whose
intervals continue one another one-to-one (an interval overlaps exactly one interval of the
previous line, which overlaps only it): the cells of Choset's boustrophedon decomposition, found
at the resolution of the lines. Where an obstacle footprint or a notch of the boundary splits
or merges intervals, a cell ends and new ones begin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError

#: Shortest interval kept as a line, m (a sliver where a line grazes a vertex covers nothing).
MIN_LINE = 1e-3


def swath_width(altitude: float, fov_deg: float) -> float:
    """``W = 2 A tan(fov / 2)``, m: the across-track width the sensor sees at altitude A."""
    return 2.0 * altitude * math.tan(math.radians(fov_deg) / 2.0)


def line_spacing(altitude: float, fov_deg: float, overlap: float) -> float:
    """``w = W (1 - overlap)``, m."""
    spacing = swath_width(altitude, fov_deg) * (1.0 - overlap)
    if not spacing > 0.0:
        raise ParameterError(f"gives no line spacing ({spacing:g} m)", field="overlap")
    return spacing


@dataclass(frozen=True)
class Cell:
    """One boustrophedon cell: its lines in order across the sweep.

    Attributes
    ----------
    lines
        ``(k, 2, 2)`` the lines' two ends (x, y), m, in the local frame, each from its low to
        its high x' (the sweep direction); consecutive lines are neighbours.
    """

    lines: FloatArray

    def traversal(self, variant: int) -> FloatArray:
        """``(k, 2, 2)`` the lines as flown in ``variant`` (0-3): bit 0 starts at the last
        line, bit 1 flies the first line backwards; directions then alternate."""
        lines = self.lines[::-1] if variant & 1 else self.lines
        flip = np.arange(lines.shape[0]) % 2 == (0 if variant & 2 else 1)
        return np.where(flip[:, None, None], lines[:, ::-1], lines)


def rotation(angle_deg: float) -> FloatArray:
    """``(2, 2)`` rotation by ``angle_deg`` (counter-clockwise from x)."""
    a = math.radians(angle_deg)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _intervals(region: object, y: float, x0: float, x1: float) -> list[tuple[float, float]]:
    from shapely.geometry import LineString

    cut = region.intersection(LineString([(x0, y), (x1, y)]))  # type: ignore[attr-defined]
    parts = getattr(cut, "geoms", [cut])
    out = []
    for part in parts:
        if part.geom_type == "LineString" and part.length > MIN_LINE:
            xs = [c[0] for c in part.coords]
            out.append((min(xs), max(xs)))
    return sorted(out)


def _overlaps(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return min(a[1], b[1]) - max(a[0], b[0]) > 0.0


def decompose(region: object, angle_deg: float, spacing: float) -> list[Cell]:
    """The boustrophedon cells of ``region`` (shapely, local m) for lines along ``angle_deg``.

    Returns the cells in the order they were closed; see the module docstring.
    """
    from shapely import affinity

    turned = affinity.rotate(region, -angle_deg, origin=(0.0, 0.0))
    x0, y0, x1, y1 = turned.bounds  # type: ignore[attr-defined]
    height = y1 - y0
    n = max(1, math.ceil(height / spacing - 1e-9))
    ys = y0 + (np.arange(n) + 0.5) * height / n
    back = rotation(angle_deg)
    open_cells: list[tuple[tuple[float, float], list[tuple[float, float, float]]]] = []
    closed: list[list[tuple[float, float, float]]] = []
    for y in ys:
        intervals = _intervals(turned, float(y), x0 - 1.0, x1 + 1.0)
        continued = []
        for interval in intervals:
            above = [j for j, (last, _) in enumerate(open_cells) if _overlaps(last, interval)]
            if len(above) == 1:
                last = open_cells[above[0]][0]
                below = [i for i in intervals if _overlaps(last, i)]
                if len(below) == 1:
                    continued.append((above[0], interval))
        keep = {j for j, _ in continued}
        closed += [lines for j, (_, lines) in enumerate(open_cells) if j not in keep]
        taken = {i for _, i in continued}
        next_open = [(interval, open_cells[j][1] + [(interval[0], interval[1], float(y))])
                     for j, interval in continued]
        next_open += [(i, [(i[0], i[1], float(y))]) for i in intervals if i not in taken]
        open_cells = next_open
    closed += [lines for _, lines in open_cells]
    cells = []
    for lines in closed:
        ends = np.array([[[a, y], [b, y]] for a, b, y in lines])  # (k, 2, 2) turned frame
        cells.append(Cell(lines=ends @ back.T))
    return cells
