"""Path planning with a guaranteed safety distance rho (Bashir et al., section IV).

The public entry point is :func:`planning.interest_points.planner.plan`; each equation of the paper lives in
the module named for it (``interest_points`` for eq. 13, ``admissible_edges`` for eq. 9,
``lazy_search`` for theorem 2 and eq. 10).
"""

from __future__ import annotations

from uavplan.mapping.lazy import lazy_getattr

_PUBLIC = {  # name -> module it lives in; each imported on first use (PEP 562)
    "ALGORITHMS": "uavplan.planning.interest_points.planner",
    "plan": "uavplan.planning.interest_points.planner",
    "PlanResult": "uavplan.planning.result",
    "PlanStats": "uavplan.planning.result",
    "PlanningError": "uavplan.planning.errors",
    "StartTooCloseError": "uavplan.planning.errors",
    "GoalTooCloseError": "uavplan.planning.errors",
    "OutsideBoundaryError": "uavplan.planning.errors",
    "NoPathError": "uavplan.planning.errors",
    "RHO_RTOL": "uavplan.planning.tolerance",
    "clearance_floor": "uavplan.planning.tolerance",
    "is_clear": "uavplan.planning.tolerance",
}

__all__ = sorted(_PUBLIC)


__getattr__ = lazy_getattr(__name__, _PUBLIC)
