"""Points buried in obstacles: the compiled crossing-number test agrees with GEOS."""

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers import rectangle_worlds
from uavplan.mapping import ObstacleMap, PolygonObstacle
from uavplan.mapping.obstacle_map import box_ring
from uavplan.planning.geometry.containment import buried
from uavplan.planning.interest_points.graph import build_interest_graph


def check_against_geos(obstacle_map, geometry, points, sides=None):
    got = buried(obstacle_map, points, geometry, sides)
    segs = obstacle_map.segments()
    geoms = obstacle_map.obstacle_geometries()
    for p, inside in zip(points, got):
        if (
            min((shapely.distance(shapely.LineString(s.reshape(2, 2)), shapely.Point(p)) for s in segs), default=1.0)
            < 1e-6
        ):
            continue  # on a side the crossing number may go either way (never asked: points keep rho)
        assert inside == any(g.covers(shapely.Point(p)) for g in geoms)


@settings(max_examples=40, deadline=None)
@given(rectangle_worlds(max_rectangles=8), st.integers(0, 2**32 - 1))
def test_buried_matches_geos_among_rectangles(problem, seed):
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    g = graph.sides.geometry
    rng = np.random.default_rng(seed)
    points = np.column_stack([rng.uniform(g.x0, g.x0 + g.nx * g.cell, 60), rng.uniform(g.y0, g.y0 + g.ny * g.cell, 60)])
    check_against_geos(problem.obstacle_map, g, points)


@settings(max_examples=40, deadline=None)
@given(
    st.integers(5, 150),
    st.lists(st.floats(40.0, 100.0), min_size=150, max_size=150),
    st.booleans(),
    st.integers(0, 2**32 - 1),
    st.booleans(),
)
def test_buried_matches_geos_with_courtyards(k, radii, hole, seed, by_row):
    """A star-shaped polygon, optionally with a courtyard (inside the hole is outside the
    obstacle), and a rectangle beside it, inside a boundary (not an obstacle); a polygon of
    more than ``ROW_WALK_SIDES`` sides tested through the side grid's rows when it is given."""
    from uavplan.mapping import Rectangle

    ang = np.linspace(0, 2 * math.pi, k, endpoint=False)
    outer = tuple((float(r * math.cos(a)), float(r * math.sin(a))) for r, a in zip(radii[:k], ang))
    holes = (tuple((float(15 * math.cos(a)), float(15 * math.sin(a))) for a in ang[::-1]),) if hole else ()
    m = ObstacleMap(
        (Rectangle((150.0, 0.0), 20.0, 30.0, 0.3),), (PolygonObstacle(outer, holes),), box_ring(-200, -200, 200, 200)
    )
    graph = build_interest_graph(m, (-190.0, -190.0), (190.0, 190.0), 2.0)
    rng = np.random.default_rng(seed)
    points = rng.uniform(-190, 190, (150, 2))
    if hole:
        points[:20] = rng.uniform(-10, 10, (20, 2))  # in the courtyard
    check_against_geos(m, graph.sides.geometry, points, graph.sides if by_row else None)
    assert not buried(m, np.array([[-199.0, 0.0]]), graph.sides.geometry)[0]  # inside the boundary only
