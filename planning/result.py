"""The planner's output, shared by the interest-point planner and the baselines."""

from __future__ import annotations

from dataclasses import dataclass

from uavplan.mapping.codec import Codec, TextEnum, json_dataclass, json_field


class Method(TextEnum):
    """How a path is planned: the paper's interest points (eq. 13, Dijkstra/A*) or the exact
    shortest path of tangents and arcs (``planning.exact.method``)."""

    INTEREST_POINTS = "interest-points"
    EXACT = "exact"


@dataclass(frozen=True)
class PlanStats:
    """The work done: graph size, edges tested exactly, edges skipped by the bound, time."""

    vertices: int
    interest_points: int  # eq. (13) candidates before dropping
    dropped_points: int
    expansions: int
    edges_tested: int
    edges_pruned: int
    plan_seconds: float | None  # wall time of the call; None when planned untimed (a mission stage)


@json_dataclass(frozen=True)
class PlanResult(Codec):
    """A planned path V: waypoints (m, ENU), its length, time at speed v, and its clearance.

    ``min_clearance_m`` is the smallest distance of the whole polyline to any obstacle side,
    computed after planning (it is >= rho up to ``planning.tolerance.RHO_RTOL``).
    """

    path: tuple[tuple[float, float], ...]
    length_m: float
    flight_time_s: float
    min_clearance_m: float
    rho: float
    speed: float
    algorithm: str
    stats: PlanStats = json_field(flatten=True)  # its keys beside the others in the JSON

    @property
    def polyline_length_m(self) -> float:
        """The length of the polyline flown (m): the path itself, as for the exact method's
        ``ExactResult.polyline_length_m`` (whose arcs are flown as tangent polygons)."""
        return self.length_m

    @property
    def pieces(self) -> tuple:
        """No segments and arcs beyond the polyline (the exact method's ``ExactResult.pieces``
        has them): a flight follows ``path``."""
        return ()
