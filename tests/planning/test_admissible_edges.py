"""Eq. (9): the grid-walking edge test agrees with the exhaustive one and with GEOS."""

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers import RHO_RTOL, many_sided_worlds, pocketed_worlds, rectangle_worlds
from uavplan.mapping import ObstacleMap, Rectangle
from uavplan.planning.interest_points.admissible_edges import (
    NO_BLOCK_BOXES,
    NO_BLOCK_SIDES,
    NO_BLOCKS,
    admissible_mask,
    edge_blocked,
    points_clear,
)
from uavplan.planning.interest_points.graph import build_interest_graph
from uavplan.planning.tolerance import clearance_floor


def grid_blocked(graph, edge, rho):
    stamp = np.zeros(len(graph.segments), np.int64)
    return edge_blocked(*edge, graph.segments, graph.sides, NO_BLOCKS, clearance_floor(rho), stamp, 1)


@given(rectangle_worlds(max_rectangles=6), st.lists(st.tuples(*[st.floats(-80, 380)] * 4), min_size=1, max_size=20))
def test_grid_walk_matches_exhaustive_and_geos(problem, edges):
    m = problem.obstacle_map
    graph = build_interest_graph(m, problem.start, problem.goal, problem.rho)
    edges = np.array(edges)
    exhaustive = admissible_mask(edges, m.segments(), problem.rho)
    sides = [shapely.LineString([s[:2], s[2:]]) for s in m.segments()]
    for e, ok in zip(edges, exhaustive):
        assert grid_blocked(graph, e, problem.rho) == (not ok)
        if sides and e[0:2].tolist() != e[2:].tolist():
            d = min(shapely.LineString([e[:2], e[2:]]).distance(s) for s in sides)
            # GEOS and our kernel may round differently within 1e-9 of the floor
            promised = problem.rho * (1 - RHO_RTOL)  # the README's rule, not the code's constant
            if abs(d - promised) > 1e-7:
                assert ok == (d >= promised)


@settings(max_examples=40, deadline=None)
@given(many_sided_worlds(), st.lists(st.integers(0, 10**6), min_size=30, max_size=30))
def test_walk_through_ring_blocks_matches_exhaustive(problem, picks):
    """The search's index (``edge_sides``: a ring's leaf blocks looked into only when their
    disk comes near) against every side at once, on edges between the graph's own vertices
    (many run along the ring at about rho: the close calls) and on edges to random points."""
    m = problem.obstacle_map
    graph = build_interest_graph(m, problem.start, problem.goal, problem.rho)
    assert len(graph.rings.sides) > 0
    pts = graph.points
    rng = np.random.default_rng(picks[0])
    ends = np.vstack([pts, rng.uniform(-300, 300, size=(10, 2))])
    edges = np.array([[*ends[a % len(ends)], *ends[b % len(ends)]] for a, b in zip(picks, picks[1:] + picks[:1])])
    near = np.array([[*pts[i], *pts[(i + d) % len(pts)]] for i in range(0, len(pts), 7) for d in (1, 3, 9, 27)])
    edges = np.vstack([edges, near])
    exhaustive = admissible_mask(edges, m.segments(), problem.rho)
    sides = shapely.linestrings([[s[:2], s[2:]] for s in m.segments()])
    stamp = np.zeros(len(graph.segments) + len(graph.rings.sides), np.int64)
    blocks = (graph.rings.sides, graph.rings.disk)
    for k, (e, ok) in enumerate(zip(edges, exhaustive)):
        blocked = edge_blocked(*e, graph.segments, graph.edge_sides, blocks, clearance_floor(problem.rho), stamp, k + 1)
        assert blocked == (not ok), e
        if e[0:2].tolist() != e[2:].tolist():  # and both against GEOS, away from the floor's rounding
            d = float(shapely.distance(shapely.LineString([e[:2], e[2:]]), sides).min())
            if abs(d - problem.rho * (1 - RHO_RTOL)) > 1e-7:
                assert ok == (d >= problem.rho * (1 - RHO_RTOL)), (e, d)


def test_edge_at_exactly_rho_along_a_side_is_admissible():
    rho = 10.0
    r = Rectangle((0.0, 0.0), 40.0, 20.0)  # sides at y = +-10
    m = ObstacleMap((r,))
    graph = build_interest_graph(m, (-100.0, 50.0), (100.0, 50.0), rho)
    along = (-30.0, 20.0, 30.0, 20.0)  # exactly rho above the top side
    assert admissible_mask(np.array([along]), m.segments(), rho)[0]
    assert not grid_blocked(graph, along, rho)
    closer = (-30.0, 20.0 - 1e-6, 30.0, 20.0 - 1e-6)
    assert not admissible_mask(np.array([closer]), m.segments(), rho)[0]
    assert grid_blocked(graph, closer, rho)


def test_rounding_below_rho_within_tolerance_still_counts():
    rho = 10.0
    m = ObstacleMap((Rectangle((0.0, 0.0), 40.0, 20.0),))
    graph = build_interest_graph(m, (-100.0, 50.0), (100.0, 50.0), rho)
    y = 10.0 + rho * (1 - 1e-12)  # rho minus a rounding error
    assert not grid_blocked(graph, (-30.0, y, 30.0, y), rho)


def test_long_edge_across_many_cells():
    rects = tuple(Rectangle((float(x), 0.0), 10.0, 10.0) for x in range(0, 1000, 50))
    m = ObstacleMap(rects)
    graph = build_interest_graph(m, (-100.0, 100.0), (1100.0, 100.0), 5.0)
    assert not grid_blocked(graph, (-100.0, 10.0, 1100.0, 10.0), 5.0)  # 5 m above every top side
    assert grid_blocked(graph, (-100.0, 9.0, 1100.0, 9.0), 5.0)
    assert grid_blocked(graph, (1100.0, -30.0, -100.0, 30.0), 5.0)  # crosses them all, walked backwards


def test_points_clear_drops_points_closer_than_rho():
    m = ObstacleMap((Rectangle((0.0, 0.0), 20.0, 20.0),))
    graph = build_interest_graph(m, (-100.0, 0.0), (100.0, 0.0), 5.0)
    pts = np.array([[0.0, 15.0], [0.0, 14.9], [15.0, 15.0], [math.nan, 0.0]])[:3]
    mask = points_clear(
        pts,
        graph.segments,
        graph.sides,
        NO_BLOCK_SIDES,
        NO_BLOCK_BOXES,
        clearance_floor(5.0),
    )
    assert mask.tolist() == [True, False, True]


@given(
    rectangle_worlds(max_rectangles=6),
    st.lists(st.tuples(*[st.floats(-80, 380)] * 2), min_size=2, max_size=8),
    st.sampled_from([1.0, 1e-3, 30.0]),
)
def test_path_clearance_through_the_grid_equals_every_side_and_geos(problem, corners, scale):
    """The planner's clearance report (the side index: on each leg's way, then within the best
    distance found) equals the distance to every side, for polylines near and far from the
    sides (scale shrinks or stretches them about the start)."""
    from uavplan.planning.geometry.segment_distance import min_distance_to_segments, polyline_segments
    from uavplan.planning.interest_points.planner import path_clearance

    m = problem.obstacle_map
    graph = build_interest_graph(m, problem.start, problem.goal, problem.rho)
    pts = np.asarray(problem.start) + scale * (np.array(corners) - np.asarray(problem.start))
    legs = polyline_segments(pts)
    got = path_clearance(legs, graph)
    want = min_distance_to_segments(legs, m.segments())
    assert got == want or abs(got - want) <= 1e-9 * max(want, 1.0)
    if len(m.segments()):
        line = shapely.LineString(pts) if len(pts) > 1 else shapely.Point(pts[0])
        geos = min(shapely.distance(line, shapely.LineString(s.reshape(2, 2))) for s in m.segments())
        assert abs(got - geos) <= 1e-6 * max(geos, 1.0)


@settings(max_examples=30, deadline=None)
@given(st.one_of(many_sided_worlds(), pocketed_worlds()))
def test_points_clear_by_ring_blocks_equals_every_side(problem):
    """Dropping interest points through the ring blocks' boxes (a block's sides tested only when
    its box comes within the floor) keeps exactly the points every side keeps the floor from."""
    from uavplan.planning.interest_points.points import interest_points

    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    pts = np.ascontiguousarray(interest_points(graph.segments, problem.rho))
    floor_d = clearance_floor(problem.rho)
    mask = points_clear(pts, graph.segments, graph.edge_sides, graph.rings.sides, graph.rings.box, floor_d)
    sides = shapely.multilinestrings(graph.segments.reshape(-1, 2, 2))
    every = shapely.distance(shapely.points(pts), sides) >= floor_d  # GEOS, every side
    assert np.array_equal(mask, every)
