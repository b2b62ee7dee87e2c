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
from uuvkit.report.meshes import DEFAULT_SEGMENTS, TriangleMesh
from uuvkit.report.obstacle_views import OBSTACLE_VIEWS

#: Most vertices drawn per polyline; longer ones are thinned evenly (ends kept). A 100 Hz
#: trajectory of 60 s has 6000 samples, more than a screen shows, and each costs page size.
MAX_POLYLINE_POINTS = 4000
#: Opacity of obstacle surfaces: solid enough to read as objects, clear enough to show a
#: path behind or through them (the env-3 hole).
OBSTACLE_OPACITY = 0.55
OBSTACLE_COLOR = "#7f8fa6"
#: Where the camera starts (plotly's units of the scene box): from the -x, -y, +z side, so that
#: x grows from left to right and start (small x) sits on the left, as in the paper's figures.
CAMERA_EYE = (-1.0, -1.6, 0.8)
#: Colours of paths and trajectories in turn (plotly's default qualitative set).
PALETTE = (
    "#636efa", "#ef553b", "#00cc96", "#ab63fa", "#ffa15a",
    "#19d3f3", "#ff6692", "#b6e880", "#ff97ff", "#fecb52",
)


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

    Returns
    -------
    plotly.graph_objects.Figure
    """
    import plotly.graph_objects as go

    spec = read_scene(scene)
    traces: list[Any] = [_bounds_trace(go, spec["bounds_min"], spec["bounds_max"])]
    first_obstacle = True
    for j, obstacle in enumerate(spec["obstacles"]):
        if isinstance(obstacle, Mapping) and obstacle.get("type") == "mesh":
            continue  # drawn from the file by _solid_traces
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
    traces.extend(_solid_traces(go, scene))
    colour = iter(PALETTE * 100)
    for group, dash, named in (("path", "solid", paths), ("trajectory", "dash", trajectories)):
        for name, polyline in (named or {}).items():
            xyz = decimate(fields.points(_as_list(polyline), f"{group} {name!r}",
                                         InvalidInputError, 2))
            traces.append(
                go.Scatter3d(
                    x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines", name=str(name),
                    line={"color": next(colour), "width": 5, "dash": dash},
                    hovertemplate=(
                        f"{group} {_escape(str(name))}<br>x = %{{x:.3f}} m<br>y = %{{y:.3f}} m"
                        "<br>z = %{z:.3f} m<extra></extra>"
                    ),
                )
            )
    for name, cloud in (points or {}).items():
        xyz = fields.points(_as_list(cloud), f"points {name!r}", InvalidInputError, 1)
        traces.append(_marker_trace(go, xyz, str(name), "#444444", "circle-open", 4))
    traces.append(_marker_trace(go, spec["start"][None], "start", "#2ca02c", "circle", 7))
    traces.append(_marker_trace(go, spec["goal"][None], "goal", "#d62728", "diamond", 7))
    axis_style = {"showbackground": True, "backgroundcolor": "#f4f6fa", "gridcolor": "#d5dae3"}
    figure = go.Figure(traces)
    figure.update_layout(
        title={"text": _escape(title if title is not None else spec["name"])},
        scene={
            "aspectmode": "data",
            "camera": {"eye": dict(zip("xyz", CAMERA_EYE, strict=True))},
            "xaxis": {"title": {"text": "x (m)"}, **axis_style},
            "yaxis": {"title": {"text": "y (m)"}, **axis_style},
            "zaxis": {"title": {"text": "z (m), up"}, **axis_style},
        },
        legend={"itemsizing": "constant"},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        height=620,
    )
    return figure


#: Nodes per side of the decimated seabed surface of a view.
SEABED_NODES = 80
#: Most mesh triangles drawn (more are thinned by taking every k-th triangle).
MAX_DRAWN_TRIANGLES = 100_000


def _solid_traces(go: Any, scene: Mapping[str, Any]) -> list[Any]:
    """The seabed (a decimated surface over the bounds) and the mesh obstacles of a scene."""
    has_mesh = any(isinstance(o, Mapping) and o.get("type") == "mesh"
                   for o in scene.get("obstacles", []) or [])
    if "terrain" not in scene and not has_mesh and "current" not in scene:
        return []
    from uuvkit.scene import scene_from_mapping

    sc = scene_from_mapping(scene)
    traces: list[Any] = current_traces(go, sc)
    for solid in sc.solids:
        if hasattr(solid, "height"):
            xs = np.linspace(sc.bounds_min[0], sc.bounds_max[0], SEABED_NODES)
            ys = np.linspace(sc.bounds_min[1], sc.bounds_max[1], SEABED_NODES)
            gx, gy = np.meshgrid(xs, ys)
            gz = np.clip(solid.height(gx, gy), sc.bounds_min[2], None)
            traces.append(go.Surface(x=xs, y=ys, z=gz, colorscale="Earth", showscale=False,
                                     opacity=0.9, name="seabed",
                                     hovertemplate="seabed %{z:.2f} m<extra></extra>"))
    for j, mesh in enumerate(sc.meshes):
        data = mesh.data
        tri = data.triangles[::max(1, data.triangles.shape[0] // MAX_DRAWN_TRIANGLES)]
        traces.append(go.Mesh3d(
            x=data.vertices[:, 0], y=data.vertices[:, 1], z=data.vertices[:, 2],
            i=tri[:, 0], j=tri[:, 1], k=tri[:, 2], color=OBSTACLE_COLOR,
            opacity=OBSTACLE_OPACITY, name=f"mesh {j + 1}",
            hovertemplate=f"mesh {j + 1}: {_escape(mesh.file)}<extra></extra>"))
    return traces


#: Depths at which a view draws the current (evenly inside the bounds), and arrows per side.
CURRENT_DEPTHS = 3
CURRENT_ARROWS = 9
#: Most land cells of a current grid drawn (each one box).
MAX_LAND_BOXES = 5000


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


def current_traces(go: Any, sc: Any) -> list[Any]:
    """Cones of the scene's current at a few depths (:func:`current_arrows`), one trace each,
    and the land cells of its grid inside the bounds (boxes)."""
    traces = []
    peak = sc.current.max_speed if sc.current is not None else 0.0
    land = next((solid for solid in sc.solids if hasattr(solid, "boxes_within")), None)
    if land is not None:
        from uuvkit.report.meshes import box_mesh

        boxes = land.boxes_within(sc.bounds_min, sc.bounds_max)[:MAX_LAND_BOXES]
        if boxes.size:
            meshes = [box_mesh(lo, hi) for lo, hi in boxes]
            vertices = np.concatenate([m.vertices for m in meshes])
            triangles = np.concatenate([m.triangles + 8 * k for k, m in enumerate(meshes)])
            traces.append(go.Mesh3d(
                x=vertices[:, 0], y=vertices[:, 1], z=vertices[:, 2], i=triangles[:, 0],
                j=triangles[:, 1], k=triangles[:, 2], color="#b59b6d", opacity=0.6,
                name="land (current grid)", showlegend=True,
                hovertemplate="land of the current grid<extra></extra>"))
    for z, points, velocity in current_arrows(sc):
        traces.append(go.Cone(
            x=points[:, 0], y=points[:, 1], z=points[:, 2], u=velocity[:, 0], v=velocity[:, 1],
            w=velocity[:, 2], anchor="tail", sizemode="scaled", sizeref=0.6, cmin=0.0,
            cmax=peak or 1.0, colorscale="Blues", showscale=False, opacity=0.7,
            name=f"current at z = {z:.3g} m", showlegend=True,
            hovertemplate="current %{u:.3f}, %{v:.3f}, %{w:.3f} m/s<extra></extra>"))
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
