"""The interest-point planner of the paper (section IV): problem in, safe path out.

``plan`` checks the problem (assumption 5 for start and goal), builds the vertex set of
eq. (13), runs Dijkstra (theorem 2) or A* with lazy eq. (9) edge tests, and measures the
returned polyline's clearance. Failure is a typed exception, never an empty path.
"""

from __future__ import annotations

import math
import time

import numpy as np

from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.errors import GoalTooCloseError, NoPathError, OutsideBoundaryError, StartTooCloseError
from uavplan.planning.geometry.containment import buried
from uavplan.planning.geometry.segment_distance import (
    min_distance_to_segments,
    point_segment_distances,
    polyline_segments,
)
from uavplan.planning.interest_points.admissible_edges import polyline_clearance
from uavplan.planning.interest_points.budget_region import budget_region
from uavplan.planning.interest_points.graph import build_interest_graph
from uavplan.planning.result import PlanResult, PlanStats
from uavplan.planning.search.lazy_search import WAY_CAP, SearchSettings, lazy_search, path_indices
from uavplan.planning.search.shadows import Shadows, shadow_distance
from uavplan.planning.search.visibility_bound import N_BINS
from uavplan.planning.tolerance import bound_radius, cell_reach, clearance_floor

ALGORITHMS = ("dijkstra", "astar")
BUDGET_RATIO = 1.25
"""The first search's upper bound on the path, as a multiple of its lower bound at the start
(the heuristic, or the straight line): a vertex then looks only within the ellipse of points a
path that short could pass (``SearchSettings.budget_ratio``). A street open for kilometres no
longer keeps a sweep walking to the grid's edge behind the UAV. No path within it: the search
runs again without one, so the answer is the same, and a path longer than this costs the first
search on top."""


def budget_ratio_of(budget_ratio: float | None) -> float:
    """The first search's budget ratio: ``BUDGET_RATIO`` for None, else the value given, which
    must be at least 1 (inf: no budget).

    Parameters
    ----------
    budget_ratio : float or None
        A multiple of the start's lower bound on the path, or None.

    Returns
    -------
    float
        The ratio to search within.

    Raises
    ------
    ValueError
        Below 1 or NaN: a budget under the lower bound would find nothing.
    """
    ratio = BUDGET_RATIO if budget_ratio is None else float(budget_ratio)
    if not ratio >= 1.0:
        raise ValueError(
            f"budget_ratio must be >= 1 (a budget under the lower bound finds nothing), got {budget_ratio!r}"
        )
    return ratio


def check_endpoints(problem: PlanningProblem) -> None:
    """Raise if start or goal is outside the boundary, inside an obstacle or closer than rho to one.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Raises
    ------
    StartTooCloseError, GoalTooCloseError, PlanningError
        A or B is outside the boundary, inside an obstacle or closer than rho to a side (the
        message names the obstacle).
    """
    m = problem.obstacle_map
    segs = m.segments()
    names, owners = m.obstacle_names(), m.side_owners()
    # buried far from every side: the compiled test, no shapely polygon per obstacle
    deep = buried(m, np.array([problem.start, problem.goal], dtype=float))
    for k, (which, point, error) in enumerate(
        (("start", problem.start, StartTooCloseError), ("goal", problem.goal, GoalTooCloseError))
    ):
        if not m.inside_boundary(np.array([point]))[0]:
            raise OutsideBoundaryError(f"{which} ({point[0]:.3f}, {point[1]:.3f}) lies outside the map's boundary")
        d = point_segment_distances(np.array([point]), segs)[0] if len(segs) else np.zeros(0)
        near = len(d) > 0 and d.min() < clearance_floor(problem.rho)
        if near or deep[k]:  # on or near a side, or inside: shapely names the obstacle that holds it
            inside = m.containing_obstacle(point)
            if inside is not None:
                raise error(which, point, names[inside], 0.0, problem.rho, inside=True)
        if near:
            i = int(np.argmin(d))
            raise error(which, point, names[owners[i]], float(d[i]), problem.rho)


def _search(
    graph,
    problem: PlanningProblem,
    use_heuristic: bool,
    prune: bool,
    way_cap: int = WAY_CAP,
    budget_ratio: float | None = None,
):
    """The compiled lazy search over ``graph`` (A* with the heuristic, else Dijkstra); a vertex
    holds ``way_cap`` ways before it drops worse ones (tests lower it to reach the regeneration).
    With pruning, first within the budget (``BUDGET_RATIO``), then, if that found no path,
    without; the work counts are both searches'. ``budget_ratio``: ``budget_ratio_of``'s."""
    budget_ratio = budget_ratio_of(budget_ratio)
    if prune and math.isfinite(budget_ratio):
        g, prev, expansions, tested, pruned = _search_once(graph, problem, use_heuristic, prune, way_cap, budget_ratio)
        if path_indices(prev):
            return g, prev, expansions, tested, pruned
        g, prev, more, more_tested, more_pruned = _search_once(graph, problem, use_heuristic, prune, way_cap, math.inf)
        return g, prev, expansions + more, tested + more_tested, pruned + more_pruned
    return _search_once(graph, problem, use_heuristic, prune, way_cap, math.inf)


def _search_region_first(problem: PlanningProblem, use_heuristic: bool, prune: bool):
    """(region or None, graph, search result): first over the budget's region alone
    (``budget_region``: the obstacles a path within ``BUDGET_RATIO`` times the straight line can
    come near) when that leaves most of the map out, within that budget; a path found there is
    the shortest of the whole map (every shorter one lies in the same ellipse). Otherwise, or
    when none is found there, ``_search`` over the whole map; the work counts are all searches'.
    """
    ratio = budget_ratio_of(None)
    straight = math.dist(problem.start, problem.goal)
    region = None
    if prune:
        region = budget_region(problem.obstacle_map, problem.start, problem.goal, problem.rho, ratio * straight)
    spent = (0, 0, 0)
    if region is not None:
        graph = build_interest_graph(region.obstacle_map, problem.start, problem.goal, problem.rho)
        floor_m = _floor_m(graph, problem, use_heuristic)
        if floor_m < region.budget_m:  # the search's budget is its ratio times this floor
            found = _search_once(graph, problem, use_heuristic, prune, WAY_CAP, region.budget_m / floor_m)
            if path_indices(found[1]):
                return region, graph, found
            spent = found[2:]
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    if region is not None and ratio * _floor_m(graph, problem, use_heuristic) <= region.budget_m:
        ratio = math.inf  # the region showed no path within a budget this large: none within this one
    g, prev, expansions, tested, pruned = _search(graph, problem, use_heuristic, prune, budget_ratio=ratio)
    return None, graph, (g, prev, expansions + spent[0], tested + spent[1], pruned + spent[2])


def _floor_m(graph, problem: PlanningProblem, use_heuristic: bool) -> float:
    """The search's lower bound at the start (m), which its budget ratio multiplies: the way round
    ``graph``'s shadows under A*, the straight line under Dijkstra."""
    (sx, sy), (gx, gy) = problem.start, problem.goal
    if use_heuristic:
        return float(shadow_distance(sx, sy, gx, gy, graph.shadows))
    return math.dist(problem.start, problem.goal)


def _search_once(graph, problem: PlanningProblem, use_heuristic: bool, prune: bool, way_cap: int, budget_ratio: float):
    """One compiled lazy search (``_search``), within ``budget_ratio`` (inf: none)."""
    floor_d = clearance_floor(problem.rho)
    sh = graph.shadows if use_heuristic else Shadows.none()
    settings = SearchSettings(
        float(floor_d),
        float(bound_radius(floor_d)),
        1.0 / problem.speed,
        bool(use_heuristic),
        bool(prune),
        N_BINS,
        max(int(way_cap), 1),
        float(budget_ratio),
    )
    return lazy_search(
        graph.points,
        graph.segments,
        graph.edge_sides,
        (graph.rings.sides, graph.rings.disk),
        graph.sources,
        graph.vertices.start,
        graph.vertex_parts,
        graph.swept,
        sh,
        settings,
    )


def path_clearance(legs: np.ndarray, graph) -> float:
    """The path's distance (m) to the nearest side, through the side index
    (``planning.interest_points.admissible_edges.polyline_clearance``), or over every side when the index lists
    none near the path (a path in the open).

    Parameters
    ----------
    legs : ndarray, shape (K, 4)
        The path's segments (m).
    graph : InterestGraph
        The graph the path was found in (its sides and side index).

    Returns
    -------
    float
        The smallest distance (m); inf when there are no sides.
    """
    d = polyline_clearance(
        np.ascontiguousarray(legs), graph.segments, graph.sides, cell_reach(graph.rho, graph.sides.geometry.cell)
    )
    if not math.isfinite(d):  # no side near any leg's way: the exhaustive distance (a path in the open)
        return min_distance_to_segments(legs, graph.segments)
    return float(d)


def plan(
    problem: PlanningProblem, algorithm: str = "dijkstra", *, prune: bool = True, timed: bool = True
) -> PlanResult:
    """Plan the fastest admissible path from ``problem.start`` to ``problem.goal``.

    Parameters
    ----------
    problem : PlanningProblem
        Obstacles, start, goal, rho (m) and speed (m/s).
    algorithm : {"dijkstra", "astar"}
        Dijkstra as in the paper, or A* with the Euclidean heuristic (same length, fewer
        expansions).
    prune : bool
        Use the visibility bound to skip edges that are certainly blocked (sound; off only to
        check it).
    timed : bool
        Measure the call's wall time into ``stats.plan_seconds``; False reads no clock (the
        mission's ``plan`` stage: a stage is a pure function, the orchestrator times it).

    Returns
    -------
    PlanResult

    Raises
    ------
    StartTooCloseError, GoalTooCloseError
        An endpoint is inside an obstacle or closer than rho to one (names it and the distance).
    OutsideBoundaryError
        An endpoint lies outside the map's boundary.
    NoPathError
        No admissible path exists (enclosed goal, or passages narrower than 2 rho).

    Examples
    --------
    >>> from uavplan.mapping import ObstacleMap, PlanningProblem, Rectangle
    >>> box = Rectangle(center=(50.0, 0.0), width=20.0, length=20.0)
    >>> result = plan(PlanningProblem(ObstacleMap((box,)), (0.0, 0.0), (100.0, 0.0), rho=10.0))
    >>> round(result.length_m, 3), result.min_clearance_m >= 10.0 - 1e-8
    (112.111, True)
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {ALGORITHMS}, got {algorithm!r}")
    if not (math.isfinite(problem.rho) and problem.rho > 0):
        raise ValueError(f"rho must be finite and > 0, got {problem.rho!r}")
    if not (math.isfinite(problem.speed) and problem.speed > 0):
        raise ValueError(f"speed must be finite and > 0, got {problem.speed!r}")
    t0 = time.perf_counter()
    check_endpoints(problem)
    use_heuristic = algorithm == "astar"
    region, graph, (times, prev, expansions, tested, pruned) = _search_region_first(problem, use_heuristic, prune)
    order = path_indices(prev)
    if not order:
        raise NoPathError(problem.start, problem.goal, problem.rho, int(np.isfinite(times).sum()), len(graph.points))
    path = graph.points[order]
    path[0], path[-1] = problem.start, problem.goal  # exact input coordinates at the ends
    legs = polyline_segments(path)
    length = float(np.hypot(legs[:, 2] - legs[:, 0], legs[:, 3] - legs[:, 1]).sum())
    clearance = path_clearance(legs, graph)
    if region is not None and clearance >= region.reach_m:  # the cut boundary, or one left out, may be nearest
        clearance = min_distance_to_segments(legs, problem.obstacle_map.segments())
    seconds = (time.perf_counter() - t0) if timed else None
    return PlanResult(
        path=tuple((float(x), float(y)) for x, y in path),
        length_m=length,
        flight_time_s=length / problem.speed,
        min_clearance_m=clearance,
        rho=problem.rho,
        speed=problem.speed,
        algorithm=algorithm,
        stats=PlanStats(
            vertices=len(graph.points),
            interest_points=graph.candidates,
            dropped_points=graph.dropped,
            expansions=int(expansions),
            edges_tested=int(tested),
            edges_pruned=int(pruned),
            plan_seconds=seconds,
        ),
    )


def reachable_points(problem: PlanningProblem) -> np.ndarray:
    """Every graph vertex (m, (K, 2)) an admissible path joins to ``problem.start``, start included.

    Meant for a goal the graph cannot reach (``plan`` raised NoPathError): the search then runs
    to exhaustion and the set is complete. (Were the goal reachable, the search would stop when
    it settles the goal, and the set would hold only what it had labelled by then.) The mission
    uses it for a temporary target the graph cannot reach: the reachable vertex closest to the
    target is the best the paper's graph offers.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    ndarray, shape (K, 2)
        The reachable vertices (m), A first.
    """
    check_endpoints(problem)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    times, *_ = _search(graph, problem, False, True, budget_ratio=math.inf)  # to exhaustion: no budget
    return graph.points[np.isfinite(times)]


def warm_up() -> None:
    """Compile the numba kernels (or load them from numba's cache) before anything is timed.

    The first call in a fresh install compiles for several seconds; later processes load the
    cache in a fraction of a second. ``plan_seconds`` never includes either.
    """
    from uavplan.mapping.obstacle_map import ObstacleMap, box_ring
    from uavplan.mapping.rectangle import Rectangle

    box = ObstacleMap((Rectangle((50.0, 0.0), 20.0, 20.0),), (), box_ring(-50.0, -80.0, 150.0, 80.0))
    for algorithm in ALGORITHMS:
        plan(PlanningProblem(box, (0.0, 0.0), (100.0, 0.0), rho=10.0), algorithm)
