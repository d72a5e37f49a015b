"""The grid-search baseline (the left side of the paper's figure 1): Dijkstra or A* on cells.

The area is cut into square cells; a cell is blocked when its centre is inside an obstacle or
closer than ``rho + cell * sqrt(2) / 2`` to a side. That extra half diagonal makes the grid
path safe, not just its cell centres: every point of a move between two neighbouring free
centres lies within half a diagonal of one of them. Moves go to the 8 neighbours (cost: the
step length); A* uses the octile distance, exact for such moves. Its cost grows with
area / cell^2, which is the paper's point (figure 15).
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np
import shapely

from uavplan.mapping.jit import njit
from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.errors import NoPathError
from uavplan.planning.geometry.segment_distance import (
    min_distance_to_segments,
    point_segment_distance,
    polyline_segments,
)
from uavplan.planning.interest_points.admissible_edges import admissible_mask
from uavplan.planning.result import PlanResult, PlanStats


@njit(cache=True)
def _block_near_sides(blocked, segs, x0, y0, cell, reach):
    ny, nx = blocked.shape
    for s in range(segs.shape[0]):
        ax, ay, bx, by = segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3]
        i0 = max(int(math.floor((min(ax, bx) - reach - x0) / cell)), 0)
        i1 = min(int(math.ceil((max(ax, bx) + reach - x0) / cell)), nx - 1)
        j0 = max(int(math.floor((min(ay, by) - reach - y0) / cell)), 0)
        j1 = min(int(math.ceil((max(ay, by) + reach - y0) / cell)), ny - 1)
        for j in range(j0, j1 + 1):
            cy = y0 + (j + 0.5) * cell
            for i in range(i0, i1 + 1):
                if not blocked[j, i]:
                    if point_segment_distance(x0 + (i + 0.5) * cell, cy, ax, ay, bx, by) < reach:
                        blocked[j, i] = True


def occupancy(problem: PlanningProblem, cell: float) -> tuple[np.ndarray, float, float]:
    """Blocked cells (ny, nx) over the area and the grid origin (m).

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    cell : float
        Cell size (m).

    Returns
    -------
    blocked : ndarray of bool, shape (ny, nx)
        Cells whose centre is closer than rho to a side (or outside the boundary).
    x0, y0 : float
        The grid's lower-left corner (m).
    """
    m = problem.obstacle_map
    if m.boundary is not None:
        b = np.asarray(m.boundary)
        xmin, ymin, xmax, ymax = b[:, 0].min(), b[:, 1].min(), b[:, 0].max(), b[:, 1].max()
    else:
        pts = np.vstack([m.segments()[:, :2], m.segments()[:, 2:], [problem.start, problem.goal]])
        xmin, ymin = pts.min(axis=0) - 4 * problem.rho
        xmax, ymax = pts.max(axis=0) + 4 * problem.rho
    nx, ny = int(math.ceil((xmax - xmin) / cell)), int(math.ceil((ymax - ymin) / cell))
    blocked = np.zeros((ny, nx), dtype=np.bool_)
    _block_near_sides(
        blocked,
        np.ascontiguousarray(m.segments(), dtype=np.float64),
        xmin,
        ymin,
        cell,
        problem.rho + cell * math.sqrt(2) / 2,
    )
    for geom in m.obstacle_geometries():  # interiors, through each obstacle's bounding box only
        gx0, gy0, gx1, gy1 = geom.bounds
        i0, i1 = max(int((gx0 - xmin) // cell), 0), min(int((gx1 - xmin) // cell) + 1, nx)
        j0, j1 = max(int((gy0 - ymin) // cell), 0), min(int((gy1 - ymin) // cell) + 1, ny)
        if i1 <= i0 or j1 <= j0:
            continue
        ii, jj = np.meshgrid(np.arange(i0, i1), np.arange(j0, j1))
        inside = shapely.contains_xy(geom, xmin + (ii + 0.5) * cell, ymin + (jj + 0.5) * cell)
        blocked[jj[inside], ii[inside]] = True
    return blocked, float(xmin), float(ymin)


@njit(cache=True)
def grid_search_cells(blocked, s, t, use_heuristic):
    """Shortest 8-connected cell path on a grid (A* with the octile heuristic, or Dijkstra).

    Parameters
    ----------
    blocked : ndarray of bool, shape (ny, nx)
        Cells that may not be entered.
    s, t : int
        Flat indices of the first and the last cell.
    use_heuristic : bool
        A* (True) or Dijkstra (False).

    Returns
    -------
    g : ndarray, shape (ny * nx,)
        Path length in cells to each settled cell (inf: unreached).
    prev : ndarray of int
        Each cell's predecessor (-1: none).
    """
    ny, nx = blocked.shape
    n = nx * ny
    g = np.full(n, np.inf)
    prev = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    tx, ty = t % nx, t // nx
    g[s] = 0.0
    heap = [(0.0, np.int64(s))]
    expansions = relaxations = 0
    diag = math.sqrt(2.0)
    while len(heap) > 0:
        _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = True
        expansions += 1
        if u == t:
            break
        ux, uy = u % nx, u // nx
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dx == 0 and dy == 0:
                    continue
                vx, vy = ux + dx, uy + dy
                if vx < 0 or vy < 0 or vx >= nx or vy >= ny or blocked[vy, vx]:
                    continue
                v = vy * nx + vx
                if closed[v]:
                    continue
                relaxations += 1
                gv = g[u] + (diag if dx != 0 and dy != 0 else 1.0)
                if gv < g[v]:
                    g[v], prev[v] = gv, u
                    h = 0.0
                    if use_heuristic:
                        ax, ay = abs(vx - tx), abs(vy - ty)
                        h = max(ax, ay) + (diag - 1.0) * min(ax, ay)
                    heapq.heappush(heap, (gv + h, v))
    return g, prev, expansions, relaxations


def cell_index(blocked: np.ndarray, x0: float, y0: float, cell: float, point) -> tuple[int, int]:
    """The (column, row) of the cell holding ``point`` (m), clamped to the grid.

    Parameters
    ----------
    blocked : ndarray of bool, shape (ny, nx)
        The grid (only its shape is used).
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).
    point : tuple of float
        (x, y), m.

    Returns
    -------
    tuple of int
        (column, row).
    """
    ny, nx = blocked.shape
    return (min(max(int((point[0] - x0) // cell), 0), nx - 1), min(max(int((point[1] - y0) // cell), 0), ny - 1))


def entry_cell(blocked: np.ndarray, x0: float, y0: float, cell: float, point, reach: int, usable=None) -> int | None:
    """The flat index of the point's own cell if free, else of the nearest free cell within
    ``reach`` cells (among those ``usable(point, centres) -> bool mask`` accepts, if given).

    Parameters
    ----------
    blocked : ndarray of bool, shape (ny, nx)
        Cells that may not be entered.
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).
    point : tuple of float
        (x, y), m.
    reach : int
        How many cells away to look for a free one.
    usable : callable, optional
        ``usable(point, centres) -> bool mask``: which free cells may be entered from
        ``point``.

    Returns
    -------
    int or None
        The flat index, or None when no usable free cell is within reach.
    """
    nx = blocked.shape[1]
    i, j = cell_index(blocked, x0, y0, cell, point)
    if not blocked[j, i]:
        return j * nx + i
    ny = blocked.shape[0]
    jj, ii = np.mgrid[max(j - reach, 0) : min(j + reach + 1, ny), max(i - reach, 0) : min(i + reach + 1, nx)]
    free = ~blocked[jj, ii]
    ii, jj = ii[free], jj[free]
    if len(ii) == 0:
        return None
    centres = np.column_stack([x0 + (ii + 0.5) * cell, y0 + (jj + 0.5) * cell])
    order = np.argsort(np.hypot(*(centres - np.asarray(point, float)).T))
    ok = np.arange(len(order)) if usable is None else np.flatnonzero(usable(point, centres[order]))
    return None if len(ok) == 0 else int(jj[order[ok[0]]] * nx + ii[order[ok[0]]])


def cell_path(prev: np.ndarray, s: int, t: int, nx: int, x0: float, y0: float, cell: float) -> np.ndarray:
    """The centres (K, 2) of the cells from ``s`` to ``t`` along the search's ``prev`` links.

    Parameters
    ----------
    prev : ndarray of int
        Each cell's predecessor (``grid_search_cells``).
    s, t : int
        Flat indices of the first and the last cell.
    nx : int
        The grid's columns.
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).

    Returns
    -------
    ndarray, shape (K, 2)
        Cell centres from ``s`` to ``t`` (m).
    """
    cells = [t]
    while cells[-1] != s:
        cells.append(int(prev[cells[-1]]))
    way = np.array(cells[::-1])
    return np.column_stack([x0 + (way % nx + 0.5) * cell, y0 + (way // nx + 0.5) * cell])


def _entry_cell(
    problem: PlanningProblem, point, blocked: np.ndarray, x0: float, y0: float, cell: float, reach: int = 3
) -> int | None:
    """The point's own cell if free, else the nearest free cell within ``reach`` cells that the
    point sees by an admissible segment (a start exactly rho from a wall has a blocked cell)."""

    def admissible(p, centres):
        edges = np.hstack([np.repeat(np.array([p], float), len(centres), 0), centres])
        return admissible_mask(edges, problem.obstacle_map.segments(), problem.rho)

    return entry_cell(blocked, x0, y0, cell, point, reach, admissible)


def grid_plan(problem: PlanningProblem, cell: float = 10.0, algorithm: str = "astar") -> PlanResult:
    """Shortest 8-connected path between the cells of start and goal; same result type as ``plan``.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    cell : float
        Cell size (m).
    algorithm : {"astar", "dijkstra"}
        The search.

    Returns
    -------
    PlanResult
        The path through the cell centres (A and B at its ends).

    Raises
    ------
    NoPathError
        Start or goal cell blocked at this resolution, or no free cell path joins them.
    """
    if algorithm not in ("dijkstra", "astar"):
        raise ValueError(f"algorithm must be dijkstra or astar, got {algorithm!r}")
    if not (math.isfinite(cell) and cell > 0):
        raise ValueError(f"cell must be finite and > 0, got {cell!r}")
    t0 = time.perf_counter()
    blocked, x0, y0 = occupancy(problem, cell)
    ny, nx = blocked.shape

    s = _entry_cell(problem, problem.start, blocked, x0, y0, cell)
    t = _entry_cell(problem, problem.goal, blocked, x0, y0, cell)
    reachable = 0
    if s is not None and t is not None:
        g, prev, expansions, relaxations = grid_search_cells(blocked, s, t, algorithm == "astar")
        reachable = int(np.isfinite(g).sum())
    if s is None or t is None or reachable == 0 or not np.isfinite(g[t]):
        raise NoPathError(problem.start, problem.goal, problem.rho, reachable, int((~blocked).sum()))
    centres = cell_path(prev, s, t, nx, x0, y0, cell)
    path = np.vstack([problem.start, centres, problem.goal])
    legs = polyline_segments(path)
    length = float(np.hypot(legs[:, 2] - legs[:, 0], legs[:, 3] - legs[:, 1]).sum())
    return PlanResult(
        path=tuple(map(tuple, path.tolist())),
        length_m=length,
        flight_time_s=length / problem.speed,
        min_clearance_m=min_distance_to_segments(legs, problem.obstacle_map.segments()),
        rho=problem.rho,
        speed=problem.speed,
        algorithm=f"grid-{algorithm}({cell:g} m)",
        stats=PlanStats(
            vertices=nx * ny,
            interest_points=0,
            dropped_points=int(blocked.sum()),
            expansions=int(expansions),
            edges_tested=int(relaxations),
            edges_pruned=0,
            plan_seconds=time.perf_counter() - t0,
        ),
    )
