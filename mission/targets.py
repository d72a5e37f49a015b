"""Where the UAV goes next: the temporary target, its kind, and the region it must lie in.

The *reachable region* is the certified free space shrunk by rho (its edge is exactly the
points rho away from whatever is not certified free, and from the known area's edge), taken in
the piece that holds the UAV: every point of it can be planned to through certified space
(up to the interest-point graph's passages, see ``mission.mission_loop``). Every strategy
(``mission.navigation``) picks its temporary target in it.
"""

from __future__ import annotations

from dataclasses import dataclass

import shapely
from shapely.geometry.base import BaseGeometry

from uavplan.mapping.codec import Codec, TextEnum
from uavplan.mapping.known_map import KnownMap

MARGIN = 1.005  # GEOS draws the offset with chords and joins, which cut inside it by up to 0.22 %: 0.5 % spare


class TargetKind(TextEnum):
    """Why a temporary target was chosen."""

    TARGET = "target"  # the real target: known free and reachable with rho to spare
    CLOSEST = "closest reachable point"  # the paper's step 3 taken literally
    LEAVE_POINT = "leave point"  # free-space: where the optimistic path leaves certified space
    BOUNDARY = "boundary"  # Bug1: along the rho-contour of the obstacle met
    BUG1_CLOSEST = "bug1 closest point"  # Bug1: back to the contour's point closest to the target
    REACHABLE_VERTEX = "reachable vertex"  # the graph cannot reach the point: its best vertex instead
    LOOK = "look point"  # free-space: the nearest safe pose to a place about to be given up
    NEAREST = "nearest certifiable point"  # a destination too close to the uncertain: as near as is safe


@dataclass(frozen=True)
class Target(Codec):
    """Where to go this iteration (m) and why."""

    point: tuple[float, float]
    kind: TargetKind
    distance_to_target_m: float


class NoReachableRegion(ValueError):
    """The UAV's position keeps less than rho from what it knows: it cannot move safely."""


def reachable_region(known: KnownMap, position, rho: float, margin_m: float = 0.0) -> BaseGeometry:
    """The piece of the free space shrunk by ``rho * MARGIN + margin_m`` (m) that holds (or is
    nearest to) the UAV.

    Parameters
    ----------
    known : KnownMap
        What is known.
    position : tuple of float
        The UAV's position (x, y), m.
    rho : float
        The safety distance rho (m).
    margin_m : float
        Kept beyond rho (m).

    Returns
    -------
    shapely.Geometry
        The piece (empty when nothing is free).
    """
    key = (id(known.free), float(position[0]), float(position[1]), float(rho), float(margin_m))
    hit = _REGIONS.get(key)
    if hit is not None and hit[0] is known.free:  # the same map object, not one reusing its id
        return hit[1]
    shrunk = known.free.buffer(-(rho * MARGIN + margin_m), quad_segs=16)
    pieces = [p for p in getattr(shrunk, "geoms", [shrunk]) if not p.is_empty]
    if not pieces:
        raise NoReachableRegion(f"no point of the known free space keeps rho = {rho:g} m from every obstacle")
    here = shapely.Point(position)
    region = min(pieces, key=lambda p: p.distance(here))
    if len(_REGIONS) >= _REGIONS_KEPT:
        _REGIONS.clear()
    _REGIONS[key] = (known.free, region)
    return region


# A memo of the last regions (the same map, position and margins are asked for several times
# per decision; shrinking a map of thousands of vertices takes milliseconds). A pure function's
# cache: the value depends only on the key, whose map it holds so that its id stays unique.
_REGIONS: dict = {}
_REGIONS_KEPT = 8


def target_of(point, kind: TargetKind, target) -> Target:
    """A Target at ``point`` with its distance to the real ``target``.

    Parameters
    ----------
    point : tuple of float
        The temporary target (m).
    kind : TargetKind
        Why it was chosen.
    target : tuple of float
        The target point (x, y), m.

    Returns
    -------
    Target
        The temporary target.
    """
    x, y = float(point[0]), float(point[1])
    return Target((x, y), kind, float(shapely.Point(x, y).distance(shapely.Point(target))))


@dataclass(frozen=True)
class EscapeInput(Codec):
    known: KnownMap
    position: tuple[float, float]
    rho: float


@dataclass(frozen=True)
class Escape(Codec):
    """Where the UAV may plan from (m), and how far it must first go straight to get there."""

    point: tuple[float, float]
    distance_m: float


def escape_point(known: KnownMap, position, rho: float) -> Escape:
    """The reachable region's point nearest to a UAV that stands a little inside rho (a leg
    ended off its target by tracking error and GNSS noise): the shortest safe way out.

    Parameters
    ----------
    known : KnownMap
        What is known.
    position : tuple of float
        The UAV's position (x, y), m.
    rho : float
        The safety distance rho (m).

    Returns
    -------
    Escape
        The point (m) and its distance.
    """
    region = reachable_region(known, position, rho)
    here = shapely.Point(position)
    if region.covers(here):
        return Escape((float(position[0]), float(position[1])), 0.0)
    from shapely.ops import nearest_points

    p = nearest_points(region, here)[0]
    return Escape((float(p.x), float(p.y)), float(p.distance(here)))
