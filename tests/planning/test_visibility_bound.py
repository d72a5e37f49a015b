"""The visibility bound is sound: whatever it calls blocked fails the exact eq. (9) test."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from mapping.synthetic_worlds import random_rectangle_world
from planning.admissible_edges import admissible_mask
from planning.graph import build_interest_graph
from planning.tolerance import clearance_floor
from planning.visibility_bound import N_BINS, cell_hidden, visibility_bounds

from tests.helpers import rectangle_worlds


def bounds_from(graph, u):
    g, c = graph.sides.geometry, graph.convex
    bound = np.empty(N_BINS)
    visible = np.empty(g.nx * g.ny, np.int64)
    n = visibility_bounds(*graph.points[u], graph.segments, g.x0, g.y0, g.cell, g.nx, g.ny,
                          graph.sides.start, graph.sides.items, c.group, c.start, c.sides,
                          clearance_floor(graph.rho) * (1 - 1e-6), bound,
                          np.zeros(len(graph.segments), np.int64), np.zeros(max(len(c.start) - 1, 1), np.int64), 1, visible)
    return bound, set(visible[:n].tolist())


def check_vertex(graph, u):
    bound, visible = bounds_from(graph, u)
    g = graph.sides.geometry
    p = graph.points
    others = np.delete(np.arange(len(p)), u)
    d = np.hypot(*(p[others] - p[u]).T)
    bins = np.minimum(((np.arctan2(*(p[others] - p[u])[:, ::-1].T) + math.pi) / (2 * math.pi / N_BINS)).astype(int), N_BINS - 1)
    edges = np.hstack([np.repeat(p[u][None], len(others), 0), p[others]])
    ok = admissible_mask(edges, graph.segments, graph.rho)
    pruned = d > bound[bins]
    assert not np.any(ok & pruned), "the bound pruned an admissible edge"
    cells = (np.floor((p[others, 1] - g.y0) / g.cell).astype(int).clip(0, g.ny - 1) * g.nx
             + np.floor((p[others, 0] - g.x0) / g.cell).astype(int).clip(0, g.nx - 1))
    for v, cell, good in zip(others, cells, ok):
        if good:  # every visible vertex lies in a listed cell that is not hidden
            assert cell in visible
            assert not cell_hidden(*p[u], cell % g.nx, cell // g.nx, g.x0, g.y0, g.cell, bound)
    return pruned.sum()


@given(rectangle_worlds(max_rectangles=8), st.integers(0, 10_000))
def test_bound_never_prunes_an_admissible_edge(problem, pick):
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    check_vertex(graph, pick % len(graph.points))


def test_bound_prunes_most_candidates_in_dense_worlds():
    problem = random_rectangle_world(150, seed=3)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    rng = np.random.default_rng(0)
    pruned = sum(check_vertex(graph, int(u)) for u in rng.integers(0, len(graph.points), 12))
    assert pruned > 0.8 * 12 * (len(graph.points) - 1)


def test_sides_shorter_than_rounding_are_harmless():
    """Shapely unions leave sides of 1e-14 m; relative to a far vertex they vanish entirely."""
    from mapping import ObstacleMap, PlanningProblem, PolygonObstacle
    from planning import plan

    sliver = ((24.9981081, -6.1e-15), (24.9981081, 0.0), (60.0, 0.0), (60.0, 30.0), (25.0, 30.0))
    problem = PlanningProblem(ObstacleMap((), (PolygonObstacle(sliver),)), (-300.0, 15.0), (300.0, 15.0), 5.0)
    result = plan(problem, "astar")
    assert result.min_clearance_m >= 5.0 * (1 - 1e-9)
