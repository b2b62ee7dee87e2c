"""Time plots of closed-loop runs (plotly, 2-D): position error, attitude, thrust per thruster.

Every controller of a run is one trace per plot, in one legend group (clicking its name hides
it everywhere), in the colour it has in the 3-D view. Thrust plots draw each thruster's limits
as dashed lines and mark the samples where some thruster sat at a limit (saturation) with
crosses on the limit.

The series are the ``series`` of ``track.json`` (:func:`uuvkit.simulation.result.run_series`):
``t_s``, ``position_error_m``, ``attitude_rad``, ``attitude_d_rad``, ``thrust_N``,
``saturated``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray

#: Most samples a time plot draws per trace (the page's size; a screen is ~1400 px wide).
MAX_PLOT_SAMPLES = 500
ATTITUDE_NAMES = ("roll", "pitch", "yaw")


def _every(n: int, most: int = MAX_PLOT_SAMPLES) -> Any:
    return np.arange(0, n, max(1, -(-n // most)))


def _f32(values: Any) -> FloatArray:
    return np.asarray(values, dtype=np.float32)


def error_attitude_figure(series: Mapping[str, Mapping[str, Any]], colours: Sequence[str],
                          title: str) -> Any:
    """Position error (cm) and roll, pitch, yaw (degrees; desired dotted) against time."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    figure = make_subplots(rows=4, cols=1, shared_xaxes=True, vertical_spacing=0.04,
                           subplot_titles=("position error (cm)", "roll (deg)", "pitch (deg)",
                                           "yaw (deg)"))
    for k, (name, run) in enumerate(series.items()):
        colour = colours[k % len(colours)]
        keep = _every(len(run["t_s"]))
        t = _f32(run["t_s"])[keep]
        figure.add_trace(go.Scatter(
            x=t, y=_f32(np.asarray(run["position_error_m"])[keep] * 100.0), mode="lines",
            name=name, legendgroup=name, line={"color": colour, "width": 1.5},
            hovertemplate=f"{name}: %{{y:.2f}} cm at %{{x:.1f}} s<extra></extra>"), row=1, col=1)
        attitude = np.degrees(np.asarray(run["attitude_rad"], dtype=float)[keep])
        desired = np.degrees(np.asarray(run["attitude_d_rad"], dtype=float)[keep])
        for j, axis in enumerate(ATTITUDE_NAMES):
            figure.add_trace(go.Scatter(
                x=t, y=_f32(attitude[:, j]), mode="lines", name=name, legendgroup=name,
                showlegend=False, line={"color": colour, "width": 1.5},
                hovertemplate=f"{name} {axis}: %{{y:.2f}} deg<extra></extra>"), row=2 + j, col=1)
            if k == 0:
                figure.add_trace(go.Scatter(
                    x=t, y=_f32(desired[:, j]), mode="lines", name="desired",
                    legendgroup="desired", showlegend=j == 0,
                    line={"color": "#222222", "width": 1, "dash": "dot"}), row=2 + j, col=1)
    figure.update_xaxes(title_text="t (s)", row=4, col=1)
    figure.update_layout(title={"text": title, "x": 0.5, "font": {"size": 15}}, height=820,
                         template="none", margin={"l": 60, "r": 20, "t": 70, "b": 50},
                         legend={"orientation": "h", "y": 1.06, "x": 0.0})
    return figure


def thrust_figure(series: Mapping[str, Mapping[str, Any]], colours: Sequence[str],
                  limits: tuple[Sequence[float], Sequence[float]] | None,
                  names: Sequence[str], title: str) -> Any:
    """Thrust of each thruster (N) against time, its limits dashed, saturation marked."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    count = len(np.asarray(next(iter(series.values()))["thrust_N"])[0])
    labels = [names[i] if i < len(names) else f"thruster {i + 1}" for i in range(count)]
    rows = -(-count // 2)
    figure = make_subplots(rows=rows, cols=2, shared_xaxes=True, vertical_spacing=0.07,
                           subplot_titles=[f"{label} (N)" for label in labels])
    for i in range(count):
        row, col = 1 + i // 2, 1 + i % 2
        for k, (name, run) in enumerate(series.items()):
            keep = _every(len(run["t_s"]))
            t = _f32(run["t_s"])[keep]
            thrust = np.asarray(run["thrust_N"], dtype=float)[keep, i]
            figure.add_trace(go.Scatter(
                x=t, y=_f32(thrust), mode="lines", name=name, legendgroup=name,
                showlegend=i == 0, line={"color": colours[k % len(colours)], "width": 1.2},
                hovertemplate=f"{name} {labels[i]}: %{{y:.2f}} N<extra></extra>"),
                row=row, col=col)
            saturated = np.asarray(run["saturated"], dtype=bool)[keep]
            if limits is not None and np.any(saturated):
                low, high = float(limits[0][i]), float(limits[1][i])
                # within 2 % of the range of a limit, in a block where some jet was at one
                tol = 0.02 * max([abs(b) for b in (low, high) if np.isfinite(b)] or [1.0])
                hit = saturated & ((thrust >= high - tol) | (thrust <= low + tol))
                if np.any(hit):
                    figure.add_trace(go.Scatter(
                        x=t[hit], y=_f32(thrust[hit]), mode="markers", name="saturated",
                        legendgroup="saturated", showlegend=False,
                        marker={"symbol": "x", "size": 6, "color": "#b42318"}),
                        row=row, col=col)
        if limits is not None:
            for bound in (limits[0][i], limits[1][i]):
                if np.isfinite(bound):
                    figure.add_hline(y=float(bound), line={"color": "#b42318", "width": 1,
                                                           "dash": "dash"}, row=row, col=col)
    figure.add_trace(go.Scatter(x=[None], y=[None], mode="markers", name="saturated (at a limit)",
                                legendgroup="saturated",
                                marker={"symbol": "x", "size": 6, "color": "#b42318"}),
                     row=1, col=1)
    figure.update_layout(title={"text": title, "x": 0.5, "font": {"size": 15}},
                         height=260 * rows + 90, template="none",
                         margin={"l": 60, "r": 20, "t": 80, "b": 40},
                         legend={"orientation": "h", "y": 1.08, "x": 0.0})
    return figure
