"""The temporary target of paper section III, step 3 (after the Bug1 algorithm).

If the actual target is known free and reachable with rho to spare, it is the target.
Otherwise: with nothing in the way, the temporary target is the reachable point closest to
the target; with an obstacle in the way, the closest point to the target among the points rho
away from that obstacle's contour. Both are the point of the *reachable region* closest to the
target, where the reachable region is the certified free space shrunk by rho (its edge is
exactly the points rho away from the obstacles' and the known area's contours), taken in the
piece that holds the UAV.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.ops import nearest_points

from mapping.known_map import KnownMap

MARGIN = 1.01  # the offset is drawn with chords, which cut inside its arcs by < 0.2 %: keep 1 % spare


@dataclass(frozen=True)
class Target:
    """Where to go this iteration (m) and why: ``target`` (the real one) or ``temporary``."""

    point: tuple[float, float]
    kind: str
    distance_to_target_m: float

    def to_dict(self) -> dict:
        return {"point": list(self.point), "kind": self.kind, "distance_to_target_m": self.distance_to_target_m}

    @classmethod
    def from_dict(cls, data: dict) -> "Target":
        return cls(tuple(data["point"]), data["kind"], data["distance_to_target_m"])


class NoReachableRegion(ValueError):
    """The UAV's position keeps less than rho from what it knows: it cannot move safely."""


def reachable_region(known: KnownMap, position, rho: float) -> shapely.Geometry:
    """The piece of the rho-shrunk free space that holds (or is nearest to) the UAV."""
    shrunk = known.free.buffer(-rho * MARGIN, quad_segs=16)
    pieces = [p for p in getattr(shrunk, "geoms", [shrunk]) if not p.is_empty]
    if not pieces:
        raise NoReachableRegion(f"no point of the known free space keeps rho = {rho:g} m from every obstacle")
    here = shapely.Point(position)
    return min(pieces, key=lambda p: p.distance(here))


def choose_target(known: KnownMap, position, target, rho: float) -> Target:
    """The paper's step 3: the real target if reachable, else the closest reachable point to it."""
    region = reachable_region(known, position, rho)
    goal = shapely.Point(target)
    if region.covers(goal):
        return Target((float(target[0]), float(target[1])), "target", 0.0)
    point = nearest_points(region, goal)[0]
    return Target((float(point.x), float(point.y)), "temporary", float(point.distance(goal)))


def closest_reachable_target(problem, target) -> Target:
    """Fallback when the graph cannot reach the Bug1 point: its reachable vertex closest to the
    real ``target`` (``problem`` holds the map, the UAV's position as start, the Bug1 point as goal)."""
    from planning.planner import reachable_points

    pts = reachable_points(problem)
    d = np.hypot(pts[:, 0] - target[0], pts[:, 1] - target[1])
    best = int(np.argmin(d))
    return Target((float(pts[best, 0]), float(pts[best, 1])), "temporary (reachable vertex)", float(d[best]))
