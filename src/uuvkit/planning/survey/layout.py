"""A survey's horizontal layout at one sweep angle, and its 3-D polyline (the profile).

:func:`layout` decomposes the line region into cells, orders them (:mod:`.route`) and joins
every line to the next with a turn or transition (:mod:`.connect`); :func:`polyline` samples
that track and gives it the vertical profile (:mod:`.profile`) or a constant depth.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from uuvkit.arrays import FloatArray, IntArray
from uuvkit.planning.survey.connect import FreePlane, connect
from uuvkit.planning.survey.lines import decompose
from uuvkit.planning.survey.profile import envelope
from uuvkit.planning.survey.route import MAX_STARTS, order_cells


@dataclass(frozen=True)
class Layout:
    """The horizontal track of a survey.

    Attributes
    ----------
    pieces
        ``(k_i, 2)`` tracks in flying order, m: lines and connectors alternate.
    line_of
        Per piece: the line's index (flying order), or -1 for a turn or transition.
    connectors
        Per connector: how it was found (``straight``, ``around``, ``robust``, ``blocked``).
    cells
        Number of boustrophedon cells.
    """

    pieces: tuple[FloatArray, ...]
    line_of: tuple[int, ...]
    connectors: tuple[str, ...]
    cells: int

    @property
    def lines(self) -> int:
        """Number of survey lines."""
        return sum(1 for j in self.line_of if j >= 0)


def layout(region: object, plane: FreePlane, angle_deg: float, spacing: float,
           robust: Callable[[FloatArray, FloatArray], FloatArray | None] | None = None,
           starts: int = MAX_STARTS) -> Layout:
    """Lines of ``region`` along ``angle_deg``, ``spacing`` apart, in flying order, joined
    (``starts``: first cells the tour heuristic tries, :func:`.route.order_cells`)."""
    cells = decompose(region, angle_deg, spacing)
    if not cells:
        return Layout(pieces=(), line_of=(), connectors=(), cells=0)
    pieces: list[FloatArray] = []
    line_of: list[int] = []
    kinds: list[str] = []
    count = 0
    for c, variant in order_cells(cells, starts):
        for line in cells[c].traversal(variant):
            if pieces:
                track, kind = connect(plane, pieces[-1][-1], line[0], robust)
                pieces.append(track)
                line_of.append(-1)
                kinds.append(kind)
            pieces.append(np.asarray(line))
            line_of.append(count)
            count += 1
    return Layout(pieces=tuple(pieces), line_of=tuple(line_of), connectors=tuple(kinds),
                  cells=len(cells))


def _densify(track: FloatArray, labels: IntArray, step: float) -> tuple[FloatArray, IntArray]:
    """The polyline ``track (k, 2)`` with points at most ``step`` apart (vertices kept); each
    point takes the label of the segment it ends (``labels (k - 1,)``), and a line's segments
    (label >= 0) also their first point."""
    a, b = track[:-1], track[1:]
    n = np.maximum(1, np.ceil(np.linalg.norm(b - a, axis=1) / step).astype(np.int64))
    segment = np.repeat(np.arange(a.shape[0]), n)
    within = np.arange(segment.size) - np.repeat(np.cumsum(n) - n, n) + 1
    t = (within / n[segment])[:, None]
    points = a[segment] + t * (b[segment] - a[segment])
    out = np.concatenate([labels[:1], labels[segment]])
    # a line owns its first vertex too (the previous connector's last point)
    first = np.cumsum(n) - n
    lines = labels >= 0
    out[first[lines]] = labels[lines]
    return np.vstack([track[:1], points]), out


@dataclass(frozen=True)
class Polyline:
    """The survey path before the spline: ``xyz (N, 3)`` m, ``line (N,)`` the line index of
    each point (-1 on connectors), ``s (N,)`` horizontal arc length, m, ``seabed (N,)`` m."""

    xyz: FloatArray
    line: IntArray
    s: FloatArray
    seabed: FloatArray


def polyline(plan: Layout, step: float, height: Callable[[FloatArray, FloatArray], FloatArray],
             *, altitude: float, ceiling: float, gradient: float,
             depth: float | None = None) -> Polyline:
    """Sample the layout every ``step`` m and give it its heights: the seabed at ``altitude``
    smoothed to ``gradient`` under ``ceiling`` (:mod:`.profile`), or ``z = -depth``."""
    vertices = [plan.pieces[0][:1]]
    labels = []
    for track, line in zip(plan.pieces, plan.line_of, strict=True):
        vertices.append(np.asarray(track[1:], dtype=np.float64))
        labels.append(np.full(track.shape[0] - 1, line, dtype=np.int64))
    xy, line_index = _densify(np.vstack(vertices), np.concatenate(labels), step)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    seabed = np.asarray(height(xy[:, 0], xy[:, 1]), dtype=np.float64)
    if depth is None:
        z = envelope(s, np.minimum(seabed + altitude, ceiling), gradient)
    else:
        z = np.full(xy.shape[0], -depth)
    return Polyline(xyz=np.column_stack([xy, z]), line=line_index, s=s, seabed=seabed)


def resample_knots(xyz: FloatArray, spacing: float) -> FloatArray:
    """Knots ``(n, 3)`` equally spaced by 3-D arc length along the polyline, at most
    ``spacing`` apart, first and last kept: the spline's uniform parameter (eq. 61) is then
    close to arc length, so it interpolates without loops."""
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
    n = max(1, int(np.ceil(arc[-1] / spacing)))
    targets = np.linspace(0.0, arc[-1], n + 1)
    return np.column_stack([np.interp(targets, arc, xyz[:, k]) for k in range(3)])
