"""Passages at the edge of 2 rho: a gap of 2 rho (1 - eps) has no admissible way, one of
2 rho (1 + eps) has one (for the exact method, complete through any passage >= 2 rho), for eps
of 1e-4 and 1e-9 either side of the project's one tolerance (1e-9 relative).

Oracle: GEOS distances from the returned path to the true rectangles, and the gap's width
itself; nothing of the planner's own clearance code."""

import pytest
import shapely

from uavplan.mapping import ObstacleMap, PlanningProblem, Rectangle
from uavplan.mapping.obstacle_map import box_ring
from uavplan.planning import NoPathError, plan
from uavplan.planning.exact.method import plan_exact

RHO = 5.0


def _gap_world(gap: float, angle: float = 0.0) -> tuple[PlanningProblem, list[shapely.Polygon]]:
    """A box 200 m square whose middle is walled off north to south, but for one gap of ``gap``
    metres; start west of the wall, goal east of it."""
    half = (200.0 - gap) / 2  # each wall piece's length
    south = Rectangle((100.0, half / 2), 10.0, half, angle)
    north = Rectangle((100.0, 200.0 - half / 2), 10.0, half, angle)
    boundary = box_ring(0.0, 0.0, 200.0, 200.0)
    problem = PlanningProblem(ObstacleMap((south, north), (), boundary), (40.0, 100.0), (160.0, 100.0), RHO, 7.0)
    return problem, [shapely.Polygon(r.corners()) for r in (south, north)]


def _clearance(path, walls) -> float:
    line = shapely.LineString(path)
    return min(w.distance(line) for w in walls)


@pytest.mark.parametrize("eps", [1e-4, 1e-9])
@pytest.mark.parametrize("method", ["interest-points", "exact"])
def test_a_gap_just_narrower_than_2_rho_has_no_way(eps, method):
    problem, walls = _gap_world(2 * RHO * (1 - eps))
    if eps > 1e-8:  # beyond the tolerance: no way at all
        with pytest.raises(NoPathError):
            (plan(problem, "astar") if method == "interest-points" else plan_exact(problem))
        return
    try:  # within the tolerance: either answer, but a way returned keeps rho to the tolerance
        result = plan(problem, "astar") if method == "interest-points" else plan_exact(problem)
    except NoPathError:
        return
    assert _clearance(result.path, walls) >= RHO * (1 - 2e-9)


@pytest.mark.parametrize("eps", [5e-4, 1e-4, 1e-9])
def test_a_gap_just_wider_than_2_rho_is_passed_by_the_exact_method(eps):
    problem, walls = _gap_world(2 * RHO * (1 + eps))
    result = plan_exact(problem)
    assert _clearance(result.path, walls) >= RHO * (1 - 1e-9)
    assert result.length_m == pytest.approx(120.0, abs=1.0)  # straight through the gap


@pytest.mark.parametrize("eps", [5e-4, 1e-4])
def test_the_interest_point_planner_never_cuts_a_narrow_gap(eps):
    """The paper's vertex set may not reach through a gap this tight (the exact method does);
    whatever it returns keeps rho, and it never returns a way through a gap below 2 rho."""
    for gap in (2 * RHO * (1 + eps), 2 * RHO * (1 - eps)):
        problem, walls = _gap_world(gap)
        try:
            result = plan(problem, "astar")
        except NoPathError:
            continue
        assert gap >= 2 * RHO and _clearance(result.path, walls) >= RHO * (1 - 1e-9)
