"""How each solid kind is drawn, looked up by its kind (``source.solid_kind``).

One :class:`SolidView` per kind of :data:`uuvkit.scene.solids.SOLIDS` that a scene holds as a
source (the seabed, meshes, the land of a current grid): its traces in the interactive 3-D
view, and optionally its drawing in the static figure and in the top-down chart. The views
look the kind up in :data:`SOLID_VIEWS` instead of switching on it, so a new solid kind is one
drawing and one :func:`register_solid_view` line. A registered solid kind without a view of its
own is drawn by :data:`LEVEL_SET_VIEW` (the zero level set of its distance field), so the one
registry line that makes it a solid also makes it visible; a kind that is not a solid at all
raises :class:`~uuvkit.errors.UnknownKindError` naming the known ones. Every legend entry carries a
real name: the stem of the file the solid came from (``harbour-seabed``, ``pier``).

plotly (``go``) and matplotlib (``ax``) are passed in by the callers, which import them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.registry import Registry
from uuvkit.report.footprint import footprint_trace, footprints
from uuvkit.report.layers import (
    DEPTH_SCALE,
    OBSTACLE_COLOR,
    current_name,
    current_traces,
    land_trace,
    mesh_trace,
    seabed_grid,
    seabed_trace,
)
from uuvkit.scene import Scene
from uuvkit.scene.solids import SOLIDS, is_solid_entry, scene_tables
from uuvkit.scene.tables import SolidSource

#: Nodes per side of the seabed drawn in a static figure, and most mesh triangles drawn.
FIGURE_SEABED_NODES = 30
FIGURE_MAX_TRIANGLES = 6000
#: Nodes per side of the grid on which a kind without a view of its own is sampled (24^3 =
#: 13,824 distance evaluations: a few ms, and cells of 1/23 of the bounds).
LEVEL_SET_NODES = 24

#: (go or ax, source, its field, bounds_min (3,), bounds_max (3,)) -> plotly traces.
Traces = Callable[[Any, Any, Any, FloatArray, FloatArray], list[Any]]
#: (ax, source, its field, bounds_min, bounds_max) -> None: draws on a matplotlib 3-D axis.
Drawing = Callable[[Any, Any, Any, FloatArray, FloatArray], None]


@dataclass(frozen=True, kw_only=True)
class SolidView:
    """The drawings of one solid kind.

    Attributes
    ----------
    traces
        Its plotly 3-D traces (the interactive view).
    figure
        Its drawing on the static figure's matplotlib 3-D axis (None: left out there).
    chart
        Its plotly 2-D traces in the top-down chart (None: left out there).
    """

    traces: Traces
    figure: Drawing | None = None
    chart: Traces | None = None


#: Solid kind (``source.solid_kind``) -> its drawings.
SOLID_VIEWS: Registry[SolidView] = Registry("solid kind with a view")


def register_solid_view(name: str, view: SolidView, *, replace: bool = False) -> SolidView:
    """Add the view of the solid kind ``name``."""
    return SOLID_VIEWS.register(name, view, replace=replace)


def _stem(source: Any) -> str:
    """The legend name of a file's solid: the file's stem."""
    return Path(str(source.file)).stem


def _terrain_traces(go: Any, source: Any, solid: Any, lower: FloatArray,
                    upper: FloatArray) -> list[Any]:
    return [seabed_trace(go, solid, lower, upper, _stem(source))]


def _terrain_figure(ax: Any, source: Any, solid: Any, lower: FloatArray,
                    upper: FloatArray) -> None:
    """The seabed as a surface in chart-like depth colours."""
    from matplotlib.colors import LinearSegmentedColormap

    depth_map = LinearSegmentedColormap.from_list("depth", [c for _, c in DEPTH_SCALE])
    xs, ys, gz = seabed_grid(solid, lower, upper, FIGURE_SEABED_NODES)
    gx, gy = np.meshgrid(xs, ys)
    depth = -gz
    colours = depth_map(depth / max(float(np.max(depth)), 1e-9))
    ax.plot_surface(gx, gy, gz, facecolors=colours, linewidth=0, alpha=0.8, shade=False,
                    label=_stem(source))


def _terrain_chart(go: Any, source: Any, solid: Any, lower: FloatArray,
                   upper: FloatArray) -> list[Any]:
    """Depth contours of the seabed, labelled, with a colour bar."""
    xs, ys, gz = seabed_grid(solid, lower, upper)
    return [go.Contour(
        x=xs.astype(np.float32), y=ys.astype(np.float32), z=(-gz).astype(np.float32),
        colorscale=[list(c) for c in DEPTH_SCALE], name=_stem(source), showlegend=True,
        contours={"showlabels": True, "labelfont": {"size": 10, "color": "#1f2430"}},
        line={"width": 0.6, "color": "#5d7f99"}, opacity=0.9,
        colorbar={"title": {"text": "depth (m)"}, "x": 1.0, "len": 0.45, "y": 0.75,
                  "thickness": 14},
        hovertemplate="depth %{z:.2f} m<extra></extra>")]


def _mesh_traces(go: Any, source: Any, solid: Any, lower: FloatArray,
                 upper: FloatArray) -> list[Any]:
    return [mesh_trace(go, source, _stem(source))]


def _mesh_figure(ax: Any, source: Any, solid: Any, lower: FloatArray,
                 upper: FloatArray) -> None:
    """The mesh's triangles (thinned to :data:`FIGURE_MAX_TRIANGLES`)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    data = source.data
    tri = data.triangles[::max(1, data.triangles.shape[0] // FIGURE_MAX_TRIANGLES)]
    ax.add_collection3d(Poly3DCollection(data.vertices[tri], facecolor=OBSTACLE_COLOR,
                                         edgecolor="none", alpha=0.7, label=_stem(source)))


def _mesh_chart(go: Any, source: Any, solid: Any, lower: FloatArray,
                upper: FloatArray) -> list[Any]:
    """One footprint per connected piece of the mesh."""
    return [footprint_trace(go, footprints(source.data.vertices, source.data.triangles),
                            _stem(source))]


def _land_traces(go: Any, source: Any, solid: Any, lower: FloatArray,
                 upper: FloatArray) -> list[Any]:
    trace = land_trace(go, solid, lower, upper, "land (current grid)")
    return [] if trace is None else [trace]


def _level_set_traces(go: Any, source: Any, solid: Any, lower: FloatArray,
                      upper: FloatArray) -> list[Any]:
    """A solid kind without a drawing of its own: the zero level set of its signed distance,
    sampled on a :data:`LEVEL_SET_NODES`^3 grid over the bounds (plotly's isosurface draws it
    by marching cubes); nothing when no node lies inside the solid."""
    axes = [np.linspace(lo, hi, LEVEL_SET_NODES) for lo, hi in zip(lower, upper, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    values = np.asarray(solid.signed_distance(grid), dtype=np.float64)
    if not np.any(values <= 0.0):
        return []
    return [go.Isosurface(
        x=grid[..., 0].ravel(), y=grid[..., 1].ravel(), z=grid[..., 2].ravel(),
        value=values.ravel(), isomin=0.0, isomax=0.0, surface_count=1, opacity=0.6,
        caps={"x_show": False, "y_show": False, "z_show": False}, showscale=False,
        colorscale=[[0.0, OBSTACLE_COLOR], [1.0, OBSTACLE_COLOR]], name=source.label,
        showlegend=True, hovertemplate=f"{source.label}<extra></extra>")]


#: The view of a solid kind that registered none: its level set in the 3-D view only.
LEVEL_SET_VIEW = SolidView(traces=_level_set_traces)

register_solid_view("terrain", SolidView(traces=_terrain_traces, figure=_terrain_figure,
                                         chart=_terrain_chart))
register_solid_view("mesh", SolidView(traces=_mesh_traces, figure=_mesh_figure,
                                      chart=_mesh_chart))
register_solid_view("land", SolidView(traces=_land_traces))


def solid_view(source: SolidSource) -> SolidView:
    """The view of a source's kind: its registered one, else :data:`LEVEL_SET_VIEW` for a
    registered solid kind (an ``UnknownKindError`` for a kind that is not a solid)."""
    kind = source.solid_kind
    if kind in SOLID_VIEWS:
        return SOLID_VIEWS.get(kind)
    SOLIDS.get(kind)  # raises for a kind that is no solid
    return LEVEL_SET_VIEW


def live_scene(scene: Mapping[str, Any]) -> Scene | None:
    """The live scene of a mapping that names a solid or a current (their data come from
    files), else None: a scene of primitives alone is drawn from the mapping."""
    tables = [t.key for t in scene_tables() if not t.in_obstacles]
    entries = scene.get("obstacles", []) or []
    if "current" not in scene and not any(k in scene for k in tables) \
            and not any(is_solid_entry(o) for o in entries):
        return None
    from uuvkit.scene import scene_from_mapping

    return scene_from_mapping(scene)


def _parts(sc: Scene | None
           ) -> list[tuple[SolidView, SolidSource, Any, FloatArray, FloatArray]]:
    """(view, source, field, bounds_min, bounds_max) of each solid of a live scene."""
    if sc is None:
        return []
    lower, upper = np.asarray(sc.bounds_min), np.asarray(sc.bounds_max)
    return [(solid_view(source), source, solid, lower, upper)
            for source, solid in sc.solid_parts()]


def file_layer_traces(go: Any, scene: Mapping[str, Any]) -> list[Any]:
    """Every solid of a scene mapping (seabed, meshes, land, new kinds) by its kind's view,
    then the current's arrows."""
    sc = live_scene(scene)
    if sc is None:
        return []
    traces: list[Any] = []
    for view, source, solid, lower, upper in _parts(sc):
        traces += view.traces(go, source, solid, lower, upper)
    return traces + current_traces(go, sc, current_name(scene))


def draw_solids(ax: Any, scene: Mapping[str, Any]) -> None:
    """Every solid of a scene mapping whose kind draws on the static figure."""
    for view, source, solid, lower, upper in _parts(live_scene(scene)):
        if view.figure is not None:
            view.figure(ax, source, solid, lower, upper)


def solid_chart_traces(go: Any, sc: Scene | None) -> list[Any]:
    """The chart traces of every solid of a live scene (:func:`live_scene`; None: a scene of
    primitives alone, no solids) whose kind is on the chart."""
    traces: list[Any] = []
    for view, source, solid, lower, upper in _parts(sc):
        if view.chart is not None:
            traces += view.chart(go, source, solid, lower, upper)
    return traces
