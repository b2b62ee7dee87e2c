"""Horizontal footprints of a scene's obstacles (primitives and meshes), grown by a clearance.

The surveyable area (docs/survey.md) is the survey polygon minus these footprints. A footprint
is the projection of the solid on the horizontal plane, whatever its depth (a hull floating
above the survey altitude removes its shadow too: a camera cannot see the seabed under it, and
a line under it is no line the vehicle can be certified to fly at the altitude above the seabed
without knowing the gap).

* sphere: the disc of its radius; box: its rectangle;
* cylinder and disk: the convex hull of the projections of their end circles (exact for a
  cylinder; for a disk with a hole the hole is ignored, a conservative footprint);
* mesh: the union of its projected triangles.

Each is then buffered by the clearance (the scene's plus the survey's): a point outside the
grown footprint is at least the clearance from the solid horizontally.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from uuvkit.registry import Registry
from uuvkit.scene import Scene

#: Points on each circle whose projections bound a cylinder or disk footprint; the hull is
#: grown by the sagitta r (1 - cos(pi / n)) so that the polygon contains the true footprint.
CIRCLE_POINTS = 48
#: An infinite cylinder is projected over this length (m): it crosses any survey area.
INFINITE_LENGTH = 1.0e5


def _circle(center: np.ndarray, axis: np.ndarray, radius: float) -> np.ndarray:
    """``(CIRCLE_POINTS, 3)`` points of the circle of ``radius`` about ``axis`` at ``center``."""
    axis = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    angle = np.linspace(0.0, 2.0 * math.pi, CIRCLE_POINTS, endpoint=False)
    return center + radius * (np.cos(angle)[:, None] * u + np.sin(angle)[:, None] * v)


def _axisymmetric(center: Any, axis: Any, radius: float, half: float) -> Any:
    from shapely.geometry import MultiPoint

    c, a = np.asarray(center, float), np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    ends = [_circle(c + s * half * a, a, radius) for s in (-1.0, 1.0)]
    hull = MultiPoint(np.vstack(ends)[:, :2]).convex_hull
    return hull.buffer(radius * (1.0 - math.cos(math.pi / CIRCLE_POINTS)) + 1e-9)


def _sphere_footprint(sphere: Any) -> Any:
    from shapely.geometry import Point

    return Point(sphere.center[0], sphere.center[1]).buffer(sphere.radius, 64)


def _box_footprint(box: Any) -> Any:
    from shapely.geometry import box as rectangle

    return rectangle(box.min[0], box.min[1], box.max[0], box.max[1])


def _cylinder_footprint(cylinder: Any) -> Any:
    half = cylinder.half_length if math.isfinite(cylinder.half_length) else INFINITE_LENGTH
    return _axisymmetric(cylinder.center, cylinder.axis, cylinder.radius, half)


def _disk_footprint(disk: Any) -> Any:
    return _axisymmetric(disk.center, disk.axis, disk.radius, 0.5 * disk.thickness)


#: Primitive obstacle type (``obstacle.kind``) -> its footprint (shapely polygon, m); an
#: unknown type raises ``UnknownKindError``.
PRIMITIVE_FOOTPRINTS: Registry[Callable[[Any], Any]] = Registry("obstacle type", field="type")
PRIMITIVE_FOOTPRINTS.register("sphere", _sphere_footprint)
PRIMITIVE_FOOTPRINTS.register("box", _box_footprint)
PRIMITIVE_FOOTPRINTS.register("cylinder", _cylinder_footprint)
PRIMITIVE_FOOTPRINTS.register("disk", _disk_footprint)


def primitive_footprint(obstacle: Any) -> Any:
    """The horizontal footprint of one primitive obstacle (shapely polygon, m), by its type's
    entry in :data:`PRIMITIVE_FOOTPRINTS`."""
    return PRIMITIVE_FOOTPRINTS.get(obstacle.kind)(obstacle)


def mesh_footprint(mesh: Any) -> Any:
    """The union of the mesh's triangles projected on the horizontal plane (shapely, m)."""
    import shapely

    corners = mesh.data.corners[:, :, :2]  # (t, 3, 2)
    # degenerate (edge-on) projections have no area and add nothing to the union
    u, v = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    keep = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]) > 1e-12
    triangles = shapely.polygons(np.concatenate([corners[keep], corners[keep, :1]], axis=1))
    return shapely.union_all(triangles)


def footprints(scene: Scene, clearance: float) -> Any:
    """Union of every obstacle's footprint grown by ``scene.clearance + clearance`` (m)."""
    import shapely
    from shapely.geometry import Polygon

    shapes = [primitive_footprint(o) for o in scene.obstacles]
    shapes += [mesh_footprint(m) for m in scene.meshes]
    if not shapes:
        return Polygon()
    grow = float(scene.clearance) + float(clearance)
    return shapely.union_all([s.buffer(grow, 16) if grow > 0 else s for s in shapes])
