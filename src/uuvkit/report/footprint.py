"""Horizontal footprints of solids for the top-down chart: convex hulls of each connected
piece, drawn as filled polygons."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray

FOOTPRINT_COLOR = "rgba(90, 100, 120, 0.55)"


def _cross(a: FloatArray, b: FloatArray) -> float:
    """z of the cross product of two plane vectors (> 0: b is counter-clockwise of a)."""
    return float(a[0] * b[1] - a[1] * b[0])


def convex_hull_2d(points: ArrayLike) -> FloatArray:
    """``(m, 2)`` the convex hull of ``(n, 2)`` points, counter-clockwise (Andrew's monotone
    chain), first point not repeated."""
    p = np.unique(np.asarray(points, dtype=float), axis=0)
    if len(p) < 3:
        return p

    def half(rows: FloatArray) -> list[FloatArray]:
        out: list[FloatArray] = []
        for q in rows:
            while len(out) >= 2 and _cross(out[-1] - out[-2], q - out[-2]) <= 0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def footprints(vertices: ArrayLike, triangles: ArrayLike) -> list[FloatArray]:
    """One ``(m, 2)`` convex footprint per connected piece of a triangle mesh (20 pilings give
    20 footprints, not one hull around all of them)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    v = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64)
    rows = np.concatenate([t[:, 0], t[:, 1]])
    cols = np.concatenate([t[:, 1], t[:, 2]])
    graph = coo_matrix((np.ones(rows.size), (rows, cols)), shape=(len(v), len(v)))
    count, label = connected_components(graph, directed=False)
    used = np.zeros(len(v), dtype=bool)
    used[t.ravel()] = True
    return [convex_hull_2d(v[(label == k) & used, :2]) for k in range(count)
            if np.any((label == k) & used)]


def footprint_trace(go: Any, hulls: list[FloatArray], name: str) -> Any:
    """Polygons as one filled trace (``None`` between them), one legend entry."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    for hull in hulls:
        if len(hull) < 3:
            continue
        xs += [*hull[:, 0].tolist(), float(hull[0, 0]), None]
        ys += [*hull[:, 1].tolist(), float(hull[0, 1]), None]
    return go.Scatter(x=xs, y=ys, mode="lines", fill="toself", fillcolor=FOOTPRINT_COLOR,
                      line={"color": "#4a5363", "width": 1}, name=name, legendgroup=name,
                      hoverinfo="name")
