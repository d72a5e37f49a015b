"""What the UAV knows so far: the union of everything it has certified free (docs/ARCHITECTURE.md).

Each capture certifies a star-shaped region around the UAV (``perception.extract``: per
sector, free out to a range). Views are merged by the union of their free regions, never by
adding up blocked ones: a later view can only shrink an obstacle's possible extent where it
saw free space, and it can never lose part of one. The known area is the union of the
horizon disks seen from; inside it, everything not certified free is blocked.

Both regions are drawn inside their true extents (chords under arcs, inscribed disks), so
the map errs on the blocked side. For planning, the known area's outline is the boundary and
every blocked part a polygon obstacle (holes in the known area, never seen, are obstacles).

Beside them, the map keeps the *evidence* of walls seen (``perception.evidence``): points
(x, y) with an uncertainty radius u (m) such that a tall obstacle lies within u of each. They
are what the no-path proof (``mission.no_path``) and the free-space strategy
(``mission.strategies.free_space``) use; blocked space is not evidence (it may be a shadow).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from uavplan.mapping.codec import Codec, json_dataclass, json_field
from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle, polygon_parts

DISK_SEGMENTS = 64  # per quarter circle: the inscribed polygon is within 0.01 % of the radius


def horizon_disk(center, horizon_m: float) -> shapely.Polygon:
    """The horizon disk round ``center``: an inscribed polygon of ``DISK_SEGMENTS`` segments a
    quarter circle (inside the true disk, so nothing beyond the horizon is ever counted).

    Parameters
    ----------
    center : tuple of float
        The view's centre (x, y), m.
    horizon_m : float
        Its radius (m).

    Returns
    -------
    shapely.Polygon
        The disk (m).
    """
    return shapely.Point(center).buffer(horizon_m, quad_segs=DISK_SEGMENTS)


def free_region(center, sector_ranges_m, sector_deg: float | None = None, *, starts_deg=None) -> shapely.Polygon:
    """The star polygon certified free by one view: sector s free out to its range (m).

    Sectors are ``sector_deg`` wide from east, or (``starts_deg``) start where given and end
    where the next one starts, the last at the first plus 360 degrees. Each sector's arc is
    drawn as its chord, which lies inside it: the polygon errs on the blocked side.

    Parameters
    ----------
    center : tuple of float
        The view's centre (x, y), m.
    sector_ranges_m : sequence of float
        Each sector's certified range (m).
    sector_deg : float, optional
        The sectors' width (deg), when they are equal.
    starts_deg : sequence of float, optional
        Each sector's first direction (deg from east, counter-clockwise), when they are not.

    Returns
    -------
    shapely.Polygon
        The star (m).
    """
    cx, cy = center
    ranges = np.asarray(sector_ranges_m, dtype=float)
    if starts_deg is None:
        if sector_deg is None:
            raise ValueError("give sector_deg or starts_deg")
        starts_deg = np.arange(len(ranges)) * sector_deg
    starts = np.radians(np.asarray(starts_deg, dtype=float))
    ends = np.append(starts[1:], starts[0] + 2 * math.pi)
    pts = []
    for r, a0, a1 in zip(ranges, starts, ends):
        if r <= 0:
            pts.append((cx, cy))
            continue
        for a in (a0, a1):
            pts.append((cx + r * math.cos(a), cy + r * math.sin(a)))
    poly = shapely.Polygon(pts)
    return poly if poly.is_valid else shapely.make_valid(poly).buffer(0)


EVIDENCE_CELL_M = 0.5  # one evidence point per 0.5 m square: a wall seen again adds nothing


def no_evidence() -> np.ndarray:
    """An empty (0, 3) evidence array.

    Returns
    -------
    ndarray, shape (0, 3)
        No rows.
    """
    return np.zeros((0, 3))


def evidence_array(data) -> np.ndarray:
    """Evidence rows (x, y, u, m) from any nested sequence (an empty list too), as (K, 3) floats.

    Parameters
    ----------
    data : array_like
        Rows ``x, y, u`` (m), or an empty list.

    Returns
    -------
    ndarray, shape (K, 3)
        The rows as floats.
    """
    return np.asarray(data, dtype=float).reshape(-1, 3)


def _to_millimetre(evidence) -> np.ndarray:
    return np.asarray(evidence).round(3)


def evidence_field():
    """The dataclass field of an evidence array: written to the millimetre, read back (K, 3).

    Returns
    -------
    dataclasses.Field
        The field (default: no evidence).
    """
    return json_field(encode=_to_millimetre, decode=evidence_array, default_factory=no_evidence)


def thin_evidence(evidence, cell: float = EVIDENCE_CELL_M) -> np.ndarray:
    """Evidence (K, 3) thinned to one point per ``cell`` (m) square: the least uncertain one,
    rounded to the millimetre (so a recorded map reads back exactly).

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Walls seen: rows ``x, y, u`` (m): a point of a wall and its position uncertainty.
    cell : float
        The thinning square's side (m).

    Returns
    -------
    ndarray, shape (K', 3)
        One row per occupied square, to the millimetre.
    """
    ev = evidence_array(evidence)
    if len(ev) == 0:
        return no_evidence()
    key = np.floor(ev[:, :2] / cell).astype(np.int64)
    order = np.lexsort((ev[:, 2], key[:, 1], key[:, 0]))
    k = key[order]
    first = np.ones(len(k), bool)
    first[1:] = np.any(k[1:] != k[:-1], axis=1)
    return np.round(ev[order][first], 3)


@json_dataclass(frozen=True, eq=False)
class KnownMap(Codec):
    """The certified free region and the known area (shapely geometries, local metres), and
    the evidence of walls seen: (K, 3) rows x, y, u (m). Logs before GeoJSON geometry wrote
    ``free_wkt`` / ``area_wkt``: still read."""

    free: BaseGeometry = json_field(old_keys=("free_wkt",))
    area: BaseGeometry = json_field(old_keys=("area_wkt",))
    evidence: np.ndarray = evidence_field()

    def blocked(self) -> BaseGeometry:
        """Everything inside the known area that no view certified free.

        Returns
        -------
        shapely.Geometry
            The known area minus the free region (m).
        """
        return self.area.difference(self.free)


def merge_view(known: KnownMap | None, center, horizon_m: float, free: BaseGeometry, evidence=None) -> KnownMap:
    """Add one view (the region it certifies free round ``center``, its evidence) to what is known.

    Parameters
    ----------
    known : KnownMap or None
        What was known before (None: nothing).
    center : tuple of float
        The view's centre (x, y), m.
    horizon_m : float
        The view's horizon (m): it certifies nothing beyond.
    free : shapely.Geometry
        The region the view certifies free (m).
    evidence : array_like, optional
        The view's walls seen, rows ``x, y, u`` (m).

    Returns
    -------
    KnownMap
        The union of the free regions and of the known areas, the evidence thinned.
    """
    disk = horizon_disk(center, horizon_m)
    free = free.intersection(disk)
    seen = no_evidence() if evidence is None else evidence_array(evidence)
    if known is None:
        return KnownMap(free, disk, thin_evidence(seen))
    return KnownMap(
        shapely.union(known.free, free),
        shapely.union(known.area, disk),
        thin_evidence(np.vstack([known.evidence, seen])),
    )


def planning_map(known: KnownMap, position) -> ObstacleMap:
    """The obstacle map to plan in: the known area's outline as boundary, blocked parts as polygons.

    Where the known area is several pieces (it never is when views overlap), the piece holding
    ``position`` is used; everything else is outside the boundary anyway.

    Parameters
    ----------
    known : KnownMap
        What is known.
    position : tuple of float
        The UAV's position (x, y), m.

    Returns
    -------
    ObstacleMap
        Blocked regions as polygons inside the known area's outline as boundary.
    """
    pieces = polygon_parts(known.area)
    here = shapely.Point(position)
    piece = min(pieces, key=lambda p: p.distance(here))
    boundary = tuple(map(tuple, np.asarray(piece.exterior.coords)[:-1].tolist()))
    blocked = polygon_parts(piece.difference(known.free))
    holes = [shapely.Polygon(h) for h in piece.interiors]  # never seen: blocked
    obstacles = tuple(
        PolygonObstacle(
            tuple(map(tuple, np.asarray(p.exterior.coords)[:-1].tolist())),
            tuple(tuple(map(tuple, np.asarray(h.coords)[:-1].tolist())) for h in p.interiors),
        )
        for p in blocked + holes
        if p.area > 0
    )
    return ObstacleMap((), obstacles, boundary)
