"""What is where: obstacles, maps, worlds and the files that describe them.

`mapping` is the contract between seeing (`perception`) and planning (`planning`):
a planner only ever sees an :class:`ObstacleMap`, never an image.
Units are metres and radians; files use degrees (``angle_deg``).
"""

from __future__ import annotations

from uavplan.mapping.lazy import lazy_getattr

_PUBLIC = {  # name -> module it lives in; each imported on first use (PEP 562)
    "InputError": "uavplan.mapping.errors",
    "Rectangle": "uavplan.mapping.rectangle",
    "ObstacleMap": "uavplan.mapping.obstacle_map",
    "PolygonObstacle": "uavplan.mapping.obstacle_map",
    "PlanningProblem": "uavplan.mapping.world_file",
    "parse_world": "uavplan.mapping.world_file",
}

__all__ = sorted(_PUBLIC)


__getattr__ = lazy_getattr(__name__, _PUBLIC)
