"""The local frame of a scene on the Earth: the WGS 84 tangent plane (ENU) at ``[origin]``.

x east, y north, z up, metres, origin on the ellipsoid (the sea surface, z = 0) at the given
latitude and longitude. :class:`LocalFrame` converts both ways with plain numpy formulas
(ENU -> ECEF is a rotation and a shift; ECEF -> geodetic by Bowring's iteration, converged to
below 1e-12 degrees at sea level), the same ones :mod:`uuvkit.scene.terrain.kernels` compiles;
:meth:`LocalFrame.to_geodetic_pyproj` does the same through pyproj's ``topocentric``
conversion, against which the tests check them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError

#: WGS 84 semi-major axis, m.
WGS84_A = 6378137.0
#: WGS 84 flattening.
WGS84_F = 1.0 / 298.257223563
#: First eccentricity squared.
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
#: Bowring iterations of ECEF -> geodetic.
ITERATIONS = 4


def ecef_from_geodetic(lat_deg: ArrayLike, lon_deg: ArrayLike, height: ArrayLike = 0.0
                       ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """ECEF (m) of geodetic latitude, longitude (degrees) and ellipsoidal height (m)."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    h = np.asarray(height, dtype=np.float64)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    return ((n + h) * np.cos(lat) * np.cos(lon), (n + h) * np.cos(lat) * np.sin(lon),
            (n * (1.0 - WGS84_E2) + h) * np.sin(lat))


def geodetic_from_ecef(x: ArrayLike, y: ArrayLike, z: ArrayLike
                       ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Latitude, longitude (degrees) and height (m) of ECEF points (Bowring's iteration)."""
    x, y, z = (np.asarray(v, dtype=np.float64) for v in (x, y, z))
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    lat = np.arctan2(z, p * (1.0 - WGS84_E2))
    for _ in range(ITERATIONS):
        n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
        h = p / np.cos(lat) - n
        lat = np.arctan2(z, p * (1.0 - WGS84_E2 * n / (n + h)))
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    h = p / np.cos(lat) - n
    return np.degrees(lat), np.degrees(lon), h


@dataclass(frozen=True, kw_only=True)
class LocalFrame:
    """The ENU tangent plane of WGS 84 at (latitude, longitude), degrees, height 0.

    Parameters
    ----------
    latitude
        Degrees, in [-89, 89] (the plane is ill-suited to the poles).
    longitude
        Degrees, in [-180, 360).
    """

    latitude: float
    longitude: float

    def __post_init__(self) -> None:
        for name, low, high in (("latitude", -89.0, 89.0), ("longitude", -180.0, 360.0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not math.isfinite(value) or not low <= value <= high:
                raise SceneError(f"must be a number in [{low}, {high}] degrees, got {value!r}",
                                 field=f"origin.{name}")
            object.__setattr__(self, name, float(value))

    def rotation(self) -> FloatArray:
        """``(3, 3)`` rows e, n, u: ENU = R (ECEF - ECEF0)."""
        lat, lon = math.radians(self.latitude), math.radians(self.longitude)
        sl, cl, sp, cp = math.sin(lon), math.cos(lon), math.sin(lat), math.cos(lat)
        return np.array([[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]])

    def ecef_origin(self) -> FloatArray:
        """ECEF of the origin, m ``(3,)``."""
        return np.array([float(v) for v in ecef_from_geodetic(self.latitude, self.longitude)])

    def to_geodetic(self, x: ArrayLike, y: ArrayLike, z: ArrayLike = 0.0
                    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Latitude, longitude (degrees), height (m) of local points (m)."""
        enu = np.stack(np.broadcast_arrays(*(np.asarray(v, dtype=np.float64)
                                             for v in (x, y, z))), axis=-1)
        ecef = enu @ self.rotation() + self.ecef_origin()
        return geodetic_from_ecef(ecef[..., 0], ecef[..., 1], ecef[..., 2])

    def from_geodetic(self, lat: ArrayLike, lon: ArrayLike, height: ArrayLike = 0.0
                      ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Local x, y, z (m) of geodetic points (degrees, m)."""
        ecef = np.stack(np.broadcast_arrays(*ecef_from_geodetic(lat, lon, height)), axis=-1)
        enu = (ecef - self.ecef_origin()) @ self.rotation().T
        return enu[..., 0], enu[..., 1], enu[..., 2]

    def _pyproj(self) -> Any:
        from pyproj import Transformer

        return Transformer.from_pipeline(
            "+proj=pipeline +step +proj=axisswap +order=2,1 +step +proj=unitconvert "
            "+xy_in=deg +xy_out=rad +step +proj=cart +ellps=WGS84 +step +proj=topocentric "
            f"+ellps=WGS84 +lat_0={self.latitude!r} +lon_0={self.longitude!r} +h_0=0")

    def to_geodetic_pyproj(self, x: ArrayLike, y: ArrayLike, z: ArrayLike = 0.0
                           ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """:meth:`to_geodetic` through pyproj (``cart`` + ``topocentric``), the reference."""
        lat, lon, h = self._pyproj().transform(*np.broadcast_arrays(
            *(np.asarray(v, dtype=np.float64) for v in (x, y, z))), direction="INVERSE")
        return np.asarray(lat), np.asarray(lon), np.asarray(h)

    def from_geodetic_pyproj(self, lat: ArrayLike, lon: ArrayLike, height: ArrayLike = 0.0
                             ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """:meth:`from_geodetic` through pyproj, the reference."""
        x, y, z = self._pyproj().transform(*np.broadcast_arrays(
            *(np.asarray(v, dtype=np.float64) for v in (lat, lon, height))))
        return np.asarray(x), np.asarray(y), np.asarray(z)
