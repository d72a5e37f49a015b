"""The obstacle map: rectangles, polygons and an optional closed boundary.

Every obstacle is seen by the planner as its sides (paper footnote 1: a polygon is the set of
its sides). A boundary, when present, is a closed ring the path must stay inside; its sides are
obstacles like any other, so the path keeps rho from it too.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import shapely

from uavplan.mapping.codec import Codec, is_empty, json_dataclass, json_field
from uavplan.mapping.rectangle import Rectangle, corners_of, sides_of

Ring = tuple[tuple[float, float], ...]


def rings_sides(rings) -> tuple[np.ndarray, np.ndarray]:
    """The sides of closed rings given as (K, 2) corners each (closing points optional), every
    ring at once, in ring order: corner k joined to corner k + 1, the last to the first.

    Parameters
    ----------
    rings : sequence of sequence of (float, float)
        The rings' corners (m), closing points optional.

    Returns
    -------
    sides : ndarray, shape (S, 4)
        Every ring's sides, zero-length ones dropped.
    counts : ndarray of int, shape (R,)
        How many of them each ring has.
    """
    lengths = np.fromiter((len(r) for r in rings), dtype=np.int64, count=len(rings))
    if len(rings) == 0 or lengths.sum() == 0:
        return np.zeros((0, 4)), np.zeros(len(rings), dtype=np.int64)
    pts = np.array([xy for r in rings for xy in r], dtype=float).reshape(-1, 2)
    start = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    last = start + lengths - 1
    closed = (lengths > 1) & np.all(pts[start] == pts[np.maximum(last, 0)], axis=1)
    n = lengths - closed  # corners without the closing point
    ring_of = np.repeat(np.arange(len(rings)), lengths)
    position = np.arange(len(pts)) - start[ring_of]
    corner = position < n[ring_of]  # the closing points drop out
    idx = np.flatnonzero(corner)
    ring_of, position = ring_of[corner], position[corner]
    following = np.where(position + 1 < n[ring_of], idx + 1, start[ring_of])  # the last corner joins the first
    sides = np.hstack([pts[idx], pts[following]])
    keep = np.any(sides[:, :2] != sides[:, 2:], axis=1)  # zero-length sides carry nothing
    return sides[keep], np.bincount(ring_of[keep], minlength=len(rings)).astype(np.int64)


def ring_is_convex(ring: np.ndarray) -> bool:
    """Whether a closed ring turns one way at every corner (strictly: a spike, a turn back of
    180 degrees that encloses no area, makes it non-convex).

    Parameters
    ----------
    ring : ndarray, shape (K, 2)
        The corners (m), closed or not.

    Returns
    -------
    bool
        True when every corner turns the same way or goes straight on.
    """
    pts = ring[:-1] if len(ring) > 1 and np.array_equal(ring[0], ring[-1]) else ring
    a = pts - np.roll(pts, 1, axis=0)
    b = np.roll(pts, -1, axis=0) - pts
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    scale = np.hypot(*a.T) * np.hypot(*b.T)
    straight = np.abs(cross) <= 1e-12 * scale
    if np.any(straight & (dot <= 0)):
        return False
    turns = cross[~straight]
    return bool(np.all(turns > 0) or np.all(turns < 0))


@json_dataclass(frozen=True)
class PolygonObstacle(Codec):
    """A polygonal obstacle: an exterior ring and optional holes (courtyards: free space).
    JSON: ``{"exterior": [[x, y], ...], "holes": [...]}`` (no ``holes`` when there are none)."""

    exterior: Ring
    holes: tuple[Ring, ...] = json_field(omit=is_empty, default=())

    def rings(self) -> tuple[Ring, ...]:
        """The exterior ring, then the holes.

        Returns
        -------
        tuple of Ring
            The rings (m).
        """
        return (self.exterior, *self.holes)

    def to_shapely(self) -> shapely.Polygon:
        """The obstacle as a shapely polygon.

        Returns
        -------
        shapely.Polygon
            The polygon (m).
        """
        return shapely.Polygon(self.exterior, self.holes)


def polygon_parts(geom) -> list[shapely.Polygon]:
    """The non-empty polygons of any shapely geometry (lines and points carry no area).

    Parameters
    ----------
    geom : shapely.Geometry
        Any geometry.

    Returns
    -------
    list of shapely.Polygon
        Its polygons with area.
    """
    if isinstance(geom, shapely.Polygon):
        return [] if geom.is_empty else [geom]
    if isinstance(geom, (shapely.MultiPolygon, shapely.GeometryCollection)):
        return [p for g in geom.geoms for p in polygon_parts(g)]
    return []


def box_ring(xmin: float, ymin: float, xmax: float, ymax: float) -> Ring:
    """The counter-clockwise ring of an axis-aligned box.

    Parameters
    ----------
    xmin, ymin, xmax, ymax : float
        The box (m).

    Returns
    -------
    Ring
        Its four corners, counter-clockwise.
    """
    return ((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax))


@json_dataclass(frozen=True)
class ObstacleMap(Codec):
    """Obstacles (rectangles and polygons) and an optional boundary ring, in metres (ENU).

    Overlapping and touching obstacles are normal input. JSON: ``{"rectangles", "polygons",
    "boundary"}`` (no ``boundary`` when there is none).
    """

    rectangles: tuple[Rectangle, ...] = ()
    polygons: tuple[PolygonObstacle, ...] = ()
    boundary: Ring | None = json_field(omit=is_empty, default=None)

    # -- the planner's view -------------------------------------------------------------
    def segments(self) -> np.ndarray:
        """Every side as an (S, 4) float array of rows ``x1, y1, x2, y2``.

        Order: rectangles (4 sides each), polygons (every ring), then the boundary.

        Returns
        -------
        ndarray, shape (S, 4)
            The sides (m), read-only.
        """
        return self._segments_and_owners[0]

    def side_owners(self) -> np.ndarray:
        """For each row of :meth:`segments`, the index into :meth:`obstacle_names`.

        Returns
        -------
        ndarray of int, shape (S,)
            The owning obstacle of each side.
        """
        return self._segments_and_owners[1]

    def obstacle_names(self) -> list[str]:
        """Names a user can find in the input: ``rectangles[3]``, ``polygons[0]``, ``boundary``.

        Returns
        -------
        list of str
            One name per obstacle, then ``boundary`` if there is one.
        """
        names = [f"rectangles[{i}]" for i in range(len(self.rectangles))]
        names += [f"polygons[{i}]" for i in range(len(self.polygons))]
        if self.boundary is not None:
            names.append("boundary")
        return names

    def polygon_rings(self) -> np.ndarray:
        """Where each polygon ring's sides are in :meth:`segments`: rows ``first side, side
        count, 1 for an exterior (0: a hole)``, in order (rectangles and the boundary are not
        listed).

        Returns
        -------
        ndarray of int, shape (R, 3)
            One row per exterior and hole.
        """
        return self._segments_and_owners[2]

    @cached_property
    def _segments_and_owners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        parts, owners = [sides_of(self.rectangles)], [np.repeat(np.arange(len(self.rectangles)), 4)]
        base = len(self.rectangles)
        all_rings = [ring for poly in self.polygons for ring in poly.rings()]
        owner = np.array([j for j, poly in enumerate(self.polygons) for _ in poly.rings()], dtype=np.int64)
        exterior = np.array([int(k == 0) for poly in self.polygons for k in range(len(poly.rings()))], dtype=np.int64)
        sides, counts = rings_sides(all_rings)  # every polygon's rings in one pass
        parts.append(sides)
        owners.append(np.repeat(base + owner, counts))
        first = 4 * len(self.rectangles) + np.cumsum(counts) - counts  # each ring's first side
        spans = np.column_stack([first, counts, exterior]).astype(np.int64)
        if self.boundary is not None:
            s, _ = rings_sides([self.boundary])
            parts.append(s)
            owners.append(np.full(len(s), base + len(self.polygons)))
        spans.setflags(write=False)
        segs = np.ascontiguousarray(np.vstack(parts), dtype=float)
        segs.setflags(write=False)
        return segs, np.concatenate(owners).astype(np.int64), spans

    # -- geometry a user asks about ------------------------------------------------------
    def obstacle_geometries(self) -> np.ndarray:
        """The obstacles as an array of shapely polygons (index = obstacle, boundary excluded).

        Returns
        -------
        ndarray of shapely.Polygon
            One per obstacle.
        """
        return self._geometries

    @cached_property
    def _geometries(self) -> np.ndarray:
        rects = np.asarray(shapely.polygons(corners_of(self.rectangles)))
        polys = [p.to_shapely() for p in self.polygons]
        return np.concatenate([np.atleast_1d(rects), np.array(polys, dtype=object)]).astype(object)

    def containing_obstacle(self, point) -> int | None:
        """Index of an obstacle whose closed area holds ``point``, or None.

        Parameters
        ----------
        point : tuple of float
            (x, y), m.

        Returns
        -------
        int or None
            The obstacle's index (into ``obstacle_names``), or None.
        """
        geoms = self.obstacle_geometries()
        if len(geoms) == 0:
            return None
        hits = np.flatnonzero(shapely.covers(geoms, shapely.Point(point)))
        return int(hits[0]) if len(hits) else None

    def inside_any_obstacle(self, xy: np.ndarray) -> np.ndarray:
        """Boolean mask: which of the (K, 2) points lie inside (or on) some obstacle.

        Parameters
        ----------
        xy : array_like, shape (K, 2)
            Points (m).

        Returns
        -------
        ndarray of bool, shape (K,)
            True where inside (or on) an obstacle.
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        geoms = self.obstacle_geometries()
        if len(geoms) == 0 or len(xy) == 0:
            return np.zeros(len(xy), dtype=bool)
        hits, _ = shapely.STRtree(geoms).query(shapely.points(xy), predicate="intersects")
        mask = np.zeros(len(xy), dtype=bool)
        mask[hits] = True
        return mask

    def inside_boundary(self, xy: np.ndarray) -> np.ndarray:
        """Boolean mask: which of the (K, 2) points lie inside the boundary (all, if none).

        Parameters
        ----------
        xy : array_like, shape (K, 2)
            Points (m).

        Returns
        -------
        ndarray of bool, shape (K,)
            True where strictly inside the boundary.
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if self._boundary_polygon is None:
            return np.ones(len(xy), dtype=bool)
        return shapely.contains_xy(self._boundary_polygon, xy[:, 0], xy[:, 1])

    @cached_property
    def _boundary_polygon(self) -> shapely.Polygon | None:
        """The boundary ring as one shapely polygon, built once (a known map's outline has
        thousands of corners, and the mission asks about points many times a decision)."""
        return None if self.boundary is None else shapely.Polygon(self.boundary)

    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of every side; (0, 0, 0, 0) for an empty map.

        Returns
        -------
        tuple of float
            (xmin, ymin, xmax, ymax), m.
        """
        s = self.segments()
        if len(s) == 0:
            return (0.0, 0.0, 0.0, 0.0)
        xs, ys = s[:, [0, 2]], s[:, [1, 3]]
        return (float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max()))
