"""The survey area: a GeoJSON Polygon/MultiPolygon (lon/lat, holes allowed) or local ``x,y``
vertices, read into a valid shapely polygon in the scene's local frame (m).

Which errors (one line each, naming the source and the field): a file that is no GeoJSON
polygon, a ring with fewer than three distinct vertices or a non-finite number, a
self-intersecting or otherwise invalid polygon (shapely's reason and where), lon/lat without a
local origin, and an area not inside the scene's horizontal bounds.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import InvalidInputError
from uuvkit.scene.geodesy.frame import LocalFrame

#: Most vertices an area may have (a guard against runaway files).
MAX_VERTICES = 100_000


def _bad(problem: str, source: str | None, field: str) -> InvalidInputError:
    return InvalidInputError(problem, source=source, field=field)


def parse_vertices(text: str, field: str = "area") -> list[tuple[float, float]]:
    """``"x,y x,y ..."`` (m, local frame) -> vertices; a one-line error otherwise."""
    vertices = []
    for token in text.split():
        parts = token.split(",")
        try:
            x, y = (float(p) for p in parts)
        except ValueError:
            raise _bad(f"vertex {token!r} is not x,y (two numbers, metres)", None,
                       field) from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise _bad(f"vertex {token!r} is not finite", None, field)
        vertices.append((x, y))
    return vertices


def _rings(coords: Any, source: str | None, field: str) -> list[np.ndarray]:
    if not isinstance(coords, list) or not coords:
        raise _bad("a polygon needs a list of rings of [lon, lat] positions", source, field)
    rings = []
    for r, ring in enumerate(coords):
        try:
            array = np.asarray(ring, dtype=np.float64)
        except (TypeError, ValueError):
            raise _bad(f"ring {r} is not a list of [lon, lat] positions", source,
                       field) from None
        if array.ndim != 2 or array.shape[1] < 2 or not np.all(np.isfinite(array)):
            raise _bad(f"ring {r} must be a list of finite [lon, lat] positions", source, field)
        rings.append(array[:, :2])
    return rings


def _geojson_polygons(data: Any, source: str | None) -> list[list[np.ndarray]]:
    """The polygons (each a list of rings, lon/lat) of a GeoJSON object."""
    kind = data.get("type") if isinstance(data, dict) else None
    if kind == "FeatureCollection":
        polygons = []
        for j, feature in enumerate(data.get("features") or []):
            geometry = feature.get("geometry") if isinstance(feature, dict) else None
            if isinstance(geometry, dict) and geometry.get("type") in ("Polygon",
                                                                       "MultiPolygon"):
                polygons += _geojson_polygons(geometry, f"{source}: features[{j}]"
                                              if source else None)
        if not polygons:
            raise _bad("no Polygon or MultiPolygon feature", source, "features")
        return polygons
    if kind == "Feature":
        return _geojson_polygons(data.get("geometry"), source)
    if kind == "Polygon":
        return [_rings(data.get("coordinates"), source, "coordinates")]
    if kind == "MultiPolygon":
        parts = data.get("coordinates")
        if not isinstance(parts, list) or not parts:
            raise _bad("a MultiPolygon needs a list of polygons", source, "coordinates")
        return [_rings(p, source, f"coordinates[{j}]") for j, p in enumerate(parts)]
    raise _bad(f"must be a GeoJSON Polygon, MultiPolygon, Feature or FeatureCollection, got "
               f"type {kind!r}", source, "type")


def polygon_from_rings(polygons: list[list[np.ndarray]], source: str | None,
                       field: str) -> Any:
    """A valid shapely (Multi)Polygon from local rings; a one-line error when it is not."""
    import shapely
    from shapely.geometry import MultiPolygon, Polygon
    from shapely.validation import explain_validity

    shapes = []
    for p, rings in enumerate(polygons):
        for r, ring in enumerate(rings):
            distinct = np.unique(np.round(ring, 9), axis=0)
            if distinct.shape[0] < 3:
                where = f"polygon {p} ring {r}" if len(polygons) > 1 else f"ring {r}"
                raise _bad(f"{where} needs at least three distinct vertices", source, field)
        shapes.append(Polygon(rings[0], [ring for ring in rings[1:]]))
    geometry = shapes[0] if len(shapes) == 1 else MultiPolygon(shapes)
    if not geometry.is_valid:
        raise _bad(f"not a valid polygon: {explain_validity(geometry)}", source, field)
    if geometry.area <= 0.0:
        raise _bad("has no area", source, field)
    return shapely.normalize(geometry)


def read_area(area: Any, *, frame: LocalFrame | None, source: str | None = None,
              field: str = "area") -> Any:
    """The survey area as a shapely polygon in the local frame, m.

    Parameters
    ----------
    area
        A shapely polygon (local, m), a list of ``(x, y)`` vertices (m), a ``"x,y x,y ..."``
        string, a GeoJSON mapping, or the path of a GeoJSON file (lon/lat degrees).
    frame
        The local frame lon/lat are placed in (the scene's ``[origin]`` or ``--origin``).
    """
    from shapely.geometry.base import BaseGeometry

    if isinstance(area, BaseGeometry):
        import shapely
        from shapely.validation import explain_validity

        if area.geom_type not in ("Polygon", "MultiPolygon") or area.is_empty:
            raise _bad(f"must be a Polygon or MultiPolygon, got {area.geom_type}", source, field)
        if not area.is_valid:
            raise _bad(f"not a valid polygon: {explain_validity(area)}", source, field)
        return shapely.normalize(area)
    if isinstance(area, str | os.PathLike) and (Path(area).suffix.lower() in (".geojson", ".json")
                                              or Path(area).is_file()):
        from uuvkit.io import read_json

        source = str(area)
        area = read_json(area)
    if isinstance(area, str):
        area = parse_vertices(area, field)
    if isinstance(area, dict):
        polygons = _geojson_polygons(area, source)
        if frame is None:
            raise _bad("lon/lat needs a local origin: the scene's [origin] or --origin",
                       source, "origin")
        local = []
        for rings in polygons:
            placed = []
            for ring in rings:
                x, y, _ = frame.from_geodetic(ring[:, 1], ring[:, 0], 0.0)
                placed.append(np.column_stack([np.asarray(x), np.asarray(y)]))
            local.append(placed)
        return polygon_from_rings(local, source, field)
    try:
        ring = np.asarray(area, dtype=np.float64)
    except (TypeError, ValueError):
        raise _bad("must be x,y vertices, a GeoJSON polygon or a GeoJSON file", source,
                   field) from None
    if ring.ndim != 2 or ring.shape[1] != 2 or not np.all(np.isfinite(ring)):
        raise _bad("must be a list of finite (x, y) vertices, m", source, field)
    if ring.shape[0] > MAX_VERTICES:
        raise _bad(f"at most {MAX_VERTICES} vertices, got {ring.shape[0]}", source, field)
    return polygon_from_rings([[ring]], source, field)


def check_inside(area: Any, lower: Any, upper: Any, source: str | None = None,
                 field: str = "area") -> None:
    """Raise unless the area lies inside the bounds' horizontal rectangle."""
    from shapely.geometry import box

    rectangle = box(float(lower[0]), float(lower[1]), float(upper[0]), float(upper[1]))
    if not rectangle.contains(area):
        x0, y0, x1, y1 = area.bounds
        raise _bad(f"outside the scene's bounds: the area spans x [{x0:.6g}, {x1:.6g}], "
                   f"y [{y0:.6g}, {y1:.6g}] m, the bounds x [{lower[0]:g}, {upper[0]:g}], "
                   f"y [{lower[1]:g}, {upper[1]:g}] m", source, field)
