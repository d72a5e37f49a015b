"""Every planner by its ``Method``, in one table: a new planner is an entry here (and its
mission stage in ``mission.stages.PLAN_STAGE``), not a branch in each caller.

Both results answer the same questions: ``path`` (the polyline flown, m), ``length_m``,
``polyline_length_m``, ``min_clearance_m`` and ``pieces`` (the exact method's segments and
arcs; () for the paper's polyline), so callers never ask which planner made one.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.result import Method


class PlannedPath(Protocol):
    """What every planner's result answers (``PlanResult``, ``ExactResult``)."""

    @property
    def path(self) -> tuple[tuple[float, float], ...]: ...  # the polyline flown (m)

    @property
    def length_m(self) -> float: ...  # of the path as planned: segments and arcs (m)

    @property
    def polyline_length_m(self) -> float: ...  # of the polyline flown (m)

    @property
    def min_clearance_m(self) -> float: ...  # to every side (m)

    @property
    def pieces(self) -> tuple: ...  # ("segment", a, b) and ("arc", Arc); () for a polyline


def _interest_points(problem: PlanningProblem, algorithm: str, timed: bool) -> PlannedPath:
    from uavplan.planning.interest_points.planner import plan

    return plan(problem, algorithm, timed=timed)


def _exact(problem: PlanningProblem, algorithm: str, timed: bool) -> PlannedPath:
    from uavplan.planning.exact.method import plan_exact

    return plan_exact(problem, timed=timed)  # one algorithm: the lazy search over tangents


PLANNERS: dict[Method, Callable[[PlanningProblem, str, bool], PlannedPath]] = {
    Method.INTEREST_POINTS: _interest_points,
    Method.EXACT: _exact,
}


def plan_with(
    method: Method | str, problem: PlanningProblem, algorithm: str = "astar", *, timed: bool = True
) -> PlannedPath:
    """Plan ``problem`` by ``method``: a ``PlanResult`` (interest points, ``algorithm`` astar or
    dijkstra) or an ``ExactResult`` (the exact method).

    Parameters
    ----------
    method : Method or str
        The planner (``interest-points`` or ``exact``).
    problem : PlanningProblem
        Obstacles, start, goal, rho (m) and speed (m/s).
    algorithm : {"astar", "dijkstra"}
        The interest-point search (the exact method has one).
    timed : bool
        Record the plan's wall time (False: ``plan_seconds`` is None, as a mission stage wants).

    Returns
    -------
    PlanResult or ExactResult
        The path, its length (m) and clearance (m), its pieces.

    Raises
    ------
    PlanningError
        No path, or a start or goal too close to a side (named).
    """
    return PLANNERS[Method(method)](problem, algorithm, timed)
