"""Independent checks used across the tests: nothing here calls the planner's own kernels.

- :func:`shapely_clearance`: the path's distance to every obstacle side and area, by GEOS.
- :func:`brute_force_length`: the paper's graph built the slow, obvious way (pure-Python
  distances over every vertex pair and side), searched with networkx's Dijkstra.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import shapely
from hypothesis import assume
from hypothesis import strategies as st

from mapping import ObstacleMap, PlanningProblem, Rectangle
from mapping.obstacle_map import box_ring
from planning.interest_points import interest_points
from planning.segment_distance import point_segment_distance, segment_distance
from planning.tolerance import RHO_RTOL

_py_point_seg = point_segment_distance.py_func
_py_seg_seg = segment_distance.py_func


def with_changes(base: dict, **changes) -> dict:
    """A deep copy of a JSON object with keys replaced, or removed where the value is KeyError."""
    import copy

    out = copy.deepcopy(base)
    for key, value in changes.items():
        if value is KeyError:
            out.pop(key)
        else:
            out[key] = value
    return out


def shapely_clearance(problem: PlanningProblem, path) -> float:
    """Smallest GEOS distance from the path polyline to any obstacle side or obstacle area."""
    line = shapely.LineString(path) if len(path) > 1 else shapely.Point(path[0])
    sides = [shapely.LineString([s[:2], s[2:]]) for s in problem.obstacle_map.segments()]
    areas = list(problem.obstacle_map.obstacle_geometries())
    geoms = sides + areas
    return float(min(shapely.distance(line, g) for g in geoms)) if geoms else math.inf


def assert_safe(problem: PlanningProblem, result) -> None:
    """The contract: starts at A, ends at B, and keeps rho from everything (checked by GEOS)."""
    assert tuple(result.path[0]) == tuple(problem.start)
    assert tuple(result.path[-1]) == tuple(problem.goal)
    clearance = shapely_clearance(problem, result.path)
    assert clearance >= problem.rho * (1 - RHO_RTOL) - 1e-9, clearance
    if math.isfinite(clearance):
        assert abs(result.min_clearance_m - clearance) <= 1e-6 * max(1.0, clearance)
    else:
        assert result.min_clearance_m == math.inf
    if problem.obstacle_map.boundary is not None:
        inner = shapely.Polygon(problem.obstacle_map.boundary)
        assert inner.covers(shapely.LineString(result.path)) or len(result.path) == 1


def brute_force_length(problem: PlanningProblem) -> float:
    """Dijkstra length (m) on the full graph of eq. (13) points and eq. (9) edges; inf if none."""
    segs = problem.obstacle_map.segments().tolist()
    floor_d = problem.rho * (1 - RHO_RTOL)
    boundary = None if problem.obstacle_map.boundary is None else shapely.Polygon(problem.obstacle_map.boundary)
    pts = [tuple(problem.start), tuple(problem.goal)]
    for p in interest_points(np.array(segs).reshape(-1, 4), problem.rho).tolist():
        if all(_py_point_seg(p[0], p[1], *s) >= floor_d for s in segs):
            if boundary is None or boundary.contains(shapely.Point(p)):
                pts.append(tuple(p))
    graph = nx.Graph()
    graph.add_nodes_from(range(len(pts)))
    for i in range(len(pts)):
        for j in range(i + 1, len(pts)):
            (ax, ay), (bx, by) = pts[i], pts[j]
            if all(_py_seg_seg(ax, ay, bx, by, *s) >= floor_d for s in segs):
                graph.add_edge(i, j, weight=math.hypot(bx - ax, by - ay))
    try:
        return nx.dijkstra_path_length(graph, 0, 1)
    except nx.NetworkXNoPath:
        return math.inf


def endpoint_clear(obstacle_map: ObstacleMap, point, rho: float) -> bool:
    """GEOS: the point keeps 1.01 rho from every obstacle and lies inside the boundary."""
    p = shapely.Point(point)
    if obstacle_map.boundary is not None and shapely.Polygon(obstacle_map.boundary).exterior.distance(p) < 1.01 * rho:
        return False
    if obstacle_map.boundary is not None and not shapely.Polygon(obstacle_map.boundary).contains(p):
        return False
    return all(g.distance(p) >= 1.01 * rho for g in obstacle_map.obstacle_geometries())


@st.composite
def rectangle_worlds(draw, max_rectangles: int = 5, size: float = 300.0):
    """Random worlds: 0-5 rectangles (overlaps and touches allowed), random rho, start, goal."""
    n = draw(st.integers(0, max_rectangles))
    coord = st.floats(0.0, size, allow_nan=False)
    rects = tuple(
        Rectangle(
            (draw(coord), draw(coord)),
            draw(st.floats(2.0, 90.0)),
            draw(st.floats(2.0, 90.0)),
            draw(st.floats(0.0, math.pi)),
        )
        for _ in range(n)
    )
    rho = draw(st.sampled_from([1.0, 5.0, 10.0, 15.0]))
    boundary = box_ring(-60.0, -60.0, size + 60.0, size + 60.0) if draw(st.booleans()) else None
    m = ObstacleMap(rects, (), boundary)
    start = (draw(coord), draw(coord))
    goal = (draw(coord), draw(coord))
    assume(endpoint_clear(m, start, rho) and endpoint_clear(m, goal, rho))
    return PlanningProblem(m, start, goal, rho, draw(st.sampled_from([5.0, 7.0])))
