"""The exact method: the shortest path that keeps rho, through any passage at least 2 rho wide.

Beyond the paper's vertex set (eq. 13), which can miss a passage a little wider than 2 rho and
turns at points rho*sqrt(2) from the corners: the shortest path with clearance >= rho among
polygons is made of straight segments tangent to the rho-discs round the obstacles' convex
corners, joined by arcs of those discs (the reduced visibility graph of discs, e.g. Liu and
Arimoto 1992; de Berg et al., *Computational Geometry*, ch. 15, for polygons). Here:

- a disc of radius rho at every convex corner (an obstacle's angle < 180 degrees there; a
  reflex corner, a courtyard's inner corner included, is never wrapped by a shortest path);
- nodes: the tangent points of every bitangent of two discs (outer and inner), of the lines
  from start and goal to each disc, each with the sense (counter-clockwise or clockwise) in
  which a path touching there goes round its disc;
- edges: a tangent segment kept when it keeps rho from every side (``planning.tolerance``) and
  stays rho inside the boundary; on each disc, arcs between neighbouring tangent points of the
  same sense, kept when every point of the arc keeps rho from every side (checked every
  ``ARC_CHECK_DEG`` and at the ends);
- A* on length (time at constant speed is proportional), the straight distance to the goal its
  heuristic; an arc is checked only when the search first would use it.

The result gives the arcs (centre, radius, angles, sense) and a polyline whose vertices lie on
tangents *outside* each arc (the circumscribed polygon: chords would cut inside the disc);
its bulge outside the arc is at most ``CHORD_ERROR_M``, and its clearance is measured exactly
on the polyline (``min_clearance_m``). Cost: O(C^2) candidate segments for C convex corners,
each tested against every side (chunked); meant for worlds of up to a few hundred corners.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from mapping.codec import Codec, from_json, json_field, to_json
from mapping.world_file import PlanningProblem
from planning.admissible_edges import NO_BLOCK_DISKS, NO_BLOCK_SIDES, edge_blocked, points_clear
from planning.graph import side_index
from planning.errors import NoPathError
from planning.planner import check_endpoints
from planning.segment_distance import min_distance_to_segments
from planning.tolerance import clearance_floor

ARC_CHECK_DEG = 1.0  # arcs are checked at least this often (and at both ends)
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
    return tuple(("segment", tuple(d["segment"][0]), tuple(d["segment"][1])) if "segment" in d
                 else ("arc", from_json(Arc, d["arc"])) for d in data)


@dataclass(frozen=True)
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
    min_clearance_m: float  # of the polyline, to every side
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


def convex_corners(problem: PlanningProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C, 2) corners where an obstacle's angle is below 180 degrees and that lie outside
    every other obstacle (a corner buried in another obstacle is never touched), and the unit
    directions (C, 2) of the side arriving at each corner and of the side leaving it: a point
    of the corner's disc that keeps rho from both sides lies in the cone ``d . arriving >= 0
    and d . leaving <= 0`` (any ring orientation).

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    corners : ndarray, shape (C, 2)
        The convex corners (m).
    arriving, leaving : ndarray, shape (C, 2)
        Unit directions of the side arriving at and leaving each corner.
    """
    m = problem.obstacle_map
    rings = [r.corners() for r in m.rectangles]
    for poly in m.polygons:
        rings.append(np.asarray(poly.exterior, dtype=float))
        rings += [np.asarray(h, dtype=float) for h in poly.holes]
    corners, arriving, leaving = [np.zeros((0, 2))], [np.zeros((0, 2))], [np.zeros((0, 2))]
    for ring in rings:
        ring = np.asarray(ring, dtype=float)
        prev, nxt = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
        a = ring - prev
        b = nxt - ring
        a /= np.linalg.norm(a, axis=1, keepdims=True)
        b /= np.linalg.norm(b, axis=1, keepdims=True)
        away = (-b + a)  # from the corner, away from both neighbours
        ok = np.linalg.norm(away, axis=1) > 1e-12
        probe = ring + 1e-6 * np.where(ok[:, None], away / np.maximum(np.linalg.norm(away, axis=1, keepdims=True),
                                                                     1e-300), 0.0)
        convex = ok & ~m.inside_any_obstacle(probe)  # on another obstacle's side: kept; inside it: dropped
        corners.append(ring[convex])
        arriving.append(a[convex])
        leaving.append(b[convex])
    c = np.vstack(corners)
    _, first = np.unique(np.round(c, 9), axis=0, return_index=True)
    first = np.sort(first)
    return c[first], np.vstack(arriving)[first], np.vstack(leaving)[first]


def _in_cone(points: np.ndarray, disc: np.ndarray, centres, arriving, leaving, r: float) -> np.ndarray:
    """Which tangent points lie in their corner's cone (elsewhere on the disc they are closer
    than rho to a side of that corner, so nothing through them is admissible)."""
    d = points - centres[disc]
    tol = 1e-9 * r
    return (np.einsum("ij,ij->i", d, arriving[disc]) >= -tol) & (np.einsum("ij,ij->i", d, leaving[disc]) <= tol)


def _tangents_from_point(p: np.ndarray, centres: np.ndarray, r: float):
    """Tangent points from p to each disc: (K*2, 2) points, disc index, sense (+1 ccw / -1 cw)."""
    d = centres - p
    dist = np.hypot(d[:, 0], d[:, 1])
    ok = dist >= r * (1 - 1e-12)
    base = np.arctan2(p[1] - centres[:, 1], p[0] - centres[:, 0])  # from each centre toward p
    alpha = np.arccos(np.clip(r / np.maximum(dist, r), -1.0, 1.0))
    pts, disc, sense = [], [], []
    for sgn in (1.0, -1.0):
        ang = base + sgn * alpha
        t = centres + r * np.column_stack([np.cos(ang), np.sin(ang)])
        u = t - p  # travel from p to t
        n = t - centres
        s = np.sign(n[:, 0] * u[:, 1] - n[:, 1] * u[:, 0])
        s[s == 0] = sgn
        pts.append(t[ok])
        disc.append(np.flatnonzero(ok))
        sense.append(s[ok])
    return np.vstack(pts), np.concatenate(disc), np.concatenate(sense)


def _bitangents(centres: np.ndarray, r: float):
    """Every bitangent of every pair of discs: (M, 4) segments (travel from the first disc to
    the second), the two discs and the senses at both ends."""
    n = len(centres)
    i, j = np.triu_indices(n, 1)
    c1, c2 = centres[i], centres[j]
    d = c2 - c1
    dist = np.hypot(d[:, 0], d[:, 1])
    keep = dist > 1e-9
    i, j, c1, c2, d, dist = i[keep], j[keep], c1[keep], c2[keep], d[keep], dist[keep]
    u = d / dist[:, None]
    nrm = np.column_stack([-u[:, 1], u[:, 0]])
    segs, a, b = [], [], []
    for sgn in (1.0, -1.0):  # outer: both tangent points offset the same way
        segs.append(np.hstack([c1 + sgn * r * nrm, c2 + sgn * r * nrm]))
        a.append(i)
        b.append(j)
    inner = dist >= 2 * r
    if inner.any():  # inner: through the midpoint, tangent points symmetric about it
        ci, cj, di = c1[inner], c2[inner], dist[inner]
        mid = (ci + cj) / 2
        base = np.arctan2(mid[:, 1] - ci[:, 1], mid[:, 0] - ci[:, 0])
        alpha = np.arccos(np.clip(r / (di / 2), -1.0, 1.0))
        for sgn in (1.0, -1.0):
            ang = base + sgn * alpha
            t1 = ci + r * np.column_stack([np.cos(ang), np.sin(ang)])
            segs.append(np.hstack([t1, 2 * mid - t1]))
            a.append(i[inner])
            b.append(j[inner])
    segs = np.vstack(segs)
    a, b = np.concatenate(a), np.concatenate(b)
    travel = segs[:, 2:] - segs[:, :2]
    n1, n2 = segs[:, :2] - centres[a], segs[:, 2:] - centres[b]
    s1 = np.sign(n1[:, 0] * travel[:, 1] - n1[:, 1] * travel[:, 0])
    s2 = np.sign(n2[:, 0] * travel[:, 1] - n2[:, 1] * travel[:, 0])
    return segs, a, b, s1, s2


@njit(cache=True)
def _blocked_each(cands, sides, x0, y0, cell, nx, ny, start, items, floor_d):
    """eq. (9) for every candidate segment, over the sides the uniform grid puts near it."""
    out = np.zeros(cands.shape[0], np.bool_)
    stamp = np.zeros(sides.shape[0], np.int64)
    for k in range(cands.shape[0]):
        out[k] = edge_blocked(cands[k, 0], cands[k, 1], cands[k, 2], cands[k, 3], sides, x0, y0, cell, nx, ny,
                              start, items, NO_BLOCK_SIDES, NO_BLOCK_DISKS, floor_d, stamp, k + 1)
    return out


def _clear_segments(segs: np.ndarray, sides: np.ndarray, floor_d: float, rho: float) -> np.ndarray:
    """Which candidate segments keep ``floor_d`` from every side: the planner's own eq. (9)
    kernel over the planner's grid of the sides (``planning.graph.side_index``), so a segment
    meets only the sides near it."""
    if len(sides) == 0 or len(segs) == 0:
        return np.ones(len(segs), dtype=bool)
    index = side_index(sides, np.vstack([segs[:, :2], segs[:, 2:]]), rho)
    g = index.geometry
    return ~_blocked_each(np.ascontiguousarray(segs), sides, g.x0, g.y0, g.cell, g.nx, g.ny, index.start,
                          index.items, floor_d)


def _arc_clear(centre, r, a0: float, sweep: float, ccw: bool, sides, floor_d: float, index) -> bool:
    """Whether the arc's samples (every ``ARC_CHECK_DEG`` and both ends) keep ``floor_d`` from
    every side, each sample tested against the sides its cell of ``index`` lists (the grid
    lists every side whose rho-capsule reaches the cell: ``planning.graph.side_index``)."""
    if len(sides) == 0:
        return True
    steps = max(2, int(math.ceil(math.degrees(sweep) / ARC_CHECK_DEG)) + 1)
    ang = a0 + (1 if ccw else -1) * np.linspace(0.0, sweep, steps)
    pts = np.ascontiguousarray(np.column_stack([centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang)]))
    g = index.geometry
    return bool(points_clear(pts, sides, g.x0, g.y0, g.cell, g.nx, g.ny, index.start, index.items, floor_d).all())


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
    return [(cx + out_r * math.cos(a0 + sense * (i + 0.5) * step), cy + out_r * math.sin(a0 + sense * (i + 0.5) * step))
            for i in range(k)]


def _candidates(start, goal, centres, arriving, leaving, r: float):
    """Every candidate segment, as arrays: the segments (M, 4) and, at each end, the disc (-1
    start, -2 goal) and the sense there. Start-goal, the tangents from start and goal, every
    bitangent; a tangent point outside its corner's cone is dropped here (nothing through it
    is admissible)."""
    parts = [(np.hstack([start, goal])[None, :], np.array([-1]), np.array([-2]), np.zeros(1), np.zeros(1))]
    if len(centres):
        tp, td, ts = _tangents_from_point(start, centres, r)
        parts.append((np.hstack([np.repeat(start[None], len(tp), 0), tp]), np.full(len(tp), -1), td, np.zeros(len(tp)), ts))
        tp, td, ts = _tangents_from_point(goal, centres, r)
        # from a disc to the goal: the sense is the reverse of the goal's view of it
        parts.append((np.hstack([tp, np.repeat(goal[None], len(tp), 0)]), td, np.full(len(tp), -2), -ts, np.zeros(len(tp))))
    if len(centres) > 1:
        parts.append(_bitangents(centres, r))
    for k in range(1, len(parts)):  # both tangent points in their corners' cones, or nothing is admissible
        seg, da, db, sa, sb = parts[k]
        keep = np.ones(len(seg), dtype=bool)
        if (da >= 0).any():
            keep[da >= 0] &= _in_cone(seg[da >= 0, :2], da[da >= 0], centres, arriving, leaving, r)
        if (db >= 0).any():
            keep[db >= 0] &= _in_cone(seg[db >= 0, 2:], db[db >= 0], centres, arriving, leaving, r)
        parts[k] = (seg[keep], da[keep], db[keep], sa[keep], sb[keep])
    segs = np.vstack([q[0] for q in parts])
    disc_a = np.concatenate([q[1] for q in parts]).astype(np.int64)
    disc_b = np.concatenate([q[2] for q in parts]).astype(np.int64)
    sense_a = np.concatenate([q[3] for q in parts])
    sense_b = np.concatenate([q[4] for q in parts])
    return segs, disc_a, disc_b, sense_a, sense_b


def _pieces(prev: list, where: list, centres: np.ndarray, r: float) -> list:
    """The path found, from start (node 0) to goal (node 1): its segments, and its arcs with
    neighbouring pieces on one disc and in one sense merged into one arc."""
    steps = []
    v = 1
    while v != 0:
        u, arc = prev[v]
        steps.append((u, v, arc))
        v = u
    pieces: list = []
    for u, v, arc in reversed(steps):
        if arc is None:
            pieces.append(("segment", where[u], where[v]))
            continue
        disc, a0, sweep, ccw = arc
        c = (float(centres[disc][0]), float(centres[disc][1]))
        signed = sweep if ccw else -sweep
        if pieces and pieces[-1][0] == "arc" and pieces[-1][1].center == c and pieces[-1][1].ccw == ccw:
            last = pieces[-1][1]
            pieces[-1] = ("arc", Arc(c, r, last.start_deg, last.end_deg + math.degrees(signed), ccw))
        else:
            pieces.append(("arc", Arc(c, r, math.degrees(a0), math.degrees(a0 + signed), ccw)))
    return pieces


def _polyline(pieces, start, goal, sides: np.ndarray, floor_d: float):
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
        clearance = min_distance_to_segments(legs, sides) if len(legs) else math.inf
        if clearance >= floor_d:
            length = float(np.hypot(legs[:, 2] - legs[:, 0], legs[:, 3] - legs[:, 1]).sum()) if len(legs) else 0.0
            return path, length, error, clearance
        error /= 10
    return None


def plan_exact(problem: PlanningProblem, *, timed: bool = True) -> ExactResult:
    """The shortest path from start to goal that keeps rho from every obstacle side.

    Parameters
    ----------
    problem : PlanningProblem
        Obstacles, start, goal, rho (m) and speed (m/s), as for ``planning.plan``.
    timed : bool
        Measure the call's wall time into ``plan_seconds`` (False: no clock, for a stage).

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

    Examples
    --------
    >>> from mapping import ObstacleMap, PlanningProblem, Rectangle
    >>> box = Rectangle(center=(50.0, 0.0), width=20.0, length=20.0)
    >>> r = plan_exact(PlanningProblem(ObstacleMap((box,)), (0.0, 0.0), (100.0, 0.0), rho=10.0))
    >>> round(r.length_m, 3), len(r.arcs), r.min_clearance_m >= 10.0 - 1e-8
    (109.799, 2, True)
    """
    t0 = time.perf_counter() if timed else None
    check_endpoints(problem)
    r = float(problem.rho)
    floor_d = clearance_floor(r)
    m = problem.obstacle_map
    sides = np.ascontiguousarray(m.segments(), dtype=float)
    centres, arriving, leaving = convex_corners(problem)
    start, goal = np.asarray(problem.start, float), np.asarray(problem.goal, float)

    segs, disc_a, disc_b, sense_a, sense_b = _candidates(start, goal, centres, arriving, leaving, r)
    ok = _clear_segments(segs, sides, floor_d, r)
    if m.boundary is not None:
        pts = np.vstack([segs[:, :2], segs[:, 2:]])
        inside = m.inside_boundary(pts)
        ok &= inside[: len(segs)] & inside[len(segs):]

    def end_key(disc: int, sense: float, x: float, y: float):
        return ("S", 0) if disc == -1 else ("G", 0) if disc == -2 else ("D", disc, sense, (x, y))

    keep = np.flatnonzero(ok)
    ends = [(end_key(int(disc_a[k]), float(sense_a[k]), float(segs[k, 0]), float(segs[k, 1])),
             end_key(int(disc_b[k]), float(sense_b[k]), float(segs[k, 2]), float(segs[k, 3]))) for k in keep]
    segs = segs[keep]

    # nodes: start, goal, and (disc, sense, point); edges both ways with the sense reversed
    ids: dict = {("S", 0): 0, ("G", 0): 1}
    where: list = [tuple(start), tuple(goal)]
    adj: list[list] = [[], []]

    def node(key):
        if key[0] != "D":
            return ids[key]
        k = (key[0], key[1], key[2], (round(key[3][0], 9), round(key[3][1], 9)))
        if k not in ids:
            ids[k] = len(where)
            where.append(key[3])
            adj.append([])
        return ids[k]

    def flip(key):
        return key if key[0] != "D" else (key[0], key[1], -key[2], key[3])

    edges = 0
    for (u, v), seg in zip(ends, segs):
        length = float(math.hypot(seg[2] - seg[0], seg[3] - seg[1]))
        a_id, b_id = node(u), node(v)
        adj[a_id].append((b_id, length, None))
        ra, rb = node(flip(v)), node(flip(u))  # the way back: the senses reverse
        adj[ra].append((rb, length, None))
        edges += 2

    # arcs: on each disc, neighbouring points of one sense, in that sense
    by_disc: dict = {}
    for key, i in ids.items():
        if key[0] == "D":
            by_disc.setdefault((key[1], key[2]), []).append(i)
    for (disc, sense), members in by_disc.items():
        c = centres[disc]
        ang = np.array([math.atan2(where[i][1] - c[1], where[i][0] - c[0]) for i in members])
        order = np.argsort(ang) if sense > 0 else np.argsort(-ang)
        ring = [members[k] for k in order]
        angs = [float(ang[k]) for k in order]
        for k in range(len(ring) if len(ring) > 1 else 0):
            i, j = ring[k], ring[(k + 1) % len(ring)]
            sweep = (angs[(k + 1) % len(ring)] - angs[k]) * sense % (2 * math.pi)
            if sweep > 1e-12:  # checked only if the search reaches it (below)
                adj[i].append((j, r * sweep, (disc, angs[k], sweep, sense > 0)))
                edges += 1

    # A* on length (the straight distance to the goal is a consistent heuristic); an arc is
    # checked the first time the search would use it
    gx, gy = where[1]
    h = [math.hypot(x - gx, y - gy) for x, y in where]
    checked: dict = {}
    arc_index = side_index(sides, centres, r) if len(sides) and len(centres) else None

    def arc_ok(arc) -> bool:
        if arc not in checked:
            disc, a0, sweep, ccw = arc
            checked[arc] = _arc_clear(centres[disc], r, a0, sweep, ccw, sides, floor_d, arc_index)
        return checked[arc]

    dist = [math.inf] * len(where)
    prev: list = [None] * len(where)
    dist[0] = 0.0
    heap = [(h[0], 0)]
    done = [False] * len(where)
    while heap:
        _, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == 1:
            break
        d = dist[u]
        for v, w, arc in adj[u]:
            if d + w < dist[v] and (arc is None or arc_ok(arc)):
                dist[v], prev[v] = d + w, (u, arc)
                heapq.heappush(heap, (d + w + h[v], v))
    if not math.isfinite(dist[1]):
        raise NoPathError(problem.start, problem.goal, r, sum(math.isfinite(x) for x in dist), len(where))

    pieces = _pieces(prev, where, centres, r)
    flown = _polyline(pieces, start, goal, sides, floor_d)
    if flown is None:
        raise NoPathError(problem.start, problem.goal, r, 0, len(where))
    path, poly_len, error, clearance = flown
    true_len = sum(piece_length(p) for p in pieces)
    return ExactResult(tuple(pieces), tuple(path), float(true_len), poly_len, error, float(clearance), r,
                       float(problem.speed), len(where), edges,
                       time.perf_counter() - t0 if timed else None)
