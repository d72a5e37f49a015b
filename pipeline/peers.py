"""Peer planners for ``uavplan bench plan --peers`` (benchmark only, never used to plan).

extremitypathfinder computes exact Euclidean shortest paths on a visibility graph of polygons.
We give it the free space of the same world: the boundary shrunk by rho, minus every
obstacle grown by rho with square (mitre) corners. Every corner of those offsets is one of our
eq. (13) interest points, so our path is never longer than its path (docs/ARCHITECTURE.md).
"""

from __future__ import annotations

import time

import shapely

from mapping.world_file import PlanningProblem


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
    m = problem.obstacle_map
    grown = shapely.unary_union([g.buffer(problem.rho, join_style="mitre") for g in m.obstacle_geometries()])
    if m.boundary is None:
        raise ValueError("the peer needs a bounded world")
    inner = shapely.Polygon(m.boundary).buffer(-problem.rho * (1 - 1e-6), join_style="mitre")
    free = inner.difference(grown)
    start = shapely.Point(problem.start)
    parts = getattr(free, "geoms", [free])
    for part in parts:
        if part.covers(start):
            return shapely.geometry.polygon.orient(part, sign=1.0)
    raise ValueError("the start is not in the mitre free space")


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
    from extremitypathfinder import PolygonEnvironment

    t0 = time.perf_counter()
    free = mitre_free_space(problem)
    env = PolygonEnvironment()
    env.store(list(free.exterior.coords)[:-1], [list(h.coords)[:-1] for h in free.interiors], validate=False)
    env.prepare()
    _, length = env.find_shortest_path(problem.start, problem.goal)
    return (float("inf") if length is None else float(length)), time.perf_counter() - t0
