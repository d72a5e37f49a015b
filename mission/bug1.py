"""Bug1 (Lumelsky and Stepanov, Algorithmica 1987) for a UAV that sees only to its horizon.

Move toward the target; on meeting an obstacle, go all the way round it, remembering the
point of its boundary closest to the target; go back to that point and leave toward the
target from there. If the way toward the target is blocked again at that leave point, Bug1
says the target is unreachable (here the no-path proof, ``mission.no_path``, must confirm it
from the walls seen before the mission says so).

For this UAV the "boundary" is the rho-contour of what is not certified free: the edge of
the reachable region (``mission.targets.reachable_region``), which keeps rho from every
obstacle and from the edge of the known area. Each iteration the temporary target walks
along that contour (obstacle on the right) from the UAV's position, as far as the known map
allows: it stops where the contour meets the edge of the known area (the next capture will
show more of the obstacle), after ``STEP_HORIZONS`` horizons, or when the lap is done. The
state (mode, hit point, closest point so far, distance travelled along the contour) is an
input and an output of the ``choose_target`` stage, so a replay is exact.

One deliberate shortcut, which keeps Bug1 complete: whenever the target itself lies in the
reachable region, the UAV goes there (Bug1 proper would finish the lap first and then leave
from the closest point, which would be the target).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry.polygon import orient

from mapping.codec import Codec
from mission.targets import MARGIN

STEP_HORIZONS = 0.6  # the farthest a follow step walks along the contour, in horizons
WALK_SAMPLE_M = 1.0
LAP_MIN_RHO = 6.0  # a lap counts only after this many rho travelled along the contour
LAP_CLOSE_RHO = 1.5  # ... and when the walk comes back within this many rho of the hit point
FRONTIER_SLACK_M = 1.0


class Bug1Mode(str, enum.Enum):
    TOWARD = "toward"  # motion to the target
    FOLLOW = "follow"  # round the obstacle met
    RETURN = "return"  # back to the closest point, to leave from there
    LEAVE = "leave"  # at the closest point: one more try toward the target


@dataclass(frozen=True)
class Bug1State(Codec):
    """Bug1's memory (m): where the obstacle was met, the contour's point closest to the
    target so far, and how far the UAV has gone round."""

    mode: Bug1Mode = Bug1Mode.TOWARD
    hit: tuple[float, float] | None = None
    closest: tuple[float, float] | None = None
    closest_distance_m: float | None = None
    travelled_m: float = 0.0
    laps: int = 0


def contour_near(region: shapely.Geometry, position) -> shapely.LinearRing:
    """The reachable region's boundary ring nearest to ``position``, oriented so that walking
    along it keeps the region on the left and the obstacle on the right."""
    poly = orient(region, 1.0)
    rings = [poly.exterior, *poly.interiors]
    here = shapely.Point(position)
    return min(rings, key=lambda r: r.distance(here))


@dataclass(frozen=True)
class Walk:
    """A walk along the contour: where it stopped (m), how far it went, and why."""

    stop: tuple[float, float]
    walked_m: float
    closest: tuple[float, float]
    closest_distance_m: float
    lap_done: bool
    why: str


def walk_contour(region, area_edge, position, target, rho: float, margin_m: float, horizon_m: float,
                 state: Bug1State) -> Walk:
    """Walk the contour from the UAV's projection on it, obstacle on the right."""
    ring = contour_near(region, position)
    length = ring.length
    s0 = ring.project(shapely.Point(position))
    limit = min(STEP_HORIZONS * horizon_m, length)
    s = np.arange(0.0, limit + WALK_SAMPLE_M / 2, WALK_SAMPLE_M)
    pts = shapely.get_coordinates(shapely.line_interpolate_point(ring, (s0 + s) % length))
    frontier = shapely.distance(area_edge, shapely.points(pts)) <= rho * MARGIN + margin_m + FRONTIER_SLACK_M
    dist = np.hypot(pts[:, 0] - target[0], pts[:, 1] - target[1])
    hit = np.asarray(state.hit if state.hit is not None else position)
    back = (state.travelled_m + s >= LAP_MIN_RHO * rho) & (np.hypot(*(pts - hit).T) <= LAP_CLOSE_RHO * rho)
    stop, why = len(s) - 1, f"walked {limit:.0f} m"
    events = [(int(np.argmax(back)), "back at the hit point: lap done") if back.any() else None,
              (int(np.argmax(frontier[1:])) + 1, "the contour leaves the known map") if frontier[1:].any() else None]
    for e in sorted([e for e in events if e is not None]):
        stop, why = e
        break
    best = int(np.argmin(dist[: stop + 1]))
    return Walk(tuple(map(float, pts[stop])), float(s[stop]), tuple(map(float, pts[best])), float(dist[best]),
                why.startswith("back"), why)


def after_walk(state: Bug1State, walk: Walk) -> Bug1State:
    """The state once the UAV goes to ``walk.stop``."""
    closest, d = state.closest, state.closest_distance_m
    if d is None or walk.closest_distance_m < d:
        closest, d = walk.closest, walk.closest_distance_m
    mode = Bug1Mode.RETURN if walk.lap_done else Bug1Mode.FOLLOW
    return replace(state, mode=mode, closest=closest, closest_distance_m=d,
                   travelled_m=state.travelled_m + walk.walked_m, laps=state.laps + int(walk.lap_done))


def hit_state(state: Bug1State, position, target) -> Bug1State:
    """Meeting an obstacle: remember where, start going round."""
    p = (float(position[0]), float(position[1]))
    return replace(state, mode=Bug1Mode.FOLLOW, hit=p, closest=p, closest_distance_m=math.dist(p, target),
                   travelled_m=0.0)
