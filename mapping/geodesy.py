"""WGS84 lon/lat <-> the local metric frame (x east, y north, metres), through pyproj.

The frame is a transverse Mercator projection centred on the origin (scale 1 there): conformal,
so rectangles stay rectangles, and within a few km of the origin it agrees with the ENU tangent
plane of REP-103 to well under a millimetre. The origin is the mission's start (docs/ARCHITECTURE.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from pyproj import Transformer


@lru_cache(maxsize=64)
def _transformer(lon: float, lat: float) -> Transformer:
    """The projection of the frame at (lon, lat), made once per origin: building a pyproj
    Transformer takes about 10 ms, and a mission's log asks for its frame dozens of times."""
    proj = f"+proj=tmerc +lat_0={lat!r} +lon_0={lon!r} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m"
    return Transformer.from_crs("EPSG:4326", proj, always_xy=True)


@dataclass(frozen=True)
class LocalFrame:
    """A local metric frame with its origin at (``lon``, ``lat``) degrees WGS84."""

    lon: float
    lat: float

    def __post_init__(self):
        from mapping.validate import check_lonlat

        check_lonlat(self.lon, self.lat, None, "origin")

    @property
    def _forward(self) -> Transformer:
        return _transformer(float(self.lon), float(self.lat))

    def to_local(self, lon, lat) -> tuple[np.ndarray, np.ndarray]:
        """Degrees -> metres (arrays or scalars).

        Parameters
        ----------
        lon, lat : float or ndarray
            WGS84 longitude and latitude (degrees).

        Returns
        -------
        x : ndarray
            East of the frame's origin (m).
        y : ndarray
            North of the frame's origin (m).
        """
        return self._forward.transform(lon, lat)

    def to_lonlat(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Metres -> degrees (arrays or scalars).

        Parameters
        ----------
        x, y : float or ndarray
            East and north of the frame's origin (m).

        Returns
        -------
        lon : ndarray
            WGS84 longitude (degrees).
        lat : ndarray
            WGS84 latitude (degrees).
        """
        return self._forward.transform(x, y, direction="INVERSE")

    def xy(self, lonlat) -> tuple[float, float]:
        """One (lon, lat) point -> (x, y) metres.

        Parameters
        ----------
        lonlat : tuple of float
            (lon, lat), degrees.

        Returns
        -------
        tuple of float
            (x, y), m.
        """
        x, y = self.to_local(lonlat[0], lonlat[1])
        return float(x), float(y)

    def lonlat(self, xy) -> tuple[float, float]:
        """One (x, y) point -> (lon, lat) degrees.

        Parameters
        ----------
        xy : tuple of float
            (x, y), m.

        Returns
        -------
        tuple of float
            (lon, lat), degrees.
        """
        lon, lat = self.to_lonlat(xy[0], xy[1])
        return float(lon), float(lat)


def rfc7946(geom):
    """``geom`` with its rings oriented as RFC 7946 wants them: exteriors counter-clockwise,
    holes clockwise (lon/lat keeps the local frame's handedness: x east, y north).

    Parameters
    ----------
    geom : shapely.Geometry
        Polygons (or anything: other parts pass as they are).

    Returns
    -------
    shapely.Geometry
        The same geometry, rings oriented.
    """
    import shapely

    return shapely.orient_polygons(geom, exterior_cw=False)
