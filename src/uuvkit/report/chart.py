"""The 2-D chart view of a scene: top-down, as a nautical chart.

Seabed depth as filled contours (shallow light, deep dark blue: :data:`layers.DEPTH_SCALE`)
with labelled lines, obstacles' footprints (the convex hull of each connected piece of its
surface, projected on the horizontal), paths coloured by depth (or by any value given, such as
speed) with a colour bar, the current as arrows coloured by speed (with its own colour bar),
start and goal. Axes are east and north in metres at equal scale;
when the scene has an ``[origin]`` each tick also reads its latitude or longitude (WGS 84,
through the scene's local tangent plane).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray
from uuvkit.report.footprint import convex_hull_2d, footprint_trace
from uuvkit.report.solid_views import live_scene, solid_chart_traces
from uuvkit.scene import Scene
from uuvkit.scene.solids import is_solid_entry

#: Colours of a path's depth (or speed) markers: another scale than the seabed's.
PATH_SCALE = "Plasma"
#: Most markers drawn per path.
MAX_PATH_MARKERS = 600


def obstacle_footprint_traces(go: Any, scene: Mapping[str, Any]) -> list[Any]:
    """Footprints of the primitive obstacles, one entry (the solids, such as each mesh's
    footprints under its file's stem, are their kinds' chart traces: ``solid_chart_traces``)."""
    from uuvkit.report.view3d import obstacle_mesh, read_scene

    spec = read_scene(scene)
    hulls = []
    for j, obstacle in enumerate(spec["obstacles"]):
        if is_solid_entry(obstacle):
            continue
        mesh = obstacle_mesh(obstacle, spec["bounds_min"], spec["bounds_max"], f"obstacles[{j}]")
        if mesh is not None:
            hulls.append(convex_hull_2d(mesh.vertices[:, :2]))
    return [footprint_trace(go, hulls, "obstacles")] if hulls else []


def _geo_ticks(scene: Mapping[str, Any], lower: FloatArray, upper: FloatArray
               ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Axis settings of east and north: metres, and latitude/longitude under an origin."""
    x_axis: dict[str, Any] = {"title": {"text": "x (m), east"}}
    y_axis: dict[str, Any] = {"title": {"text": "y (m), north"}}
    origin = scene.get("origin")
    if not isinstance(origin, Mapping):
        return x_axis, y_axis
    from uuvkit.scene.geodesy.frame import LocalFrame

    frame = LocalFrame(latitude=origin["latitude"], longitude=origin["longitude"])
    middle = 0.5 * (lower + upper)
    for axis, k, hemis in ((x_axis, 0, "EW"), (y_axis, 1, "NS")):
        ticks = _nice_ticks(lower[k], upper[k])
        at = [(t, middle[1]) if k == 0 else (middle[0], t) for t in ticks]
        lat, lon, _ = frame.to_geodetic(np.array([a[0] for a in at]), np.array([a[1] for a in at]))
        degrees = lon if k == 0 else lat
        axis.update(tickvals=ticks.tolist(), ticktext=[
            f"{t:g} m<br>{abs(d):.4f}\u00b0{hemis[0] if d >= 0 else hemis[1]}"
            for t, d in zip(ticks, degrees, strict=True)])
        axis["title"]["text"] += " [origin " + (
            f"{frame.latitude:.4f}\u00b0, {frame.longitude:.4f}\u00b0]")
    return x_axis, y_axis


def _nice_ticks(low: float, high: float, count: int = 6) -> FloatArray:
    """About ``count`` round tick values in [low, high]."""
    raw = (high - low) / count
    step = 10 ** np.floor(np.log10(raw))
    step *= min((m for m in (1, 2, 5, 10) if m * step >= raw), default=10)
    return np.arange(np.ceil(low / step) * step, high + 1e-9 * step, step)


def path_trace(go: Any, name: str, xyz: FloatArray, colour: str,
               values: tuple[str, FloatArray] | None, show_scale: bool) -> list[Any]:
    """A path top-down: its line, and markers coloured by depth (or ``values``: (title,
    (n,) per point)), with a colour bar when ``show_scale``."""
    from uuvkit.report.view3d import decimate

    title, per_point = values if values is not None else ("path depth (m)", -xyz[:, 2])
    drawn = decimate(xyz, 2 * MAX_PATH_MARKERS)
    line = go.Scatter(x=drawn[:, 0].astype(np.float32), y=drawn[:, 1].astype(np.float32),
                      mode="lines", line={"color": colour, "width": 2}, name=name,
                      legendgroup=name)
    keep = decimate(np.column_stack([xyz, per_point]), MAX_PATH_MARKERS)
    markers = go.Scatter(
        x=keep[:, 0].astype(np.float32), y=keep[:, 1].astype(np.float32), mode="markers",
        marker={"color": keep[:, 3].astype(np.float32), "colorscale": PATH_SCALE, "size": 5,
                # at least 1 unit of range: a level path is one colour, not noise
                "cmin": float(np.floor(np.min(keep[:, 3]))),
                "cmax": float(max(np.ceil(np.max(keep[:, 3])), np.floor(np.min(keep[:, 3])) + 1)),
                "showscale": show_scale,
                "colorbar": {"title": {"text": title}, "x": 1.09, "len": 0.45, "y": 0.25,
                             "thickness": 14}},
        name=f"{name} ({title})", legendgroup=name, showlegend=False,
        hovertemplate=f"{name}<br>x %{{x:.1f}} m, y %{{y:.1f}} m<br>{title} "
                      "%{marker.color:.2f}<extra></extra>")
    return [line, markers]


#: Arrows along the longer side of the chart's current field (as many per metre across).
CHART_ARROWS = 24


def current_chart_trace(go: Any, sc: Scene | None,
                        paths: Mapping[str, ArrayLike] | None) -> Any:
    """The scene's current as arrows on the chart (None without a current): a grid of
    :data:`CHART_ARROWS` along the longer side, as dense across, at the paths' median depth
    (the middle of the bounds without a path), at the current's first time, pointing
    downstream, coloured by speed with a colour bar (the 3-D view's speed scale). ``sc`` is the
    live scene of :func:`~uuvkit.report.solid_views.live_scene` (None: no current)."""
    if sc is None or sc.current is None:
        return None
    from uuvkit.report.layers import SPEED_SCALE

    lower, upper = np.asarray(sc.bounds_min, float), np.asarray(sc.bounds_max, float)
    depths = [np.asarray(p, float)[:, 2] for p in (paths or {}).values()]
    z = float(np.median(np.concatenate(depths))) if depths else 0.5 * (lower[2] + upper[2])
    # one spacing both ways: CHART_ARROWS along the longer side
    step = float(np.max(upper[:2] - lower[:2])) / (CHART_ARROWS + 1)
    xs, ys = (lower[k] + np.arange(step, upper[k] - lower[k] - 0.5 * step, step)
              for k in (0, 1))
    gx, gy = np.meshgrid(xs, ys)
    points = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)])
    velocity = np.asarray(sc.current.velocity(points, 0.0), dtype=float)
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    moving = speed > 0.0
    if not np.any(moving):
        return None
    # a marker's angle is clockwise from north (up): east is 90 degrees
    angle = np.degrees(np.arctan2(velocity[moving, 0], velocity[moving, 1]))
    return go.Scatter(
        x=points[moving, 0].astype(np.float32), y=points[moving, 1].astype(np.float32),
        mode="markers", name=f"current at z = {z:.3g} m",
        marker={"symbol": "arrow", "angle": angle.astype(np.float32), "size": 13,
                "color": speed[moving].astype(np.float32), "cmin": 0.0,
                "cmax": float(np.max(speed)), "colorscale": [list(c) for c in SPEED_SCALE],
                "line": {"width": 0.5, "color": "#5a3a1a"}, "showscale": True,
                "colorbar": {"title": {"text": "current (m/s)"}, "x": 1.0, "len": 0.45,
                             "y": 0.25, "thickness": 14}},
        customdata=np.column_stack([velocity[moving, :2], speed[moving]]).astype(np.float32),
        hovertemplate="current %{customdata[0]:.3f}, %{customdata[1]:.3f} m/s (speed "
                      "%{customdata[2]:.3f} m/s)<extra></extra>")


def chart_figure(scene: Mapping[str, Any], paths: Mapping[str, ArrayLike] | None = None,
                 *, values: Mapping[str, tuple[str, ArrayLike]] | None = None,
                 highlights: Mapping[str, ArrayLike] | None = None,
                 title: str | None = None) -> Any:
    """A top-down plotly chart of a scene mapping and its paths.

    Parameters
    ----------
    scene
        Scene mapping (``docs/scenes.md``).
    paths
        Name -> (n, 3) positions, m.
    values
        Name of a path -> (title, (n,) values) to colour it by (default its depth, m).
    highlights
        Named point sets (n, 3), m, drawn large (closest approaches).
    title
        Figure title (default: the scene's name, "chart").

    Returns
    -------
    plotly.graph_objects.Figure
    """
    import plotly.graph_objects as go

    from uuvkit.report.colours import assign_colours
    from uuvkit.report.view3d import GOAL_COLOR, HIGHLIGHT_COLOR, START_COLOR, read_scene

    spec = read_scene(scene)
    lower, upper = spec["bounds_min"], spec["bounds_max"]
    # the solids first (a seabed's filled contours must lie under the footprints)
    live = live_scene(scene)  # once: its seabed, meshes and current are read from files
    traces: list[Any] = solid_chart_traces(go, live) + obstacle_footprint_traces(go, scene)
    current = current_chart_trace(go, live, paths)
    if current is not None:
        traces.append(current)
    colours = assign_colours(str(n) for n in paths or {})
    for k, (name, polyline) in enumerate((paths or {}).items()):
        xyz = np.asarray(polyline, dtype=float)
        given = (values or {}).get(name)
        traces += path_trace(go, str(name), xyz, colours[str(name)],
                             None if given is None else (given[0], np.asarray(given[1], float)),
                             show_scale=k == 0)
    for label, cloud in (highlights or {}).items():
        xyz = np.asarray(cloud, dtype=float).reshape(-1, 3)
        traces.append(go.Scatter(x=xyz[:, 0], y=xyz[:, 1], mode="markers", name=label,
                                 marker={"color": HIGHLIGHT_COLOR, "size": 14, "symbol": "x"}))
    for label, point, colour, symbol in (("start", spec["start"], START_COLOR, "circle"),
                                         ("goal", spec["goal"], GOAL_COLOR, "diamond")):
        traces.append(go.Scatter(x=[point[0]], y=[point[1]], mode="markers", name=label,
                                 marker={"color": colour, "size": 11, "symbol": symbol}))
    x_axis, y_axis = _geo_ticks(scene, lower, upper)
    figure = go.Figure(traces)
    figure.update_layout(
        title={"text": title or f"{spec['name']}: chart (top-down)", "x": 0.5,
               "font": {"size": 15}},
        xaxis={**x_axis, "range": [lower[0], upper[0]], "constrain": "domain"},
        yaxis={**y_axis, "range": [lower[1], upper[1]], "scaleanchor": "x", "scaleratio": 1},
        legend={"x": 0.0, "y": -0.12, "orientation": "h"}, height=640, template="none",
        margin={"l": 90, "r": 40, "t": 40, "b": 90}, plot_bgcolor="#ffffff")
    return figure
