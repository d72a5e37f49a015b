"""The planner's output, shared by the interest-point planner and the baselines."""

from __future__ import annotations

from dataclasses import asdict, dataclass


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


@dataclass(frozen=True)
class PlanResult:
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
    stats: PlanStats

    @property
    def polyline_length_m(self) -> float:
        """The length of the polyline flown (m): the path itself, as for the exact method's
        ``ExactResult.polyline_length_m`` (whose arcs are flown as tangent polygons)."""
        return self.length_m

    def to_dict(self) -> dict:
        """The JSON form printed by ``uavplan plan --json``."""
        out = {
            "path": [list(p) for p in self.path],
            "length_m": self.length_m,
            "flight_time_s": self.flight_time_s,
            "min_clearance_m": self.min_clearance_m,
            "rho": self.rho,
            "speed": self.speed,
            "algorithm": self.algorithm,
        }
        out.update(asdict(self.stats))
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "PlanResult":
        stats = PlanStats(**{k: data[k] for k in PlanStats.__dataclass_fields__})
        return cls(
            path=tuple(tuple(p) for p in data["path"]),
            length_m=data["length_m"],
            flight_time_s=data["flight_time_s"],
            min_clearance_m=data["min_clearance_m"],
            rho=data["rho"],
            speed=data["speed"],
            algorithm=data["algorithm"],
            stats=stats,
        )
