"""A*'s shadow heuristic: the way round a convex polygon against a visibility graph, shadows
that hold no free space (sampled, GEOS distances), and lengths unchanged where they apply."""

import dataclasses
import math

import numpy as np
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tests.helpers import many_sided_worlds, shortest_length
from uavplan.mapping import ObstacleMap, PolygonObstacle
from uavplan.mapping.scenes.synthetic_worlds import polygon_sides_world
from uavplan.planning import plan
from uavplan.planning.geometry.convex_hull import hull_indices
from uavplan.planning.interest_points.graph import build_interest_graph
from uavplan.planning.interest_points.planner import _search
from uavplan.planning.search.shadows import Shadows, geodesic_around, shadow_of
from uavplan.planning.tolerance import clearance_floor

points = st.tuples(st.floats(-300.0, 300.0), st.floats(-300.0, 300.0))


def reference_way_round(poly: shapely.Polygon, p, g) -> float:
    """networkx over P, G and the polygon's corners, an edge wherever the segment does not
    enter the polygon's interior (GEOS): the shortest way round, by a separate route."""
    nodes = [tuple(p), tuple(g)] + [tuple(c) for c in np.asarray(poly.exterior.coords)[:-1]]
    inner = poly.buffer(-1e-7)
    edges = [
        (i, j, math.dist(nodes[i], nodes[j]))
        for i in range(len(nodes))
        for j in range(i + 1, len(nodes))
        if not shapely.LineString([nodes[i], nodes[j]]).intersects(inner)
    ]
    return shortest_length(len(nodes), edges)


@settings(max_examples=150, deadline=None)
@given(st.lists(points, min_size=3, max_size=30), points, points)
def test_way_round_a_convex_polygon_equals_a_visibility_graph(corners, p, g):
    hull = shapely.MultiPoint(corners).convex_hull
    assume(hull.geom_type == "Polygon" and hull.area > 1.0)
    assume(hull.distance(shapely.Point(p)) > 1e-3 and hull.distance(shapely.Point(g)) > 1e-3)
    ring = np.asarray(shapely.geometry.polygon.orient(hull, 1.0).exterior.coords)[:-1]
    step = np.linalg.norm(np.roll(ring, -1, axis=0) - ring, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(step)[:-1]])
    ours = geodesic_around(p[0], p[1], g[0], g[1], np.ascontiguousarray(ring), 0, len(ring), cum, step.sum())
    assert math.isclose(ours, reference_way_round(hull, p, g), rel_tol=1e-7, abs_tol=1e-6)


def test_a_repeated_corner_does_not_hide_the_polygon():
    """A shadow may repeat a corner (a straight corner's two offset points coincide): the way
    round stays the visibility graph's, not the straight line through."""
    square = np.array([(0.0, 0.0), (10.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)])
    step = np.linalg.norm(np.roll(square, -1, axis=0) - square, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(step)[:-1]])
    ours = geodesic_around(-5.0, 5.0, 15.0, 5.0, square, 0, len(square), cum, step.sum())
    assert math.isclose(ours, reference_way_round(shapely.Polygon(square[[0, 1, 3, 4]]), (-5.0, 5.0), (15.0, 5.0)))
    assert ours > 20.0


def sample_inside(poly: shapely.Polygon, n: int, rng) -> np.ndarray:
    x0, y0, x1, y1 = poly.bounds
    cand = rng.uniform((x0, y0), (x1, y1), size=(20 * n, 2))
    inside = shapely.contains_xy(poly, cand[:, 0], cand[:, 1])
    return cand[inside][:n]


@st.composite
def obstacles(draw):
    """A polygon round the origin: regular (convex), radii drawn per corner (star-shaped, often
    not convex), spikes (fine alternating radii: triangular pockets, whose depth
    ``_pockets`` bounds), spikes with a notch, or a U (its hull holds free space)."""
    kind = draw(st.sampled_from(["regular", "star", "spikes", "notched", "u"]))
    if kind == "u":
        w, depth, wall = draw(st.floats(20.0, 200.0)), draw(st.floats(20.0, 200.0)), draw(st.floats(1.0, 20.0))
        ring = [
            (0, 0),
            (w + 2 * wall, 0),
            (w + 2 * wall, depth),
            (w + wall, depth),
            (w + wall, wall),
            (wall, wall),
            (wall, depth),
            (0, depth),
        ]
        return shapely.Polygon(ring)
    k = draw(st.integers(3, 60)) if kind in ("regular", "star") else 2 * draw(st.integers(20, 600))
    ang = np.linspace(0, 2 * math.pi, k, endpoint=False)
    if kind == "regular":
        radii = np.full(k, draw(st.floats(10.0, 200.0)))
    elif kind == "star":
        radii = np.array(draw(st.lists(st.floats(10.0, 200.0), min_size=k, max_size=k)))
    else:
        outer, inner = draw(st.floats(50.0, 200.0)), draw(st.floats(0.2, 0.95))
        radii = np.where(np.arange(k) % 2 == 0, outer, inner * outer)
        if kind == "notched":  # three corners pulled in: a pocket that skips more than one corner
            at = draw(st.integers(0, k - 4))
            radii[at + 1 : at + 4] = 0.5 * inner * outer
    poly = shapely.Polygon(np.column_stack([radii * np.cos(ang), radii * np.sin(ang)]))
    assume(poly.is_valid)
    return poly


@settings(max_examples=120, deadline=None)
@given(obstacles(), st.sampled_from([1.0, 5.0, 10.0, 30.0]))
def test_a_shadow_holds_no_point_of_free_space(shape, rho):
    """Through the planner's door (``Shadows.of_map``: convex rings, triangular pockets, the
    shapely check) and through ``shadow_of``: 300 points drawn inside each shadow are all closer
    than the floor to the obstacle (GEOS distances)."""
    floor_d = clearance_floor(rho)
    ring = tuple(map(tuple, np.asarray(shape.exterior.coords)[:-1].tolist()))
    sh = Shadows.of_map(ObstacleMap((), (PolygonObstacle(ring),)), floor_d)
    found = [sh.verts[sh.start[i] : sh.start[i + 1]] for i in range(len(sh.disk))]
    direct = shadow_of(shape, floor_d)
    rng = np.random.default_rng(0)
    for k in found + ([direct] if direct is not None else []):
        poly = shapely.Polygon(k)
        assert poly.is_valid and poly.exterior.is_ccw and len(k) <= 64
        pts = sample_inside(poly, 300, rng)
        d = shapely.distance(shape, shapely.points(pts))
        assert np.all(d < floor_d), d.max()


@settings(max_examples=100, deadline=None)
@given(st.lists(points, min_size=3, max_size=40), st.booleans())
def test_hull_corners_equal_geos(pts, coarse):
    pts = np.round(np.array(pts), 0 if coarse else 6)  # coarse: duplicates and collinear points
    hull = shapely.convex_hull(shapely.multipoints(pts))
    assume(hull.geom_type == "Polygon")
    ours = shapely.Polygon(pts[hull_indices(pts, np.lexsort((pts[:, 1], pts[:, 0])))])
    # the shoelace formula's rounding: a few eps of the coordinates' square a corner (a thin
    # triangle far from the origin has two areas 1e-12 apart by the corner it starts from)
    rounding = 4 * np.finfo(float).eps * len(pts) * float(np.abs(pts).max()) ** 2
    assert ours.exterior.is_ccw and math.isclose(ours.area, hull.area, rel_tol=1e-12, abs_tol=rounding)
    assert ours.symmetric_difference(hull).area <= 1e-9 * hull.area


def test_spikes_get_a_shadow_a_notch_none():
    """A star of 5000 sides (pockets 0.5 m wide) is shadowed nearly to its rho-offset; three
    corners pulled in make a pocket no triangle bounds: none (too many corners to check)."""
    star = polygon_sides_world("star", 5000).obstacle_map
    sh = Shadows.of_map(star, clearance_floor(10.0))
    assert len(sh.disk) == 1 and 209.0 < sh.disk[0, 2] < 210.0
    ring = np.array(star.polygons[0].exterior)
    ring[11:14] *= 0.5
    notched = ObstacleMap((), (PolygonObstacle(tuple(map(tuple, ring.tolist()))),))
    assert len(Shadows.of_map(notched, clearance_floor(10.0)).disk) == 0


def test_a_u_open_wide_gets_no_shadow_a_circle_does():
    u = shapely.Polygon([(0, 0), (120, 0), (120, 100), (110, 100), (110, 10), (10, 10), (10, 100), (0, 100)])
    assert shadow_of(u, clearance_floor(5.0)) is None
    circle = polygon_sides_world("circle", 5000).obstacle_map
    sh = Shadows.of_map(circle, clearance_floor(10.0))
    assert len(sh.disk) == 1 and 209.0 < sh.disk[0, 2] < 210.0  # the circle of 200 m grown by rho


@settings(max_examples=40, deadline=None)
@given(many_sided_worlds())
def test_lengths_with_shadows_equal_dijkstra_on_many_sided_worlds(problem):
    """A* with the shadow heuristic against Dijkstra (no heuristic) on the same graph: one
    ring of 20-120 sides, convex or star-shaped, courtyards, three boundaries."""
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    g_astar = _search(graph, problem, True, True)[0][1]
    g_dijkstra = _search(graph, problem, False, True)[0][1]
    assert (g_astar == g_dijkstra == math.inf) or math.isclose(g_astar, g_dijkstra, rel_tol=1e-9)


def test_the_circle_expands_fewer_vertices_same_length():
    """Round a circle of 600 sides the shadow steers A* to the way round: fewer expansions
    than with the straight line alone, the same length."""
    problem = polygon_sides_world("circle", 600)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    assert graph.shadows.disk.shape[0] == 1
    g, _, expanded, _, _ = _search(graph, problem, True, True)
    g_line, _, expanded_line, _, _ = _search(dataclasses.replace(graph, shadows=Shadows.none()), problem, True, True)
    assert math.isclose(g[1], g_line[1], rel_tol=1e-9)
    assert math.isclose(g[1] * problem.speed, plan(problem, "astar").length_m, rel_tol=1e-9)
    assert expanded < 0.8 * expanded_line, (expanded, expanded_line)
