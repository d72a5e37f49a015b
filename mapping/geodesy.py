"""WGS84 lon/lat <-> the local metric frame (x east, y north, metres), through pyproj.

The frame is a transverse Mercator projection centred on the origin (scale 1 there): conformal,
so rectangles stay rectangles, and within a few km of the origin it agrees with the ENU tangent
plane of REP-103 to well under a millimetre. The origin is the mission's start (docs/ARCHITECTURE.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from pyproj import Transformer

WGS84_A_M = 6378137.0
WGS84_B_M = 6356752.314245
RADIUS_MIN_M = WGS84_B_M**2 / WGS84_A_M
"""The least radius of curvature of the WGS84 ellipsoid (m: the meridian's, at the equator)."""
K_UTM_MIN = 0.9996
"""UTM's scale on a zone's central meridian, the least scale any point of any UTM zone has: a
distance measured in the place's UTM zone is at least this times the ground distance."""
FRAME_REACH_M = 2_000_000.0
"""How far from the origin a planning area may reach (m); beyond it the area is refused (the
transverse Mercator series PROJ uses keep millimetres to about 3900 km, and a UAV's area is
small: the limit only catches a coordinate typed wrong)."""


def scale_bound(max_abs_x_m: float) -> float:
    """An upper bound on the frame's scale factor k over points within ``max_abs_x_m`` of the
    central meridian (easting, m).

    On a sphere of radius R transverse Mercator's scale is cosh(x / R) (Snyder, *Map
    Projections: A Working Manual*, eq. 8-7 inverted); on the ellipsoid k is below that same
    expression with R the ellipsoid's least radius of curvature (checked against PROJ's own
    scale factors in ``tests/mapping/test_geodesy.py``). The 1e-9 covers rounding.

    Parameters
    ----------
    max_abs_x_m : float
        The largest |x| (m) of the area.

    Returns
    -------
    float
        k_max >= 1.
    """
    return math.cosh(abs(max_abs_x_m) / RADIUS_MIN_M) * (1.0 + 1e-9)


def clearance_scale(corners) -> float:
    """The factor by which rho is widened in the frame, so that a clearance of rho in the
    frame's metres is at least rho on the ground and in the place's UTM zone, everywhere in the
    area spanned by ``corners``: k_max / K_UTM_MIN.

    A plane distance d between two sets is at most k_max times the ground distance (the image
    of the shortest ground curve is at most k_max times as long), and a UTM distance is at least
    K_UTM_MIN times the ground one; so d / (k_max / K_UTM_MIN) is below both. Sides are straight
    in the frame rather than geodesics; for a building's side (at most a few hundred metres)
    the two differ by far less than a millimetre within ``FRAME_REACH_M``.

    Parameters
    ----------
    corners : sequence of (x, y)
        Points of the frame (m) whose bounding box holds the planning area.

    Returns
    -------
    float
        The factor (slightly above 1: 1.0004 at the origin, 1.0024 400 km east of it).

    Raises
    ------
    InputError
        Part of the area lies farther than ``FRAME_REACH_M`` from the origin (named).
    """
    from uavplan.mapping.errors import InputError

    xy = [(float(x), float(y)) for x, y in corners]
    reach = max(math.hypot(x, y) for x, y in xy)
    if not reach <= FRAME_REACH_M:
        raise InputError(
            f"the planning area reaches {reach / 1000:.0f} km from the start, beyond the "
            f"{FRAME_REACH_M / 1000:.0f} km the local frame is accurate over",
            None,
            "area",
        )
    return scale_bound(max(abs(x) for x, _ in xy)) / K_UTM_MIN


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
        from uavplan.mapping.validate import check_lonlat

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
