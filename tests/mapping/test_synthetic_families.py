"""The benchmark's hard families are what they say: K sides, valid, start and goal clear."""

import pytest
import shapely

from tests.helpers import assert_safe, endpoint_clear
from uavplan.mapping.scenes.synthetic_worlds import POLYGON_SHAPES, polygon_sides_world, tiny_obstacles_world
from uavplan.planning import plan


@pytest.mark.parametrize("shape", POLYGON_SHAPES)
@pytest.mark.parametrize("sides", [12, 200])
def test_one_polygon_of_about_k_sides_planned_safely(shape, sides):
    problem = polygon_sides_world(shape, sides)
    (poly,) = problem.obstacle_map.polygons
    assert abs(len(poly.exterior) - sides) <= 3 and shapely.Polygon(poly.exterior).is_valid
    assert endpoint_clear(problem.obstacle_map, problem.start, problem.rho)
    assert endpoint_clear(problem.obstacle_map, problem.goal, problem.rho)
    result = plan(problem, "astar")
    assert_safe(problem, result)
    assert result.length_m > shapely.LineString([problem.start, problem.goal]).length  # it is in the way


def test_tiny_obstacles_are_half_metre_squares_and_plannable():
    problem = tiny_obstacles_world(300, seed=2)
    rects = problem.obstacle_map.rectangles
    assert 280 <= len(rects) <= 300 and all(r.width == r.length == 0.5 for r in rects)
    assert_safe(problem, plan(problem, "astar"))
