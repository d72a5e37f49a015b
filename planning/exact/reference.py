"""The exact method built the obvious way: every tangent segment first, then the search.

The reference the lazy tangent search (``planning.exact.tangent_search``) must match, as
``planning.baselines.exhaustive`` is for the interest-point planner: the same discs and cones
(``planning.exact.method.convex_corners``), every outer and inner bitangent and every tangent from
start and goal tested by eq. (9) at once, arcs between neighbouring tangent points of one
sense on each disc (tested exactly, ``planning.exact.tangent_search.arc_blocked``, when first used),
A* on length over that graph. O(C^2) segments for C corners: meant for tests and small worlds.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.exact.method import DiscWorld
from uavplan.planning.exact.tangent_search import arc_blocked
from uavplan.planning.interest_points.admissible_edges import NO_BLOCK_DISKS, NO_BLOCK_SIDES, edge_blocked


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
    seg_parts: list[np.ndarray] = []
    a_parts: list[np.ndarray] = []
    b_parts: list[np.ndarray] = []
    for sgn in (1.0, -1.0):  # outer: both tangent points offset the same way
        seg_parts.append(np.hstack([c1 + sgn * r * nrm, c2 + sgn * r * nrm]))
        a_parts.append(i)
        b_parts.append(j)
    inner = dist >= 2 * r
    if inner.any():  # inner: through the midpoint, tangent points symmetric about it
        ci, cj, di = c1[inner], c2[inner], dist[inner]
        mid = (ci + cj) / 2
        base = np.arctan2(mid[:, 1] - ci[:, 1], mid[:, 0] - ci[:, 0])
        alpha = np.arccos(np.clip(r / (di / 2), -1.0, 1.0))
        for sgn in (1.0, -1.0):
            ang = base + sgn * alpha
            t1 = ci + r * np.column_stack([np.cos(ang), np.sin(ang)])
            seg_parts.append(np.hstack([t1, 2 * mid - t1]))
            a_parts.append(i[inner])
            b_parts.append(j[inner])
    segs = np.vstack(seg_parts)
    a, b = np.concatenate(a_parts), np.concatenate(b_parts)
    travel = segs[:, 2:] - segs[:, :2]
    n1, n2 = segs[:, :2] - centres[a], segs[:, 2:] - centres[b]
    s1 = np.sign(n1[:, 0] * travel[:, 1] - n1[:, 1] * travel[:, 0])
    s2 = np.sign(n2[:, 0] * travel[:, 1] - n2[:, 1] * travel[:, 0])
    return segs, a, b, s1, s2


@njit(cache=True)
def _blocked_each(cands, sides, index, floor_d):
    """eq. (9) for every candidate segment, over the sides the uniform grid puts near it."""
    out = np.zeros(cands.shape[0], np.bool_)
    stamp = np.zeros(sides.shape[0], np.int64)
    for k in range(cands.shape[0]):
        no_blocks = (NO_BLOCK_SIDES, NO_BLOCK_DISKS)
        out[k] = edge_blocked(
            cands[k, 0], cands[k, 1], cands[k, 2], cands[k, 3], sides, index, no_blocks, floor_d, stamp, k + 1
        )
    return out


def _clear_segments(segs: np.ndarray, sides: np.ndarray, floor_d: float, index) -> np.ndarray:
    """Which candidate segments keep ``floor_d`` from every side: the planner's own eq. (9)
    kernel over the grid of the sides (``planning.exact.method.DiscWorld.index``: it covers every
    disc), so a segment meets only the sides near it."""
    if len(sides) == 0 or len(segs) == 0:
        return np.ones(len(segs), dtype=bool)
    return ~_blocked_each(np.ascontiguousarray(segs), sides, index, floor_d)


def _candidates(start, goal, centres, arriving, leaving, r: float):
    """Every candidate segment, as arrays: the segments (M, 4) and, at each end, the disc (-1
    start, -2 goal) and the sense there. Start-goal, the tangents from start and goal, every
    bitangent; a tangent point outside its corner's cone is dropped here (nothing through it
    is admissible)."""
    parts = [(np.hstack([start, goal])[None, :], np.array([-1]), np.array([-2]), np.zeros(1), np.zeros(1))]
    if len(centres):
        tp, td, ts = _tangents_from_point(start, centres, r)
        parts.append(
            (np.hstack([np.repeat(start[None], len(tp), 0), tp]), np.full(len(tp), -1), td, np.zeros(len(tp)), ts)
        )
        tp, td, ts = _tangents_from_point(goal, centres, r)
        # from a disc to the goal: the sense is the reverse of the goal's view of it
        parts.append(
            (np.hstack([tp, np.repeat(goal[None], len(tp), 0)]), td, np.full(len(tp), -2), -ts, np.zeros(len(tp)))
        )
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


def reference_exact_length(problem: PlanningProblem) -> float:
    """The exact method's shortest length (m) over the whole tangent graph (inf: no path).

    Parameters
    ----------
    problem : PlanningProblem
        Obstacles, start, goal, rho (m) and speed (m/s).

    Returns
    -------
    float
        The length of the shortest path of tangents and arcs that keeps rho (m), inf when the
        rho-free space does not join start and goal.
    """
    d = DiscWorld.of(problem)
    r, floor_d, m, sides, centres, start, goal = (
        d.rho,
        d.floor_d,
        problem.obstacle_map,
        d.sides,
        d.centres,
        d.start,
        d.goal,
    )
    segs, disc_a, disc_b, sense_a, sense_b = _candidates(start, goal, centres, d.arriving, d.leaving, r)
    ok = _clear_segments(segs, sides, floor_d, d.index)
    if m.boundary is not None:
        pts = np.vstack([segs[:, :2], segs[:, 2:]])
        inside = m.inside_boundary(pts)
        ok &= inside[: len(segs)] & inside[len(segs) :]

    def end_key(disc: int, sense: float, x: float, y: float):
        return ("S", 0) if disc == -1 else ("G", 0) if disc == -2 else ("D", disc, sense, (x, y))

    keep = np.flatnonzero(ok)
    ends = [
        (
            end_key(int(disc_a[k]), float(sense_a[k]), float(segs[k, 0]), float(segs[k, 1])),
            end_key(int(disc_b[k]), float(sense_b[k]), float(segs[k, 2]), float(segs[k, 3])),
        )
        for k in keep
    ]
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
    arc_index = d.index if len(sides) else None
    stamp = np.zeros(len(sides), np.int64)

    def arc_ok(arc) -> bool:
        if arc not in checked:
            disc, a0, sweep, ccw = arc
            if arc_index is None:
                checked[arc] = True
            else:
                stamp[:] = 0
                piece = (centres[disc][0], centres[disc][1], r, a0, sweep, 1.0 if ccw else -1.0)
                scratch = np.empty(len(sides), np.int64)
                checked[arc] = not arc_blocked(piece, sides, arc_index, floor_d, stamp, 1, scratch)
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
        du = dist[u]
        for v, w, arc in adj[u]:
            if du + w < dist[v] and (arc is None or arc_ok(arc)):
                dist[v], prev[v] = du + w, (u, arc)
                heapq.heappush(heap, (du + w + h[v], v))
    return dist[1]
