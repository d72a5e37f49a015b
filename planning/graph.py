"""The vertices of the paper's graph: A (root), B (sink) and the usable eq. (13) points.

Interest points closer than rho to any side are dropped (no admissible edge can leave them),
as are exact duplicates (neighbouring sides of a rectangle share their mitre corner), points
outside the map's boundary and points inside an obstacle (deeper than rho: unreachable, since
every edge to them crosses a side). A uniform grid indexes the sides (grown by rho) and the vertices,
so that neither dropping nor the search compares everything with everything.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mapping.obstacle_map import ObstacleMap, ring_sides
from planning.admissible_edges import points_clear
from planning.interest_points import interest_points
from planning.spatial_grid import CellIndex, GridGeometry
from planning.tolerance import CONVEX_AREA_RTOL, cell_reach, clearance_floor

_DEDUP_DECIMALS = 9  # 1 nm: points that agree this far are the same corner


@dataclass(frozen=True)
class InterestGraph:
    """Vertex positions (V, 2) with A at 0 and B at 1, the sides, and their grid indexes."""

    points: np.ndarray
    segments: np.ndarray
    rho: float
    candidates: int  # eq. (13) points before dropping
    sides: CellIndex
    vertices: CellIndex
    convex: "ConvexGroups"
    rings: "RingGroups"

    @property
    def dropped(self) -> int:
        return self.candidates - (len(self.points) - 2)


@dataclass(frozen=True)
class ConvexGroups:
    """Which sides form one convex obstacle (rectangles, convex polygons without holes).

    ``group[s]`` is the obstacle of side s, or -1 (a side on its own: non-convex polygons,
    holes, the boundary); the sides of group k are ``sides[start[k]:start[k + 1]]``.
    """

    group: np.ndarray
    start: np.ndarray
    sides: np.ndarray

    @classmethod
    def of_map(cls, obstacle_map: ObstacleMap) -> "ConvexGroups":
        """The convex groups of a map's sides (rectangles and convex polygons without holes).

        Parameters
        ----------
        obstacle_map : ObstacleMap
            The obstacles and the optional boundary (m).

        Returns
        -------
        ConvexGroups
            Group of each side and each group's sides.
        """
        owners = obstacle_map.side_owners()
        n_rect = len(obstacle_map.rectangles)
        convex = np.zeros(len(obstacle_map.obstacle_names()), dtype=bool)
        convex[:n_rect] = True
        for j, poly in enumerate(obstacle_map.polygons):
            shape = poly.to_shapely()
            convex[n_rect + j] = not poly.holes and shape.convex_hull.area <= shape.area * (1 + CONVEX_AREA_RTOL)
        side_convex = convex[owners] if len(owners) else np.zeros(0, dtype=bool)
        members = np.flatnonzero(side_convex)
        kinds, group_of_member = np.unique(owners[members], return_inverse=True)
        group = np.full(len(owners), -1, dtype=np.int64)
        group[members] = group_of_member
        order = members[np.argsort(group_of_member, kind="stable")]
        start = np.concatenate([[0], np.cumsum(np.bincount(group_of_member, minlength=len(kinds)))])
        return cls(group, start.astype(np.int64), order.astype(np.int64))


@dataclass(frozen=True)
class RingGroups:
    """Which sides form one ring (a rectangle, a polygon's exterior, one of its holes), in
    order: ``ring[s]`` is the ring of side s (-1: the boundary), ring k's sides are
    ``start[k] .. start[k + 1] - 1`` (segments come ring by ring, ``ObstacleMap.segments``)."""

    ring: np.ndarray
    start: np.ndarray

    @classmethod
    def of_map(cls, obstacle_map: ObstacleMap) -> "RingGroups":
        """The rings of a map's sides, in the order of ``ObstacleMap.segments``.

        Parameters
        ----------
        obstacle_map : ObstacleMap
            The obstacles and the optional boundary (m).

        Returns
        -------
        RingGroups
            Ring of each side and each ring's first side.
        """
        counts = [4] * len(obstacle_map.rectangles)
        for poly in obstacle_map.polygons:
            counts += [len(ring_sides(np.asarray(r))) for r in poly.rings()]
        start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        ring = np.full(len(obstacle_map.segments()), -1, dtype=np.int64)
        ring[: start[-1]] = np.repeat(np.arange(len(counts)), counts)
        return cls(ring, start)


def usable_interest_points(obstacle_map: ObstacleMap, rho: float, sides: CellIndex) -> tuple[np.ndarray, int]:
    """The eq. (13) points worth a vertex, and how many candidates there were.

    Parameters
    ----------
    obstacle_map : ObstacleMap
        The obstacles and the optional boundary (m).
    rho : float
        The safety distance rho (m).
    sides : CellIndex
        The side index (``side_index``).

    Returns
    -------
    points : ndarray, shape (K, 2)
        The eq. (13) points at >= rho from every side and inside the boundary (m).
    candidates : int
        How many eq. (13) points there were before dropping.
    """
    segs = obstacle_map.segments()
    pts = interest_points(segs, rho)
    n = len(pts)
    if n == 0:
        return pts, 0
    _, first = np.unique(np.round(pts, _DEDUP_DECIMALS), axis=0, return_index=True)
    pts = pts[np.sort(first)]
    g = sides.geometry
    keep = points_clear(np.ascontiguousarray(pts), segs, g.x0, g.y0, g.cell, g.nx, g.ny, sides.start, sides.items, clearance_floor(rho))
    pts = pts[keep]
    pts = pts[obstacle_map.inside_boundary(pts)]
    return pts[~obstacle_map.inside_any_obstacle(pts)], n


def side_index(segs: np.ndarray, places: np.ndarray, rho: float) -> CellIndex:
    """The uniform grid of the sides (S, 4) over them and ``places`` ((K, 2) points, m) with
    2 rho to spare, each side listed in every cell its rho-capsule may reach: grown a little
    past rho, so that border cases fall inside, never outside, a cell's list (eq. 9's kernel,
    ``admissible_edges.edge_blocked``, relies on it).

    Parameters
    ----------
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    places : ndarray, shape (K, 2)
        Points the grid must cover too (start, goal, vertices), m.
    rho : float
        The safety distance rho (m).

    Returns
    -------
    CellIndex
        The grid and its per-cell side lists.
    """
    xs = np.concatenate([segs[:, [0, 2]].ravel(), places[:, 0]])
    ys = np.concatenate([segs[:, [1, 3]].ravel(), places[:, 1]])
    pad = 2.0 * rho
    geometry = GridGeometry.covering(xs.min() - pad, ys.min() - pad, xs.max() + pad, ys.max() + pad, len(segs))
    return CellIndex.of_segments(geometry, segs, cell_reach(rho, geometry.cell))


def build_interest_graph(obstacle_map: ObstacleMap, start, goal, rho: float) -> InterestGraph:
    """Vertices and spatial indexes for one planning problem (start and goal already checked).

    Parameters
    ----------
    obstacle_map : ObstacleMap
        The obstacles and the optional boundary (m).
    start, goal : tuple of float
        A and B (m).
    rho : float
        The safety distance rho (m).

    Returns
    -------
    InterestGraph
        Vertices (A, B, the interest points), their index, the side index and the groups.
    """
    segs = np.ascontiguousarray(obstacle_map.segments(), dtype=np.float64)
    ends = np.array([start, goal], dtype=float)
    sides = side_index(segs, ends, rho)
    pts, candidates = usable_interest_points(obstacle_map, rho, sides)
    points = np.ascontiguousarray(np.vstack([ends, pts]))
    return InterestGraph(
        points, segs, rho, candidates, sides, CellIndex.of_points(sides.geometry, points), ConvexGroups.of_map(obstacle_map),
        RingGroups.of_map(obstacle_map),
    )
