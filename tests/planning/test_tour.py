"""Tours on known maps: every leg is a rho-safe planned path (checked by GEOS), the order the best."""

import itertools
import math
from dataclasses import replace

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tests.helpers import assert_safe, brute_force_length, endpoint_clear, rectangle_worlds
from uavplan.mapping import ObstacleMap, PlanningProblem, Rectangle
from uavplan.mapping.world_file import Destination
from uavplan.planning.errors import GoalTooCloseError
from uavplan.planning.tours.tour import plan_legs, plan_tour
from uavplan.planning.tours.tour_order import tour_length


@st.composite
def tour_worlds(draw):
    problem = draw(rectangle_worlds(max_rectangles=4))
    coord = st.floats(0.0, 300.0, allow_nan=False)
    extra = [(draw(coord), draw(coord)) for _ in range(draw(st.integers(1, 3)))]
    pts = [problem.goal, *extra]
    assume(all(endpoint_clear(problem.obstacle_map, p, problem.rho) for p in extra))
    assume(len({problem.start, *pts}) == len(pts) + 1)
    return problem, tuple(Destination(f"d{i}", p) for i, p in enumerate(pts)), draw(st.booleans())


@settings(max_examples=40, deadline=None)
@given(tour_worlds())
def test_every_leg_is_safe_and_the_order_is_the_best_over_independent_lengths(world):
    problem, destinations, return_home = world
    tour = plan_tour(problem, destinations, return_home=return_home)
    n = len(destinations)
    nodes = [tuple(problem.start), *(d.point for d in destinations), tuple(problem.start)]
    independent = [[0.0] * (n + 2) for _ in range(n + 2)]
    for a, b in itertools.combinations(range(n + 2), 2):
        if nodes[a] != nodes[b]:
            independent[a][b] = independent[b][a] = brute_force_length(replace(problem, start=nodes[a], goal=nodes[b]))
    for a, b, leg in tour.legs:  # each leg: from its node to its node, rho-safe by GEOS, as long as the slow graph
        assert_safe(replace(problem, start=nodes[a], goal=nodes[b]), leg)
        assert leg.length_m == pytest.approx(independent[a][b], rel=1e-7)
    reachable = [k for k in range(n) if math.isfinite(independent[0][k + 1])]
    assert sorted(tour.order.order) == reachable
    assert set(tour.left_out) == set(range(n)) - set(reachable)
    if reachable:  # no order of the reachable destinations is shorter (lengths from the slow graph)
        best = min(tour_length_of(independent, o, return_home) for o in itertools.permutations(reachable))
        assert tour.length_m == pytest.approx(best, rel=1e-7)
        assert tour.path[0] == tuple(problem.start)
        assert tour.path[-1] == (tuple(problem.start) if return_home else destinations[tour.order.order[-1]].point)


def tour_length_of(d, order, return_home):
    import numpy as np

    return tour_length(np.array(d), order, return_home)


def test_an_enclosed_destination_is_left_out_and_the_others_visited():
    walls = tuple(
        Rectangle(c, w, length)
        for c, w, length in (((0, 45), 100, 10), ((0, -45), 100, 10), ((45, 0), 10, 100), ((-45, 0), 10, 100))
    )
    problem = PlanningProblem(ObstacleMap(walls), (-200.0, 0.0), (0.0, 0.0), 5.0)
    tour = plan_tour(
        problem, (Destination("inside", (0.0, 0.0)), Destination("outside", (200.0, 0.0))), return_home=True
    )
    assert tour.order.order == (1,)
    assert "no admissible path" in tour.left_out[0]
    told = []
    legs = plan_legs(
        problem,
        (Destination("inside", (0.0, 0.0)), Destination("outside", (200.0, 0.0))),
        progress=lambda done, total: told.append((done, total)),
    )
    assert legs.unreachable == (0,)
    assert told == [(1, 3), (2, 3), (3, 3)] and legs.plans == 2  # the leg from the enclosed one is not planned


def test_a_destination_too_close_is_named_by_index_and_name():
    problem = PlanningProblem(ObstacleMap((Rectangle((100, 0), 20, 20),)), (0.0, 0.0), (200.0, 0.0), 10.0)
    with pytest.raises(GoalTooCloseError, match=r"destination 1 \('roof'\) \(100.000, 15.000\) is 5.000 m"):
        plan_tour(problem, (Destination("a", (200.0, 0.0)), Destination("roof", (100.0, 15.0))))
    with pytest.raises(GoalTooCloseError, match=r"destination 0 \('in'\).*inside"):
        plan_tour(problem, (Destination("in", (100.0, 0.0)),))


def test_the_battery_takes_the_most_destinations_that_fit_with_the_way_home():
    problem = PlanningProblem(ObstacleMap(()), (0.0, 0.0), (100.0, 0.0), 10.0)
    ds = (Destination("near", (100.0, 0.0)), Destination("far", (1000.0, 0.0)), Destination("side", (0.0, 150.0)))
    tour = plan_tour(problem, ds, budget_m=431.0)  # near, side and home: 100 + 180.28 + 150 = 430.28 m
    assert set(tour.order.order) == {0, 2} and list(tour.left_out) == [1]
    assert "battery" in tour.left_out[1]
    assert tour.length_m == pytest.approx(100 + math.hypot(100, 150))  # ends at "side": home is the reserve
    assert plan_tour(problem, ds, budget_m=429.0).order.order == (0,)  # one fits: the shortest tour of one
