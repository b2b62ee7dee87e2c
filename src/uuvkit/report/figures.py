"""Static figures (matplotlib, imported lazily) in the manner of the paper's Figs. 13-21.

Every function draws one figure, writes it atomically (PNG, or SVG by the file ending) and
returns the path; nothing here computes results.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.io import write_figure
from uuvkit.report.colours import assign_colours
from uuvkit.report.obstacle_views import OBSTACLE_VIEWS
from uuvkit.report.solid_views import draw_solids
from uuvkit.scene.solids import is_solid_entry

_CHANNELS = ("x (m)", "y (m)", "z (m)", "roll (rad)", "pitch (rad)", "yaw (rad)")
_THRUSTS = ("F_XR", "F_XL", "F_Y", "F_ZR", "F_ZFR", "F_ZFL")


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: str | Path, paths: Sequence[str | Path] = ()) -> Path:
    plt = _pyplot()
    out = write_figure(fig, path, dpi=120, bbox_inches="tight")
    for extra in paths:
        write_figure(fig, extra, bbox_inches="tight")
    plt.close(fig)
    return out


def _draw_obstacles(ax: Any, scene: Mapping[str, Any]) -> None:
    """Wireframes of the scene's primitive obstacles (each type's
    :class:`~uuvkit.report.obstacle_views.ObstacleView`), clipped to its bounds; solids such as
    meshes are drawn by their kinds' views (:func:`~uuvkit.report.solid_views.draw_solids`)."""
    lo = np.asarray(scene["bounds"]["min"], float)
    hi = np.asarray(scene["bounds"]["max"], float)
    for j, ob in enumerate(scene.get("obstacles", [])):
        if not is_solid_entry(ob):
            OBSTACLE_VIEWS.get(ob["type"], field=f"obstacles[{j}].type").wireframe(ax, ob, lo, hi)


def path_figure(scene: Mapping[str, Any], paths: Mapping[str, FloatArray], path: str | Path,
                *, trajectories: Mapping[str, FloatArray] | None = None,
                title: str = "", extra_paths: Sequence[str | Path] = ()) -> Path:
    """3-D view of a scene with planned paths and travelled trajectories (like Fig. 15)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(7, 5.5))
    ax = fig.add_subplot(projection="3d")
    _draw_obstacles(ax, scene)
    draw_solids(ax, scene)
    colours = assign_colours([*paths, *(trajectories or {})])
    for name, pts in paths.items():
        pts = np.asarray(pts)
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], linewidth=2, label=name, color=colours[name])
    for name, pts in (trajectories or {}).items():
        pts = np.asarray(pts)
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], linestyle="--", linewidth=1, label=name,
                color=colours[name])
    start, goal = np.asarray(scene["start"]), np.asarray(scene["goal"])
    ax.scatter(*start, color="green", s=40, label="start")
    ax.scatter(*goal, color="red", s=40, label="goal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    lo = np.asarray(scene["bounds"]["min"], float)
    hi = np.asarray(scene["bounds"]["max"], float)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_title(title or str(scene.get("name", "")))
    ax.legend(loc="upper left", fontsize=7)
    return _save(fig, path, extra_paths)


def convergence_figure(panels: Mapping[str, Mapping[str, Mapping[str, FloatArray]]],
                       path: str | Path, *, title: str = "",
                       extra_paths: Sequence[str | Path] = ()) -> Path:
    """Best-so-far cost per iteration (Fig. 14), one panel per environment.

    ``panels[env][algorithm] = {"median": (nit + 1,), "best": (nit + 1,)}``.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.5 * len(panels), 3.8), squeeze=False)
    for ax, (panel, curves) in zip(axes[0], panels.items(), strict=True):
        colours = assign_colours(curves)
        for label, series in curves.items():
            for kind, style in (("best", "-"), ("median", "--")):
                if kind in series:
                    y = np.asarray(series[kind], float)
                    ax.plot(np.arange(y.size), y, style, color=colours[label],
                            label=f"{label} ({kind})")
        ax.set_xlabel("iteration")
        ax.set_ylabel("best cost so far")
        ax.set_yscale("log")
        ax.set_title(panel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return _save(fig, path, extra_paths)


def empires_figure(panels: Mapping[str, Mapping[str, Mapping[str, Any]]], path: str | Path, *,
                   title: str = "", extra_paths: Sequence[str | Path] = ()) -> Path:
    """Number of ICA empires per decade (drawn beside Fig. 14), one panel per environment.

    ``panels[env][label] = {"median": (nit + 1,), "low": (nit + 1,), "high": (nit + 1,)}``
    (median over runs and its min-max band; :func:`uuvkit.experiments.paper.empires_curves`).
    The decade axis is linear up to 10 and logarithmic beyond, so a collapse in the first
    decade is as visible as a slow one.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.5 * len(panels), 3.4), squeeze=False)
    for ax, (panel, curves) in zip(axes[0], panels.items(), strict=True):
        top = 1.0
        colours = assign_colours(curves)
        for label, series in curves.items():
            y = np.asarray(series["median"], float)
            x = np.arange(y.size)
            ax.step(x, y, where="post", color=colours[label], label=f"{label} (median)")
            ax.fill_between(x, np.asarray(series["low"], float),
                            np.asarray(series["high"], float), step="post", color=colours[label],
                            alpha=0.2, label=f"{label} (min-max)")
            top = max(top, float(np.max(series["high"])))
        ax.set_xscale("symlog", linthresh=10)
        ax.set_ylim(0, top + 1)
        ax.set_xlabel("decade (iteration)")
        ax.set_ylabel("empires")
        ax.set_title(panel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return _save(fig, path, extra_paths)


def tuning_figure(histories: Mapping[str, FloatArray], path: str | Path, *, title: str = "",
                  extra_paths: Sequence[str | Path] = ()) -> Path:
    """J per Nelder-Mead evaluation, best so far (Fig. 13)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    colours = assign_colours(histories)
    for label, values in histories.items():
        y = np.minimum.accumulate(np.asarray(values, float))
        ax.plot(np.arange(1, y.size + 1), y, label=label, color=colours[label])
    ax.set_xlabel("function evaluation")
    ax.set_ylabel("J (best so far)")
    ax.set_yscale("log")
    ax.set_title(title or "Nelder-Mead tuning")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return _save(fig, path, extra_paths)


def signals_figure(t: FloatArray, desired: FloatArray, actual: Mapping[str, FloatArray],
                   path: str | Path, *, title: str = "",
                   extra_paths: Sequence[str | Path] = ()) -> Path:
    """Desired and tracked pose signals, six panels (like Figs. 16, 18, 20)."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(9, 7), sharex=True)
    colours = assign_colours(actual)
    for c, ax in enumerate(axes.T.ravel()):
        ax.plot(t, desired[:, c], "k-", linewidth=1.5, label="desired")
        for name, states in actual.items():
            ax.plot(t, states[:, c], linewidth=1, label=name, color=colours[name])
        ax.set_ylabel(_CHANNELS[c])
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("t (s)")
    axes[-1, 1].set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    return _save(fig, path, extra_paths)


def thrusts_figure(t: FloatArray, thrusts: Mapping[str, FloatArray], path: str | Path, *,
                   title: str = "", extra_paths: Sequence[str | Path] = ()) -> Path:
    """The six jet forces of each controller, one panel per controller (like Figs. 17, 19, 21)."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(thrusts), 1, figsize=(8, 2.4 * len(thrusts)), sharex=True,
                             squeeze=False)
    for ax, (name, forces) in zip(axes[:, 0], thrusts.items(), strict=True):
        for i in range(forces.shape[1]):
            ax.plot(t, forces[:, i], linewidth=0.9, label=_THRUSTS[i] if i < 6 else f"F{i}")
        ax.set_ylabel(f"{name}\nforce (N)")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(ncol=6, fontsize=7)
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(title)
    return _save(fig, path, extra_paths)


def open_loop_figure(run: Any, path: str | Path) -> Path:
    """Position, attitude and body velocity of an open-loop run."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True)
    for ax, cols, names, unit in ((axes[0], range(3), "xyz", "m"),
                                  (axes[1], range(3, 6), ("roll", "pitch", "yaw"), "rad"),
                                  (axes[2], range(6, 9), "uvw", "m/s")):
        for c, name in zip(cols, names, strict=True):
            ax.plot(run.t, run.states[:, c], label=name)
        ax.set_ylabel(unit)
        ax.legend(fontsize=7)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("open-loop run")
    return _save(fig, path)


def box_figure(groups: Mapping[str, FloatArray], path: str | Path, *, ylabel: str,
               title: str = "", extra_paths: Sequence[str | Path] = ()) -> Path:
    """Box plot of one figure per group (robustness studies)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.boxplot([np.asarray(v, float) for v in groups.values()], tick_labels=list(groups))
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    return _save(fig, path, extra_paths)
