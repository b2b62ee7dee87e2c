"""The file-backed layers of a 3-D view: seabed, mesh obstacles, current and its land.

The solids' traces are drawn through their kinds' views (:mod:`uuvkit.report.solid_views`);
the functions here are the drawings those views use.

Each layer is drawn by one small function and carries a **real name** in the legend (the stem
of the file it came from: ``harbour-seabed``, ``pier``, ``tidal-channel current``), with
``showlegend`` on, so a reader can hide it (plotly hides surface and mesh legends by default).

- the seabed uses a **chart-like depth scale**, shallow light to deep dark blue
  (:data:`DEPTH_SCALE`), with a colour bar of depth in metres;
- current arrows are cones sized in metres (the fastest arrow is :data:`ARROW_FILL` of the
  arrow spacing long), coloured by speed with a colour bar in m/s.

plotly is passed in (``go``) by the caller, which imports it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray

#: Nautical-chart depth colours: shallow water light, deep water dark blue (as on charts,
#: not the land-like brown/teal of plotly's "Earth").
DEPTH_SCALE = (
    (0.0, "#eef7fb"), (0.2, "#c6e3f2"), (0.45, "#85bfe0"), (0.7, "#3f86bf"), (1.0, "#0b2f66"),
)
#: Speed colours of current arrows (light slow, dark red fast: never confused with depth).
SPEED_SCALE = ((0.0, "#fde7c8"), (0.5, "#f08a3c"), (1.0, "#8c1d04"))
#: Nodes per side of the decimated seabed surface of a view.
SEABED_NODES = 60
#: Most mesh triangles drawn (more are thinned by taking every k-th triangle).
MAX_DRAWN_TRIANGLES = 100_000
#: Depths at which a view draws the current (evenly inside the bounds), and arrows per side.
CURRENT_DEPTHS = 3
CURRENT_ARROWS = 9
#: The fastest arrow's length as a fraction of the spacing between arrows.
ARROW_FILL = 0.8
#: Most land cells of a current grid drawn (each one box).
MAX_LAND_BOXES = 5000
OBSTACLE_COLOR = "#7f8fa6"
OBSTACLE_OPACITY = 0.55
#: Where the colour bars sit (paper x) so the seabed's and the current's do not overlap.
DEPTH_BAR_X, SPEED_BAR_X = 1.0, 1.09


def _stem(file: Any, fallback: str) -> str:
    return Path(str(file)).stem if file else fallback


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def current_name(scene: Mapping[str, Any]) -> str:
    """The legend name of a scene mapping's current: ``<file stem> current``, or ``current``."""
    current = scene.get("current")
    if isinstance(current, Mapping) and current.get("file"):
        return f"{_stem(current.get('file'), '')} current".strip()
    return "current"


def seabed_grid(solid: Any, lower: FloatArray, upper: FloatArray, nodes: int = SEABED_NODES
                ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(xs (nodes,), ys (nodes,), z (nodes, nodes))`` of a seabed over the bounds, m, cut at
    the bounds' floor."""
    xs = np.linspace(lower[0], upper[0], nodes)
    ys = np.linspace(lower[1], upper[1], nodes)
    gx, gy = np.meshgrid(xs, ys)
    return xs, ys, np.clip(solid.height(gx, gy), lower[2], None)


def seabed_trace(go: Any, solid: Any, lower: FloatArray, upper: FloatArray, name: str) -> Any:
    """The seabed as a surface coloured by depth (m, positive down) with its colour bar."""
    xs, ys, gz = seabed_grid(solid, lower, upper)
    depth = -gz
    return go.Surface(
        x=xs.astype(np.float32), y=ys.astype(np.float32), z=gz.astype(np.float32),
        surfacecolor=depth.astype(np.float32), colorscale=[list(c) for c in DEPTH_SCALE],
        cmin=0.0, cmax=float(max(np.max(depth), 1e-9)), opacity=0.95, name=name,
        showlegend=True, legendgroup=name, showscale=True,
        colorbar={"title": {"text": "depth (m)"}, "x": DEPTH_BAR_X, "len": 0.45, "y": 0.75,
                  "thickness": 14},
        hovertemplate=f"{_escape(name)}: depth %{{surfacecolor:.2f}} m<extra></extra>",
        contours={"z": {"show": True, "color": "#5d7f99", "width": 1, "usecolormap": False}},
    )


def mesh_trace(go: Any, mesh: Any, name: str) -> Any:
    """One mesh obstacle, named after its file, in the legend."""
    data = mesh.data
    tri = data.triangles[::max(1, data.triangles.shape[0] // MAX_DRAWN_TRIANGLES)]
    v = data.vertices.astype(np.float32)
    return go.Mesh3d(
        x=v[:, 0], y=v[:, 1], z=v[:, 2], i=tri[:, 0].astype(np.int32),
        j=tri[:, 1].astype(np.int32), k=tri[:, 2].astype(np.int32), color=OBSTACLE_COLOR,
        opacity=OBSTACLE_OPACITY, name=name, showlegend=True, legendgroup=name,
        lighting={"ambient": 0.7, "diffuse": 0.6, "specular": 0.1, "roughness": 0.7},
        hovertemplate=f"{_escape(name)} ({_escape(Path(str(mesh.file)).name)})<extra></extra>")


def current_arrows(sc: Any, depths: int = CURRENT_DEPTHS, per_side: int = CURRENT_ARROWS
                   ) -> list[tuple[float, FloatArray, FloatArray]]:
    """``(z, points (m, 3), velocities (m, 3))`` of the scene's current at its first time on a
    ``per_side`` x ``per_side`` grid at ``depths`` levels evenly inside the bounds (land and
    still points left out)."""
    if sc.current is None:
        return []
    lower, upper = np.asarray(sc.bounds_min), np.asarray(sc.bounds_max)
    levels = np.linspace(upper[2], lower[2], depths + 2)[1:-1]
    xs = np.linspace(lower[0], upper[0], per_side + 2)[1:-1]
    ys = np.linspace(lower[1], upper[1], per_side + 2)[1:-1]
    gx, gy = np.meshgrid(xs, ys)
    out = []
    for z in levels:
        points = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)])
        velocity = sc.current.velocity(points, 0.0)
        moving = np.linalg.norm(velocity, axis=1) > 0.0
        if np.any(moving):
            out.append((float(z), points[moving], velocity[moving]))
    return out


def arrow_spacing(sc: Any, per_side: int = CURRENT_ARROWS) -> float:
    """Distance between neighbouring arrows of :func:`current_arrows` (the smaller side), m."""
    extent = np.asarray(sc.bounds_max, dtype=float) - np.asarray(sc.bounds_min, dtype=float)
    return float(min(extent[0], extent[1]) / (per_side + 1))


def land_trace(go: Any, land: Any, lower: FloatArray, upper: FloatArray, name: str) -> Any:
    """The land cells of a current grid inside the bounds, as boxes (None if there are none)."""
    from uuvkit.report.meshes import box_mesh

    boxes = land.boxes_within(lower, upper)[:MAX_LAND_BOXES]
    if not boxes.size:
        return None
    meshes = [box_mesh(lo, hi) for lo, hi in boxes]
    vertices = np.concatenate([m.vertices for m in meshes])
    triangles = np.concatenate([m.triangles + 8 * k for k, m in enumerate(meshes)])
    return go.Mesh3d(
        x=vertices[:, 0], y=vertices[:, 1], z=vertices[:, 2], i=triangles[:, 0],
        j=triangles[:, 1], k=triangles[:, 2], color="#b59b6d", opacity=0.6,
        name=name, showlegend=True, hovertemplate=f"{_escape(name)}<extra></extra>")


def current_traces(go: Any, sc: Any, name: str = "current") -> list[Any]:
    """Cones of the scene's current at a few depths (:func:`current_arrows`), one trace per
    depth, sized in metres against the arrow spacing and coloured by speed (one colour bar).
    The land cells of its grid are a solid, drawn by their view
    (:mod:`uuvkit.report.solid_views`)."""
    traces: list[Any] = []
    arrows = current_arrows(sc)
    if not arrows:
        return traces
    peak = max(float(np.max(np.linalg.norm(v, axis=1))) for _, _, v in arrows)
    # sizemode "raw": a cone is |v| sizeref long in the scene's units (m), so the fastest
    # arrow is ARROW_FILL of the spacing between arrows
    sizeref = ARROW_FILL * arrow_spacing(sc) / peak
    for k, (z, points, velocity) in enumerate(arrows):
        traces.append(go.Cone(
            x=points[:, 0], y=points[:, 1], z=points[:, 2], u=velocity[:, 0], v=velocity[:, 1],
            w=velocity[:, 2], anchor="tail", sizemode="raw", sizeref=sizeref, cmin=0.0,
            cmax=peak, colorscale=[list(c) for c in SPEED_SCALE], showscale=k == 0,
            colorbar={"title": {"text": "current (m/s)"}, "x": SPEED_BAR_X, "len": 0.45,
                      "y": 0.25, "thickness": 14},
            opacity=0.85, name=f"{name} at z = {z:.3g} m", showlegend=True,
            legendgroup=name,
            hovertemplate="current %{u:.3f}, %{v:.3f}, %{w:.3f} m/s<extra></extra>"))
    return traces
