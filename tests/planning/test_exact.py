"""The exact method: complete through passages of 2 rho, the shortest rho-keeping path (arcs),
bracketed by independent polygon visibility graphs, never longer than the paper's."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import event, given, settings
from hypothesis import strategies as st

from tests.helpers import exact_bracket, hard_rectangle_worlds, many_sided_worlds, rectangle_worlds, shapely_clearance
from uavplan.mapping import ObstacleMap, PlanningProblem, Rectangle
from uavplan.mapping.obstacle_map import box_ring
from uavplan.planning import NoPathError, plan
from uavplan.planning.exact.method import CHORD_ERROR_M, circumscribed, plan_exact
from uavplan.planning.tolerance import RHO_RTOL


def check_polyline(problem, result):
    """The flown polyline: from start to goal, rho from everything by GEOS, close to the arcs."""
    assert result.path[0] == tuple(problem.start) and result.path[-1] == tuple(problem.goal)
    assert shapely_clearance(problem, result.path) >= problem.rho * (1 - RHO_RTOL) - 1e-9
    line = shapely.LineString(result.path)
    assert result.polyline_length_m == pytest.approx(line.length, rel=1e-12)
    # tangent polygons round an arc are longer by about 2/3 of chord error / radius of the arc (less than 1 x)
    spare = sum(a.length_m * result.chord_error_m / a.radius for a in result.arcs)
    assert result.length_m - 1e-9 <= result.polyline_length_m <= result.length_m + spare + 1e-9


def test_an_l_turn_wraps_the_corner_at_rho_and_equals_the_closed_form():
    rho = 10.0
    block = Rectangle((-150.0, 150.0), 300.0, 300.0)  # x in [-300, 0], y in [0, 300]: the corner at the origin
    problem = PlanningProblem(ObstacleMap((block,)), (-100.0, -rho), (rho, 100.0), rho)
    result = plan_exact(problem)
    assert result.length_m == pytest.approx(100.0 + math.pi / 2 * rho + 100.0, rel=1e-12)
    (arc,) = result.arcs
    assert arc.center == (0.0, 0.0) and arc.radius == rho and arc.sweep_rad == pytest.approx(math.pi / 2)
    paper = plan(problem, "astar").length_m  # turns at the mitre corner (rho, -rho)
    assert paper - result.length_m == pytest.approx(rho * (2 * math.tan(math.pi / 4) - math.pi / 2), rel=1e-9)
    check_polyline(problem, result)


def test_one_box_in_the_way_equals_the_closed_form():
    rho = 10.0
    problem = PlanningProblem(ObstacleMap((Rectangle((50.0, 0.0), 20.0, 20.0),)), (0.0, 0.0), (100.0, 0.0), rho)
    tangent = math.sqrt(40.0**2 + 10.0**2 - rho**2)  # from the start to the disc round (40, 10)
    turn = math.pi / 2 + math.atan2(10.0, 40.0) - math.acos(rho / math.hypot(40.0, 10.0))  # tangent point to the top
    assert plan_exact(problem).length_m == pytest.approx(2 * tangent + 20.0 + 2 * rho * turn, rel=1e-12)


CLOSED = box_ring(-50.0, -400.0, 250.0, 400.0)  # the walls run past it: the gap is the only way


@pytest.mark.parametrize("spare", [0.01, 1e-6])
def test_a_bent_passage_2_rho_plus_a_hair_wide_is_passed(spare):
    """A thin wall across the way with one gap of 2 rho + ``spare``: two corners facing each
    other, start and goal off its axis, so the way bends through it."""
    rho = 10.0
    half = rho + spare / 2
    wall = (Rectangle((100.0, half + 250.0), 1.0, 500.0), Rectangle((100.0, -half - 250.0), 1.0, 500.0))
    problem = PlanningProblem(ObstacleMap(wall, (), CLOSED), (0.0, 80.0), (200.0, -80.0), rho)
    result = plan_exact(problem)
    check_polyline(problem, result)
    crossing = shapely.LineString(result.path).intersection(shapely.LineString([(100, -50), (100, 50)]))
    assert abs(crossing.y) <= spare / 2 + 1e-6  # through the middle of the gap, rho from both corners


def test_a_passage_narrower_than_2_rho_is_refused():
    rho = 10.0
    wall = (Rectangle((100.0, 9.9 + 250.0), 1.0, 500.0), Rectangle((100.0, -9.9 - 250.0), 1.0, 500.0))
    with pytest.raises(NoPathError):
        plan_exact(PlanningProblem(ObstacleMap(wall, (), CLOSED), (0.0, 80.0), (200.0, -80.0), rho))


def test_the_circumscribed_polyline_stays_outside_the_arc_within_the_chord_error():
    from uavplan.planning.exact.method import Arc

    arc = Arc((3.0, 4.0), 10.0, 10.0, 130.0, True)
    pts = circumscribed(arc)
    d = [math.dist(p, arc.center) for p in pts]
    assert min(d) >= 10.0 and max(d) <= 10.0 + CHORD_ERROR_M
    poly = shapely.LineString(
        [
            (3 + 10 * math.cos(math.radians(10)), 4 + 10 * math.sin(math.radians(10))),
            *pts,
            (3 + 10 * math.cos(math.radians(130)), 4 + 10 * math.sin(math.radians(130))),
        ]
    )
    assert poly.distance(shapely.Point(arc.center)) >= 10.0 * (1 - 1e-12)  # every point of it, not only vertices


def compare_with_the_paper_and_the_bracket(problem):
    try:
        paper = plan(problem, "astar").length_m
    except NoPathError:
        paper = math.inf
    low, high = exact_bracket(problem)
    try:
        result = plan_exact(problem)
    except NoPathError:
        assert paper == math.inf and low == math.inf  # complete: only where no way exists at all
        event("no path (checked complete against the paper's planner and the bracket)")
        return
    check_polyline(problem, result)
    assert result.length_m <= paper * (1 + 1e-9) + 1e-9  # never longer than the paper's
    assert low * (1 - 1e-9) - 1e-9 <= result.length_m <= high * (1 + 1e-9) + 1e-9  # the true optimum's bracket


@settings(max_examples=25, deadline=None)
@given(rectangle_worlds(max_rectangles=3))
def test_random_worlds_within_the_bracket_and_never_longer(problem):
    compare_with_the_paper_and_the_bracket(problem)


@settings(max_examples=25, deadline=None)
@given(hard_rectangle_worlds())
def test_hard_worlds_within_the_bracket_and_never_longer(world):
    compare_with_the_paper_and_the_bracket(world[1])


def test_a_path_wraps_a_corner_of_the_boundary_that_points_into_the_free_space():
    """An L-shaped boundary: its inner corner (100, 100) is a corner the path must wrap (the
    straight line runs through it), rho from it; the length is the closed form."""
    rho = 10.0
    l_shape = ((0.0, 0.0), (200.0, 0.0), (200.0, 100.0), (100.0, 100.0), (100.0, 200.0), (0.0, 200.0))
    problem = PlanningProblem(ObstacleMap((), (), l_shape), (150.0, 50.0), (50.0, 150.0), rho)
    result = plan_exact(problem)
    d = math.hypot(50.0, 50.0)
    expected = 2 * math.sqrt(d * d - rho * rho) + rho * (math.pi - 2 * math.acos(rho / d))
    assert result.length_m == pytest.approx(expected, rel=1e-12)
    (arc,) = result.arcs
    assert arc.center == (100.0, 100.0)
    check_polyline(problem, result)
    assert shapely.Polygon(l_shape).contains(shapely.LineString(result.path))


def compare_with_the_whole_tangent_graph(problem, budget_ratio=None) -> float:
    """The lazy search (tangents made and tested as the search needs them, within
    ``budget_ratio`` first: ``plan_exact``'s) against every tangent segment tested first and
    searched as one graph: the same shortest length, or neither. Returns the reference's."""
    from uavplan.planning.exact.reference import reference_exact_length

    try:
        length = plan_exact(problem, budget_ratio=budget_ratio).length_m
    except NoPathError:
        length = math.inf
    reference = reference_exact_length(problem)
    if math.isinf(reference):
        assert math.isinf(length)
    else:
        assert length == pytest.approx(reference, rel=1e-9, abs=1e-9)
    return reference


@settings(max_examples=40, deadline=None)
@given(rectangle_worlds(max_rectangles=8))
def test_the_lazy_search_equals_the_whole_tangent_graph(problem):
    compare_with_the_whole_tangent_graph(problem)


@settings(max_examples=40, deadline=None)
@given(hard_rectangle_worlds())
def test_the_lazy_search_equals_the_whole_tangent_graph_in_hard_worlds(world):
    compare_with_the_whole_tangent_graph(world[1])


def test_the_clearance_is_the_nearest_side_even_far_from_every_side_and_none_without_sides():
    """The polyline's clearance comes from the side grid; where the grid lists no side on the
    way (everything far), it is still the distance to the nearest side, and with no side at all
    it is infinite and written as null (the mission records every plan)."""
    from uavplan.planning.exact.method import ExactResult

    far = plan_exact(
        PlanningProblem(ObstacleMap((), (), box_ring(-1000.0, -1000.0, 1000.0, 1000.0)), (0.0, 0.0), (10.0, 0.0), 1.0)
    )
    assert far.min_clearance_m == pytest.approx(990.0)
    free = plan_exact(PlanningProblem(ObstacleMap(), (0.0, 0.0), (10.0, 0.0), 1.0))
    data = free.to_dict()
    assert data["min_clearance_m"] is None and ExactResult.from_dict(data).min_clearance_m == math.inf


@settings(max_examples=25, deadline=None)
@given(many_sided_worlds())
def test_many_sided_rings_and_spiked_boundaries_match_the_whole_graph_and_keep_rho(problem):
    """Rings of 20-120 sides (star-shaped or regular, with courtyards) inside a boundary that
    may point a spike into the free space: eq. (9) over the rings' blocks, the boundary's corner
    wrapped; the same length as the whole tangent graph, and the flown polyline keeps rho by GEOS."""
    compare_with_the_whole_tangent_graph(problem)
    try:
        result = plan_exact(problem)
    except NoPathError:
        event("no path (the whole tangent graph agreed above)")
        return
    check_polyline(problem, result)


def corners_by_geos(problem):
    """The corners a path may wrap, found with GEOS: a probe 1e-6 m out along the corner's
    outward bisector lies outside every obstacle (and inside the boundary, for its corners).
    Corners whose probe is within 1e-7 m of another obstacle are left out (either answer is
    allowed there). Returns (wanted, doubtful) as sets of rounded corners."""
    import numpy as np

    m = problem.obstacle_map
    rings = [(np.asarray(r.corners()), False) for r in m.rectangles]
    rings += [(np.asarray(ring, float), False) for p in m.polygons for ring in p.rings()]
    if m.boundary is not None:
        rings.append((np.asarray(m.boundary, float), True))
    shapes = shapely.union_all(list(m.obstacle_geometries())) if len(m.obstacle_geometries()) else None
    inside = shapely.Polygon(m.boundary) if m.boundary is not None else None
    wanted, doubtful = set(), set()
    for ring, is_boundary in rings:
        for k, c in enumerate(ring):
            a = c - ring[k - 1]
            b = ring[(k + 1) % len(ring)] - c
            away = a / np.linalg.norm(a) - b / np.linalg.norm(b)
            if np.linalg.norm(away) < 1e-9:
                continue
            probe = shapely.Point(c + 1e-6 * away / np.linalg.norm(away))
            key = (round(float(c[0]), 6), round(float(c[1]), 6))
            if shapes is not None and shapes.boundary.distance(probe) < 1e-7 and not shapes.contains(probe):
                doubtful.add(key)
                continue
            free = shapes is None or not shapes.contains(probe)
            if is_boundary:
                free = free and inside.contains(probe)
            if free:
                wanted.add(key)
    return wanted, doubtful


@settings(max_examples=40, deadline=None)
@given(rectangle_worlds(max_rectangles=8))
def test_the_corners_to_wrap_are_those_geos_finds(problem):
    from uavplan.planning.exact.method import convex_corners

    wanted, doubtful = corners_by_geos(problem)
    found = {(round(float(x), 6), round(float(y), 6)) for x, y in convex_corners(problem)[0]}
    assert found - doubtful == wanted - doubtful


@settings(max_examples=20, deadline=None)
@given(many_sided_worlds())
def test_the_corners_to_wrap_of_many_sided_rings_are_those_geos_finds(problem):
    test_the_corners_to_wrap_are_those_geos_finds.hypothesis.inner_test(problem)


@settings(max_examples=40, deadline=None)
@given(
    st.one_of(
        rectangle_worlds(max_rectangles=8), hard_rectangle_worlds().map(lambda kind_and_problem: kind_and_problem[1])
    ),
    st.sampled_from([1.0, 1.03, 1.2, 2.0]),
)
def test_a_budget_changes_no_length(problem, ratio):
    """The exact method first searches only the discs a path within the budget (``ratio`` times
    its lower bound) can touch, and again over all when that finds none within it: the
    length is the whole tangent graph's at every budget, a tight one included (which makes
    the second search run), in random and in hard worlds (blocked, touching, 2 rho gaps,
    enclosed)."""
    reference = compare_with_the_whole_tangent_graph(problem, ratio)
    if math.isfinite(reference) and reference > ratio * math.dist(problem.start, problem.goal) * (1 + 1e-6):
        event("the shortest is longer than the ratio times the straight line")


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-150.0, 250.0), st.floats(-150.0, 150.0)), min_size=1, max_size=40),
    st.floats(1.0, 2.0),
    st.floats(0.5, 15.0),
)
def test_the_budget_keeps_every_disc_a_path_within_it_can_touch(centres, ratio, r):
    """``_within_budget``: a disc is kept whenever some point of its circle lies within the
    ellipse ``|SP| + |PG| <= budget`` (a path within the budget could touch or follow it there).
    The oracle walks each circle (720 points, the budget eased by the chord's sagitta)."""
    from uavplan.planning.exact.method import _within_budget

    start, goal = (0.0, 0.0), (100.0, 0.0)
    budget = ratio * 100.0
    c = np.array(centres, dtype=float)
    keep = _within_budget(c, start, goal, r, budget)
    t = np.linspace(0.0, 2 * math.pi, 720, endpoint=False)
    for k, (cx, cy) in enumerate(c):
        px, py = cx + r * np.cos(t), cy + r * np.sin(t)
        reach = np.hypot(px, py) + np.hypot(px - goal[0], py - goal[1])
        if reach.min() <= budget - 2 * r * (1 - math.cos(math.pi / 720)):
            assert keep[k], (cx, cy, reach.min(), budget)


@pytest.mark.parametrize("bad", [0.5, 0.0, -1.0, float("nan")])
def test_a_budget_under_the_lower_bound_is_refused_by_name(bad):
    """A budget ratio below 1 would find nothing by construction: both planners refuse it,
    naming the parameter and the value, before any work."""
    from uavplan.planning.interest_points.graph import build_interest_graph
    from uavplan.planning.interest_points.planner import _search

    problem = PlanningProblem(
        ObstacleMap((Rectangle(center=(50.0, 0.0), width=20.0, length=20.0),)), (0.0, 0.0), (100.0, 0.0), 10.0
    )
    with pytest.raises(ValueError, match=r"budget_ratio must be >= 1 .*got " + ("nan" if bad != bad else str(bad))):
        plan_exact(problem, budget_ratio=bad)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    with pytest.raises(ValueError, match=r"budget_ratio must be >= 1"):
        _search(graph, problem, True, True, budget_ratio=bad)


@pytest.mark.parametrize("ratio", [1.0, 1.25])
def test_a_trap_whose_way_out_leaves_the_budget_is_planned_over_every_disc(ratio):
    """A U open away from the goal round the start: the way out (272 m) is far longer than the
    budget round the straight 90 m, so the first search, over the discs within the budget,
    finds nothing, and the second, over every disc, must run: the length is the whole tangent
    graph's (hypothesis-drawn worlds rarely hold such a trap)."""
    walls = [
        Rectangle((60.0, 0.0), 10.0, 120.0, 0.0),  # the U's back, between the start and the goal
        Rectangle((20.0, 55.0), 90.0, 10.0, 0.0),
        Rectangle((20.0, -55.0), 90.0, 10.0, 0.0),
    ]
    problem = PlanningProblem(ObstacleMap(walls), start=(30.0, 0.0), goal=(120.0, 0.0), rho=5.0, speed=7.0)
    reference = compare_with_the_whole_tangent_graph(problem, ratio)
    assert reference > 2.5 * math.dist(problem.start, problem.goal)
