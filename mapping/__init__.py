"""What is where: obstacles, maps, worlds and the files that describe them.

`mapping` is the contract between seeing (`perception`) and planning (`planning`):
a planner only ever sees an :class:`ObstacleMap`, never an image.
Units are metres and radians; files use degrees (``angle_deg``).
"""

from __future__ import annotations

import importlib
from typing import Any

_PUBLIC = {  # name -> module it lives in; each imported on first use (PEP 562)
    "InputError": "uavplan.mapping.errors",
    "Rectangle": "uavplan.mapping.rectangle",
    "ObstacleMap": "uavplan.mapping.obstacle_map",
    "PolygonObstacle": "uavplan.mapping.obstacle_map",
    "PlanningProblem": "uavplan.mapping.world_file",
    "parse_world": "uavplan.mapping.world_file",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    """Import a public name on first use: importing a light module of the package (its errors)
    loads no numba."""
    if name not in _PUBLIC:
        raise AttributeError(f"module 'uavplan.mapping' has no attribute {name!r}")
    value = getattr(importlib.import_module(_PUBLIC[name]), name)
    globals()[name] = value
    return value
