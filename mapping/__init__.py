"""What is where: obstacles, maps, worlds and the files that describe them.

`mapping` is the contract between seeing (`perception`) and planning (`planning`):
a planner only ever sees an :class:`ObstacleMap`, never an image.
Units are metres and radians; files use degrees (``angle_deg``).
"""

from uavplan.mapping.errors import InputError
from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle
from uavplan.mapping.rectangle import Rectangle
from uavplan.mapping.world_file import PlanningProblem, parse_world

__all__ = [
    "InputError",
    "Rectangle",
    "ObstacleMap",
    "PolygonObstacle",
    "PlanningProblem",
    "parse_world",
]
