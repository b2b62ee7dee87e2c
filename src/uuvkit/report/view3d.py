"""Interactive 3-D views (plotly) of a scene with its planned paths and travelled trajectories.

The scene comes as a mapping in the scene file schema (``docs/scenes.md``; what
``uuvkit.scene.scene_to_mapping(scene)`` returns and ``path.json`` holds), so a view can be drawn
from a result file alone. Obstacles are solid, semi-transparent surfaces (an infinite cylinder
is drawn over the stretch of its axis inside the scene bounds); start and goal are markers;
paths are solid lines, trajectories dashed; the bounds are a thin wire box. Hovering shows each
object's numbers; the axes keep true proportions (``aspectmode="data"``).

plotly is imported when a figure is made, not when this module is imported.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, SceneError
from uuvkit.report import fields
from uuvkit.report.camera import aspect_ratio, auto_exaggeration, camera, exaggeration_menu
from uuvkit.report.colours import assign_colours
from uuvkit.report.layers import (  # noqa: F401 - the names this module always offered
    CURRENT_ARROWS,
    CURRENT_DEPTHS,
    MAX_DRAWN_TRIANGLES,
    MAX_LAND_BOXES,
    SEABED_NODES,
    current_arrows,
    current_traces,
)
from uuvkit.report.meshes import DEFAULT_SEGMENTS, TriangleMesh
from uuvkit.report.obstacle_views import OBSTACLE_VIEWS
from uuvkit.report.solid_views import file_layer_traces
from uuvkit.scene.solids import is_solid_entry

#: Most vertices drawn per polyline; longer ones are thinned evenly (ends kept). A 100 Hz
#: trajectory of 60 s has 6000 samples, more than a screen shows, and each costs page size.
MAX_POLYLINE_POINTS = 1200
#: Opacity of obstacle surfaces: solid enough to read as objects, clear enough to show a
#: path behind or through them (the env-3 hole).
OBSTACLE_OPACITY = 0.55
OBSTACLE_COLOR = "#7f8fa6"


def decimate(points: ArrayLike, max_points: int = MAX_POLYLINE_POINTS) -> FloatArray:
    """Every k-th row of ``points`` (n, 3) so that at most ``max_points`` remain; ends kept."""
    p = np.asarray(points, dtype=float)
    if max_points < 2:
        raise InvalidInputError(f"must be >= 2, got {max_points}", field="max_points")
    if len(p) <= max_points:
        return p
    step = -(-(len(p) - 1) // (max_points - 1))  # ceil: (n - 1) / step + 1 <= max_points
    keep = np.arange(0, len(p), step)
    if keep[-1] != len(p) - 1:
        keep = np.append(keep[:-1] if len(keep) == max_points else keep, len(p) - 1)
    return p[keep]


def obstacle_mesh(
    obstacle: Mapping[str, Any],
    bounds_min: ArrayLike,
    bounds_max: ArrayLike,
    field: str = "obstacle",
    segments: int = DEFAULT_SEGMENTS,
) -> TriangleMesh | None:
    """The closed surface of one obstacle mapping; ``None`` if nothing of it is in the bounds.

    Only an infinite cylinder whose axis misses the bounds box gives ``None``; every other
    obstacle is drawn whole, even where it reaches outside the bounds. The drawing is the
    type's :class:`~uuvkit.report.obstacle_views.ObstacleView`.
    """
    kind = fields.require(obstacle, "type", f"{field}.type", SceneError)

    def get(key: str) -> Any:
        return fields.require(obstacle, key, f"{field}.{key}", SceneError)

    view = OBSTACLE_VIEWS.get(kind, field=f"{field}.type")
    return view.mesh(obstacle, get, bounds_min, bounds_max, field, segments)


def obstacle_label(obstacle: Mapping[str, Any]) -> str:
    """One-line description of an (already checked) obstacle mapping, for hover text."""
    return OBSTACLE_VIEWS.get(obstacle["type"]).label(obstacle)


def read_scene(scene: Mapping[str, Any]) -> dict[str, Any]:
    """Check the fields a view needs; return name, start, goal, bounds_min/max, obstacles.

    Raises :class:`uuvkit.errors.SceneError` naming the field (``bounds.min[2]``).
    """
    err = SceneError
    if not isinstance(scene, Mapping):
        raise err(f"must be an object, got {fields.describe(scene)}", field=None)
    bounds = fields.require(scene, "bounds", "bounds", err)
    lower = fields.vector3(fields.require(bounds, "min", "bounds.min", err), "bounds.min", err)
    upper = fields.vector3(fields.require(bounds, "max", "bounds.max", err), "bounds.max", err)
    if not np.all(upper > lower):
        raise err("must be > bounds.min in every coordinate", field="bounds.max")
    obstacles = scene.get("obstacles", [])
    if not isinstance(obstacles, list | tuple):
        raise err(f"must be a list, got {fields.describe(obstacles)}", field="obstacles")
    name = scene.get("name", "scene")
    return {
        "name": name if isinstance(name, str) else "scene",
        "start": fields.vector3(fields.require(scene, "start", "start", err), "start", err),
        "goal": fields.vector3(fields.require(scene, "goal", "goal", err), "goal", err),
        "bounds_min": lower,
        "bounds_max": upper,
        "obstacles": tuple(obstacles),
    }


def scene_figure(
    scene: Mapping[str, Any],
    paths: Mapping[str, ArrayLike] | None = None,
    trajectories: Mapping[str, ArrayLike] | None = None,
    points: Mapping[str, ArrayLike] | None = None,
    *,
    title: str | None = None,
    segments: int = DEFAULT_SEGMENTS,
    exaggeration: int | None = None,
    highlights: Mapping[str, ArrayLike] | None = None,
) -> Any:
    """A plotly figure of a scene, its paths and trajectories.

    Parameters
    ----------
    scene
        Scene mapping (schema of ``docs/scenes.md``): ``start``, ``goal``, ``bounds.min/max``,
        ``obstacles``; positions in m.
    paths
        Planned paths by name, each (n, 3) positions, m; drawn as solid lines.
    trajectories
        Travelled trajectories by name, each (n, 3), m; drawn as dashed lines.
    points
        Named point sets (n, 3), m, drawn as markers (e.g. spline control points).
    title
        Figure title; the scene's name by default.
    segments
        Facets around the axis of round obstacles.
    exaggeration
        Vertical exaggeration the view opens with (None: :func:`~uuvkit.report.camera.
        auto_exaggeration` of the bounds); buttons on the view change it.
    highlights
        Named point sets (n, 3), m, drawn large (closest approaches): visible at any scale.

    Returns
    -------
    plotly.graph_objects.Figure
    """
    import plotly.graph_objects as go

    spec = read_scene(scene)
    traces: list[Any] = [_bounds_trace(go, spec["bounds_min"], spec["bounds_max"])]
    traces.extend(obstacle_traces(go, spec, segments))
    traces.extend(file_layer_traces(go, scene))
    traces.extend(line_traces(go, paths, trajectories))
    for name, cloud in (points or {}).items():
        xyz = fields.points(_as_list(cloud), f"points {name!r}", InvalidInputError, 1)
        traces.append(_marker_trace(go, xyz, str(name), "#444444", "circle-open", 4))
    for name, cloud in (highlights or {}).items():
        xyz = fields.points(_as_list(cloud), f"highlights {name!r}", InvalidInputError, 1)
        traces.append(_marker_trace(go, xyz, str(name), HIGHLIGHT_COLOR, "x", 9))
    traces.append(_marker_trace(go, spec["start"][None], "start", START_COLOR, "circle", 7))
    traces.append(_marker_trace(go, spec["goal"][None], "goal", GOAL_COLOR, "diamond", 7))
    lower, upper = spec["bounds_min"], spec["bounds_max"]
    factor = auto_exaggeration(lower, upper) if exaggeration is None else int(exaggeration)
    axis_style = {"showbackground": True, "backgroundcolor": "#f4f6fa", "gridcolor": "#d5dae3"}
    figure = go.Figure(traces)
    z_title = "z (m), up" + (f" (depth \u00d7{factor})" if factor != 1 else "")
    figure.update_layout(
        title={"text": _escape(title if title is not None else spec["name"]), "x": 0.5,
               "font": {"size": 15}},
        scene={
            "aspectmode": "manual",
            "aspectratio": aspect_ratio(lower, upper, factor),
            "camera": camera(),
            # the bounds, not what is drawn (a cone at the edge), set the box
            "xaxis": {"title": {"text": "x (m), east"}, "range": [lower[0], upper[0]],
                      **axis_style},
            "yaxis": {"title": {"text": "y (m), north"}, "range": [lower[1], upper[1]],
                      **axis_style},
            "zaxis": {"title": {"text": z_title}, "range": [lower[2], upper[2]], **axis_style},
        },
        updatemenus=exaggeration_menu(lower, upper, factor),
        legend={"itemsizing": "constant", "x": 0.0, "y": 0.94, "xanchor": "left",
                "bgcolor": "rgba(255,255,255,0.7)"},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        height=620, template="none",
    )
    return figure


#: Colours of the start and goal markers: in no palette, so a screenshot finds them.
START_COLOR = "#2ca02c"
GOAL_COLOR = "#d62728"
HIGHLIGHT_COLOR = "#ff00aa"


def obstacle_traces(go: Any, spec: Mapping[str, Any], segments: int = DEFAULT_SEGMENTS
                    ) -> list[Any]:
    """The primitive obstacles (not solids such as mesh files) as closed surfaces, one legend
    entry."""
    traces: list[Any] = []
    first_obstacle = True
    for j, obstacle in enumerate(spec["obstacles"]):
        if is_solid_entry(obstacle):
            continue  # drawn by its kind's view (report.solid_views)
        mesh = obstacle_mesh(
            obstacle, spec["bounds_min"], spec["bounds_max"], f"obstacles[{j}]", segments
        )
        if mesh is None:
            continue
        label = obstacle_label(obstacle)
        traces.append(
            go.Mesh3d(
                x=mesh.vertices[:, 0], y=mesh.vertices[:, 1], z=mesh.vertices[:, 2],
                i=mesh.triangles[:, 0], j=mesh.triangles[:, 1], k=mesh.triangles[:, 2],
                color=OBSTACLE_COLOR, opacity=OBSTACLE_OPACITY, flatshading=False,
                lighting={"ambient": 0.8, "diffuse": 0.5, "specular": 0.1, "roughness": 0.7},
                name="obstacles", legendgroup="obstacles", showlegend=first_obstacle,
                hovertemplate=f"obstacle {j + 1}: {label}<extra></extra>",
            )
        )
        first_obstacle = False
    return traces


def line_traces(go: Any, paths: Mapping[str, ArrayLike] | None,
                trajectories: Mapping[str, ArrayLike] | None) -> list[Any]:
    """Paths (solid) and trajectories (dashed), one named trace each, in the colours of
    :func:`uuvkit.report.colours.assign_colours`."""
    traces: list[Any] = []
    colours = assign_colours(str(n) for group in (paths, trajectories) for n in group or {})
    for group, dash, named in (("path", "solid", paths), ("trajectory", "dash", trajectories)):
        for name, polyline in (named or {}).items():
            xyz = decimate(fields.points(_as_list(polyline), f"{group} {name!r}",
                                         InvalidInputError, 2)).astype(np.float32)
            traces.append(
                go.Scatter3d(
                    x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines", name=str(name),
                    line={"color": colours[str(name)], "width": 5, "dash": dash},
                    hovertemplate=(
                        f"{group} {_escape(str(name))}<br>x = %{{x:.3f}} m<br>y = %{{y:.3f}} m"
                        "<br>z = %{z:.3f} m<extra></extra>"
                    ),
                )
            )
    return traces


def _as_list(value: ArrayLike) -> Any:
    """Arrays become nested lists so that one reader checks shape and finiteness of both."""
    return value.tolist() if isinstance(value, np.ndarray) else value


def _escape(text: str) -> str:
    """Plotly renders a subset of HTML in names and templates: show user text literally."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _marker_trace(go: Any, xyz: FloatArray, name: str, color: str, symbol: str, size: int) -> Any:
    return go.Scatter3d(
        x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="markers", name=name,
        marker={"color": color, "symbol": symbol, "size": size},
        hovertemplate=(
            f"{_escape(name)}<br>x = %{{x:.3f}} m<br>y = %{{y:.3f}} m<br>z = %{{z:.3f}} m"
            "<extra></extra>"
        ),
    )


def _bounds_trace(go: Any, lower: FloatArray, upper: FloatArray) -> Any:
    """The 12 edges of the bounds box as one broken line (``None`` between edges)."""
    corners = np.array([np.where([(k >> b) & 1 for b in range(3)], upper, lower) for k in range(8)])
    xyz: list[Any] = []
    for a in range(8):
        for bit in range(3):
            b = a | (1 << bit)
            if b != a:
                xyz += [corners[a].tolist(), corners[b].tolist(), [None, None, None]]
    x, y, z = (list(col) for col in zip(*xyz, strict=True))
    return go.Scatter3d(
        x=x, y=y, z=z, mode="lines", name="bounds", hoverinfo="skip",
        line={"color": "#9aa3b2", "width": 1},
    )
