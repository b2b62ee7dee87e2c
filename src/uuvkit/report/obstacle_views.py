"""How each primitive obstacle type is drawn, looked up by its ``type``.

One :class:`ObstacleView` per type of :data:`uuvkit.scene.primitives.obstacles.OBSTACLE_TYPES`
(its closed surface and hover label for the interactive 3-D view, its wireframe for the static
figure), registered in :data:`OBSTACLE_VIEWS`; the views
(:func:`uuvkit.report.view3d.obstacle_mesh`, :func:`uuvkit.report.figures.path_figure`) look the
type up instead of switching on it, so a new primitive type is its drawings here and one
registry line, and an unknown type raises a :class:`~uuvkit.errors.SceneError` naming the field
and the known types.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError
from uuvkit.registry import Registry
from uuvkit.report import fields
from uuvkit.report.meshes import (
    TriangleMesh,
    annulus_slab_mesh,
    box_mesh,
    clip_line_to_box,
    sphere_mesh,
)

#: ``get(key)``: the obstacle's field ``key`` (a ``SceneError`` naming it when missing).
Getter = Callable[[str], Any]
#: (obstacle, get, bounds_min, bounds_max, field, segments) -> its surface, or None.
MeshMaker = Callable[[Mapping[str, Any], Getter, ArrayLike, ArrayLike, str, int],
                     TriangleMesh | None]
#: (matplotlib 3-D axis, checked obstacle mapping, bounds_min (3,), bounds_max (3,)) -> None.
Wireframe = Callable[[Any, Mapping[str, Any], FloatArray, FloatArray], None]


@dataclass(frozen=True, kw_only=True)
class ObstacleView:
    """The drawing of one obstacle type.

    Attributes
    ----------
    mesh
        Its closed surface from the obstacle mapping (None: nothing of it in the bounds).
    label
        Its one-line hover text, from an already checked mapping.
    wireframe
        Its grey wireframe on a static figure's axis, clipped to the bounds where it would
        reach out of them.
    """

    mesh: MeshMaker
    label: Callable[[Mapping[str, Any]], str]
    wireframe: Wireframe


#: Obstacle type (a scene file's ``type``) -> its drawing.
OBSTACLE_VIEWS: Registry[ObstacleView] = Registry("obstacle type", field="type",
                                                  error=SceneError)


def axis_vector(value: Any, field: str) -> FloatArray:
    """A non-zero axis 3-vector (a ``SceneError`` naming ``field`` otherwise)."""
    axis = fields.vector3(value, field, SceneError)
    if not np.any(axis != 0.0):
        raise SceneError("must not be zero", field=field)
    return axis


def _fmt(v: ArrayLike) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in np.asarray(v, dtype=float).ravel()) + ")"


def _sphere(obstacle: Mapping[str, Any], get: Getter, bounds_min: ArrayLike,
            bounds_max: ArrayLike, field: str, segments: int) -> TriangleMesh:
    center = fields.vector3(get("center"), f"{field}.center", SceneError)
    radius = fields.number(get("radius"), f"{field}.radius", SceneError, 0.0, strict=True)
    return sphere_mesh(center, radius, segments)


def _box(obstacle: Mapping[str, Any], get: Getter, bounds_min: ArrayLike,
         bounds_max: ArrayLike, field: str, segments: int) -> TriangleMesh:
    lower = fields.vector3(get("min"), f"{field}.min", SceneError)
    upper = fields.vector3(get("max"), f"{field}.max", SceneError)
    if not np.all(upper > lower):
        raise SceneError("must be > min in every coordinate", field=f"{field}.max")
    return box_mesh(lower, upper)


def _cylinder(obstacle: Mapping[str, Any], get: Getter, bounds_min: ArrayLike,
              bounds_max: ArrayLike, field: str, segments: int) -> TriangleMesh | None:
    """A finite cylinder whole; an infinite one over the stretch of its axis in the bounds."""
    center = fields.vector3(get("center"), f"{field}.center", SceneError)
    radius = fields.number(get("radius"), f"{field}.radius", SceneError, 0.0, strict=True)
    axis = axis_vector(obstacle.get("axis", [0.0, 0.0, 1.0]), f"{field}.axis")
    length = obstacle.get("length")
    if length is not None:
        half = 0.5 * fields.number(length, f"{field}.length", SceneError, 0.0, strict=True)
        return annulus_slab_mesh(center, axis, 0.0, radius, half, segments)
    span = clip_line_to_box(center, axis, bounds_min, bounds_max)
    if span is None:
        return None
    middle = center + 0.5 * (span[0] + span[1]) * axis / np.linalg.norm(axis)
    return annulus_slab_mesh(middle, axis, 0.0, radius, 0.5 * (span[1] - span[0]), segments)


def _disk(obstacle: Mapping[str, Any], get: Getter, bounds_min: ArrayLike,
          bounds_max: ArrayLike, field: str, segments: int) -> TriangleMesh:
    center = fields.vector3(get("center"), f"{field}.center", SceneError)
    axis = axis_vector(get("axis"), f"{field}.axis")
    thickness = fields.number(get("thickness"), f"{field}.thickness", SceneError, 0.0,
                              strict=True)
    radius = fields.number(get("radius"), f"{field}.radius", SceneError, 0.0, strict=True)
    hole = fields.number(obstacle.get("hole_radius", 0.0), f"{field}.hole_radius", SceneError,
                         0.0)
    if hole >= radius:
        raise SceneError(f"must be < radius ({radius:g}), got {hole:g}",
                         field=f"{field}.hole_radius")
    return annulus_slab_mesh(center, axis, hole, radius, 0.5 * thickness, 2 * segments)


def _sphere_label(obstacle: Mapping[str, Any]) -> str:
    return f"sphere, centre {_fmt(obstacle['center'])} m, radius {obstacle['radius']:.4g} m"


def _box_label(obstacle: Mapping[str, Any]) -> str:
    return f"box from {_fmt(obstacle['min'])} to {_fmt(obstacle['max'])} m"


def _cylinder_label(obstacle: Mapping[str, Any]) -> str:
    length = obstacle.get("length")
    extent = "infinite" if length is None else f"length {length:.4g} m"
    return (f"cylinder, axis {_fmt(obstacle.get('axis', (0, 0, 1)))} through "
            f"{_fmt(obstacle['center'])} m, radius {obstacle['radius']:.4g} m, {extent}")


def _disk_label(obstacle: Mapping[str, Any]) -> str:
    hole = obstacle.get("hole_radius", 0.0)
    return (f"disk, centre {_fmt(obstacle['center'])} m, axis {_fmt(obstacle['axis'])}, "
            f"radius {obstacle['radius']:.4g} m, thickness {obstacle['thickness']:.4g} m"
            + (f", hole radius {hole:.4g} m" if hole else ""))


def _sphere_wire(ax: Any, obstacle: Mapping[str, Any], lo: FloatArray, hi: FloatArray
                 ) -> None:
    u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
    c, r = np.asarray(obstacle["center"], float), float(obstacle["radius"])
    ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                      c[2] + r * np.cos(v), color="grey", alpha=0.4, linewidth=0.5)


def _rings(ax: Any, obstacle: Mapping[str, Any], radii: list[float], along: FloatArray,
           lo: FloatArray, hi: FloatArray) -> None:
    """Circles of ``radii`` about the axis at the offsets ``along`` it, clipped to the bounds."""
    c = np.asarray(obstacle["center"], float)
    axis = np.asarray(obstacle.get("axis", [0, 0, 1]), float)
    axis = axis / np.linalg.norm(axis)
    e1 = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    theta = np.linspace(0, 2 * np.pi, 48)
    for r in radii:
        for s in along:
            ring = (c + s * axis)[:, None] + r * (np.outer(e1, np.cos(theta))
                                                  + np.outer(e2, np.sin(theta)))
            inside = np.all((ring >= lo[:, None] - 1e-9) & (ring <= hi[:, None] + 1e-9), axis=0)
            ring = np.where(inside, ring, np.nan)
            ax.plot(ring[0], ring[1], ring[2], color="grey", alpha=0.5, linewidth=0.7)


def _cylinder_wire(ax: Any, obstacle: Mapping[str, Any], lo: FloatArray, hi: FloatArray
                   ) -> None:
    """12 rings along its length (an infinite one: the bounds' largest side each way)."""
    length = obstacle.get("length")
    half = 0.5 * float(length) if length else float(np.max(hi - lo))
    _rings(ax, obstacle, [float(obstacle["radius"])], np.linspace(-half, half, 12), lo, hi)


def _disk_wire(ax: Any, obstacle: Mapping[str, Any], lo: FloatArray, hi: FloatArray) -> None:
    """Its rim (and hole) on both faces."""
    half = 0.5 * float(obstacle["thickness"])
    radii = [float(obstacle["radius"])]
    if obstacle.get("hole_radius"):
        radii.append(float(obstacle["hole_radius"]))
    _rings(ax, obstacle, radii, np.array([-half, half]), lo, hi)


def _box_wire(ax: Any, obstacle: Mapping[str, Any], lo: FloatArray, hi: FloatArray) -> None:
    """Its 12 edges."""
    b0, b1 = np.asarray(obstacle["min"], float), np.asarray(obstacle["max"], float)
    for i in range(3):
        others = [a for a in range(3) if a != i]
        for j in (0, 1):
            for k in (0, 1):
                p, q = b0.copy(), b0.copy()
                p[others[0]] = q[others[0]] = (b0, b1)[j][others[0]]
                p[others[1]] = q[others[1]] = (b0, b1)[k][others[1]]
                q[i] = b1[i]
                ax.plot(*zip(p, q, strict=True), color="grey", linewidth=0.7)


OBSTACLE_VIEWS.register("sphere", ObstacleView(mesh=_sphere, label=_sphere_label,
                                               wireframe=_sphere_wire))
OBSTACLE_VIEWS.register("cylinder", ObstacleView(mesh=_cylinder, label=_cylinder_label,
                                                 wireframe=_cylinder_wire))
OBSTACLE_VIEWS.register("box", ObstacleView(mesh=_box, label=_box_label, wireframe=_box_wire))
OBSTACLE_VIEWS.register("disk", ObstacleView(mesh=_disk, label=_disk_label,
                                             wireframe=_disk_wire))
