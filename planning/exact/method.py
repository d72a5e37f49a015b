"""The exact method: the shortest path that keeps rho, through any passage at least 2 rho wide.

Beyond the paper's vertex set (eq. 13), which can miss a passage a little wider than 2 rho and
turns at points rho*sqrt(2) from the corners: the shortest path with clearance >= rho among
polygons is made of straight segments tangent to the rho-discs round the obstacles' convex
corners, joined by arcs of those discs (the reduced visibility graph of discs, e.g. Liu and
Arimoto 1992; de Berg et al., *Computational Geometry*, ch. 15, for polygons). Here:

- a disc of radius rho at every corner a shortest path may wrap (``convex_corners``): an
  obstacle's corner below 180 degrees, or the boundary's pointing into the free space (a
  reflex corner, a courtyard's inner corner included, is never wrapped);
- the path: tangent segments (outer and inner bitangents of two discs, tangents from the start
  and to the goal), each kept when it keeps rho from every side (eq. 9, ``planning.tolerance``;
  a segment from inside the boundary that keeps rho from its sides stays inside), joined on
  each disc by an arc in the sense the path goes round it, kept when every point of the arc
  keeps rho from every side (exactly: ``planning.exact.tangent_search.arc_segment_distance``);
- the search: A* on length (time at constant speed is proportional) over the tangent
  segments, made and tested lazily (``planning.exact.tangent_search``; the whole graph built first
  is ``planning.exact.reference``, the tests' reference).

The result gives the arcs (centre, radius, angles, sense) and a polyline whose vertices lie on
tangents *outside* each arc (the circumscribed polygon: chords would cut inside the disc);
its bulge outside the arc is at most ``CHORD_ERROR_M``, and its clearance is measured exactly
on the polyline (``min_clearance_m``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from uavplan.mapping.codec import Codec, from_json, json_dataclass, json_field, to_json
from uavplan.mapping.rectangle import corners_of
from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.errors import NoPathError
from uavplan.planning.exact.tangent_search import (
    F_ARR,
    F_AX,
    F_AY,
    F_DEP,
    F_DX,
    F_DY,
    I_FROM,
    I_FROM_SENSE,
    Discs,
    arc_sweep,
    tangent_search,
)
from uavplan.planning.geometry.containment import buried
from uavplan.planning.geometry.segment_distance import min_distance_to_segments
from uavplan.planning.geometry.spatial_grid import CellIndex
from uavplan.planning.interest_points.admissible_edges import NO_BLOCKS, polyline_clearance
from uavplan.planning.interest_points.budget_region import focal_sums
from uavplan.planning.interest_points.graph import RingGroups, edge_sources, side_index
from uavplan.planning.interest_points.planner import budget_ratio_of, check_endpoints
from uavplan.planning.search.shadows import Shadows, shadow_distance
from uavplan.planning.tolerance import cell_reach, clearance_floor

CHORD_ERROR_M = 0.01  # the circumscribed polyline leaves an arc by at most this much


@dataclass(frozen=True)
class Arc(Codec):
    """A piece of the path on the rho-disc round a corner: from ``start_deg`` to ``end_deg``
    (degrees, counter-clockwise from east) in the sense ``ccw``."""

    center: tuple[float, float]
    radius: float
    start_deg: float
    end_deg: float
    ccw: bool

    @property
    def sweep_rad(self) -> float:
        d = math.radians(self.end_deg - self.start_deg)
        return d % (2 * math.pi) if self.ccw else (-d) % (2 * math.pi)

    @property
    def length_m(self) -> float:
        """The arc's length (m)."""
        return self.radius * self.sweep_rad

    def point_at(self, along_rad: float) -> tuple[float, float]:
        """The point ``along_rad`` from the arc's start, in its sense.

        Parameters
        ----------
        along_rad : float
            The angle travelled from the start (rad, 0 .. ``sweep_rad``).

        Returns
        -------
        tuple of float
            The point (m).
        """
        angle = math.radians(self.start_deg) + (along_rad if self.ccw else -along_rad)
        return (self.center[0] + self.radius * math.cos(angle), self.center[1] + self.radius * math.sin(angle))

    def json_extras(self) -> dict:
        """Derived values its JSON carries for a reader: ``length_m``.

        Returns
        -------
        dict
            ``{"length_m": ...}``.
        """
        return {"length_m": self.length_m}


def piece_length(piece) -> float:
    """A piece's length (m): a segment's, or an arc's.

    Parameters
    ----------
    piece : tuple
        ``("segment", (x0, y0), (x1, y1))`` or ``("arc", Arc)``.

    Returns
    -------
    float
        The length (m).
    """
    return math.dist(piece[1], piece[2]) if piece[0] == "segment" else piece[1].length_m


def pieces_to_json(pieces) -> list:
    """The JSON form of a path's pieces.

    Parameters
    ----------
    pieces : sequence
        ``("segment", (x0, y0), (x1, y1))`` or ``("arc", Arc)``, in order.

    Returns
    -------
    list of dict
        ``{"segment": [[x0, y0], [x1, y1]]}`` or ``{"arc": {...}}`` per piece.
    """
    return [{"segment": [list(p[1]), list(p[2])]} if p[0] == "segment" else {"arc": to_json(p[1])} for p in pieces]


def pieces_from_json(data) -> tuple:
    """The pieces ``pieces_to_json`` wrote.

    Parameters
    ----------
    data : list of dict
        The JSON form.

    Returns
    -------
    tuple
        The pieces, arcs as ``Arc``.
    """
    return tuple(
        ("segment", tuple(d["segment"][0]), tuple(d["segment"][1]))
        if "segment" in d
        else ("arc", from_json(Arc, d["arc"]))
        for d in data
    )


@json_dataclass(frozen=True)
class ExactResult(Codec):
    """The exact shortest path: its pieces, the flyable polyline and their lengths (m).
    JSON (``uavplan plan --method exact --json``): the fields, ``pieces`` as ``{"segment":
    [[x0, y0], [x1, y1]]}`` or ``{"arc": {...}}`` in order, and the derived ``method``,
    ``flight_time_s`` and ``arcs``."""

    # ("segment", (x0, y0), (x1, y1)) or ("arc", Arc), in order
    pieces: tuple = json_field(encode=pieces_to_json, decode=pieces_from_json)
    path: tuple[tuple[float, float], ...]  # the circumscribed polyline
    length_m: float  # of segments and arcs: the true optimum's length
    polyline_length_m: float
    chord_error_m: float
    min_clearance_m: float = json_field(infinite_as_null=True)  # of the polyline, to every side (inf: no side)
    rho: float
    speed: float
    nodes: int
    edges: int
    plan_seconds: float | None

    @property
    def flight_time_s(self) -> float:
        """At constant speed along the flown polyline (s)."""
        return self.polyline_length_m / self.speed

    @property
    def arcs(self) -> list[Arc]:
        """The arcs among the pieces, in order."""
        return [p[1] for p in self.pieces if p[0] == "arc"]

    def json_extras(self) -> dict:
        """Derived values its JSON carries for a reader: ``method``, ``flight_time_s``, ``arcs``.

        Returns
        -------
        dict
            ``{"method": "exact", "flight_time_s": ..., "arcs": [...]}``.
        """
        return {"method": "exact", "flight_time_s": self.flight_time_s, "arcs": self.arcs}


def convex_corners(
    problem: PlanningProblem, index: CellIndex | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C, 2) corners a shortest path may wrap: where an obstacle's angle is below 180 degrees,
    or the boundary's above 180 degrees seen from inside (its corner pointing into the free
    space), and that lie outside every other obstacle (a corner buried in another obstacle is
    never touched); and the unit directions (C, 2) of the side arriving at each corner and of
    the side leaving it: a point of the corner's disc that keeps rho from both sides lies in
    the cone ``d . arriving >= 0 and d . leaving <= 0`` (any ring orientation).

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    index : CellIndex, optional
        The side grid (``planning.interest_points.graph.side_index``): the test for corners buried in another
        obstacle goes through it (None: every obstacle whose box holds the corner, by all
        its sides).

    Returns
    -------
    corners : ndarray, shape (C, 2)
        The corners (m).
    arriving, leaving : ndarray, shape (C, 2)
        Unit directions of the side arriving at and leaving each corner.
    """
    m = problem.obstacle_map
    rings = [corners_of(m.rectangles).reshape(-1, 2)] if m.rectangles else []
    sizes = [np.full(len(m.rectangles), 4)] if m.rectangles else []
    for poly in m.polygons:
        for ring in poly.rings():
            rings.append(np.asarray(ring, dtype=float))
            sizes.append(np.array([len(ring)]))
    n_obstacle = sum(len(r) for r in rings)
    if m.boundary is not None:
        rings.append(np.asarray(m.boundary, dtype=float))
        sizes.append(np.array([len(m.boundary)]))
    if not rings:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))
    pts = np.vstack(rings)
    size = np.concatenate(sizes)
    first = np.repeat(np.cumsum(size) - size, size)  # each corner's ring's first corner
    count = np.repeat(size, size)
    pos = np.arange(len(pts)) - first
    a = pts - pts[first + (pos - 1) % count]
    b = pts[first + (pos + 1) % count] - pts
    a /= np.maximum(np.linalg.norm(a, axis=1, keepdims=True), 1e-300)
    b /= np.maximum(np.linalg.norm(b, axis=1, keepdims=True), 1e-300)
    away = a - b  # from the corner, away from both neighbours: out of its smaller angle
    length = np.linalg.norm(away, axis=1)
    ok = length > 1e-12
    probe = pts + 1e-6 * away / np.maximum(length, 1e-300)[:, None]
    # inside another obstacle: dropped (the compiled crossing number: GEOS's STRtree took most
    # of a mission plan; a probe exactly on another's side may go either way, and a corner kept
    # there only costs tangents that eq. 9 refuses)
    free = ~buried(m, probe, sides=index)
    free[n_obstacle:] &= m.inside_boundary(probe[n_obstacle:])  # the boundary's corners into the free space
    keep = ok & free
    c, a, b = pts[keep], a[keep], b[keep]
    _, unique = np.unique(np.round(c, 9), axis=0, return_index=True)
    unique = np.sort(unique)
    return c[unique], a[unique], b[unique]


CORNERS_PER_CELL = 16  # corner_cells' target: a table of tangents tests a cell, then its corners


def corner_cells(centres: np.ndarray, per_cell: int = CORNERS_PER_CELL) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The corners by cells of a uniform grid (about ``per_cell`` a cell), each non-empty cell
    with a disk that holds its corners: the tangent search passes over a cell whose directions
    cannot leave a disc's cone (``planning.exact.tangent_search._cell_may_hold``).

    Parameters
    ----------
    centres : ndarray, shape (C, 2)
        The corners (m).
    per_cell : int
        Corners wanted per cell.

    Returns
    -------
    start, items : ndarray of int
        CSR: cell q holds the corners ``items[start[q]:start[q + 1]]``.
    disk : ndarray, shape (Q, 3)
        Each cell's ``(cx, cy, radius)`` (m).
    """
    if len(centres) == 0:
        return np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros((0, 3))
    lo, hi = centres.min(axis=0), centres.max(axis=0)
    span = np.maximum(hi - lo, 1e-9)
    size = max(math.sqrt(span[0] * span[1] * per_cell / len(centres)), float(span.max()) / 256, 1e-9)
    ij = np.minimum(((centres - lo) / size).astype(np.int64), 255)
    key = ij[:, 1] * 256 + ij[:, 0]
    items = np.argsort(key, kind="stable").astype(np.int64)
    keys, first = np.unique(key[items], return_index=True)
    start = np.append(first, len(items)).astype(np.int64)
    pts = centres[items]
    box_lo = np.minimum.reduceat(pts, first, axis=0)
    box_hi = np.maximum.reduceat(pts, first, axis=0)
    mid = (box_lo + box_hi) / 2
    owner = np.repeat(np.arange(len(keys)), np.diff(start))
    radius = np.zeros(len(keys))
    np.maximum.at(radius, owner, np.hypot(*(pts - mid[owner]).T))
    disk = np.column_stack([mid, radius * (1 + 1e-9) + 1e-9])
    return start, items, np.ascontiguousarray(disk)


@dataclass(frozen=True)
class DiscWorld:
    """What the exact method works on, once the endpoints are checked: rho (m), the sides
    (S, 4) and their grid (``planning.interest_points.graph.side_index``: 2 rho round the sides and the
    endpoints, so it covers every disc), the discs' centres (the corners a path may wrap,
    ``convex_corners``) with each corner's arriving and leaving directions, start and goal (m)."""

    rho: float
    sides: np.ndarray
    index: CellIndex
    centres: np.ndarray
    arriving: np.ndarray
    leaving: np.ndarray
    start: np.ndarray
    goal: np.ndarray

    @classmethod
    def of(cls, problem: PlanningProblem) -> DiscWorld:
        """The problem's discs and sides, its endpoints checked first.

        Parameters
        ----------
        problem : PlanningProblem
            Obstacles, start, goal, rho (m) and speed (m/s).

        Returns
        -------
        DiscWorld
            Its parts.

        Raises
        ------
        StartTooCloseError, GoalTooCloseError, OutsideBoundaryError
            As for ``planning.plan``.
        """
        check_endpoints(problem)
        r = float(problem.rho)
        sides = np.ascontiguousarray(problem.obstacle_map.segments(), dtype=float)
        start, goal = np.asarray(problem.start, float), np.asarray(problem.goal, float)
        index = side_index(sides, np.array([start, goal]), r)
        centres, arriving, leaving = convex_corners(problem, index)
        return cls(
            r,
            sides,
            index,
            np.ascontiguousarray(centres),
            np.ascontiguousarray(arriving),
            np.ascontiguousarray(leaving),
            start,
            goal,
        )

    @property
    def floor_d(self) -> float:
        """The clearance floor (m), ``planning.tolerance.clearance_floor(rho)``."""
        return clearance_floor(self.rho)


def circumscribed(arc: Arc, chord_error_m: float = CHORD_ERROR_M) -> list[tuple[float, float]]:
    """The vertices, strictly between the arc's ends, of a polyline tangent to the arc at
    evenly spaced points (so it never enters the disc), leaving the arc by <= ``chord_error_m``.

    Parameters
    ----------
    arc : Arc
        The arc to cover.
    chord_error_m : float
        The most the polyline may leave the arc (m).

    Returns
    -------
    list of tuple of float
        The polyline's vertices (m) between the arc's ends, in the arc's sense.
    """
    sweep = arc.sweep_rad
    if sweep <= 1e-12:
        return []
    step_max = 2 * math.acos(arc.radius / (arc.radius + chord_error_m))
    k = max(1, int(math.ceil(sweep / step_max)))
    step = sweep / k
    sense = 1.0 if arc.ccw else -1.0
    a0 = math.radians(arc.start_deg)
    out_r = arc.radius / math.cos(step / 2)
    cx, cy = arc.center
    return [
        (cx + out_r * math.cos(a0 + sense * (i + 0.5) * step), cy + out_r * math.sin(a0 + sense * (i + 0.5) * step))
        for i in range(k)
    ]


def _pieces(path: np.ndarray, vf: np.ndarray, vi: np.ndarray, centres: np.ndarray, r: float) -> list:
    """The path found (its tangent segments, ``planning.exact.tangent_search``) as pieces: each
    segment, and before it the arc on its first disc from where the last one arrived."""
    pieces: list = []
    for k, x in enumerate(path):
        if k > 0:
            disc, sense = int(vi[x, I_FROM]), float(vi[x, I_FROM_SENSE])
            a0 = float(vf[path[k - 1], F_ARR])
            sweep = arc_sweep(a0, float(vf[x, F_DEP]), sense)
            if sweep > 1e-12:
                c = (float(centres[disc][0]), float(centres[disc][1]))
                pieces.append(("arc", Arc(c, r, math.degrees(a0), math.degrees(a0 + sense * sweep), sense > 0)))
        pieces.append(("segment", (float(vf[x, F_DX]), float(vf[x, F_DY])), (float(vf[x, F_AX]), float(vf[x, F_AY]))))
    return pieces


def _polyline(pieces, start, goal, clearance_of, floor_d: float):
    """The polyline to fly: the segments, each arc as its circumscribed polygon; it bulges
    outside the arcs, so its clearance is measured, and the polygon made finer (chord error
    / 10, three times at most) where it must be. (path, length m, chord error m, clearance m),
    or None if even the finest comes closer than ``floor_d``."""
    error = CHORD_ERROR_M
    for _ in range(4):
        path = [tuple(start)]
        for p in pieces:
            if p[0] == "arc":
                path.extend(circumscribed(p[1], error))
            else:
                path.append(tuple(p[2]))
        path[-1] = tuple(goal)
        legs = np.array([[*a, *b] for a, b in zip(path, path[1:])])
        clearance = clearance_of(legs) if len(legs) else math.inf
        if clearance >= floor_d:
            length = float(np.hypot(legs[:, 2] - legs[:, 0], legs[:, 3] - legs[:, 1]).sum()) if len(legs) else 0.0
            return path, length, error, clearance
        error /= 10
    return None


def _within_budget(centres: np.ndarray, start, goal, r: float, budget_m: float) -> np.ndarray:
    """Which discs a path no longer than ``budget_m`` (m) can touch: every point P of such a path
    has ``|SP| + |PG| <= budget_m``, and a disc it follows or touches has its centre within r
    of such a point, so ``|Sc| + |cG| <= budget_m + 2 r`` (pushed out against rounding)."""
    return focal_sums(centres, start, goal) <= (budget_m + 2.0 * r) * (1.0 + 1e-9) + 1e-9


def plan_exact(problem: PlanningProblem, *, timed: bool = True, budget_ratio: float | None = None) -> ExactResult:
    """The shortest path from start to goal that keeps rho from every obstacle side.

    Parameters
    ----------
    problem : PlanningProblem
        Obstacles, start, goal, rho (m) and speed (m/s), as for ``planning.plan``.
    timed : bool
        Measure the call's wall time into ``plan_seconds`` (False: no clock, for a stage).
    budget_ratio : float or None
        The first search's budget as a multiple of the start's lower bound, the way round the
        large obstacles' shadows (at least the straight line; None:
        ``planning.interest_points.planner.BUDGET_RATIO``; inf: none; ``budget_ratio_of``). It takes only the discs
        a path within the budget can touch (``_within_budget``); a path it finds within the
        budget is the shortest, and otherwise the search runs again over every disc.

    Returns
    -------
    ExactResult
        The pieces (segments and arcs), the circumscribed polyline to fly, the true and the
        polyline lengths (m), the polyline's clearance (m) and the graph's size.

    Raises
    ------
    StartTooCloseError, GoalTooCloseError, OutsideBoundaryError
        As for ``planning.plan``.
    NoPathError
        The rho-free space does not join start and goal (every way narrower than 2 rho).
    ValueError
        ``budget_ratio`` below 1 (``budget_ratio_of``).

    Examples
    --------
    >>> from uavplan.mapping import ObstacleMap, PlanningProblem, Rectangle
    >>> box = Rectangle(center=(50.0, 0.0), width=20.0, length=20.0)
    >>> r = plan_exact(PlanningProblem(ObstacleMap((box,)), (0.0, 0.0), (100.0, 0.0), rho=10.0))
    >>> round(r.length_m, 3), len(r.arcs), r.min_clearance_m >= 10.0 - 1e-8
    (109.799, 2, True)
    """
    t0 = time.perf_counter()
    ratio = budget_ratio_of(budget_ratio)
    d = DiscWorld.of(problem)
    r, floor_d, m, sides, index, centres, start, goal = (
        d.rho,
        d.floor_d,
        problem.obstacle_map,
        d.sides,
        d.index,
        d.centres,
        d.start,
        d.goal,
    )
    geo = index.geometry
    sh = Shadows.of_map(m, floor_d)
    reach = cell_reach(r, geo.cell)
    rings = RingGroups.of_map(m)  # eq. (9) looks at a many-sided ring's blocks first, as the planner's does
    walked = edge_sources(geo, sides, rings, reach) if len(rings.sides) else index
    blocks = (rings.sides, rings.disk) if len(rings.sides) else NO_BLOCKS

    def search(keep: np.ndarray):
        kept = d.centres[keep]
        found = tangent_search(
            Discs(kept, d.arriving[keep], d.leaving[keep], r),
            corner_cells(kept),
            start[0],
            start[1],
            goal[0],
            goal[1],
            sides,
            index,
            walked,
            blocks,
            floor_d,
            sh,
        )
        return (*found, kept)

    budget_m = ratio * shadow_distance(start[0], start[1], goal[0], goal[1], sh)  # a lower bound, as A*'s heuristic
    keep = (
        _within_budget(d.centres, start, goal, r, budget_m) if math.isfinite(budget_m) else np.ones(len(centres), bool)
    )
    length, path, vf, vi, stats, centres = search(keep)
    if not keep.all() and not length <= budget_m * (1.0 + 1e-9):  # none within the budget: every disc
        more = stats
        length, path, vf, vi, stats, centres = search(np.ones(len(d.centres), bool))
        stats = stats + more
    if not math.isfinite(length):
        raise NoPathError(problem.start, problem.goal, r, int(stats[1]), int(stats[0]))

    pieces = _pieces(path, vf, vi, centres, r)

    def clearance_of(legs: np.ndarray) -> float:  # exact: over the side grid, or every side when it lists none
        d = float(polyline_clearance(np.ascontiguousarray(legs, dtype=float), sides, index, reach))
        return d if math.isfinite(d) or len(sides) == 0 else min_distance_to_segments(legs, sides)

    flown = _polyline(pieces, start, goal, clearance_of, floor_d)
    if flown is None:
        raise NoPathError(problem.start, problem.goal, r, 0, int(stats[0]))
    path, poly_len, error, clearance = flown
    true_len = sum(piece_length(p) for p in pieces)
    return ExactResult(
        tuple(pieces),
        tuple(path),
        float(true_len),
        poly_len,
        error,
        float(clearance),
        r,
        float(problem.speed),
        int(stats[0]),
        int(stats[4]),
        (time.perf_counter() - t0) if timed else None,
    )
