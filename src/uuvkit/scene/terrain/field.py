"""The seabed as a solid: a regular elevation grid, bilinear in its own coordinates.

A :class:`TerrainGrid` holds elevations (m, negative below the sea surface, GEBCO's
convention) at the nodes of a regular grid in its own coordinates: local metres (u = x east,
v = y north) or degrees (u = longitude, v = latitude) with a :class:`~uuvkit.scene.geodesy.frame.
LocalFrame` tying the scene to the Earth. The seabed surface is ``z = h(x, y)``, h the bilinear
interpolation of the grid at (u, v) (for a lat/lon grid: local (x, y, 0) -> (lat, lon) through
the ENU plane, then bilinear in lat/lon). Everything below is solid.

:class:`TerrainField` is a certified lower bound of the Euclidean distance to that solid::

    f(p) = min( (z - h(x, y)) / sqrt(1 + L^2),  R )

with L an upper bound of |grad h| over every cell within R (horizontally) of the bounds and R
the field's ``reach``. *Lower bound*: for the nearest solid point q of a point p above the
seabed, either |p - q| >= R >= f, or q lies within R of p, so h is L-Lipschitz between them and
``z - h(x, y) <= (z_p - z_q) + L |xy_p - xy_q| <= sqrt(1 + L^2) |p - q|`` (Cauchy-Schwarz).
*1-Lipschitz*: ``|d(z - h)| <= |dz| + L |dxy| <= sqrt(1 + L^2) |dp|``, and the clamp keeps it.
So the guarantee is ``Guarantee.lower_bound(1.0)``, the same constant the certificate uses
for exact fields; the tests sample it.

Above the seabed the field is raised to ``min(D_S, cover_cap)``, the distance to a cover of the
bilinear cells (:mod:`uuvkit.scene.terrain.cover_kernels`; also a 1-Lipschitz lower bound, and
so is the max of both), unless ``1 / sqrt(1 + L^2) >= SLOPE_TIGHT``: then the slope bound alone
is within 1 % of the exact distance (which is at most the vertical gap) and the cover cap is 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray, IntArray
from uuvkit.errors import SceneError
from uuvkit.scene.field import Guarantee
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.primitives.obstacles import as_points
from uuvkit.scene.terrain.cover import (
    COVER_BLOCK,
    COVER_CAP,
    COVER_CELLS,
    cover_distance_reference,
    cover_pyramid,
    placement_bend,
)

#: Most nodes of a terrain grid (5000 x 5000; 200 MB as float64).
MAX_GRID_NODES = 25_000_000
#: Smallest reach R of the terrain field, m (see the module docstring); also >= 10 cells.
MIN_REACH = 25.0
#: Slope-bound factor ``1 / sqrt(1 + L^2)`` from which the cover is not searched (cover cap 0):
#: the exact distance is at most the vertical gap, so for L <= 0.1425 the slope bound alone is
#: at least 99 % of it wherever the reach allows, and the search (microseconds a point, most of
#: a robust plan's time on a 2000 x 2000 grid) could raise the field by less than 1 %.
SLOPE_TIGHT = 0.99
#: Most blocks per axis of the elevation-range lattice (:func:`block_ranges`).
MAX_BLOCKS = 256
#: Widening of each block's elevation range, m: far above the rounding of a bilinear value
#: (a few ulps of the elevations), so that a point below or above the range is so for the
#: computed value too.
BLOCK_TOLERANCE = 1e-9
#: Relative margin on the slope bound of a lat/lon grid (the ENU -> lat/lon Jacobian, taken at
#: the corners of the region, varies by less than 1e-6 relative over 100 km).
JACOBIAN_MARGIN = 1e-4


class CompiledTerrain(NamedTuple):
    """A terrain field as arguments of :func:`uuvkit.scene.terrain.kernels.terrain_min`.

    ``top`` is the grid's highest elevation (m); ``blocks (nby, nbx, 2)`` the elevation range
    (m, widened by :data:`BLOCK_TOLERANCE`) over each square block of edge ``bsize`` (m) of
    a lattice in local (x, y) from ``(bx0, by0)`` (:func:`block_ranges`); ``cover_cap`` (m) the
    distance the cell cover is searched to, ``pyramid`` and ``levels`` the highest cover point
    (m) of blocks of ``block 2^l x block 2^l`` cells, level by level
    (:func:`~uuvkit.scene.terrain.cover.cover_pyramid`) and ``bend`` (m)
    the allowance for placing lat/lon cells by the local Jacobian
    (:mod:`uuvkit.scene.terrain.cover_kernels`).
    """

    u0: float
    du: float
    v0: float
    dv: float
    elevation: FloatArray
    geographic: bool
    rotation: FloatArray
    ecef0: FloatArray
    inv_scale: float
    reach: float
    top: float
    bx0: float
    by0: float
    bsize: float
    blocks: FloatArray
    cover_cap: float
    pyramid: FloatArray
    levels: IntArray
    block: int
    bend: float
    kind: str = "terrain"


@dataclass(frozen=True, kw_only=True, eq=False)
class TerrainGrid:
    """Elevations on a regular grid.

    Parameters
    ----------
    u, v
        ``(nu,)``, ``(nv,)`` increasing, equally spaced node coordinates: x, y in m, or
        longitude, latitude in degrees (``geographic``).
    elevation
        ``(nv, nu)`` elevations, m (NaN where the file has no data).
    geographic
        Whether u, v are longitude and latitude.
    name
        What errors call it (the file).
    uncertainty
        ``(nv, nu)`` vertical uncertainty (m) the elevations were raised by (``[terrain]
        uncertainty = K`` times it), or None; NaN where the file has none.
    """

    u: FloatArray
    v: FloatArray
    elevation: FloatArray
    geographic: bool = False
    name: str = "terrain"
    uncertainty: FloatArray | None = None

    def __post_init__(self) -> None:
        u = np.asarray(self.u, dtype=np.float64)
        v = np.asarray(self.v, dtype=np.float64)
        elevation = np.ascontiguousarray(self.elevation, dtype=np.float64)
        if u.ndim != 1 or v.ndim != 1 or u.size < 2 or v.size < 2:
            raise SceneError("a grid needs at least 2 x 2 nodes", field=self.name)
        if elevation.shape != (v.size, u.size):
            raise SceneError(f"elevation has shape {elevation.shape}, expected "
                             f"{(v.size, u.size)}", field=self.name)
        if u.size * v.size > MAX_GRID_NODES:
            raise SceneError(f"at most {MAX_GRID_NODES} grid nodes, got {u.size * v.size}",
                             field=self.name)
        for label, axis in (("x" if not self.geographic else "longitude", u),
                            ("y" if not self.geographic else "latitude", v)):
            step = np.diff(axis)
            if not np.all(np.isfinite(axis)) or np.any(step <= 0) or \
                    np.max(np.abs(step - step.mean())) > 1e-6 * abs(step.mean()) + 1e-12:
                raise SceneError(f"{label} coordinates must be increasing and equally spaced",
                                 field=self.name)
            # no survey grid is finer than a millimetre (1e-8 degree ~ 1.1 mm); finer spacings
            # are a units mistake, and the cover's cell search and its Jacobian lose meaning
            finest, unit = (1e-8, "degree") if self.geographic else (1e-3, "m")
            if step.mean() < finest:
                hint = ("; the coordinates look like longitude/latitude degrees read as metres: "
                        'name the axes lon/lat, or set [terrain] crs = "EPSG:4326"'
                        if not self.geographic and -180.0 <= u[0] and u[-1] <= 360.0
                        and -90.0 <= v[0] and v[-1] <= 90.0 else ": wrong units?")
                raise SceneError(f"{label} spacing {step.mean():.3g} {unit} is below "
                                 f"{finest:g} {unit}{hint}", field=self.name)
        if self.uncertainty is not None:
            uncertainty = np.asarray(self.uncertainty, dtype=np.float64)
            if uncertainty.shape != elevation.shape:
                raise SceneError(f"uncertainty has shape {uncertainty.shape}, expected "
                                 f"{elevation.shape}", field=self.name)
            object.__setattr__(self, "uncertainty", uncertainty)
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "v", v)
        object.__setattr__(self, "elevation", elevation)

    def raised(self, factor: float) -> TerrainGrid:
        """The grid with every elevation raised by ``factor`` (>= 0) times its uncertainty (m);
        ``factor = 0`` returns the grid itself (its uncertainty dropped)."""
        if factor == 0.0:
            return TerrainGrid(u=self.u, v=self.v, elevation=self.elevation,
                               geographic=self.geographic, name=self.name)
        if self.uncertainty is None:
            raise SceneError(f"{self.name} has no uncertainty layer (a BAG has one)",
                             field="terrain.uncertainty")
        return TerrainGrid(u=self.u, v=self.v, elevation=self.elevation + factor
                           * self.uncertainty, geographic=self.geographic, name=self.name,
                           uncertainty=self.uncertainty)

    @property
    def du(self) -> float:
        """Node spacing along u (m or degrees)."""
        return float((self.u[-1] - self.u[0]) / (self.u.size - 1))

    @property
    def dv(self) -> float:
        """Node spacing along v (m or degrees)."""
        return float((self.v[-1] - self.v[0]) / (self.v.size - 1))

    def at(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """Bilinear elevation (m) at grid coordinates (numpy; the definition), clamped."""
        uu, vv = np.broadcast_arrays(np.asarray(u, dtype=np.float64),
                                     np.asarray(v, dtype=np.float64))
        nv, nu = self.elevation.shape
        fu = np.clip((uu - self.u[0]) / self.du, 0.0, nu - 1.0)
        fv = np.clip((vv - self.v[0]) / self.dv, 0.0, nv - 1.0)
        i = np.minimum(fu.astype(np.int64), nu - 2)
        j = np.minimum(fv.astype(np.int64), nv - 2)
        s, t = fu - i, fv - j
        e = self.elevation
        return ((1 - t) * ((1 - s) * e[j, i] + s * e[j, i + 1])
                + t * ((1 - s) * e[j + 1, i] + s * e[j + 1, i + 1]))


def _region(grid: TerrainGrid, frame: LocalFrame | None, lower: FloatArray, upper: FloatArray,
            pad: float) -> tuple[slice, slice, FloatArray]:
    """Cell index ranges (rows, columns) covering the local rectangle ``[lower, upper]``
    (x, y) padded by ``pad`` m, and the Jacobian bound ``|d(u, v)/d(x, y)|`` entries (2, 2)."""
    xs = np.linspace(lower[0] - pad, upper[0] + pad, 9)
    ys = np.linspace(lower[1] - pad, upper[1] + pad, 9)
    gx, gy = np.meshgrid(xs, ys)
    if grid.geographic:
        assert frame is not None
        lat, lon, _ = frame.to_geodetic(gx, gy, 0.0)
        uu, vv = lon, lat
        step = 1.0
        lat_p, lon_p, _ = frame.to_geodetic(gx + step, gy, 0.0)
        lat_q, lon_q, _ = frame.to_geodetic(gx, gy + step, 0.0)
        jac = np.array([[np.max(np.abs(lon_p - lon)), np.max(np.abs(lon_q - lon))],
                        [np.max(np.abs(lat_p - lat)), np.max(np.abs(lat_q - lat))]])
        jac = jac / step * (1.0 + JACOBIAN_MARGIN)
    else:
        uu, vv = gx, gy
        jac = np.eye(2)
    i0 = int(np.clip(np.floor((uu.min() - grid.u[0]) / grid.du), 0, grid.u.size - 2))
    i1 = int(np.clip(np.ceil((uu.max() - grid.u[0]) / grid.du), 1, grid.u.size - 1))
    j0 = int(np.clip(np.floor((vv.min() - grid.v[0]) / grid.dv), 0, grid.v.size - 2))
    j1 = int(np.clip(np.ceil((vv.max() - grid.v[0]) / grid.dv), 1, grid.v.size - 1))
    return slice(j0, j1), slice(i0, i1), jac


def slope_bound(grid: TerrainGrid, frame: LocalFrame | None, lower: FloatArray,
                upper: FloatArray, pad: float) -> float:
    """L >= |grad h| (dimensionless) over the cells within ``pad`` m of the rectangle.

    In a cell the bilinear h has ``dh/du`` between its two u-edge differences over du (it is
    linear in v) and likewise ``dh/dv``; through the Jacobian bound J of (x, y) -> (u, v),
    ``|dh/dx| <= J_uu |dh/du| + J_vx |dh/dv|`` and ``|dh/dy|`` alike.
    """
    rows, cols, jac = _region(grid, frame, lower, upper, pad)
    e = grid.elevation[rows.start:rows.stop + 1, cols.start:cols.stop + 1]
    hu = np.abs(np.diff(e, axis=1)) / grid.du  # (r + 1, c)
    hv = np.abs(np.diff(e, axis=0)) / grid.dv  # (r, c + 1)
    hu_cell = np.maximum(hu[:-1], hu[1:])
    hv_cell = np.maximum(hv[:, :-1], hv[:, 1:])
    gx = jac[0, 0] * hu_cell + jac[1, 0] * hv_cell
    gy = jac[0, 1] * hu_cell + jac[1, 1] * hv_cell
    slope = np.hypot(gx, gy)
    if not np.all(np.isfinite(slope)):
        return math.inf
    return float(np.max(slope))


def block_ranges(grid: TerrainGrid, frame: LocalFrame | None, lower: FloatArray,
                 upper: FloatArray) -> tuple[float, float, float, FloatArray]:
    """Elevation ranges over a lattice of square blocks in local (x, y) covering the bounds.

    Returns the lattice's corner ``(bx0, by0)`` and edge ``bsize`` (m) and ``blocks (nby,
    nbx, 2)``: the lowest and highest node elevation (m) of every grid cell that the block's
    image in grid coordinates touches, widened by :data:`BLOCK_TOLERANCE`. The bilinear value
    in a cell lies between its four nodes, so ``low <= h <= high`` over the block. For a lat/lon
    grid the image of a block is taken as the box of its corners' images padded by one cell and
    by ``b^2 / 1e5`` m: the ENU -> lat/lon map bends a block edge of b m by about b^2 / (8 R),
    R ~ 6.4e6 m the Earth's radius (1.8 mm for b = 300 m; the pad is 60 times that).
    Off the lattice the kernels fall back to the grid's highest elevation.
    """
    extent = np.maximum(upper[:2] - lower[:2], 1e-9)
    cell = min(TerrainField.spacing(grid, frame))
    bsize = max(float(np.max(extent)) / MAX_BLOCKS, cell)
    nb = np.ceil(extent / bsize).astype(np.int64) + 2  # one block of margin each side
    bx0, by0 = float(lower[0] - bsize), float(lower[1] - bsize)
    xs = bx0 + bsize * np.arange(nb[0] + 1)
    ys = by0 + bsize * np.arange(nb[1] + 1)
    gx, gy = np.meshgrid(xs, ys)  # (nby + 1, nbx + 1) corners
    if grid.geographic:
        assert frame is not None
        lat, lon, _ = frame.to_geodetic(gx, gy, 0.0)
        uu, vv = lon, lat
        bend = bsize**2 / 1e5  # m; see above
        _, _, jac = _region(grid, frame, lower, upper, bsize)
        pad_u = grid.du + float(np.max(jac[0])) * bend
        pad_v = grid.dv + float(np.max(jac[1])) * bend
    else:
        uu, vv = gx, gy
        pad_u, pad_v = grid.du, grid.dv
    corners_u = np.stack([uu[:-1, :-1], uu[:-1, 1:], uu[1:, :-1], uu[1:, 1:]])
    corners_v = np.stack([vv[:-1, :-1], vv[:-1, 1:], vv[1:, :-1], vv[1:, 1:]])
    nv, nu = grid.elevation.shape
    i0 = np.clip(np.floor((corners_u.min(axis=0) - pad_u - grid.u[0]) / grid.du), 0, nu - 1)
    i1 = np.clip(np.ceil((corners_u.max(axis=0) + pad_u - grid.u[0]) / grid.du), 0, nu - 1)
    j0 = np.clip(np.floor((corners_v.min(axis=0) - pad_v - grid.v[0]) / grid.dv), 0, nv - 1)
    j1 = np.clip(np.ceil((corners_v.max(axis=0) + pad_v - grid.v[0]) / grid.dv), 0, nv - 1)
    from uuvkit.scene.terrain.kernels import node_ranges

    blocks = node_ranges(grid.elevation, j0.astype(np.int64), j1.astype(np.int64),
                         i0.astype(np.int64), i1.astype(np.int64))
    finite = np.isfinite(blocks)
    blocks[..., 0] = np.where(finite[..., 0], blocks[..., 0] - BLOCK_TOLERANCE, -math.inf)
    blocks[..., 1] = np.where(finite[..., 1], blocks[..., 1] + BLOCK_TOLERANCE, math.inf)
    return bx0, by0, bsize, np.ascontiguousarray(blocks)


def check_covers(grid: TerrainGrid, frame: LocalFrame | None, lower: FloatArray,
                 upper: FloatArray) -> None:
    """Refuse a grid that does not cover the bounds (x, y) or has NaN cells inside them."""
    xs = np.linspace(lower[0], upper[0], 33)
    ys = np.linspace(lower[1], upper[1], 33)
    gx, gy = np.meshgrid(xs, ys)
    if grid.geographic:
        if frame is None:
            raise SceneError("a lat/lon grid needs an [origin] table", field="terrain.file")
        lat, lon, _ = frame.to_geodetic(gx, gy, 0.0)
        uu, vv = lon, lat
    else:
        uu, vv = gx, gy
    unit = "degrees" if grid.geographic else "m"
    if uu.min() < grid.u[0] or uu.max() > grid.u[-1] or vv.min() < grid.v[0] \
            or vv.max() > grid.v[-1]:
        if not grid.geographic and _looks_like_degrees(grid):
            raise SceneError(
                f"the grid's x {grid.u[0]:.9g}..{grid.u[-1]:.9g}, y {grid.v[0]:.9g}.."
                f"{grid.v[-1]:.9g} look like longitude/latitude degrees read as metres: name "
                'the axes lon/lat, or set [terrain] crs = "EPSG:4326"', field="terrain.file")
        raise SceneError(
            f"the grid ({grid.u[0]:.9g}..{grid.u[-1]:.9g}, {grid.v[0]:.9g}..{grid.v[-1]:.9g} "
            f"{unit}) does not cover the bounds ({uu.min():.9g}..{uu.max():.9g}, "
            f"{vv.min():.9g}..{vv.max():.9g} {unit})", field="terrain.file")
    rows, cols, _ = _region(grid, frame, lower, upper, 0.0)
    block = grid.elevation[rows.start:rows.stop + 1, cols.start:cols.stop + 1]
    if grid.uncertainty is not None:
        spread = grid.uncertainty[rows.start:rows.stop + 1, cols.start:cols.stop + 1]
        unknown = int(np.count_nonzero(~np.isfinite(spread)))
        if unknown:
            raise SceneError(f"{unknown} node(s) inside the bounds have no uncertainty (NaN): "
                             "set uncertainty = 0 to plan on the surveyed elevations alone",
                             field="terrain.uncertainty")
    bad = int(np.count_nonzero(~np.isfinite(block)))
    if bad:
        raise SceneError(f"{bad} NaN or nodata node(s) inside the bounds", field="terrain.file")


def _looks_like_degrees(grid: TerrainGrid) -> bool:
    """A local grid whose coordinates fit longitude/latitude and whose nodes are less than
    0.01 apart (about 1 km in degrees, 1 cm in metres): probably degrees read as metres."""
    return bool(-180.0 <= grid.u[0] and grid.u[-1] <= 360.0 and -90.0 <= grid.v[0]
                and grid.v[-1] <= 90.0 and max(grid.du, grid.dv) < 0.01)


@dataclass(frozen=True, kw_only=True, eq=False)
class TerrainField:
    """The seabed's certified lower-bound distance (see the module docstring), m.

    Parameters
    ----------
    grid
        The elevations.
    frame
        The local frame (required for a lat/lon grid).
    lower, upper
        The scene's bounds (m); the slope bound L is taken over the cells within ``reach``
        of their (x, y) rectangle.
    reach
        R, m (default: the larger of :data:`MIN_REACH` and 10 cells).
    """

    grid: TerrainGrid
    frame: LocalFrame | None
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    reach: float | None = None
    _compiled: CompiledTerrain = field(init=False, repr=False)

    def __post_init__(self) -> None:
        lower = np.asarray(self.lower, dtype=np.float64)
        upper = np.asarray(self.upper, dtype=np.float64)
        if self.grid.geographic and self.frame is None:
            raise SceneError("a lat/lon grid needs an [origin] table", field="terrain.file")
        reach = self.reach
        if reach is None:
            cell = self.resolution()
            reach = max(MIN_REACH, 10.0 * max(cell))
        object.__setattr__(self, "reach", float(reach))
        slope = slope_bound(self.grid, self.frame, lower, upper, float(reach))
        if not math.isfinite(slope):
            raise SceneError("NaN or nodata nodes near the bounds", field="terrain.file")
        frame = self.frame
        rotation = frame.rotation() if frame is not None else np.eye(3)
        ecef0 = frame.ecef_origin() if frame is not None else np.zeros(3)
        finite = self.grid.elevation[np.isfinite(self.grid.elevation)]
        bx0, by0, bsize, blocks = block_ranges(self.grid, frame, lower, upper)
        cap = min(COVER_CAP, float(reach), COVER_CELLS * min(self.resolution()))
        cover = self.grid.elevation
        if 1.0 / math.sqrt(1.0 + slope * slope) >= SLOPE_TIGHT:
            cap, cover = 0.0, np.zeros((2, 2))  # tight enough: no cover search, no pyramid
        cells = max(self.resolution())
        pyramid, levels = cover_pyramid(cover, COVER_BLOCK)
        bend = placement_bend(frame if self.grid.geographic else None, lower - reach,
                              upper + reach, cap + 2.0 * math.sqrt(2.0) * cells)
        object.__setattr__(self, "_compiled", CompiledTerrain(
            u0=float(self.grid.u[0]), du=self.grid.du, v0=float(self.grid.v[0]),
            dv=self.grid.dv, elevation=self.grid.elevation, geographic=self.grid.geographic,
            rotation=np.ascontiguousarray(rotation), ecef0=ecef0,
            inv_scale=1.0 / math.sqrt(1.0 + slope * slope), reach=float(reach),
            top=float(finite.max()) if finite.size else 0.0, bx0=bx0, by0=by0, bsize=bsize,
            blocks=blocks, cover_cap=cap, pyramid=pyramid, levels=levels, block=COVER_BLOCK,
            bend=bend))

    @property
    def slope(self) -> float:
        """The slope bound L used (dimensionless)."""
        return math.sqrt(1.0 / self._compiled.inv_scale**2 - 1.0)

    def resolution(self) -> tuple[float, float]:
        """Node spacing (m) along x and y (for lat/lon: at the origin)."""
        return TerrainField.spacing(self.grid, self.frame)

    @staticmethod
    def spacing(grid: TerrainGrid, frame: LocalFrame | None) -> tuple[float, float]:
        """Node spacing (m) of ``grid`` along x and y (for lat/lon: at the frame's origin)."""
        if not grid.geographic:
            return grid.du, grid.dv
        assert frame is not None
        lat = math.radians(frame.latitude)
        from uuvkit.scene.geodesy.frame import WGS84_A, WGS84_E2

        w = math.sqrt(1.0 - WGS84_E2 * math.sin(lat) ** 2)
        meridian = WGS84_A * (1.0 - WGS84_E2) / w**3
        normal = WGS84_A / w
        return (math.radians(grid.du) * normal * math.cos(lat),
                math.radians(grid.dv) * meridian)

    @property
    def guarantee(self) -> Guarantee:
        """A lower bound of the Euclidean distance, 1-Lipschitz (module docstring)."""
        return Guarantee.lower_bound(1.0)

    def height(self, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """Seabed elevation h(x, y) (m) at local points (numpy)."""
        if self.grid.geographic:
            assert self.frame is not None
            lat, lon, _ = self.frame.to_geodetic(x, y, 0.0)
            return self.grid.at(lon, lat)
        return self.grid.at(x, y)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """The field (m) at points ``(..., 3)`` -> ``(...)`` (numpy; the definition): the slope
        bound ``old``, raised above the seabed to ``min(D_S, cover_cap)`` (the cover's distance,
        :func:`~uuvkit.scene.terrain.cover.cover_distance_reference`, one point at a time,
        searched within the vertical gap: the point straight below is in the cover)."""
        array = as_points(points)
        flat = array.reshape(-1, 3)
        c = self._compiled
        gap = flat[:, 2] - self.height(flat[:, 0], flat[:, 1])
        value = np.minimum(gap * c.inv_scale, c.reach)
        frame = self.frame if self.grid.geographic else None
        for k in np.flatnonzero((gap > 0) & (value < c.cover_cap) & (c.inv_scale < 1.0)):
            tight = cover_distance_reference(c.elevation, c.u0, c.du, c.v0, c.dv, frame,
                                             flat[k], min(c.cover_cap, gap[k]), c.bend)
            value[k] = max(value[k], tight)
        return value.reshape(array.shape[:-1])

    def __call__(self, points: ArrayLike) -> FloatArray:
        """The compiled value: ``(..., 3)`` -> ``(...)``."""
        from uuvkit.scene.terrain.kernels import terrain_min

        array = as_points(points)
        xyz = np.ascontiguousarray(array.reshape(-1, 3).T)
        out = np.full(xyz.shape[1], math.inf)
        terrain_min(xyz[0], xyz[1], xyz[2], *self._compiled[:-1], 0.0, out)
        return out.reshape(array.shape[:-1])

    def compiled(self) -> CompiledTerrain:
        """The kernel's arguments (shared; read them only)."""
        return self._compiled
