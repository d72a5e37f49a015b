"""APF and grid baselines on hand-made worlds whose answers are known."""

import math

import numpy as np
import pytest

from tests.helpers import assert_safe
from uavplan.mapping import ObstacleMap, PlanningProblem, Rectangle
from uavplan.mapping.obstacle_map import box_ring
from uavplan.mapping.scenes.synthetic_worlds import paper_like_world, random_rectangle_world
from uavplan.planning import NoPathError, plan
from uavplan.planning.baselines.apf import OUTCOMES, APFFailure, APFParams, apf_plan, apf_tuned
from uavplan.planning.baselines.grid_search import grid_plan, occupancy


def u_trap():
    """A U open toward the start; the goal straight behind its bottom."""
    walls = (
        Rectangle((0.0, 0.0), 10.0, 120.0),
        Rectangle((-50.0, 60.0), 110.0, 10.0),
        Rectangle((-50.0, -60.0), 110.0, 10.0),
    )
    return PlanningProblem(ObstacleMap(walls), (-60.0, 0.0), (150.0, 0.0), 5.0)


def test_apf_reaches_the_goal_in_the_open():
    p = PlanningProblem(ObstacleMap(), (0.0, 0.0), (300.0, 400.0), 10.0)
    r = apf_plan(p)
    assert r.path[-1] == (300.0, 400.0) and r.length_m == pytest.approx(500.0, abs=1.0)


def test_apf_gets_stuck_in_a_u_trap_and_says_so():
    with pytest.raises(APFFailure) as e:
        apf_plan(u_trap())
    assert e.value.outcome in ("local_minimum", "oscillation")
    assert e.value.path[-1][0] < 0  # inside the U, short of its bottom wall
    # our planner goes round it
    assert_safe(u_trap(), plan(u_trap()))


def test_apf_collision_with_a_weak_field():
    wall = ObstacleMap((Rectangle((50.0, 0.0), 4.0, 400.0),))
    with pytest.raises(APFFailure, match="collision"):
        apf_plan(PlanningProblem(wall, (0.0, 0.0), (100.0, 0.0), 10.0), APFParams(lam=1.0))


def test_apf_gives_up_at_the_iteration_limit():
    p = PlanningProblem(ObstacleMap(), (0.0, 0.0), (1000.0, 0.0), 10.0)
    with pytest.raises(APFFailure) as e:
        apf_plan(p, APFParams(max_iterations=50))
    assert e.value.outcome == "iteration_limit" and e.value.iterations == 50
    assert e.value.outcome in OUTCOMES


def test_apf_reaches_the_goal_on_an_empty_map():
    result = apf_plan(PlanningProblem(ObstacleMap(), (0.0, 0.0), (100.0, 0.0), 10.0))
    assert math.dist(result.path[-1], (100.0, 0.0)) <= 1e-6 and result.length_m >= 100.0 - 1e-6


def test_apf_tuning_keeps_the_shortest_safe_path():
    p = random_rectangle_world(10, 1)
    best = apf_tuned(p, lambdas=(1e2, 1e3, 1e4))
    lengths = []
    for lam in (1e2, 1e3, 1e4):
        try:
            lengths.append(apf_plan(p, APFParams(lam=lam)).length_m)
        except APFFailure:
            pass
    assert best.length_m == min(lengths)
    assert_safe(p, best)


def test_apf_tuning_reports_failure_when_no_lambda_works():
    with pytest.raises(APFFailure):
        apf_tuned(u_trap())


def test_grid_diagonal_in_the_open_is_exact():
    # start and goal on cell centres along the grid's diagonal: 8-connected moves are exact
    m = ObstacleMap((), (), box_ring(0.0, 0.0, 200.0, 200.0))
    p = PlanningProblem(m, (25.0, 25.0), (175.0, 175.0), 10.0)
    r = grid_plan(p, cell=10.0)
    assert r.length_m == pytest.approx(150 * math.sqrt(2), abs=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_grid_paths_are_safe_and_near_ours(seed):
    p = random_rectangle_world(30, seed)
    ours = plan(p, "astar")
    grid = grid_plan(p, cell=5.0)
    assert_safe(p, grid)
    # the grid's path is an octile polyline kept a half diagonal farther out: a little longer
    assert ours.length_m * 0.97 <= grid.length_m <= ours.length_m * 1.15
    assert grid_plan(p, cell=5.0, algorithm="dijkstra").length_m == pytest.approx(grid.length_m)


def test_grid_cost_grows_with_area_over_cell_size():
    p = paper_like_world(area=2000.0)
    coarse, fine = grid_plan(p, cell=20.0), grid_plan(p, cell=5.0)
    assert fine.stats.vertices == pytest.approx(16 * coarse.stats.vertices, rel=0.02)
    assert fine.stats.expansions > 8 * coarse.stats.expansions
    blocked, _, _ = occupancy(p, 5.0)
    assert blocked.shape == (400, 400)


def test_grid_enclosed_goal():
    ring = [Rectangle((0.0, y), 100.0, 10.0) for y in (-45.0, 45.0)] + [
        Rectangle((x, 0.0), 10.0, 100.0) for x in (-45.0, 45.0)
    ]
    with pytest.raises(NoPathError):
        grid_plan(PlanningProblem(ObstacleMap(tuple(ring)), (-200.0, 0.0), (0.0, 0.0), 5.0), cell=2.0)


def test_grid_rejects_bad_cell():
    with pytest.raises(ValueError, match="cell"):
        grid_plan(u_trap(), cell=0.0)
    assert np.isfinite(grid_plan(u_trap(), cell=2.0).length_m)
