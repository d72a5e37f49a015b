"""Which points lie inside an obstacle, compiled: the interest points buried in an obstacle.

An interest point that keeps rho from every side (``admissible_edges.points_clear``) is either
outside every obstacle or deep inside one, never on a side; deep inside, it is unreachable and
is dropped. Shapely answers this too (``ObstacleMap.inside_any_obstacle``), but at the cost of
a point object per candidate. Here each point is tested only against the obstacles whose box
holds it (a cell index of the boxes), by the crossing number over the obstacle's sides (every
ring: a courtyard's hole counts as outside): all of them for a small obstacle, and for one of
more than ``ROW_WALK_SIDES`` sides only those the side grid lists in the cells to the point's
right on its row, each crossing counted in the one cell that holds it (a point pays for the
sides on its row, not for the whole ring), and not at all for a point outside its convex hull
(``planning.geometry.convex_hull.outside_convex``: a spiky star's points between its spikes).
The timings behind these choices are in docs/benchmarks.md ("Speed").
"""

from __future__ import annotations

import math

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.mapping.obstacle_map import ObstacleMap
from uavplan.planning.geometry.convex_hull import hull_indices, outside_convex
from uavplan.planning.geometry.spatial_grid import CellIndex, GridGeometry, cell_of_point, range_boxes


@njit(cache=True)
def _crossings_odd(px, py, segs, first, end):
    """Whether a rightward ray from (px, py) crosses the sides ``first .. end - 1`` an odd number of times."""
    inside = False
    for s in range(first, end):
        x1, y1, x2, y2 = segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3]
        if (y1 > py) != (y2 > py) and px < x1 + (py - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


ROW_WALK_SIDES = 64  # an obstacle of more sides is tested through the side grid's row (when given)
_NO_LISTS = np.zeros(0, np.int64)  # no side grid: every obstacle by all its sides
_NO_HULLS = np.zeros((0, 2))  # no side grid: no hull either


@njit(cache=True)
def _crossings_odd_by_row(px, py, segs, owners, o, x0, y0, cell, nx, ny, s_start, s_items):
    """``_crossings_odd`` over obstacle o's sides, from the side grid: the rightward ray from
    (px, py) runs along its row; a side crossing it is listed in the cell of the crossing
    (its box holds the crossing), and counted there only."""
    ix = int(math.floor((px - x0) / cell))
    iy = int(math.floor((py - y0) / cell))
    inside = False
    if iy < 0 or iy >= ny:
        return inside
    for i in range(max(ix, 0), nx):
        k = iy * nx + i
        for q in range(s_start[k], s_start[k + 1]):
            s = s_items[q]
            if owners[s] != o:
                continue
            x1, y1, x2, y2 = segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3]
            if (y1 > py) != (y2 > py):
                xc = x1 + (py - y1) * (x2 - x1) / (y2 - y1)
                if px < xc and int(math.floor((xc - x0) / cell)) == i:
                    inside = not inside
    return inside


@njit(cache=True)
def _inside_kernel(points, segs, obstacles, index, owners, side_lists, hulls):
    """Which points lie inside an obstacle: ``obstacles = (first, end, boxes)`` (each one's
    sides and box), ``index`` the obstacles by cell, ``owners`` each side's obstacle,
    ``side_lists = (s_start, s_items)`` the side grid on the same cells (empty: none, every
    obstacle by all its sides), ``hulls = (hulls, h_start)`` the large ones' convex hulls."""
    first, end, boxes = obstacles
    (x0, y0, cell, nx, ny), start, items = index
    s_start, s_items = side_lists
    hulls, h_start = hulls
    out = np.zeros(points.shape[0], np.bool_)
    by_row = s_start.shape[0] == nx * ny + 1  # the side grid is given
    for i in range(points.shape[0]):
        px, py = points[i, 0], points[i, 1]
        k = cell_of_point(px, py, x0, y0, cell, nx, ny)
        if k < 0:
            continue  # outside the grid, which covers every obstacle
        for j in range(start[k], start[k + 1]):
            o = items[j]
            if boxes[o, 0] <= px <= boxes[o, 2] and boxes[o, 1] <= py <= boxes[o, 3]:
                if h_start[o + 1] > h_start[o] and outside_convex(px, py, hulls, h_start[o], h_start[o + 1]):
                    continue  # outside its hull
                if by_row and end[o] - first[o] > ROW_WALK_SIDES:
                    odd = _crossings_odd_by_row(px, py, segs, owners, o, x0, y0, cell, nx, ny, s_start, s_items)
                else:
                    odd = _crossings_odd(px, py, segs, first[o], end[o])
                if odd:
                    out[i] = True
                    break
    return out


def buried(
    obstacle_map: ObstacleMap, points: np.ndarray, geometry: GridGeometry | None = None, sides: CellIndex | None = None
) -> np.ndarray:
    """Mask of the points (K, 2) that lie inside some obstacle; meant for points at >= rho from
    every side (on a side the crossing number may go either way).

    Parameters
    ----------
    obstacle_map : ObstacleMap
        The obstacles (the boundary is not one).
    points : ndarray, shape (K, 2)
        Points (m), each away from every side.
    geometry : GridGeometry, optional
        A grid covering the obstacles (the side index's); None: one cell over them all (for a
        few points, where an index would cost more than it saves).
    sides : CellIndex, optional
        The side index (``planning.interest_points.graph.side_index``, plain sides): given, an obstacle of
        more than ``ROW_WALK_SIDES`` sides is tested through it (and first against its convex
        hull), and its grid is the one used.

    Returns
    -------
    ndarray of bool, shape (K,)
        True where the point is inside an obstacle.
    """
    pts = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
    segs = obstacle_map.segments()
    owners = obstacle_map.side_owners()
    n_obstacles = len(obstacle_map.rectangles) + len(obstacle_map.polygons)
    if n_obstacles == 0 or len(pts) == 0:
        return np.zeros(len(pts), dtype=bool)
    ids = np.arange(n_obstacles)
    first = np.searchsorted(owners, ids, side="left").astype(np.int64)  # sides come obstacle by obstacle
    end = np.searchsorted(owners, ids, side="right").astype(np.int64)
    boxes = range_boxes(segs, first, end)
    if sides is not None:
        geometry = sides.geometry
    if geometry is None:
        lo, hi = boxes[:, :2].min(axis=0), boxes[:, 2:].max(axis=0)
        geometry = GridGeometry(float(lo[0]), float(lo[1]), max(float((hi - lo).max()), 1.0) * 2.0, 1, 1)
    index = CellIndex.of_boxes(geometry, boxes)
    side_lists = (sides.start, sides.items) if sides is not None else (_NO_LISTS, _NO_LISTS)
    # the hulls pay for themselves over a batch (the graph's interest points), not for a few points
    hulls = _hulls(segs, first, end) if sides is not None else (_NO_HULLS, np.zeros(len(first) + 1, np.int64))
    return _inside_kernel(pts, segs, (first, end, boxes), index, owners, side_lists, hulls)


def _hulls(segs: np.ndarray, first: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The convex hulls (ccw, CSR: obstacle o's are ``hulls[h_start[o]:h_start[o + 1]]``) of
    the obstacles of more than ``ROW_WALK_SIDES`` sides (none for the others, whose sides cost
    less than a hull)."""
    parts, counts = [], np.zeros(len(first), dtype=np.int64)
    for o in np.flatnonzero(end - first > ROW_WALK_SIDES).tolist():
        corners = np.ascontiguousarray(segs[first[o] : end[o], :2])
        idx = hull_indices(corners, np.lexsort((corners[:, 1], corners[:, 0])))
        if len(idx) >= 3:
            parts.append(corners[idx])
            counts[o] = len(idx)
    h_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    hulls = np.ascontiguousarray(np.vstack(parts)) if parts else np.zeros((0, 2))
    return hulls, h_start
