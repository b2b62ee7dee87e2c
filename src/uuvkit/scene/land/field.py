"""Land in a current grid as a solid: the cells of the nodes the file marks as land.

A current file marks land by NaN or its fill value (CMEMS: every level below the seabed and
every level of a dry column). The land solid is the union of the grid cells of the land
nodes, a node's cell being the points whose nearest node is that node axis by axis (the
cells split at the midpoints between nodes; the edge cells reach to infinity, as the field's
values are clamped there). In a column the consecutive land levels are merged into one box.

For a local-metre grid the cells are boxes and :class:`LandField` is their exact distance
(the minimum of the boxes' signed distances), clamped to the reach R::

    f(p) = min( min_b sd_b(p), R )

For a lat/lon grid the cells are boxes in the scaled coordinates ``phi(p) = ((lon - lon0) a,
(lat - lat0) b, z)`` (a, b the metres per degree at the origin), and ``f(p) = min(d'(phi(p)),
R M) / M`` with d' the boxes' distance in phi and M >= |D phi| over the bounds padded by R
(the map from the local plane to phi is nearly an isometry: M - 1 is about 1e-3 over 10 km).
*Lower bound*: for the nearest land point q of p, either |p - q| >= R >= f, or the segment
p q lies in the padded region, so ``|phi(p) - phi(q)| <= M |p - q|`` and ``d'(phi(p)) <= M
|p - q|``. *1-Lipschitz*: d' is, and phi stretches by at most M. So the guarantee is
``Guarantee.lower_bound(1.0)`` as for the seabed (:mod:`uuvkit.scene.terrain.field`); the tests
sample it against brute force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.arrays import FloatArray
from uuvkit.scene.current.field import CurrentField
from uuvkit.scene.field import Guarantee
from uuvkit.scene.geodesy.frame import WGS84_A, WGS84_E2
from uuvkit.scene.primitives.obstacles import as_points
from uuvkit.scene.tables import SolidSite
from uuvkit.scene.terrain.field import JACOBIAN_MARGIN, MIN_REACH


class CompiledLand(NamedTuple):
    """A land field as arguments of :func:`uuvkit.scene.land.kernels.land_min`."""

    u_edges: FloatArray
    v_edges: FloatArray
    column_start: NDArray[np.int64]
    run_top: FloatArray
    run_bottom: FloatArray
    geographic: bool
    rotation: FloatArray
    ecef0: FloatArray
    scale: FloatArray  # lon0, lat0 (degrees), a, b (m per degree), first longitude
    inv_stretch: float
    reach: float
    kind: str = "land"


def _edges(axis: FloatArray) -> FloatArray:
    """Cell edges of nodes (midpoints; -inf and +inf at the ends), ``(n + 1,)``."""
    middle = 0.5 * (axis[1:] + axis[:-1])
    return np.concatenate([[-math.inf], middle, [math.inf]])


def metres_per_degree(latitude: float) -> tuple[float, float]:
    """Metres per degree of longitude and of latitude at ``latitude`` (WGS 84)."""
    lat = math.radians(latitude)
    w = math.sqrt(1.0 - WGS84_E2 * math.sin(lat) ** 2)
    return (math.radians(1.0) * WGS84_A / w * math.cos(lat),
            math.radians(1.0) * WGS84_A * (1.0 - WGS84_E2) / w**3)


@dataclass(frozen=True, kw_only=True, eq=False)
class LandField:
    """The land of a current grid as a certified lower-bound distance, m (module docstring).

    Parameters
    ----------
    current
        The field (its ``land`` mask and axes).
    lower, upper
        The scene's bounds (m): M is taken over them padded by ``reach``.
    reach
        R, m (default: the larger of :data:`~uuvkit.scene.terrain.field.MIN_REACH` and two cells).
    """

    current: CurrentField
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    reach: float | None = None
    _compiled: CompiledLand = field(init=False, repr=False)

    def __post_init__(self) -> None:
        c = self.current
        if c.geographic:
            assert c.frame is not None
            a, b = metres_per_degree(c.frame.latitude)
            lon0 = c.frame.longitude + (360.0 if c.frame.longitude < c.u[0] else 0.0)
            scale = np.array([lon0, c.frame.latitude, a, b, c.u[0]])
        else:
            scale = np.array([0.0, 0.0, 1.0, 1.0, -math.inf])
        u_edges = (_edges(c.u) - scale[0]) * scale[2]
        v_edges = (_edges(c.v) - scale[1]) * scale[3]
        cells = [np.diff(e[1:-1]) for e in (u_edges, v_edges)]
        widest = max([float(np.max(w)) for w in cells if w.size] or [0.0])
        reach = self.reach if self.reach is not None else max(MIN_REACH, 2.0 * widest)
        object.__setattr__(self, "reach", float(reach))
        depth_edges = _edges(c.depth)
        # runs of consecutive land levels in each column, in column order (row-major nonzero)
        nd, nv, nu = c.land.shape
        padded = np.zeros((nv, nu, nd + 2), dtype=np.int8)
        padded[:, :, 1:-1] = c.land.transpose(1, 2, 0)
        change = np.diff(padded, axis=2)
        sj, si, first = np.nonzero(change == 1)
        _, _, stop = np.nonzero(change == -1)
        counts = np.bincount(sj * nu + si, minlength=nv * nu)
        starts = np.concatenate([[0], np.cumsum(counts)])
        tops = -depth_edges[first]
        bottoms = -depth_edges[stop]
        frame = c.frame if c.geographic else None
        stretch = self._stretch(scale) if c.geographic else 1.0
        object.__setattr__(self, "_compiled", CompiledLand(
            u_edges=u_edges, v_edges=v_edges, column_start=starts.astype(np.int64),
            run_top=np.ascontiguousarray(tops, dtype=np.float64),
            run_bottom=np.ascontiguousarray(bottoms, dtype=np.float64),
            geographic=bool(c.geographic),
            rotation=np.ascontiguousarray(frame.rotation() if frame else np.eye(3)),
            ecef0=np.ascontiguousarray(frame.ecef_origin() if frame else np.zeros(3)),
            scale=scale, inv_stretch=1.0 / stretch, reach=float(reach)))

    def _stretch(self, scale: FloatArray) -> float:
        """M >= |D phi| over the bounds padded by the reach (9 x 9 samples, 1 m differences,
        the Jacobian's variation over the region being far below the margin)."""
        frame = self.current.frame
        assert frame is not None and self.reach is not None
        pad = self.reach
        xs = np.linspace(self.lower[0] - pad, self.upper[0] + pad, 9)
        ys = np.linspace(self.lower[1] - pad, self.upper[1] + pad, 9)
        gx, gy = np.meshgrid(xs, ys)

        def phi(x: FloatArray, y: FloatArray) -> FloatArray:
            lat, lon, _ = frame.to_geodetic(x, y, 0.0)
            lon = np.where(lon < scale[4], lon + 360.0, lon)
            return np.stack([(lon - scale[0]) * scale[2], (lat - scale[1]) * scale[3]], -1)

        base = phi(gx, gy)
        jac = np.stack([phi(gx + 1.0, gy) - base, phi(gx, gy + 1.0) - base], axis=-1)
        norms = np.linalg.norm(jac, ord=2, axis=(-2, -1))
        return max(1.0, float(np.max(norms))) * (1.0 + JACOBIAN_MARGIN)

    @property
    def guarantee(self) -> Guarantee:
        """A lower bound of the Euclidean distance, 1-Lipschitz (module docstring)."""
        return Guarantee.lower_bound(1.0)

    @property
    def boxes(self) -> int:
        """Number of land boxes (merged runs of land levels)."""
        return int(self._compiled.run_top.size)

    def boxes_within(self, lower: ArrayLike, upper: ArrayLike) -> FloatArray:
        """The land boxes cut to the box ``[lower, upper]`` (m): ``(m, 2, 3)`` lower and upper
        corners in the local frame (for a lat/lon grid each cell's local bounding box: for
        drawing, not for distances)."""
        c = self._compiled
        low, high = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
        nu = c.u_edges.size - 1
        columns = np.repeat(np.arange(c.column_start.size - 1), np.diff(c.column_start))
        j, i = np.divmod(columns, nu)
        u0, u1 = c.u_edges[i], c.u_edges[i + 1]
        v0, v1 = c.v_edges[j], c.v_edges[j + 1]
        if c.geographic:
            frame = self.current.frame
            assert frame is not None
            corners_u = np.stack([u0, u1, u0, u1], -1) / c.scale[2] + c.scale[0]
            corners_v = np.stack([v0, v0, v1, v1], -1) / c.scale[3] + c.scale[1]
            with np.errstate(invalid="ignore"):
                x, y, _ = frame.from_geodetic(np.clip(corners_v, -89.9, 89.9),
                                              np.clip(corners_u, -1e3, 1e3), 0.0)
            # edge cells reach to infinity: keep their unbounded sides unbounded
            x = np.where(np.isfinite(corners_u), x, np.sign(corners_u) * math.inf)
            y = np.where(np.isfinite(corners_v), y, np.sign(corners_v) * math.inf)
            # a corner at an infinite latitude (longitude) was projected from the clipped
            # pole (antimeridian): its x (y) is meaningless, so it does not widen the box
            x = np.where(np.isfinite(corners_v) | ~np.isfinite(corners_u), x, np.nan)
            y = np.where(np.isfinite(corners_u) | ~np.isfinite(corners_v), y, np.nan)
            u0, u1 = np.nanmin(x, -1), np.nanmax(x, -1)
            v0, v1 = np.nanmin(y, -1), np.nanmax(y, -1)
        boxes = np.stack([np.stack([u0, v0, c.run_bottom], -1),
                          np.stack([u1, v1, c.run_top], -1)], axis=1)
        boxes = np.clip(boxes, low, high)
        keep = np.all(boxes[:, 1] > boxes[:, 0], axis=-1)
        return boxes[keep]

    def mapped(self, points: ArrayLike) -> FloatArray:
        """phi(p): the points in the grid's scaled coordinates, ``(..., 3)``, m."""
        array = as_points(points)
        c = self._compiled
        if not c.geographic:
            return array
        frame = self.current.frame
        assert frame is not None
        lat, lon, _ = frame.to_geodetic(array[..., 0], array[..., 1], 0.0)
        lon = np.where(lon < c.scale[4], lon + 360.0, lon)
        return np.stack([(lon - c.scale[0]) * c.scale[2], (lat - c.scale[1]) * c.scale[3],
                         array[..., 2]], axis=-1)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """The field (m) at points ``(..., 3)`` -> ``(...)`` (numpy, every box: the definition)."""
        c = self._compiled
        p = self.mapped(points)
        flat = p.reshape(-1, 3)
        lows, highs = [], []
        nu = c.u_edges.size - 1
        for column in range(c.column_start.size - 1):
            j, i = divmod(column, nu)
            for r in range(c.column_start[column], c.column_start[column + 1]):
                lows.append((c.u_edges[i], c.v_edges[j], c.run_bottom[r]))
                highs.append((c.u_edges[i + 1], c.v_edges[j + 1], c.run_top[r]))
        out = np.full(flat.shape[0], c.reach / c.inv_stretch)
        if lows:
            low, high = np.array(lows), np.array(highs)
            for start in range(0, flat.shape[0], 256):
                q = flat[start:start + 256, None, :]
                with np.errstate(invalid="ignore"):
                    gaps = np.maximum(low - q, q - high)  # (n, boxes, 3): < 0 inside a slab
                outside = np.sqrt(np.sum(np.maximum(gaps, 0.0) ** 2, axis=-1))
                inside = np.minimum(np.max(gaps, axis=-1), 0.0)
                out[start:start + 256] = np.minimum(out[start:start + 256],
                                                    np.min(outside + inside, axis=-1))
        return (out * c.inv_stretch).reshape(p.shape[:-1])

    def __call__(self, points: ArrayLike) -> FloatArray:
        """The compiled value: ``(..., 3)`` -> ``(...)``."""
        from uuvkit.scene.land.kernels import land_min

        array = as_points(points)
        xyz = np.ascontiguousarray(array.reshape(-1, 3).T)
        out = np.full(xyz.shape[1], math.inf)
        land_min(xyz[0], xyz[1], xyz[2], *self._compiled[:-1], 0.0, out)
        return out.reshape(array.shape[:-1])

    def compiled(self) -> CompiledLand:
        """The kernel's arguments (shared; read them only)."""
        return self._compiled


@dataclass(frozen=True, kw_only=True, eq=False)
class CurrentLand:
    """The land of a scene's current grid as the land kind's solid source.

    A scene file names it only through ``[current]`` (the land kind has no table of its own).
    """

    current: CurrentField

    #: Its kind in :data:`uuvkit.scene.solids.SOLIDS`.
    solid_kind = "land"

    @property
    def label(self) -> str:
        """How messages name it."""
        return "land of the current field"

    def solid_field(self, site: SolidSite) -> LandField:
        """The land's field over the scene's bounds."""
        return LandField(current=self.current, lower=site.lower, upper=site.upper)
