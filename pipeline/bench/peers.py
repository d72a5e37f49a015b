"""Peer planners for ``uavplan bench plan --peers`` (benchmark only, never used to plan).

extremitypathfinder computes exact Euclidean shortest paths on a visibility graph of polygons.
We give it the free space of the same world: the boundary shrunk by rho, minus every
obstacle grown by rho with square (mitre) corners. Every corner of those offsets is one of our
eq. (13) interest points, so our path is never longer than its path (docs/ARCHITECTURE.md).
"""

from __future__ import annotations

import math
import time

import shapely

from uavplan.mapping.world_file import PlanningProblem


def mitre_free_space(problem: PlanningProblem) -> shapely.Polygon:
    """The region whose points keep rho from every obstacle, with square offset corners.

    The boundary is shrunk by rho (1 - 1e-6) so that a start exactly rho from the edge (the
    paper worlds) lies inside, as the peer requires.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    shapely.Polygon
        The region.
    """
    grown = [g.buffer(problem.rho, join_style="mitre") for g in problem.obstacle_map.obstacle_geometries()]
    return _start_piece(problem, grown)


def _start_piece(problem: PlanningProblem, grown) -> shapely.Polygon:
    """The boundary shrunk by rho less the ``grown`` obstacles: the piece holding the start,
    counter-clockwise (the boundary by rho (1 - 1e-6), so that a start exactly rho from it,
    as in the paper worlds, lies inside)."""
    m = problem.obstacle_map
    if m.boundary is None:
        raise ValueError("the peer needs a bounded world")
    inner = shapely.Polygon(m.boundary).buffer(-problem.rho * (1 - 1e-6), join_style="mitre")
    free = inner.difference(shapely.unary_union(grown))
    start = shapely.Point(problem.start)
    for part in getattr(free, "geoms", [free]):
        if part.covers(start):
            return shapely.geometry.polygon.orient(part, sign=1.0)
    raise ValueError("the start is not in the peer's free space")


def extremitypathfinder_plan(problem: PlanningProblem) -> tuple[float, float]:
    """(path length m, seconds including graph preparation) from extremitypathfinder.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    tuple of float
        (length m, seconds).
    """
    t0 = time.perf_counter()
    length = _shortest(mitre_free_space(problem), problem)
    return length, time.perf_counter() - t0


BRACKET_QUAD_SEGS = 16  # segments per quarter circle in the optimality bracket (width ~1e-6 of the length)


def buffered_free_space(problem: PlanningProblem, grow_m: float, quad_segs: int) -> shapely.Polygon:
    """The free space with every obstacle grown by ``grow_m`` with round corners of
    ``quad_segs`` segments per quarter circle (their vertices on the circle of ``grow_m``), the
    boundary shrunk by rho; the piece that holds the start.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    grow_m : float
        How far the obstacles are grown (m).
    quad_segs : int
        Segments per quarter circle at the obstacles' corners.

    Returns
    -------
    shapely.Polygon
        The region, counter-clockwise.
    """
    grown = [g.buffer(grow_m, quad_segs=quad_segs) for g in problem.obstacle_map.obstacle_geometries()]
    return _start_piece(problem, grown)


def optimum_bracket(problem: PlanningProblem, quad_segs: int = BRACKET_QUAD_SEGS) -> tuple[float, float, float]:
    """Lower and upper bounds (m) on the shortest path that keeps rho, from extremitypathfinder's
    exact visibility graphs over two approximations of the rho-offsets.

    Inscribed: obstacles grown by rho with the corner arcs' vertices on the rho-circle, so the
    grown obstacles lie inside the true offsets; every path that keeps rho is a path there, so
    its shortest is a lower bound. Circumscribed: grown by rho / cos(pi / (4 quad_segs)), so
    each corner polygon's edges touch the rho-circle from outside; its paths keep rho, so its
    shortest is an upper bound. The boundary is convex in the bench worlds (a box), whose
    inward offset has no arcs.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    quad_segs : int
        Segments per quarter circle.

    Returns
    -------
    lower_m, upper_m : float
        The bounds (m; inf when the peer finds no path).
    seconds : float
        The time of both (s).
    """
    t0 = time.perf_counter()
    out = []
    for grow in (problem.rho, problem.rho / math.cos(math.pi / (4 * quad_segs))):
        out.append(_shortest(buffered_free_space(problem, grow, quad_segs), problem))
    return out[0], out[1], time.perf_counter() - t0


def _shortest(free: shapely.Polygon, problem: PlanningProblem) -> float:
    """extremitypathfinder's shortest path length (m) from start to goal inside ``free``
    (inf when there is none)."""
    from extremitypathfinder import PolygonEnvironment

    env = PolygonEnvironment()
    env.store(list(free.exterior.coords)[:-1], [list(h.coords)[:-1] for h in free.interiors], validate=False)
    env.prepare()
    _, length = env.find_shortest_path(problem.start, problem.goal)
    return float("inf") if length is None else float(length)
