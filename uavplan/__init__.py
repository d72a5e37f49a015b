"""uavplan: UAV path planning that keeps a guaranteed safety distance rho from every obstacle
(Bashir et al., "An Obstacle Avoidance Approach for UAV Path Planning"), and the
perception-to-plan mission loop around it.

The repository's folders are this package's parts (docs/ARCHITECTURE.md): ``uavplan.mapping``
(what is where), ``uavplan.planning`` (the planners), ``uavplan.perception`` (seeing),
``uavplan.mission`` (the loop of paper section III) and ``uavplan.pipeline`` (files, the
command line, the log). The names below are the public face; each is imported on first use,
so ``import uavplan`` stays cheap for the command line.

>>> import uavplan
>>> wall = uavplan.Rectangle(center=(50.0, 0.0), width=20.0, length=20.0, angle=0.0)
>>> problem = uavplan.PlanningProblem(uavplan.ObstacleMap([wall]), start=(0.0, 0.0), goal=(100.0, 0.0),
...                                   rho=5.0, speed=7.0)
>>> result = uavplan.plan(problem, "astar")
>>> 100.0 < result.length_m < 130.0
True
"""

from __future__ import annotations

from uavplan.mapping.lazy import lazy_getattr

__version__ = "0.1.0"

_PUBLIC = {  # name -> module it lives in
    "plan": "uavplan.planning.interest_points.planner",
    "plan_exact": "uavplan.planning.exact.method",
    "PlanResult": "uavplan.planning.result",
    "ExactResult": "uavplan.planning.exact.method",
    "Method": "uavplan.planning.result",
    "PlanningError": "uavplan.planning.errors",
    "NoPathError": "uavplan.planning.errors",
    "StartTooCloseError": "uavplan.planning.errors",
    "GoalTooCloseError": "uavplan.planning.errors",
    "InputError": "uavplan.mapping.errors",
    "Rectangle": "uavplan.mapping.rectangle",
    "ObstacleMap": "uavplan.mapping.obstacle_map",
    "PolygonObstacle": "uavplan.mapping.obstacle_map",
    "PlanningProblem": "uavplan.mapping.world_file",
    "Scenario": "uavplan.mapping.scenario",
    "MissionSummary": "uavplan.mission.mission_loop",
    "Outcome": "uavplan.mission.mission_loop",
    "Strategy": "uavplan.mission.navigation",
    "run_mission": "uavplan.pipeline.mission_run",
    "load_world": "uavplan.pipeline.files",
    "load_scenario": "uavplan.pipeline.files",
}
_RENAMED = {"run_mission": "run_unrecorded"}  # public name -> the function's own name

__all__ = sorted(_PUBLIC)


__getattr__ = lazy_getattr(__name__, _PUBLIC, _RENAMED)


def __dir__() -> list[str]:
    """The public names beside the module's own."""
    return sorted(set(globals()) | set(_PUBLIC))
