"""The planner end to end: safe (checked by GEOS), optimal on its graph, clear failures."""

import math

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

from tests.helpers import (
    assert_safe,
    brute_force_length,
    hard_rectangle_worlds,
    many_sided_worlds,
    mitre_oracle_length,
    pocketed_worlds,
    rectangle_worlds,
)
from uavplan.mapping import ObstacleMap, PlanningProblem, PolygonObstacle, Rectangle
from uavplan.mapping.obstacle_map import box_ring
from uavplan.mapping.scenes.synthetic_worlds import PAPER_GOALS, paper_like_world, random_rectangle_world
from uavplan.planning import (
    GoalTooCloseError,
    NoPathError,
    OutsideBoundaryError,
    PlanningError,
    StartTooCloseError,
    plan,
)


def close(a, b):
    return a == b or abs(a - b) <= 1e-9 * max(1.0, abs(b))


@settings(max_examples=60)
@given(rectangle_worlds())
def test_random_worlds_safe_and_equal_to_brute_force(problem):
    expected = brute_force_length(problem)
    for algorithm in ("dijkstra", "astar"):
        try:
            result = plan(problem, algorithm)
        except NoPathError:
            assert expected == math.inf
            continue
        assert_safe(problem, result)
        assert close(result.length_m, expected), (algorithm, result.length_m, expected)
        assert close(result.flight_time_s, result.length_m / problem.speed)


def never_longer_than_the_mitre_oracle(problem):
    """The oracle shares nothing with eq. (13) (module ``tests.helpers``): our path is never
    longer, and wherever the oracle finds a way, so do we."""
    oracle = mitre_oracle_length(problem)
    try:
        ours = plan(problem, "astar").length_m
    except NoPathError:
        ours = math.inf
    assert ours <= oracle * (1 + 1e-9) + 1e-9, (ours, oracle)
    return ours, oracle


@settings(max_examples=60, deadline=None)
@given(rectangle_worlds())
def test_random_worlds_never_longer_than_an_independent_visibility_graph(problem):
    never_longer_than_the_mitre_oracle(problem)


@settings(max_examples=80, deadline=None)
@given(hard_rectangle_worlds())
def test_hard_worlds_blocked_touching_2rho_gaps_enclosed(world):
    kind, problem = world
    expected = brute_force_length(problem)
    ours, oracle = never_longer_than_the_mitre_oracle(problem)
    assert close(ours, expected) or ours == expected == math.inf, (kind, ours, expected)
    if math.isfinite(ours):
        assert_safe(problem, plan(problem, "astar"))
    if kind == "blocked":  # the straight line is not admissible: the way bends
        assert ours > math.dist(problem.start, problem.goal) * (1 + 1e-9)


@pytest.mark.parametrize("n, seed", [(20, s) for s in range(4)] + [(40, s) for s in range(2)])
def test_denser_worlds_equal_the_full_graph_built_by_geos(n, seed):
    problem = random_rectangle_world(n, seed)
    reference = brute_force_length(problem)
    results = [plan(problem, a, prune=p) for a in ("dijkstra", "astar") for p in (True, False)]
    for r in results:
        assert close(r.length_m, reference)
        assert_safe(problem, r)
    pruned, unpruned = results[0].stats, results[1].stats
    assert pruned.edges_pruned > 0 and unpruned.edges_pruned == 0
    assert pruned.edges_tested < unpruned.edges_tested
    assert results[2].stats.expansions <= results[0].stats.expansions  # A* expands no more


@pytest.mark.parametrize("goal", PAPER_GOALS)
def test_paper_worlds(goal):
    problem = paper_like_world(goal)
    result = plan(problem)
    assert_safe(problem, result)
    assert close(result.length_m, brute_force_length(problem))
    assert result.length_m >= math.dist(problem.start, goal)


def test_straight_segment_when_admissible():
    m = ObstacleMap((Rectangle((50.0, 40.0), 20.0, 20.0),))
    result = plan(PlanningProblem(m, (0.0, 0.0), (100.0, 0.0), 10.0))
    assert result.path == ((0.0, 0.0), (100.0, 0.0))
    assert result.length_m == 100.0
    assert result.min_clearance_m == pytest.approx(30.0)  # bottom side at y = 30


def test_empty_world_is_a_straight_line():
    result = plan(PlanningProblem(ObstacleMap(), (0.0, 0.0), (3.0, 4.0), 1.0))
    assert result.path == ((0.0, 0.0), (3.0, 4.0)) and result.length_m == 5.0


def test_start_equals_goal():
    m = ObstacleMap((Rectangle((50.0, 0.0), 20.0, 20.0),))
    result = plan(PlanningProblem(m, (0.0, 0.0), (0.0, 0.0), 10.0))
    assert result.length_m == 0.0 and result.path == ((0.0, 0.0), (0.0, 0.0))


def test_enclosed_goal_raises_no_path():
    ring = [Rectangle((0.0, y), 100.0, 10.0) for y in (-45.0, 45.0)]
    ring += [Rectangle((x, 0.0), 10.0, 100.0) for x in (-45.0, 45.0)]
    m = ObstacleMap(tuple(ring))
    with pytest.raises(NoPathError, match="enclosed.*narrower than 2 rho = 10 m"):
        plan(PlanningProblem(m, (-200.0, 0.0), (0.0, 0.0), 5.0))


@pytest.mark.parametrize("gap, passes", [(9.5, False), (10.0, True), (10.5, True)])
def test_passage_must_be_2_rho_wide(gap, passes):
    """Two walls from the boundary's edges leave a gap on the direct line; rho = 5 m."""
    rho, top, bottom = 5.0, 250.0, -150.0
    upper_lo, lower_hi = 50.0 + gap / 2, 50.0 - gap / 2
    walls = (
        Rectangle((0.0, (upper_lo + top) / 2), 10.0, top - upper_lo),
        Rectangle((0.0, (bottom + lower_hi) / 2), 10.0, lower_hi - bottom),
    )
    m = ObstacleMap(walls, (), box_ring(-100.0, bottom, 100.0, top))
    problem = PlanningProblem(m, (-50.0, 50.0), (50.0, 50.0), rho)
    if passes:  # 10.0 is exactly 2 rho: the path runs at exactly rho from both wall ends
        result = plan(problem)
        assert_safe(problem, result)
        assert result.length_m == pytest.approx(100.0)
    else:
        with pytest.raises(NoPathError, match="narrower than 2 rho = 10 m"):
            plan(problem)


def test_start_too_close_names_obstacle_and_distance():
    m = ObstacleMap((Rectangle((0.0, 0.0), 10.0, 10.0), Rectangle((50.0, 0.0), 10.0, 10.0)))
    with pytest.raises(StartTooCloseError, match=r"start \(58\.000, 0\.000\) is 3\.000 m from rectangles\[1\]"):
        plan(PlanningProblem(m, (58.0, 0.0), (200.0, 0.0), 10.0))


def test_goal_inside_obstacle_is_named():
    m = ObstacleMap((), (PolygonObstacle(((0.0, 0.0), (100.0, 0.0), (50.0, 80.0))),))
    with pytest.raises(GoalTooCloseError, match=r"goal .* inside polygons\[0\]"):
        plan(PlanningProblem(m, (-50.0, -50.0), (50.0, 30.0), 5.0))


@pytest.mark.parametrize(
    "start, where",
    [
        ((30.0, 40.0), "deep inside"),
        ((0.0, 40.0), "on a side"),
        ((2.0, 40.0), "just inside, nearer than rho"),
        ((50.0, 40.0), "in the courtyard, far from its sides"),
    ],
)
def test_endpoint_inside_is_named_wherever_it_lies(start, where):
    """Inside is said before "too close" whether the point is deep inside (the compiled test),
    on a side or near one (GEOS); a courtyard is not inside."""
    outer = ((0.0, 0.0), (100.0, 0.0), (100.0, 80.0), (0.0, 80.0))
    hole = ((40.0, 30.0), (40.0, 50.0), (60.0, 50.0), (60.0, 30.0))
    m = ObstacleMap((), (PolygonObstacle(outer, (hole,)),))
    problem = PlanningProblem(m, start, (300.0, 40.0), 5.0)
    if where.startswith("in the courtyard"):
        with pytest.raises(StartTooCloseError, match=r"m from polygons\[0\]"):  # 10 m from the hole's sides
            plan(PlanningProblem(m, start, (300.0, 40.0), 12.0))
        return
    with pytest.raises(StartTooCloseError, match=r"start .* inside polygons\[0\]"):
        plan(problem)


def test_endpoint_outside_boundary():
    m = ObstacleMap((), (), box_ring(0.0, 0.0, 100.0, 100.0))
    with pytest.raises(OutsideBoundaryError, match="goal"):
        plan(PlanningProblem(m, (50.0, 50.0), (150.0, 50.0), 5.0))


def test_start_exactly_rho_from_a_side_is_accepted():
    # paper assumption (5) with equality: the paper world's start is 10 m from the west edge
    problem = paper_like_world(PAPER_GOALS[0])
    assert problem.start == (10.0, 50.0) and problem.rho == 10.0
    assert_safe(problem, plan(problem))


def test_path_stays_rho_inside_bounds():
    m = ObstacleMap((Rectangle((50.0, 50.0), 60.0, 98.0),), (), box_ring(0.0, 0.0, 100.0, 130.0))
    problem = PlanningProblem(m, (10.0, 10.0), (90.0, 10.0), 5.0)
    result = plan(problem)
    assert_safe(problem, result)
    assert max(y for _, y in result.path) <= 125.0 + 1e-9  # went over the top, rho below the edge


def test_overlapping_and_touching_rectangles_are_normal_input():
    rects = (Rectangle((0.0, 0.0), 40.0, 40.0), Rectangle((20.0, 20.0), 40.0, 40.0), Rectangle((60.0, 0.0), 40.0, 40.0))
    problem = PlanningProblem(ObstacleMap(rects), (-60.0, -60.0), (120.0, 80.0), 5.0)
    result = plan(problem)
    assert_safe(problem, result)
    assert close(result.length_m, brute_force_length(problem))


def test_polygon_obstacle_with_a_courtyard():
    outer = ((0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0))
    hole = ((30.0, 30.0), (30.0, 70.0), (70.0, 70.0), (70.0, 30.0))
    m = ObstacleMap((), (PolygonObstacle(outer, (hole,)),))
    problem = PlanningProblem(m, (-20.0, 50.0), (120.0, 50.0), 5.0)
    result = plan(problem)
    assert_safe(problem, result)
    assert close(result.length_m, brute_force_length(problem))
    with pytest.raises(NoPathError):  # the courtyard is free but walled in
        plan(PlanningProblem(m, (-20.0, 50.0), (50.0, 50.0), 5.0))


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_bad_rho(bad):
    with pytest.raises(ValueError, match="rho"):
        plan(PlanningProblem(ObstacleMap(), (0.0, 0.0), (1.0, 1.0), bad))


def test_unknown_algorithm():
    with pytest.raises(ValueError, match="algorithm"):
        plan(PlanningProblem(ObstacleMap(), (0.0, 0.0), (1.0, 1.0), 1.0), "bfs")


def test_result_round_trips_through_dict():
    from uavplan.planning import PlanResult

    result = plan(paper_like_world(PAPER_GOALS[2]))
    assert PlanResult.from_dict(result.to_dict()) == result
    assert np.isfinite(result.stats.plan_seconds)


def test_known_limit_a_passage_barely_wider_than_2_rho():
    """The paper's vertex set is incomplete: here the only way out is a gap 20.18 m wide
    between a rectangle's corner and the area's edge (rho = 10 m), and no eq. (13) point lies
    in the 0.18 m window a path would need. The planner must say so, not hang or collide."""
    from uavplan.mapping.scenes.synthetic_worlds import obstructed_world
    from uavplan.pipeline.experiments.paper import solvable

    problem = obstructed_world(10, 142)
    assert solvable(problem)  # the rho-free space (GEOS) does connect start and goal
    with pytest.raises(NoPathError, match="narrower than 2 rho"):
        plan(problem)


@settings(max_examples=40, deadline=None)
@given(
    st.one_of(
        rectangle_worlds(max_rectangles=8),
        hard_rectangle_worlds().map(lambda w: w[1]),
        many_sided_worlds(),
        pocketed_worlds(),
    ),
    st.sampled_from([1, 2]),
)
def test_dropped_ways_change_no_travel_time(problem, cap):
    """A vertex holding ``cap`` ways drops those no better than all of them and, when a dropped
    one would come first, is given every way again less those found blocked (``lazy_search``'s
    regeneration). With a cap of 1 or 2 that happens all over: every vertex both searches settle
    has the same travel time as in the search that drops nothing, for A* and for Dijkstra."""
    from uavplan.planning.interest_points.graph import build_interest_graph
    from uavplan.planning.interest_points.planner import _search, check_endpoints

    try:
        check_endpoints(problem)
    except PlanningError as e:  # an input whose endpoints are refused: discarded, and counted
        event(f"endpoints refused: {type(e).__name__}")
        assume(False)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    for heuristic in (True, False):
        every = _search(graph, problem, heuristic, True, way_cap=10**9)[0]
        capped = _search(graph, problem, heuristic, True, way_cap=cap)[0]
        assert every[1] == capped[1] or close(capped[1], every[1])  # the goal's time (inf: unreachable)
        both = np.isfinite(every) & np.isfinite(capped)
        assert np.allclose(capped[both], every[both], rtol=1e-12, atol=0.0)


def test_the_oracles_eq13_points_are_the_papers_by_hand():
    """``tests.helpers.paper_interest_points`` (the brute force's points, from angles) on one
    side from (0, 0) to (10, 0), rho 1: C -+ (1, 1) behind C, D +- (1, 1) beyond D."""
    from tests.helpers import paper_interest_points

    got = sorted((round(x, 9), round(y, 9)) for x, y in paper_interest_points([(0.0, 0.0, 10.0, 0.0)], 1.0))
    assert got == [(-1.0, -1.0), (-1.0, 1.0), (11.0, -1.0), (11.0, 1.0)]


@settings(max_examples=50, deadline=None)
@given(rectangle_worlds(), st.sampled_from([1.0, 1.02, 1.1, 1.5]))
def test_a_search_within_a_budget_finds_the_shortest_path_or_none(problem, ratio):
    """Within a budget (``SearchSettings.budget_ratio`` times the start's lower bound) a vertex
    looks only inside the ellipse of points a path that short could pass. The path found is
    then the brute force's shortest; none found is allowed only when the shortest is longer than
    the budget (checked against the straight line, which every lower bound is at least); and the
    planner's search, which runs again without the budget, always finds the shortest."""
    from uavplan.planning.interest_points.graph import build_interest_graph
    from uavplan.planning.interest_points.planner import WAY_CAP, _search, _search_once, check_endpoints

    try:
        check_endpoints(problem)
    except PlanningError as e:
        event(f"endpoints refused: {type(e).__name__}")
        assume(False)
    expected = brute_force_length(problem) / problem.speed
    straight = math.dist(problem.start, problem.goal) / problem.speed
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    for heuristic in (True, False):
        within = _search_once(graph, problem, heuristic, True, WAY_CAP, ratio)[0][1]
        if math.isfinite(within):
            assert close(within, expected), (heuristic, within, expected)
        else:
            event("nothing within the budget")
            assert expected > ratio * straight * (1 - 1e-9), (heuristic, expected, ratio * straight)
        again = _search(graph, problem, heuristic, True, budget_ratio=ratio)[0][1]
        assert again == expected or close(again, expected), (heuristic, again, expected)
