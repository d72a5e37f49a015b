"""Bug1 (Lumelsky and Stepanov, Algorithmica 1987) for a UAV that sees only to its horizon.

Move toward the target; on meeting an obstacle, go all the way round it, remembering the
point of its boundary closest to the target; go back to that point and leave toward the
target from there. If the way toward the target is blocked again at that leave point, Bug1
says the target is unreachable (here the no-path proof, ``mission.no_path``, must confirm it
from the walls seen before the mission says so).

For this UAV "the obstacle" is the connected piece of the walls seen (``perception.evidence``)
nearest to where it was met, each wall point grown by what a flyable way keeps from it
(``mission.strategies.free_space.flyable_keep_m``); its contour is the outline of that piece. Each
iteration the temporary target walks along the contour (obstacle on the right) from the
UAV's projection on it, as far as the known map allows: it stops where the contour leaves
the reachable region (``mission.targets.reachable_region``: the next capture will show more
of the obstacle), after ``STEP_HORIZONS`` horizons, or when the lap is done: back near the hit
point, or (the hit point may lie off the contour as it is now known: the obstacle grows while
the UAV goes round) once the walk has gone the whole contour's length round. The obstacle
grows as more of it is seen; a different obstacle met on the way toward the target is gone
round in turn. The
state (mode, hit point, closest point so far, distance travelled along the contour) is an
input and an output of the ``choose_target`` stage, so a replay is exact.

Two deliberate departures from Bug1 proper. Whenever the target itself lies in the reachable
region, the UAV goes there (Bug1 proper would finish the lap first and then leave from the
closest point, which would be the target). And when Bug1 concludes "unreachable" but the
walls seen do not prove it (``mission.no_path``; the obstacle as seen is not the obstacle as
it is, e.g. a spiral whose mouth looks closed when its walls are grown by what a flyable way
keeps), the mission goes on with the free-space strategy instead of stopping
(``mission.navigation``), and the reason says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry.polygon import orient
from shapely.ops import nearest_points

from uavplan.mapping.codec import Codec, TextEnum
from uavplan.mapping.known_map import evidence_array
from uavplan.mapping.points import xy as point_xy

STEP_HORIZONS = 0.35  # the farthest a follow step walks along the contour, in horizons
WALK_SAMPLE_M = 1.0
LAP_MIN_RHO = 6.0  # a lap counts only after this many rho travelled along the contour
LAP_CLOSE_RHO = 1.5  # ... and when the walk comes back within this many rho of the hit point
WALK_SLACK_M = 3.0  # a contour point this close to the reachable region still counts as walkable
LAP_LENGTH_FACTOR = 1.1  # ... or once the walk has gone this many times the contour's length round


class Bug1Mode(TextEnum):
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


def contour_of(obstacle: shapely.Polygon, position, evidence: np.ndarray | None = None) -> shapely.LinearRing:
    """The contour of the obstacle that bounds the free space the UAV is in, oriented so that
    walking along it keeps the obstacle on the right: the edge of a hole the UAV is in (a
    courtyard, or a spiral whose mouth the walls seen close), else the outline.

    The obstacle is the walls grown by what a flyable way keeps, more than the UAV keeps, so the
    UAV often stands inside it. Which side of the walls it is on is then read from the walls
    grown by less than its distance to them (``evidence``): in a hole of that, the obstacle's
    holes inside it are its contours (the nearest); outside all of them, the outline. (Without
    ``evidence``, the nearest contour.) A pocket the growth leaves between walls is so never
    mistaken for the UAV's side: going round it would never come back to the hit point.

    Parameters
    ----------
    obstacle : shapely.Geometry
        The obstacle as known (walls seen, grown).
    position : tuple of float
        The UAV's position (x, y), m.
    evidence : ndarray, shape (K, 3), optional
        The walls seen: rows ``x, y, u`` (m).

    Returns
    -------
    shapely.LinearRing
        The contour, obstacle on the right.
    """
    poly = orient(obstacle, -1.0)
    here = shapely.Point(position)
    holes = list(poly.interiors)
    pocket = next((r for r in holes if shapely.Polygon(r).contains(here)), None)
    if pocket is not None:
        return pocket
    if not holes or not poly.contains(here):
        return poly.exterior
    if evidence is None:
        return min([poly.exterior, *holes], key=lambda r: r.distance(here))
    ev = evidence_array(evidence)
    ev = ev[shapely.contains_xy(poly, ev[:, 0], ev[:, 1])]
    if len(ev) == 0:
        return poly.exterior
    reach = 0.9 * float(np.hypot(*(ev[:, :2] - np.asarray(position, dtype=float)).T).min())
    side = next(
        (
            shapely.Polygon(r)
            for piece in walls_seen(ev, reach)  # the walls grown by less: the UAV stays outside them
            for r in piece.interiors
            if shapely.Polygon(r).contains(here)
        ),
        None,
    )
    if side is None:
        return poly.exterior
    inside = [r for r in holes if side.contains(shapely.Polygon(r).representative_point())]
    return min(inside or [poly.exterior, *holes], key=lambda r: r.distance(here))


@dataclass(frozen=True)
class Walk:
    """A walk along the contour: where it stopped (m), how far it went, and why."""

    stop: tuple[float, float]
    walked_m: float
    closest: tuple[float, float]
    closest_distance_m: float
    lap_done: bool
    why: str


def walk_contour(
    obstacle, region, position, target, rho: float, horizon_m: float, state: Bug1State, evidence=None
) -> Walk:
    """Walk the obstacle's contour (the walls seen, grown by what a flyable way keeps) from the
    UAV's projection on it, obstacle on the right, while it stays in (or within
    ``WALK_SLACK_M`` of) the reachable region; each point walked is taken into the region.

    Parameters
    ----------
    obstacle : shapely.Geometry
        The obstacle as known (walls seen, grown).
    region : shapely.Geometry
        The reachable region (certified free space the UAV can reach).
    position : tuple of float
        The UAV's position (x, y), m.
    target : tuple of float
        The target point (x, y), m.
    rho : float
        The safety distance rho (m).
    horizon_m : float
        The view's horizon (m): a walk goes at most a few horizons per step.
    state : Bug1State
        Where the obstacle was met and how far the UAV has gone round it.
    evidence : ndarray, shape (K, 3), optional
        The walls seen (``contour_of``: which side of them the UAV is on).

    Returns
    -------
    Walk
        Where the walk stopped and why, and the walked point closest to the target.
    """
    ring = contour_of(obstacle, position, evidence)
    length = ring.length
    s0 = ring.project(shapely.Point(position))
    limit = min(STEP_HORIZONS * horizon_m, length)
    s = np.arange(0.0, limit + WALK_SAMPLE_M / 2, WALK_SAMPLE_M)
    pts = shapely.get_coordinates(shapely.line_interpolate_point(ring, (s0 + s) % length))
    walkable = shapely.distance(region, shapely.points(pts)) <= WALK_SLACK_M
    hit = np.asarray(state.hit if state.hit is not None else position)
    gone = state.travelled_m + s
    back = (gone >= LAP_MIN_RHO * rho) & (np.hypot(*(pts - hit).T) <= LAP_CLOSE_RHO * rho)
    round_once = gone >= LAP_LENGTH_FACTOR * length  # the hit point may lie off the contour as now known
    stop, why = len(s) - 1, f"walked {limit:.0f} m"
    events = [
        (int(np.argmax(back)), "back at the hit point: lap done") if back.any() else None,
        (int(np.argmax(round_once)), "gone once round the whole contour: lap done") if round_once.any() else None,
        (int(np.argmax(~walkable[1:])), "the contour leaves what is known to be free")
        if (~walkable[1:]).any()
        else None,
    ]
    for e in sorted([e for e in events if e is not None]):
        stop, why = e
        break
    taken = [nearest_points(region, shapely.Point(p))[0] for p in pts[: stop + 1 : 5]] + [
        nearest_points(region, shapely.Point(pts[stop]))[0]
    ]
    xy = np.array([(q.x, q.y) for q in taken])
    dist = np.hypot(xy[:, 0] - target[0], xy[:, 1] - target[1])
    best = int(np.argmin(dist))
    return Walk(
        point_xy(xy[-1]),
        float(s[stop]),
        point_xy(xy[best]),
        float(dist[best]),
        why.endswith("lap done"),
        why,
    )


def after_walk(state: Bug1State, walk: Walk) -> Bug1State:
    """The state once the UAV goes to ``walk.stop``.

    Parameters
    ----------
    state : Bug1State
        The state before.
    walk : Walk
        The walk taken.

    Returns
    -------
    Bug1State
        The state after (distance gone round, closest point so far, lap done).
    """
    closest, d = state.closest, state.closest_distance_m
    if d is None or walk.closest_distance_m < d:
        closest, d = walk.closest, walk.closest_distance_m
    mode = Bug1Mode.RETURN if walk.lap_done else Bug1Mode.FOLLOW
    return replace(
        state,
        mode=mode,
        closest=closest,
        closest_distance_m=d,
        travelled_m=state.travelled_m + walk.walked_m,
        laps=state.laps + int(walk.lap_done),
    )


def hit_state(state: Bug1State, position, target) -> Bug1State:
    """Meeting an obstacle: remember where, start going round.

    Parameters
    ----------
    state : Bug1State
        The state before.
    position : tuple of float
        The UAV's position (x, y), m.
    target : tuple of float
        The target point (x, y), m.

    Returns
    -------
    Bug1State
        Going round, from the hit point ``position``.
    """
    p = (float(position[0]), float(position[1]))
    return replace(
        state, mode=Bug1Mode.FOLLOW, hit=p, closest=p, closest_distance_m=math.dist(p, target), travelled_m=0.0
    )


WALL_QUAD_SEGS = 4  # segments a quarter circle of a disk whose sagitta bounds the hulls' excess
HULL_QUAD_SEGS = 8  # shapely's quad_segs growing a hull (at 4, GEOS cut up to 4 % of k off its rounds)


def walls_seen(evidence: np.ndarray, keep_m: float) -> list[shapely.Polygon]:
    """The obstacles as the UAV knows them: the connected pieces of the walls seen, each point
    grown by ``keep_m`` (m); empty when no wall was seen.

    The union of one disk a point is what is meant, but a mission's evidence grows to tens of
    thousands of points in bands a few metres wide (each capture places a wall a little
    differently), and GEOS's union of that many overlapping disks was a third of a family
    sweep's time. So the points are grouped in square cells and each cell's convex hull is
    grown instead: a hull of diameter d grown by k holds every disk of its points and exceeds
    their union by at most ``k - sqrt(k^2 - d^2 / 4)``. The cell (``hull_cell_m``) keeps that
    excess within a disk polygon's sagitta at ``WALL_QUAD_SEGS`` (1.9 % of k), and the hulls are
    grown at ``HULL_QUAD_SEGS``: the pieces hold every disk shrunk by that sagitta (what the
    disks' own 16-gons held) and reach at most that far beyond the disks
    (tests/mission/test_bug1_walls.py).

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Walls seen: rows ``x, y, u`` (m): a point of a wall and its position uncertainty.
    keep_m : float
        How far each point is grown (m).

    Returns
    -------
    list of shapely.Polygon
        The pieces.
    """
    ev = evidence_array(evidence)
    if len(ev) == 0:
        return []
    points = ev[:, :2]
    _, cell_of = np.unique(np.floor(points / hull_cell_m(keep_m)).astype(np.int64), axis=0, return_inverse=True)
    cell_of = cell_of.reshape(-1)
    order = np.argsort(cell_of, kind="stable")
    hulls = shapely.convex_hull(shapely.multipoints(points[order], indices=cell_of[order]))
    grown = shapely.union_all(shapely.buffer(hulls, keep_m, quad_segs=HULL_QUAD_SEGS))
    return list(getattr(grown, "geoms", [grown]))


def hull_cell_m(keep_m: float) -> float:
    """The side (m) of the cells ``walls_seen`` takes hulls over: a cell's diagonal d is the
    widest hull, whose excess ``k - sqrt(k^2 - d^2 / 4)`` over its points' disks of radius
    ``k = keep_m`` must stay within a disk polygon's own sagitta ``k (1 - cos(pi / (4 q)))``
    (q = ``WALL_QUAD_SEGS``).

    Parameters
    ----------
    keep_m : float
        The disks' radius (m), > 0.

    Returns
    -------
    float
        The cell's side (m).
    """
    sagitta = keep_m * (1.0 - math.cos(math.pi / (4 * WALL_QUAD_SEGS)))
    half_diagonal = math.sqrt(max(2.0 * keep_m * sagitta - sagitta * sagitta, 0.0))
    return max(2.0 * half_diagonal / math.sqrt(2.0), 1e-3)


def obstacle_near(walls: list[shapely.Polygon], point) -> shapely.Polygon | None:
    """The piece of ``walls`` nearest to ``point``, or None when there is none.

    Parameters
    ----------
    walls : list of shapely.Polygon
        The walls seen (``walls_seen``).
    point : tuple of float
        (x, y), m.

    Returns
    -------
    shapely.Polygon or None
        The nearest piece.
    """
    here = shapely.Point(point)
    return min(walls, key=lambda p: p.distance(here)) if walls else None


def same_obstacle(walls: list[shapely.Polygon], hit, ahead) -> bool:
    """Is the obstacle in the way at ``ahead`` the one met at ``hit`` (Bug1's unreachability
    test), or another one, to be gone round in turn?

    Parameters
    ----------
    walls : list of shapely.Polygon
        The walls seen (``walls_seen``).
    hit : tuple of float
        Where the obstacle was met (m).
    ahead : tuple of float
        The point in the way now (m).

    Returns
    -------
    bool
        Whether both lie on one piece.
    """
    a, b = obstacle_near(walls, hit), obstacle_near(walls, ahead)
    return a is None or b is None or a.equals(b)


def closest_on_contour(obstacle, region, target) -> tuple[tuple[float, float], float] | None:
    """The walkable point of the obstacle's contours (as now known) closest to the target,
    taken into the reachable region, and its distance (m); None if no point is walkable.

    The obstacle grows while the UAV goes round it (a spiral's inner faces are seen only
    from its mouth): before Bug1 says the target is unreachable, the closest point is looked
    for again on the whole contour as it is known now.

    Parameters
    ----------
    obstacle : shapely.Geometry
        The obstacle as known now.
    region : shapely.Geometry
        The reachable region.
    target : tuple of float
        The target point (x, y), m.

    Returns
    -------
    tuple or None
        ((x, y), distance to the target in m), or None.
    """
    poly = orient(obstacle, -1.0)
    pts = np.vstack(
        [
            shapely.get_coordinates(shapely.line_interpolate_point(r, np.arange(0.0, r.length, 2 * WALK_SAMPLE_M)))
            for r in [poly.exterior, *poly.interiors]
        ]
    )
    ok = shapely.distance(region, shapely.points(pts)) <= WALK_SLACK_M
    if not ok.any():
        return None
    pts = pts[ok]
    d = np.hypot(pts[:, 0] - target[0], pts[:, 1] - target[1])
    q = nearest_points(region, shapely.Point(pts[int(np.argmin(d))]))[0]
    return (float(q.x), float(q.y)), float(q.distance(shapely.Point(target)))
