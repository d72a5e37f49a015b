"""Path planning with a guaranteed safety distance rho (Bashir et al., section IV).

The public entry point is :func:`planning.interest_points.planner.plan`; each equation of the paper lives in
the module named for it (``interest_points`` for eq. 13, ``admissible_edges`` for eq. 9,
``lazy_search`` for theorem 2 and eq. 10).
"""

from uavplan.mapping.jit_cache import configure as _configure_jit_cache

_configure_jit_cache()


from uavplan.planning.errors import (  # noqa: E402 (after the cache is configured)
    GoalTooCloseError,
    NoPathError,
    OutsideBoundaryError,
    PlanningError,
    StartTooCloseError,
)
from uavplan.planning.interest_points.planner import ALGORITHMS, plan  # noqa: E402
from uavplan.planning.result import PlanResult, PlanStats  # noqa: E402
from uavplan.planning.tolerance import RHO_RTOL, clearance_floor, is_clear  # noqa: E402

__all__ = [
    "ALGORITHMS",
    "plan",
    "PlanResult",
    "PlanStats",
    "PlanningError",
    "StartTooCloseError",
    "GoalTooCloseError",
    "OutsideBoundaryError",
    "NoPathError",
    "RHO_RTOL",
    "clearance_floor",
    "is_clear",
]
