"""The first search over the budget's region alone (planning.interest_points.budget_region).

Worlds: a street of rectangles between start and goal, and a far quarter of many more, so that
the region leaves most of the map out. The oracles are GEOS: the ellipse as a polygon that
contains it, distances to every true rectangle; and the planner over the whole map for the
length (a path found in the region must be the whole map's shortest).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mapping.obstacle_map import ObstacleMap, box_ring
from uavplan.mapping.rectangle import Rectangle
from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.interest_points import budget_region as region_module
from uavplan.planning.interest_points import planner
from uavplan.planning.interest_points.budget_region import budget_region

RHO = 5.0


def _world(seed: int, length: float, near: int, far: int, wall: bool) -> PlanningProblem:
    """Start (0, 0), goal (length, 0); ``near`` rectangles about the way, ``far`` ones at least
    ``length`` to the north; ``wall``: a wall across the way from near the south boundary to
    half a ``length`` north of it, so the shortest way is a detour longer than the budget."""
    rng = np.random.default_rng(seed)
    start, goal = (0.0, 0.0), (length, 0.0)
    ends = shapely.MultiPoint([start, goal])
    rects: list[Rectangle] = []

    def add(cx: float, cy: float, w: float, h: float, angle: float) -> None:
        r = Rectangle(center=(cx, cy), width=w, length=h, angle=angle)
        if shapely.Polygon(r.corners()).distance(ends) > RHO + 1.0:
            rects.append(r)

    for _ in range(near):
        x, y = rng.uniform(0, length), rng.uniform(-length / 3, length / 3)
        add(x, y, rng.uniform(2, 30), rng.uniform(2, 30), rng.uniform(0, math.pi))
    for _ in range(far):
        x, y = rng.uniform(-length, 2 * length), rng.uniform(length, 3 * length)
        add(x, y, rng.uniform(2, 20), rng.uniform(2, 20), rng.uniform(0, math.pi))
    if wall:
        # two overlapping pieces: the one across the way alone would be passed under, 1.17 times
        # the straight line (A*'s floor, within the budget); both make the way over the top, 1.42
        rects.append(Rectangle(center=(length / 2, 0.1 * length), width=4.0, length=0.8 * length, angle=0.0))
        rects.append(Rectangle(center=(length / 2, -1.55 * length), width=4.0, length=2.7 * length, angle=0.0))
        # a block on the detour, outside the budget's ellipse: a search that kept to the
        # region's map past its budget would fly through it
        rects.append(Rectangle(center=(length / 2, length / 2 + RHO + 8), width=12.0, length=12.0, angle=0.0))
    boundary = box_ring(-1.5 * length, -3 * length, 2.5 * length, 3.5 * length)
    return PlanningProblem(ObstacleMap(tuple(rects), (), boundary), start, goal, rho=RHO)


def _ellipse_hull(start, goal, budget: float, n: int = 720) -> shapely.Polygon:
    """A polygon that contains the ellipse |SP| + |PG| <= budget: its tangents at n points."""
    a = budget / 2
    c = math.dist(start, goal) / 2
    b = math.sqrt(a * a - c * c)
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    grow = 1 / math.cos(math.pi / n)  # the polygon of tangents lies within this of the ellipse's scale
    x, y = a * grow * np.cos(t), b * grow * np.sin(t)
    theta = math.atan2(goal[1] - start[1], goal[0] - start[0])
    mx, my = (start[0] + goal[0]) / 2, (start[1] + goal[1]) / 2
    cos, sin = math.cos(theta), math.sin(theta)
    return shapely.Polygon(np.column_stack([mx + x * cos - y * sin, my + x * sin + y * cos]))


def _truth(problem: PlanningProblem):
    return shapely.union_all([shapely.Polygon(r.corners()) for r in problem.obstacle_map.rectangles])


@settings(max_examples=12)
@given(seed=st.integers(0, 10_000), length=st.floats(150, 500), wall=st.booleans())
def test_the_region_first_gives_the_whole_maps_path_and_its_true_clearance(seed, length, wall):
    problem = _world(seed, length, near=12, far=150, wall=wall)
    region = budget_region(problem.obstacle_map, problem.start, problem.goal, RHO, planner.BUDGET_RATIO * length)
    assert region is not None, "the world leaves most sides out: the region is used"
    result = planner.plan(problem, "astar")
    with pytest.MonkeyPatch.context() as m:
        m.setattr(region_module, "KEEP_SHARE", -1.0)  # never a region: the whole map
        whole = planner.plan(problem, "astar")
    assert result.length_m == pytest.approx(whole.length_m, rel=1e-12, abs=1e-9)
    if wall:
        assert result.length_m > planner.BUDGET_RATIO * length, "the detour is longer than the budget"
    track = shapely.LineString(result.path)
    true_clearance = track.distance(_truth(problem))
    assert true_clearance >= RHO - 1e-7
    assert result.min_clearance_m == pytest.approx(true_clearance, abs=1e-6)


@settings(max_examples=20)
@given(seed=st.integers(0, 10_000), length=st.floats(100, 600), ratio=st.floats(1.01, 2.0))
def test_every_obstacle_left_out_lies_beyond_its_reach_of_the_ellipse(seed, length, ratio):
    problem = _world(seed, length, near=20, far=100, wall=False)
    budget = ratio * length
    # a long wall beside the ellipse, 5 m off it at its middle, both ends far beyond its reach
    minor = math.sqrt((budget / 2) ** 2 - (length / 2) ** 2)
    beside = Rectangle(center=(length / 2, minor + 6.0), width=3 * length, length=2.0, angle=0.0)
    rectangles = (*problem.obstacle_map.rectangles, beside)
    world = ObstacleMap(rectangles, (), problem.obstacle_map.boundary)
    problem = PlanningProblem(world, problem.start, problem.goal, RHO)
    region = budget_region(problem.obstacle_map, problem.start, problem.goal, RHO, budget)
    kept = {tuple(r.center) for r in region.obstacle_map.rectangles} if region else None
    if region is None:
        return  # most of the sides are near: nothing left out to check
    hull = _ellipse_hull(problem.start, problem.goal, budget)
    for r in problem.obstacle_map.rectangles:
        if tuple(r.center) not in kept:
            assert shapely.Polygon(r.corners()).distance(hull) > region.reach_m - 1e-6
    clipped, whole = shapely.Polygon(region.obstacle_map.boundary), shapely.Polygon(problem.obstacle_map.boundary)
    assert whole.covers(hull.buffer(region.reach_m)), "the worlds' boundary holds the ellipse's reach"
    assert clipped.covers(hull.buffer(region.reach_m - 0.01))  # the hull is up to mm outside the ellipse
    assert whole.covers(clipped.buffer(-1e-6))


def test_a_path_in_the_open_reports_the_nearest_obstacle_even_one_left_out():
    """A straight way with nothing near the ellipse: the region holds no obstacle and its boundary
    is cut 123.5 m from the way, nearer than the nearest obstacle (143 m, left out). The clearance
    reported is GEOS's over every true side, not the cut boundary's."""
    length = 300.0  # the ellipse reaches 112.5 m either side of the way; the reach is 11 m
    rects = [Rectangle(center=(150.0 + 10 * k, 145.0), width=4.0, length=4.0, angle=0.0) for k in range(-6, 7)]
    boundary = box_ring(-400.0, -400.0, 700.0, 1200.0)
    problem = PlanningProblem(ObstacleMap(tuple(rects), (), boundary), (0.0, 0.0), (length, 0.0), rho=RHO)
    region = budget_region(problem.obstacle_map, problem.start, problem.goal, RHO, planner.BUDGET_RATIO * length)
    assert region is not None and len(region.obstacle_map.rectangles) == 0
    result = planner.plan(problem, "astar")
    truth = _truth(problem).union(shapely.Polygon(problem.obstacle_map.boundary).exterior)
    assert result.length_m == pytest.approx(length)
    assert result.min_clearance_m == pytest.approx(shapely.LineString(result.path).distance(truth), abs=1e-6)


@pytest.mark.parametrize(("east", "in_region"), [(318.0, True), (326.0, False)])
def test_a_path_within_the_budget_comes_from_the_region_and_a_longer_one_from_the_whole_map(east, in_region):
    """The goal in a U open to the east, 300 m from the start: the way in round the U's north
    arm is 368 m with arms to x = 318 m (within the budget, 375 m) and 383 m with arms to 326 m
    (over it). The first is the region's, the second the whole map's; both are the whole map's
    shortest, and the region's path is never longer than its budget."""
    arm = east - 278.0
    u = [
        Rectangle(center=(280.0, 0.0), width=4.0, length=54.0, angle=0.0),
        Rectangle(center=(278.0 + arm / 2, 25.0), width=arm, length=4.0, angle=0.0),
        Rectangle(center=(278.0 + arm / 2, -25.0), width=arm, length=4.0, angle=0.0),
    ]
    far = [Rectangle(center=(150.0 + 10 * k, 400.0), width=4.0, length=4.0, angle=0.0) for k in range(-20, 20)]
    world = ObstacleMap(tuple(u + far), (), box_ring(-400, -400, 700, 700))
    problem = PlanningProblem(world, (0.0, 0.0), (300.0, 0.0), rho=RHO)
    region, graph, found = planner._search_region_first(problem, True, True)
    order = planner.path_indices(found[1])
    length = float(np.hypot(*np.diff(graph.points[order], axis=0).T).sum())
    assert (region is not None) == in_region
    if region is not None:
        assert length <= region.budget_m + 1e-9
    with pytest.MonkeyPatch.context() as m:
        m.setattr(region_module, "KEEP_SHARE", -1.0)
        whole = planner.plan(problem, "astar")
    assert length == pytest.approx(whole.length_m, abs=1e-9)
    assert shapely.LineString(graph.points[order]).distance(_truth(problem)) >= RHO - 1e-7
