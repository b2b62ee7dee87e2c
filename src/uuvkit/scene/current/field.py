"""The water's velocity in a scene: a constant, or a grid read from a CF NetCDF file.

A :class:`CurrentField` holds the velocity of the water (m/s, local frame: x east, y north,
z up) at the nodes of a rectilinear grid ``(time, depth, v, u)``:

* ``time``: seconds since the field's first time (:attr:`CurrentField.time_origin`, a
  ``numpy.datetime64`` when the file says when), one node for a steady field;
* ``depth``: m, positive down (z = -depth), increasing, not necessarily equally spaced (CMEMS
  levels are not);
* ``v, u``: latitude, longitude (degrees, ``geographic``; the scene's ``[origin]`` ties them
  to the local frame) or y, x (local metres).

The value at a point is the **trilinear** interpolation in (depth, v, u) of the node values,
**linear in time** between the two neighbouring times (so quadrilinear over the 16 corners);
outside the grid on any axis the value is that of the nearest edge (clamped), so a
constant field is a grid with one node on every axis and the callers never branch on the
kind. Land nodes (NaN or the fill value in the file) hold zero velocity, so the flow falls to
zero towards a coast over one cell; their solid is :class:`uuvkit.scene.land.field.LandField`.

For a lat/lon grid the file's eastward/northward components at each node are turned into local
x, y once, at load, along the node's own east and north directions (:func:`horizontal_basis`;
the meridians converge: at 60 degrees N, 10 km east of the origin, east differs from x by 0.16
degrees); the upward component is z.

:meth:`CurrentField.velocity` is the numpy definition; :func:`uuvkit.scene.current.kernels.
current_at` compiles the same formula over :meth:`CurrentField.packed` arrays, and the tests
compare both with scipy's ``RegularGridInterpolator``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError
from uuvkit.scene.checks import as_vector3
from uuvkit.scene.geodesy.frame import LocalFrame
from uuvkit.scene.primitives.obstacles import as_points

#: Most grid nodes of a current field (times x depths x rows x columns).
MAX_CURRENT_NODES = 20_000_000
#: Fastest current accepted, m/s (a guard against files in cm/s read as m/s).
MAX_CURRENT_SPEED = 20.0


class CurrentPack(NamedTuple):
    """A current field as arrays for :func:`uuvkit.scene.current.kernels.current_at`.

    Attributes
    ----------
    time : (nt,) s since the first time, increasing.
    depth : (nd,) m, positive down, increasing.
    v, u : (nv,), (nu,) latitude, longitude (degrees) or y, x (m), increasing.
    values : (nt, nd, nv, nu, 3) local-frame velocity (m/s) at the nodes, land 0.
    geographic : whether v, u are latitude and longitude.
    rotation : (3, 3) ENU rotation of the origin (identity for local grids).
    ecef0 : (3,) ECEF of the origin, m (zeros for local grids).
    """

    time: FloatArray
    depth: FloatArray
    v: FloatArray
    u: FloatArray
    values: FloatArray
    geographic: bool
    rotation: FloatArray
    ecef0: FloatArray


def _axis(values: Any, name: str, source: str) -> FloatArray:
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 1 or array.size < 1:
        raise SceneError(f"{name} must be a 1-D axis with at least one node", field=source)
    if not np.all(np.isfinite(array)):
        raise SceneError(f"{name} coordinates must be finite", field=source)
    if array.size > 1 and np.any(np.diff(array) <= 0.0):
        raise SceneError(f"{name} coordinates must be strictly increasing", field=source)
    return np.ascontiguousarray(array)


def node_axes(lat: FloatArray, lon: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """ECEF unit vectors east, north, up ``(..., 3)`` at geodetic (lat, lon) degrees."""
    la, lo = np.radians(lat), np.radians(lon)
    east = np.stack([-np.sin(lo), np.cos(lo), np.zeros_like(lo)], axis=-1)
    north = np.stack([-np.sin(la) * np.cos(lo), -np.sin(la) * np.sin(lo), np.cos(la)], axis=-1)
    up = np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], axis=-1)
    return east, north, up


def horizontal_basis(frame: LocalFrame, lat: FloatArray, lon: FloatArray) -> FloatArray:
    """``(nv, nu, 2, 2)``: the local (x, y) unit directions of east (``[..., 0, :]``) and
    north (``[..., 1, :]``) at the nodes (lat, lon) degrees.

    Each is the node's own east or north axis expressed in the origin's ENU frame, its small
    vertical part (the Earth's curvature: 1.6e-3 rad at 10 km) dropped and the rest scaled
    back to unit length: columns are vertical and z is height above the surface in a scene,
    so a horizontal current stays horizontal and keeps its speed.
    """
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    east, north, _ = node_axes(la, lo)
    out = np.stack([east @ frame.rotation().T, north @ frame.rotation().T], axis=-2)[..., :2]
    return np.asarray(out / np.linalg.norm(out, axis=-1, keepdims=True), dtype=np.float64)


def _locate(axis: FloatArray, value: FloatArray) -> tuple[Any, Any, FloatArray]:
    """Lower and upper node index and the weight of the upper one, clamped at the ends."""
    n = axis.size
    if n == 1:
        zero = np.zeros(value.shape, dtype=np.int64)
        return zero, zero, np.zeros(value.shape)
    clamped = np.clip(value, axis[0], axis[-1])
    i = np.clip(np.searchsorted(axis, clamped, side="right") - 1, 0, n - 2)
    w = (clamped - axis[i]) / (axis[i + 1] - axis[i])
    return i, i + 1, w


@dataclass(frozen=True, kw_only=True, eq=False)
class CurrentField:
    """Water velocity in the local frame (x east, y north, z up), m/s (module docstring).

    Build one with :meth:`constant`, :meth:`from_grid` or
    :func:`uuvkit.scene.current.reader.read_current`.

    Parameters
    ----------
    time, depth, v, u
        Node axes (see :class:`CurrentPack`).
    values
        ``(nt, nd, nv, nu, 3)`` local-frame velocity at the nodes, m/s (land 0).
    land
        ``(nd, nv, nu)`` True at land nodes (NaN or fill value in the file at some time).
    geographic
        Whether ``v, u`` are latitude and longitude (degrees).
    frame
        The scene's local frame (required for a lat/lon grid).
    time_origin
        The date of ``time = 0`` (``numpy.datetime64``), or None when the file has no time.
    file
        The file it was read from (None for a constant or an in-memory grid).
    """

    time: FloatArray
    depth: FloatArray
    v: FloatArray
    u: FloatArray
    values: FloatArray
    land: Any
    geographic: bool = False
    frame: LocalFrame | None = None
    time_origin: np.datetime64 | None = None
    file: str | None = None

    def __post_init__(self) -> None:
        source = "current.file" if self.file else "current"
        for name in ("time", "depth", "v", "u"):
            object.__setattr__(self, name, _axis(getattr(self, name), name, source))
        shape = (self.time.size, self.depth.size, self.v.size, self.u.size)
        if math.prod(shape) > MAX_CURRENT_NODES:
            raise SceneError(f"at most {MAX_CURRENT_NODES} grid nodes, got {math.prod(shape)}",
                             field=source)
        values = np.ascontiguousarray(self.values, dtype=np.float64)
        if values.shape != (*shape, 3):
            raise SceneError(f"values have shape {values.shape}, expected {(*shape, 3)}",
                             field=source)
        if not np.all(np.isfinite(values)):
            raise SceneError("velocities must be finite (land nodes hold 0)", field=source)
        land = np.ascontiguousarray(self.land, dtype=bool)
        if land.shape != shape[1:]:
            raise SceneError(f"land mask has shape {land.shape}, expected {shape[1:]}",
                             field=source)
        if self.geographic and self.frame is None:
            raise SceneError("a lat/lon current grid needs an [origin] table (latitude, "
                             "longitude)", field="current.file")
        values.setflags(write=False)
        land.setflags(write=False)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "land", land)

    # ------------------------------------------------------------------ constructors

    @classmethod
    def constant(cls, velocity: ArrayLike) -> CurrentField:
        """A uniform, steady current ``velocity`` (3,), m/s, local frame."""
        array = np.array(as_vector3(velocity, "current.velocity"))  # booleans, NaN refused
        speed = float(np.linalg.norm(array))
        if speed > MAX_CURRENT_SPEED:
            raise SceneError(f"|velocity| = {speed:.6g} m/s exceeds {MAX_CURRENT_SPEED} m/s",
                             field="current.velocity")
        zero = np.zeros(1)
        return cls(time=zero, depth=zero, v=zero, u=zero, values=array.reshape(1, 1, 1, 1, 3),
                   land=np.zeros((1, 1, 1), dtype=bool))

    @classmethod
    def from_grid(cls, *, east: ArrayLike, north: ArrayLike, up: ArrayLike | None = None,
                  time: ArrayLike, depth: ArrayLike, v: ArrayLike, u: ArrayLike,
                  geographic: bool = False, frame: LocalFrame | None = None,
                  time_origin: np.datetime64 | None = None, file: str | None = None
                  ) -> CurrentField:
        """A field from component grids ``(nt, nd, nv, nu)`` of the file's convention.

        ``east``, ``north``, ``up`` (m/s; ``up`` optional, 0) are the eastward, northward and
        upward velocity; NaN marks land. A node is land when ``east`` is NaN at any time; the
        other components must be NaN at exactly the same nodes and times, and the mask must
        not change with time (a NaN inside water is refused, not guessed).
        """
        source = "current.file" if file else "current"
        axes = [_axis(a, n, source) for a, n in ((time, "time"), (depth, "depth"),
                                                  (v, "latitude" if geographic else "y"),
                                                  (u, "longitude" if geographic else "x"))]
        shape = tuple(a.size for a in axes)
        names = ("uo", "vo", "wo")
        comps: list[FloatArray | None] = []
        for name, comp in zip(names, (east, north, up), strict=True):
            if comp is None:
                comps.append(None)
                continue
            array = np.asarray(comp, dtype=np.float64)
            if array.shape != shape:
                raise SceneError(f"{name} has shape {array.shape}, expected (time, depth, "
                                 f"{'lat, lon' if geographic else 'y, x'}) = {shape}",
                                 field=source)
            comps.append(array)
        assert comps[0] is not None
        mask = np.isnan(comps[0])
        for name, comp in zip(names[1:], comps[1:], strict=True):
            if comp is None:
                continue
            other = np.isnan(comp)
            if np.any(other != mask):
                where = np.argwhere(other != mask)[0]
                kind = "NaN" if other[tuple(where)] else "a value"
                raise SceneError(f"{name} has {kind} at node (time, depth, row, column) = "
                                 f"{tuple(int(i) for i in where)} where uo has "
                                 f"{'a value' if kind == 'NaN' else 'NaN'}", field=source)
        land = np.any(mask, axis=0)
        changing = mask != land[None]
        if np.any(changing):
            where = np.argwhere(changing)[0]
            raise SceneError(f"NaN inside water: node (time, depth, row, column) = "
                             f"{tuple(int(i) for i in where)} is NaN at some times only",
                             field=source)
        stacked = np.stack([np.zeros(shape) if c is None else np.where(mask, 0.0, c)
                            for c in comps], axis=-1)
        if not np.all(np.isfinite(stacked)):
            raise SceneError("velocities must be finite numbers or NaN (land)", field=source)
        speed = float(np.max(np.linalg.norm(stacked, axis=-1))) if stacked.size else 0.0
        if speed > MAX_CURRENT_SPEED:
            raise SceneError(f"a speed of {speed:.6g} m/s exceeds {MAX_CURRENT_SPEED} m/s: are "
                             "the velocities in m/s?", field=source)
        if geographic:
            if frame is None:
                raise SceneError("a lat/lon current grid needs an [origin] table (latitude, "
                                 "longitude)", field="current.file")
            basis = horizontal_basis(frame, axes[2], axes[3])  # (nv, nu, 2, 2)
            horizontal = (stacked[..., 0:1] * basis[..., 0, :]
                          + stacked[..., 1:2] * basis[..., 1, :])
            stacked = np.concatenate([horizontal, stacked[..., 2:3]], axis=-1)
        return cls(time=axes[0], depth=axes[1], v=axes[2], u=axes[3], values=stacked,
                   land=land, geographic=geographic, frame=frame, time_origin=time_origin,
                   file=file)

    # ------------------------------------------------------------------ properties

    @property
    def steady(self) -> bool:
        """True when the field has one time (t is ignored)."""
        return self.time.size == 1

    @property
    def is_constant(self) -> bool:
        """True for a uniform, steady field (one node on every axis)."""
        return self.values.shape[:4] == (1, 1, 1, 1)

    @property
    def max_speed(self) -> float:
        """The largest |c| on the grid, m/s."""
        return float(np.max(np.linalg.norm(self.values, axis=-1)))

    @property
    def duration(self) -> float:
        """Time span of the grid, s (0 for a steady field)."""
        return float(self.time[-1] - self.time[0])

    def field_time(self, when: str | np.datetime64) -> float:
        """Seconds since :attr:`time_origin` of a date (ISO 8601 text or ``datetime64``).

        Raises :class:`~uuvkit.errors.SceneError` when the field has no dates (a steady field
        or a file without a time axis) or ``when`` is not a date.
        """
        if self.time_origin is None:
            raise SceneError("the current field has no dates (steady, or no time axis in the "
                             "file): give the start time in seconds", field="current")
        try:
            date = np.datetime64(when, "ms")  # type: ignore[call-overload]
        except (ValueError, TypeError):
            raise SceneError(f"must be an ISO 8601 date such as 2026-03-01T12:00, got "
                             f"{when!r}", field="start_time") from None
        if np.isnat(date):
            raise SceneError(f"must be a date, got {when!r}", field="start_time")
        return float((date - self.time_origin) / np.timedelta64(1, "s"))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CurrentField):
            return NotImplemented
        if self.file is not None or other.file is not None:
            return self.file == other.file and self.frame == other.frame
        return (self.geographic == other.geographic and self.frame == other.frame
                and all(np.array_equal(getattr(self, n), getattr(other, n))
                        for n in ("time", "depth", "v", "u", "values", "land")))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        if self.is_constant:
            return f"CurrentField.constant({[float(c) for c in self.values[0, 0, 0, 0]]})"
        return f"CurrentField(file={self.file!r}, nodes={self.values.shape[:4]})"

    # ------------------------------------------------------------------ evaluation

    def grid_coordinates(self, points: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Depth (m, down), v and u (degrees or m) of local points ``(..., 3)``."""
        array = as_points(points)
        x, y, z = array[..., 0], array[..., 1], array[..., 2]
        if self.geographic:
            assert self.frame is not None
            lat, lon, _ = self.frame.to_geodetic(x, y, 0.0)
            lon = np.where(lon < self.u[0], lon + 360.0, lon)  # grids in [0, 360)
            return -z, lat, lon
        return -z, y, x

    def velocity(self, points: ArrayLike, t: float | ArrayLike = 0.0) -> FloatArray:
        """The water's velocity (m/s) at local points ``(..., 3)`` (m) and times ``t`` (s since
        :attr:`time_origin`, broadcast against the points) -> ``(..., 3)``. Land -> 0.

        The numpy definition (module docstring); a steady field ignores ``t``.
        """
        depth, v, u = self.grid_coordinates(points)
        times = np.broadcast_to(np.asarray(t, dtype=np.float64), depth.shape)
        index = [_locate(axis, np.asarray(c, dtype=np.float64)) for axis, c in
                 ((self.time, times), (self.depth, depth), (self.v, v), (self.u, u))]
        out = np.zeros((*depth.shape, 3))
        for corner in range(16):
            weight = np.ones(depth.shape)
            nodes = []
            for bit, (lo, hi, w) in enumerate(index):
                upper = (corner >> (3 - bit)) & 1
                nodes.append(hi if upper else lo)
                weight = weight * (w if upper else 1.0 - w)
            out += weight[..., None] * self.values[nodes[0], nodes[1], nodes[2], nodes[3]]
        return out

    def packed(self) -> CurrentPack:
        """The arrays of :class:`CurrentPack` (shared; read them only)."""
        frame = self.frame if self.geographic else None
        return CurrentPack(
            time=self.time, depth=self.depth, v=self.v, u=self.u, values=self.values,
            geographic=bool(self.geographic),
            rotation=np.ascontiguousarray(frame.rotation() if frame else np.eye(3)),
            ecef0=np.ascontiguousarray(frame.ecef_origin() if frame else np.zeros(3)))

    def compiled_velocity(self, points: ArrayLike, t: float | ArrayLike = 0.0) -> FloatArray:
        """:meth:`velocity` through the compiled kernel (same numbers): ``(..., 3)``."""
        from uuvkit.scene.current.kernels import current_many

        array = as_points(points)
        xyz = np.ascontiguousarray(array.reshape(-1, 3))
        times = np.ascontiguousarray(np.broadcast_to(np.asarray(t, dtype=np.float64),
                                                     array.shape[:-1]).reshape(-1))
        out = np.empty_like(xyz)
        current_many(self.packed(), xyz, times, out)
        return out.reshape(array.shape)

    # ------------------------------------------------------------------ description

    def summary(self) -> str:
        """Extent, depth levels, time span and maximum speed, one line."""
        if self.is_constant:
            c = self.values[0, 0, 0, 0]
            return (f"constant [{c[0]:.6g}, {c[1]:.6g}, {c[2]:.6g}] m/s "
                    f"(|c| = {self.max_speed:.4g} m/s)")
        unit = "deg" if self.geographic else "m"
        names = ("lat", "lon") if self.geographic else ("y", "x")
        times = f"{self.time.size} time(s)"
        if not self.steady:
            start = f" from {self.time_origin}" if self.time_origin is not None else ""
            times += f" over {self.duration:.6g} s{start}"
        land = int(np.count_nonzero(self.land))
        return (f"{self.u.size} x {self.v.size} nodes, {names[1]} {self.u[0]:.8g}..{self.u[-1]:.8g}"
                f" {unit}, {names[0]} {self.v[0]:.8g}..{self.v[-1]:.8g} {unit}, "
                f"{self.depth.size} depth level(s) {self.depth[0]:.4g}..{self.depth[-1]:.4g} m, "
                f"{times}, max speed {self.max_speed:.4g} m/s, {land} land node(s)")


def check_current_covers(current: CurrentField, lower: ArrayLike, upper: ArrayLike) -> None:
    """Refuse a grid that does not cover the bounds (x, y; depth below the first level).

    Above the first depth level the value is that level's (CMEMS's first level is 0.49 m deep,
    so the surface layer is always above it); axes with one node are uniform and cover
    everything.
    """
    low = np.asarray(lower, dtype=np.float64)
    high = np.asarray(upper, dtype=np.float64)
    if current.is_constant:
        return
    xs = np.linspace(low[0], high[0], 33)
    ys = np.linspace(low[1], high[1], 33)
    gx, gy = np.meshgrid(xs, ys)
    _, vv, uu = current.grid_coordinates(np.stack([gx, gy, np.zeros_like(gx)], axis=-1))
    unit = "degrees" if current.geographic else "m"
    names = ("latitude", "longitude") if current.geographic else ("y", "x")
    where = f"{Path(current.file).name}: " if current.file else ""
    for name, axis, values in ((names[1], current.u, uu), (names[0], current.v, vv)):
        if axis.size > 1 and (values.min() < axis[0] or values.max() > axis[-1]):
            raise SceneError(f"{where}the grid's {name} {axis[0]:.9g}..{axis[-1]:.9g} {unit} "
                             f"does not cover the bounds ({values.min():.9g}.."
                             f"{values.max():.9g} {unit})",
                             field="current.file")
    deepest = -float(low[2])
    if current.depth.size > 1 and current.depth[-1] < deepest:
        raise SceneError(f"{where}the grid's deepest level ({current.depth[-1]:.6g} m) is above "
                         f"the bounds' bottom ({deepest:.6g} m deep)", field="current.file")
