"""A scene: start, goal, search bounds and obstacles, with the paper's collision function OF.

Collision (eq. 62, with the strict inequalities of eq. 83-84): a point collides when it lies
strictly inside an obstacle grown by ``clearance`` (``signed_distance < 0``) **or** outside the
closed bounds box (the water surface z = 0 and the operating area are limits too). Points on an
obstacle's surface or on the bounds do not collide.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError
from uuvkit.scene.checks import Vector3, as_name, as_text, as_vector3, corners, non_negative
from uuvkit.scene.current.field import CurrentField, check_current_covers
from uuvkit.scene.field import CompiledField, SolidField
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.mesh.solid import MeshObstacle
from uuvkit.scene.primitives.obstacles import Obstacle, as_points
from uuvkit.scene.scene_field import SceneField
from uuvkit.scene.solids import SOLIDS
from uuvkit.scene.tables import SolidSite, SolidSource
from uuvkit.scene.terrain.solid import Terrain

#: Most obstacles a scene may hold (a guard against runaway files; the kernels loop over all).
MAX_OBSTACLES = 10_000


#: Largest coordinate of the bounds, m (10 000 km from the origin, a quarter of the Earth: a
#: local frame's tangent plane is far off the surface long before); the dense samples of a path
#: are capped apart from it (``uuvkit.planning.result.MAX_DENSE_SAMPLES``). Bounds of +-1e9 m
#: took 35 s to write an 88 MB path.json, and +-1e308 overflowed the cost to inf.
MAX_COORDINATE = 1e7


def _check_extent(low: Vector3, high: Vector3) -> None:
    for name, corner in (("bounds.min", low), ("bounds.max", high)):
        worst = max(abs(c) for c in corner)
        if worst > MAX_COORDINATE:
            raise SceneError(f"must be within {MAX_COORDINATE:g} m of the origin in every "
                             f"axis, got {worst:g} m (place the origin near the area)",
                             field=name)


#: The scene as arrays for the compiled kernels: its :class:`~uuvkit.scene.field.CompiledField`.
PackedScene = CompiledField


@dataclass(frozen=True, kw_only=True)
class Scene:
    """Start, goal, search bounds and obstacles of a planning problem (world frame, z up).

    Parameters
    ----------
    name
        Short name (a preset's name, or the file's ``name``).
    start, goal
        Start and goal positions (m); each must lie inside the bounds and outside every obstacle
        grown by ``clearance``.
    bounds_min, bounds_max
        Corners (m) of the box the control points are searched in and the path must stay in
        (``bounds.min`` / ``bounds.max`` in files); ``min < max`` in every axis.
    obstacles
        The obstacles (at most :data:`MAX_OBSTACLES`).
    clearance
        Margin (m), >= 0, added around every obstacle.
    description
        Free text.
    origin
        The local frame's tie to the Earth (``[origin]``), or None.
    terrain
        The seabed (``[terrain]``), or None; its grid must cover the bounds.
    meshes
        Mesh obstacles (``[[obstacles]]`` of ``type = "mesh"``).
    current
        The water's velocity (``[current]``), or None (still water); a grid must cover the
        bounds.
    layers
        Solids of the other registered kinds (:data:`uuvkit.scene.solids.SOLIDS`), each a
        :class:`~uuvkit.scene.tables.SolidSource` (its scene file table is its kind's
        :class:`~uuvkit.scene.tables.SceneTable`).
    """

    name: str
    start: Vector3
    goal: Vector3
    bounds_min: Vector3
    bounds_max: Vector3
    obstacles: tuple[Obstacle, ...] = ()
    clearance: float = 0.0
    description: str = ""
    origin: LocalFrame | None = None
    terrain: Terrain | None = None
    meshes: tuple[MeshObstacle, ...] = ()
    current: CurrentField | None = None
    layers: tuple[SolidSource, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", as_name(self.name, "name"))
        object.__setattr__(self, "description", as_text(self.description, "description"))
        object.__setattr__(self, "start", as_vector3(self.start, "start"))
        object.__setattr__(self, "goal", as_vector3(self.goal, "goal"))
        low, high = corners(self.bounds_min, self.bounds_max, "bounds.min", "bounds.max")
        _check_extent(low, high)
        object.__setattr__(self, "bounds_min", low)
        object.__setattr__(self, "bounds_max", high)
        object.__setattr__(self, "clearance", non_negative(self.clearance, "clearance"))
        obstacles = _obstacle_tuple(self.obstacles)
        object.__setattr__(self, "obstacles", obstacles)
        if self.origin is not None and not isinstance(self.origin, LocalFrame):
            raise SceneError("must be a LocalFrame", field="origin")
        if self.terrain is not None:
            if not isinstance(self.terrain, Terrain):
                raise SceneError("must be a Terrain", field="terrain")
            from uuvkit.scene.terrain.field import check_covers

            check_covers(self.terrain.data, self.origin, np.asarray(self.bounds_min),
                         np.asarray(self.bounds_max))
        meshes = tuple(self.meshes)
        for j, mesh in enumerate(meshes):
            if not isinstance(mesh, MeshObstacle):
                raise SceneError("must be a MeshObstacle", field=f"meshes[{j}]")
        object.__setattr__(self, "meshes", meshes)
        if self.current is not None:
            if not isinstance(self.current, CurrentField):
                raise SceneError("must be a CurrentField", field="current")
            if self.current.geographic and self.current.frame != self.origin:
                raise SceneError("a lat/lon current grid must be read in the scene's [origin] "
                                 "frame", field="current")
            check_current_covers(self.current, self.bounds_min, self.bounds_max)
        object.__setattr__(self, "layers", _layer_tuple(self.layers))
        for label in ("start", "goal"):
            self._check_free(label, getattr(self, label))

    def _check_free(self, label: str, point: Vector3) -> None:
        for i, (value, low, high) in enumerate(
            zip(point, self.bounds_min, self.bounds_max, strict=True)
        ):
            if not low <= value <= high:
                raise SceneError(
                    f"outside the bounds: {label}[{i}] = {value} is not in [{low}, {high}]",
                    field=label,
                )
        for j, obstacle in enumerate(self.obstacles):
            distance = float(obstacle.signed_distance(point)) - self.clearance
            if distance < 0.0:
                raise SceneError(
                    f"inside obstacles[{j}] ({obstacle.kind}): signed distance "
                    f"{distance:.6g} m (clearance {self.clearance} m included)",
                    field=label,
                )
        for source, solid in zip(self._sources, self.solids, strict=True):
            distance = float(solid(np.asarray(point))) - self.clearance
            if distance < 0.0:
                raise SceneError(f"inside the {source.label}: distance {distance:.6g} m "
                                 f"(clearance {self.clearance} m included)", field=label)

    @property
    def solid_sources(self) -> tuple[SolidSource, ...]:
        """The solids the scene's file names, in its order: the seabed, the meshes, the
        layers (what :func:`~uuvkit.scene.serialize.scene_to_mapping` writes)."""
        return ((self.terrain,) if self.terrain is not None else ()) + self.meshes + self.layers

    @cached_property
    def _sources(self) -> tuple[SolidSource, ...]:
        """:attr:`solid_sources` and the land of the current grid, if it has any."""
        if self.current is None or not np.any(self.current.land):
            return self.solid_sources
        from uuvkit.scene.land.field import CurrentLand

        return (*self.solid_sources, CurrentLand(current=self.current))

    @cached_property
    def solids(self) -> tuple[SolidField, ...]:
        """The distance fields of the seabed, the meshes, the layers and the current grid's
        land (built once, each by its source)."""
        site = SolidSite(origin=self.origin, lower=self.bounds_min, upper=self.bounds_max)
        return tuple(source.solid_field(site) for source in self._sources)

    def solid_parts(self) -> tuple[tuple[SolidSource, SolidField], ...]:
        """Each solid's source with its field, in the order of :attr:`solids` (the land of
        the current grid included): what a view draws."""
        return tuple(zip(self._sources, self.solids, strict=True))

    # ----------------------------------------------------------------- geometry (numpy)

    def field(self, *, clearance: float = 0.0, bounds: bool = True) -> SceneField:
        """The scene as a :class:`~uuvkit.scene.field.DistanceField` (exact, 1-Lipschitz).

        ``min(obstacle distance - scene clearance - clearance, inside-bounds gap)``, m: positive
        in free water inside the bounds. ``clearance`` (m, >= 0) is an extra margin around the
        obstacles, not the bounds (they are the operating area, a hard limit, not something to
        keep away from). ``bounds=False`` leaves the box out.
        """
        base = self._obstacle_field if not bounds else self._bounded_field
        return base if clearance == 0.0 else base.with_clearance(clearance)

    @cached_property
    def _obstacle_field(self) -> SceneField:
        return SceneField(obstacles=self.obstacles, clearance=self.clearance,
                          lower=self.bounds_min, upper=self.bounds_max, box=False,
                          solids=self.solids)

    @cached_property
    def _bounded_field(self) -> SceneField:
        return SceneField(obstacles=self.obstacles, clearance=self.clearance,
                          lower=self.bounds_min, upper=self.bounds_max, box=True,
                          solids=self.solids)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """Distance (m) from points ``(..., 3)`` to the nearest obstacle grown by ``clearance``.

        The minimum over obstacles of their signed distance, minus ``clearance``: negative
        inside an obstacle. ``+inf`` everywhere when the scene has no obstacle. The bounds do
        not enter: see :meth:`inside_bounds` and :meth:`field`.
        """
        return self.field(bounds=False).signed_distance(points)

    def inside_bounds(self, points: ArrayLike) -> NDArray[np.bool_]:
        """True where ``bounds_min <= p <= bounds_max`` in every axis, shape ``(...)``."""
        array = as_points(points)
        inside = (array >= np.asarray(self.bounds_min)) & (array <= np.asarray(self.bounds_max))
        return np.all(inside, axis=-1)

    def collides(self, points: ArrayLike) -> NDArray[np.bool_]:
        """The paper's OF (eq. 62) at points ``(..., 3)``: True inside an obstacle or out of bounds.

        Inside means strictly (``signed_distance < 0``, clearance included), as eq. 83-84 use
        strict inequalities.
        """
        array = as_points(points)
        if self.solids:  # a mesh's numpy definition is brute force: use the compiled field
            return (self.field(bounds=False)(array) < 0.0) | ~self.inside_bounds(array)
        return (self.signed_distance(array) < 0.0) | ~self.inside_bounds(array)

    def packed(self) -> PackedScene:
        """The scene (obstacles and bounds) as arrays for :mod:`uuvkit.scene.kernels`."""
        return self.field().compiled()


def _layer_tuple(layers: Any) -> tuple[SolidSource, ...]:
    """The layers, each a solid source of a registered kind."""
    if isinstance(layers, str | bytes) or not isinstance(layers, Sequence):
        raise SceneError("must be a sequence of solid sources", field="layers")
    for j, layer in enumerate(layers):
        if not isinstance(layer, SolidSource):
            raise SceneError(f"must be a solid source (solid_kind, label, solid_field), got "
                             f"{type(layer).__name__}", field=f"layers[{j}]")
        SOLIDS.get(layer.solid_kind, field=f"layers[{j}].solid_kind")
    return tuple(layers)


def _obstacle_tuple(obstacles: Any) -> tuple[Obstacle, ...]:
    if isinstance(obstacles, str | bytes) or not isinstance(obstacles, Sequence):
        raise SceneError("must be a sequence of obstacles", field="obstacles")
    if len(obstacles) > MAX_OBSTACLES:
        raise SceneError(
            f"at most {MAX_OBSTACLES} obstacles, got {len(obstacles)}", field="obstacles"
        )
    for j, obstacle in enumerate(obstacles):
        if not isinstance(obstacle, Obstacle):
            raise SceneError(
                f"must be an obstacle, got {type(obstacle).__name__}", field=f"obstacles[{j}]"
            )
    return tuple(obstacles)
