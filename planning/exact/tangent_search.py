"""The exact method's search: A* over the tangent segments of the rho-discs, built as it goes.

The shortest path that keeps rho is a chain of segments tangent to the rho-discs round the
convex corners, joined by arcs of those discs (``planning.exact.method``). Building every bitangent
first costs O(C^2) segments and as many eq. (9) tests; here, as in the interest-point
planner's lazy search (``planning.search.lazy_search``), nothing is tested before it could be the
best way on:

- a *vertex* is one directed tangent segment: from the start or from disc i in sense s
  (+1 counter-clockwise, -1 clockwise), to disc j in sense s' or to the goal. Its ends are
  fixed by that choice (outer bitangent when s = s', inner when they differ), so its length
  and its eq. (9) verdict are its own, whichever way the path arrived at disc i;
- a way into vertex x is a closed vertex v that ends on x's first disc in x's sense, at cost
  ``g(v) + r * arc(v's end -> x's start) + |x|``: the arc in the sense s, which stays in the
  corner's cone (the only part of the disc that keeps rho from the corner's own sides, less
  than half a turn), so an arc of more than half a turn is never a way;
- the vertices leaving (disc, sense) are made the first time a path closes on that disc in
  that sense, and only those whose two ends lie in their corners' cones (about one pair in
  eight for rectangles: a path never wraps a corner it does not touch) and that the
  visibility bound of tangents leaving that disc (``planning.exact.tangent_bound``) does not prove
  blocked; the corners come by cells, and a cell whose directions miss the disc's cone is
  passed over;
- when a vertex's best way comes first, its segment is tested once (eq. 9, the planner's own
  kernel: ``planning.interest_points.admissible_edges.edge_blocked``; blocked, every way into it is dropped),
  and the way's arc exactly, against the sides near the disc (``arc_blocked``); clear, the
  vertex is closed with that way. Entries come out in order of length plus a consistent
  heuristic (the way round the large obstacles' shadows to the goal,
  ``planning.search.shadows.shadow_distance``, at least the straight line), so the first clear way of
  a vertex is its shortest, and the first vertex into the goal closes the shortest path. The
  shadows' way is computed only when a vertex first comes out (until then the straight line,
  a lower bound, keys it; it goes back in at its true key): most vertices never come out.

The queue is the lazy search's (``planning.search.search_queue``). Costs are lengths (m): at constant
speed the time is proportional.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF
from uavplan.planning.exact.tangent_bound import TANGENT_BINS, bound_of, tangent_bound
from uavplan.planning.geometry.segment_distance import norm, point_segment_distance
from uavplan.planning.geometry.spatial_grid import items_in_box
from uavplan.planning.interest_points.admissible_edges import edge_blocked
from uavplan.planning.search.search_queue import (
    NONE,
    add_way,
    grown_ways,
    pop_vertex,
    queue_vertex,
    release_ways,
    take_best_way,
)
from uavplan.planning.search.shadows import shadow_distance
from uavplan.planning.tolerance import BOUND_RTOL

START_END = -1  # a vertex's first end is the start
GOAL_END = -2  # a vertex's second end is the goal
TWO_PI = 2.0 * math.pi
CONE_TOL = 1e-9  # a tangent point counts as in its corner's cone this far (relative to rho) outside
SWEEP_TOL = 1e-9  # rad: an arc this far backwards is a rounding of no arc
CELL_ANGLE_MARGIN = 1e-7  # rad: a cell of corners is passed over only when missed by more than this
NARROW_CONE_DEG = 10.0  # a corner turning less (a facet of a curve) leaves few tangents in its cone: no
# visibility bound for them (it would cost more than it saves: a circle of 5000 sides 0.42 -> 1.25 s)
NARROW_CONE_COS = math.cos(math.radians(NARROW_CONE_DEG))
# the float fields of a vertex (columns of ``vf``) and its integer fields (columns of ``vi``)
F_DX, F_DY, F_AX, F_AY, F_DEP, F_ARR, F_LEN, F_H, F_H_FINAL = range(9)  # first end, second end,
# their angles on their discs (rad), the segment's length (m), the heuristic at the second end
# (m) and whether it is final (1.0) or still the straight line (0.0, ``tangent_search``)
I_FROM, I_FROM_SENSE, I_TO, I_TO_SENSE = range(4)  # disc (START_END) and sense; disc (GOAL_END) and sense
SEG_UNTESTED, SEG_CLEAR, SEG_BLOCKED = 0, 1, 2


class Discs(NamedTuple):
    """The rho-discs at the convex corners, one kernel argument: ``centres`` (C, 2) (m);
    ``arriving``, ``leaving`` (C, 2), per corner the unit direction of the side arriving at it
    and of the side leaving it (a point p of the disc keeps rho from both sides when
    ``(p - c) . arriving >= 0`` and ``(p - c) . leaving <= 0``: its cone); ``r`` the radius,
    rho (m)."""

    centres: np.ndarray
    arriving: np.ndarray
    leaving: np.ndarray
    r: float


@njit(**LEAF)
def on_arc(theta, a0, sweep, sense):
    """Whether the direction ``theta`` (rad) lies on the arc from ``a0`` turning ``sweep`` (rad,
    >= 0) in the sense ``sense`` (+1 counter-clockwise, -1 clockwise).

    Parameters
    ----------
    theta, a0, sweep : float
        The direction, the arc's start and its sweep (rad).
    sense : float
        +1 or -1.

    Returns
    -------
    bool
        Whether the direction is on the arc (ends included).
    """
    return ((theta - a0) * sense) % TWO_PI <= sweep


@njit(**LEAF)
def arc_segment_distance(cx, cy, r, a0, sweep, sense, ax, ay, bx, by):
    """The exact distance (m) between an arc of the circle (centre, r) and the segment AB.

    The least distance between two such pieces is reached at an end of one of them, or
    where the segment crosses the circle, or at the foot of the centre on the segment's line
    (with the arc's point in that direction): each candidate is a distance between a point of
    the arc and a point of the segment, and the least is among them.

    Parameters
    ----------
    cx, cy, r : float
        The circle (m).
    a0, sweep, sense : float
        The arc: start (rad), sweep (rad, >= 0), sense (+1 counter-clockwise, -1 clockwise).
    ax, ay, bx, by : float
        The segment's ends (m).

    Returns
    -------
    float
        The distance (m), 0 when they meet.
    """
    a1 = a0 + sense * sweep
    best = min(
        point_segment_distance(cx + r * math.cos(a0), cy + r * math.sin(a0), ax, ay, bx, by),
        point_segment_distance(cx + r * math.cos(a1), cy + r * math.sin(a1), ax, ay, bx, by),
    )
    for qx, qy in ((ax, ay), (bx, by)):  # the segment's ends against the arc's inside
        d = norm(qx - cx, qy - cy)
        if d > 0.0 and on_arc(math.atan2(qy - cy, qx - cx), a0, sweep, sense):
            best = min(best, abs(d - r))
    tx, ty = bx - ax, by - ay
    l2 = tx * tx + ty * ty
    if l2 <= 0.0:
        return best
    t = ((cx - ax) * tx + (cy - ay) * ty) / l2  # the centre's foot on the line, as a fraction of AB
    fx, fy = ax + t * tx, ay + t * ty
    h = norm(fx - cx, fy - cy)
    if 0.0 < t < 1.0 and h > 0.0 and on_arc(math.atan2(fy - cy, fx - cx), a0, sweep, sense):
        best = min(best, abs(h - r))
    if h < r:  # the line crosses the circle at the foot +- this fraction of AB
        half = math.sqrt(r * r - h * h) / math.sqrt(l2)
        for tt in (t - half, t + half):
            if 0.0 <= tt <= 1.0:
                px, py = ax + tt * tx - cx, ay + tt * ty - cy
                if on_arc(math.atan2(py, px), a0, sweep, sense):
                    return 0.0
    return best


@njit(**LEAF)
def arc_blocked(arc, segs, sides, floor_d, stamp, stamp_id, scratch):
    """True when some side comes closer than ``floor_d`` to the arc (exactly: ``arc_segment_distance``).

    The arc lies within r of its centre; a side nearer than ``floor_d`` to one of its points is
    listed in that point's cell (the grid lists every side whose rho-capsule reaches a cell:
    ``planning.interest_points.graph.side_index``), so the cells of the box of the disc hold every candidate.

    Parameters
    ----------
    arc : tuple of float
        ``(cx, cy, r, a0, sweep, sense)``: the arc (``arc_segment_distance``).
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    sides : CellIndex
        The side index (cell ``c`` lists ``items[start[c]:start[c + 1]]``).
    floor_d : float
        The clearance floor (m), ``planning.tolerance.clearance_floor(rho)``.
    stamp : ndarray of int
        One mark per side, reused across calls.
    stamp_id : int
        A value not yet in ``stamp``.
    scratch : ndarray of int
        Room for every side.

    Returns
    -------
    bool
        Whether the arc comes closer than ``floor_d`` to a side.
    """
    cx, cy, r, a0, sweep, sense = arc
    for q in range(items_in_box(cx - r, cy - r, cx + r, cy + r, sides, stamp, stamp_id, scratch)):
        e = scratch[q]
        if arc_segment_distance(cx, cy, r, a0, sweep, sense, segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3]) < floor_d:
            return True
    return False


@njit(**LEAF)
def _in_cone(px, py, c, centres, arriving, leaving, r):
    """Whether the point lies in corner c's cone (``planning.exact.method.convex_corners``)."""
    dx, dy = px - centres[c, 0], py - centres[c, 1]
    tol = CONE_TOL * r
    return dx * arriving[c, 0] + dy * arriving[c, 1] >= -tol and dx * leaving[c, 0] + dy * leaving[c, 1] <= tol


@njit(**LEAF)
def arc_sweep(a0, a1, sense):
    """The turn (rad, 0 .. 2 pi) from direction ``a0`` to ``a1`` in the sense ``sense`` (+1
    counter-clockwise, -1 clockwise); a turn a rounding short of the full one is none.

    Parameters
    ----------
    a0, a1 : float
        The directions (rad).
    sense : float
        +1 or -1.

    Returns
    -------
    float
        The sweep (rad).
    """
    sweep = ((a1 - a0) * sense) % TWO_PI
    return 0.0 if sweep > TWO_PI - SWEEP_TOL else sweep


@njit(**LEAF)
def _rotated(ux, uy, sin_a, cos_a):
    return ux * cos_a - uy * sin_a, ux * sin_a + uy * cos_a


@njit(**LEAF)
def _put(vf, vi, n, link, ends, dep, arr, h):
    """Write vertex n's fields: ``link = (from, from sense, to, to sense)``, the segment's
    ``ends = (dx, dy, ax, ay)`` (m), its angles at either disc (rad) and heuristic (m); returns
    n + 1."""
    fx, fs, tx, ts = link
    dx, dy, ax, ay = ends
    vf[n, F_DX], vf[n, F_DY], vf[n, F_AX], vf[n, F_AY] = dx, dy, ax, ay
    vf[n, F_DEP], vf[n, F_ARR], vf[n, F_LEN], vf[n, F_H] = dep, arr, norm(ax - dx, ay - dy), h
    vf[n, F_H_FINAL] = 1.0 if tx == GOAL_END else 0.0
    vi[n, I_FROM], vi[n, I_FROM_SENSE], vi[n, I_TO], vi[n, I_TO_SENSE] = fx, fs, tx, ts
    return n + 1


@njit(**LEAF)
def _tangents_to(vf, vi, n, px, py, from_disc, s, k, discs, gx, gy, bound):
    """Write the vertices from P (the start, or disc ``from_disc``'s centre, in sense s) to disc
    k of ``discs`` (``Discs``) in both senses (k == C: to the goal), those whose ends lie in their corners' cones and
    that are no longer than ``bound`` allows in their direction (``planning.exact.tangent_bound``),
    each with the straight distance from its end to the goal as its heuristic for now.
    Returns the new vertex count."""
    centres, arriving, leaving, r = discs
    n_c = centres.shape[0]
    on_disc = from_disc >= 0
    to_goal = k == n_c
    qx, qy = (gx, gy) if to_goal else (centres[k, 0], centres[k, 1])
    ex, ey = qx - px, qy - py
    dist = norm(ex, ey)
    if dist <= 1e-9 * r and not to_goal:
        return n  # two corners at one place (a goal is never on a corner: it keeps rho)
    ex, ey = (ex / dist, ey / dist) if dist > 0.0 else (1.0, 0.0)
    for t_sense in (1.0, -1.0):
        if to_goal and t_sense < 0.0:
            break
        if not on_disc and to_goal:  # start to goal
            ux, uy = ex, ey
        elif not on_disc:  # from the point P, tangent to disc k: its centre at t_sense r on the left
            sin_a = min(r / dist, 1.0)
            ux, uy = _rotated(ex, ey, -t_sense * sin_a, math.sqrt(1.0 - sin_a * sin_a))
        elif to_goal:  # from the disc, tangent, to the goal
            sin_a = min(r / dist, 1.0)
            ux, uy = _rotated(ex, ey, s * sin_a, math.sqrt(1.0 - sin_a * sin_a))
        elif t_sense == s:  # outer bitangent: parallel to the centres' line
            ux, uy = ex, ey
        else:  # inner bitangent: through the midpoint, at asin(2 r / dist) to the centres' line
            if dist < 2.0 * r:
                continue
            sin_a = min(2.0 * r / dist, 1.0)
            ux, uy = _rotated(ex, ey, s * sin_a, math.sqrt(1.0 - sin_a * sin_a))
        dx, dy = (px + s * r * uy, py - s * r * ux) if on_disc else (px, py)
        if to_goal:
            ax, ay = gx, gy
        else:
            ax, ay = qx + t_sense * r * uy, qy - t_sense * r * ux
            if not _in_cone(ax, ay, k, centres, arriving, leaving, r):
                continue
        if on_disc and not _in_cone(dx, dy, from_disc, centres, arriving, leaving, r):
            continue
        if on_disc and norm(ax - dx, ay - dy) > bound_of(bound, ux, uy):
            continue  # certainly blocked near the disc
        dep = math.atan2(dy - py, dx - px) if on_disc else 0.0
        arr = 0.0 if to_goal else math.atan2(ay - qy, ax - qx)
        h = 0.0 if to_goal else norm(gx - ax, gy - ay)
        link = (from_disc, int(s), GOAL_END if to_goal else k, int(t_sense))
        n = _put(vf, vi, n, link, (dx, dy, ax, ay), dep, arr, h)
    return n


@njit(**LEAF)
def _within(theta, mid, half):
    """Whether some direction of the arc ``mid`` +- ``half`` (rad) lies within 90 degrees of
    ``theta`` (with a margin against rounding)."""
    d = abs((theta - mid + math.pi) % TWO_PI - math.pi)
    return d <= 0.5 * math.pi + half + CELL_ANGLE_MARGIN


@njit(**LEAF)
def _cell_may_hold(px, py, s, lx, ly, rx, ry, disk, r):
    """Whether a corner in the cell of disk ``(cx, cy, radius)`` may take a tangent leaving the
    disc at P (centre) in sense s with its first end in the corner's cone: the travel
    direction u of such a tangent has ``u . (lx, ly) >= 0`` and ``u . (rx, ry) >= 0`` (the cone's
    two half-planes, turned a quarter by the sense), and u is the direction to the corner (an
    outer tangent) or that turned by s asin(2 r / dist) (an inner one). The cell's directions
    from P span ``asin(radius / dist)`` either side of its centre's; the inner tangents widen
    that by their largest turn on one side. A necessary test: a cell that passes may still
    hold nothing."""
    bx, by, rad = disk[0] - px, disk[1] - py, disk[2]
    d = norm(bx, by)
    if d <= rad:
        return True
    half = math.asin(rad / d)
    near = d - rad
    turn = 0.5 * math.pi if near <= 2.0 * r else math.asin(2.0 * r / near)
    mid = math.atan2(by, bx) + 0.5 * s * turn  # the widened arc of u: [dir - half, dir + half + s turn]
    half += 0.5 * turn
    return _within(math.atan2(ly, lx), mid, half) and _within(math.atan2(ry, rx), mid, half)


@njit(**LEAF)
def _tangents_from(vf, vi, n, px, py, from_disc, from_sense, discs, gx, gy, corner_cells, bound):
    """Write the vertices leaving the start (``from_disc == START_END``, P the start) or disc
    ``from_disc`` in sense ``from_sense`` (P its centre): to every disc in both senses and to
    the goal, those whose ends lie in their corners' cones (``_tangents_to``). From a disc,
    the corners come by cells (``corner_cells = (c_start, c_items, c_disk)``: CSR, and each
    cell's enclosing disk), and a cell that cannot hold a tangent leaving the disc's cone is passed over
    (``_cell_may_hold``); ``bound`` (``planning.exact.tangent_bound``, filled for this disc and
    sense) drops tangents certainly blocked. Returns the new vertex count."""
    centres, arriving, leaving, r = discs
    c_start, c_items, c_disk = corner_cells
    n_c = centres.shape[0]
    s = float(from_sense)
    if from_disc < 0:
        for k in range(n_c + 1):
            n = _tangents_to(vf, vi, n, px, py, from_disc, s, k, discs, gx, gy, bound)
        return n
    ax, ay = arriving[from_disc, 0], arriving[from_disc, 1]
    bx, by = leaving[from_disc, 0], leaving[from_disc, 1]
    # u . rot(a, s 90 deg) >= 0 and u . (-rot(b, s 90 deg)) >= 0: the cone of the first end, for u
    lx, ly = -s * ay, s * ax
    rx, ry = s * by, -s * bx
    for q in range(c_disk.shape[0]):
        if not _cell_may_hold(px, py, s, lx, ly, rx, ry, c_disk[q], r):
            continue
        for j in range(c_start[q], c_start[q + 1]):
            k = c_items[j]
            if k != from_disc:
                n = _tangents_to(vf, vi, n, px, py, from_disc, s, k, discs, gx, gy, bound)
    return _tangents_to(vf, vi, n, px, py, from_disc, s, n_c, discs, gx, gy, bound)


@njit(cache=True)
def _grown_vertices(vf, vi, seg, g, prev, heap, key, slot, root, need):
    """The vertex arrays copied into arrays of at least ``need`` rows (twice as long at least)."""
    n = vf.shape[0]
    m = max(2 * n, need)
    vf2, vi2 = np.empty((m, vf.shape[1])), np.empty((m, vi.shape[1]), np.int64)
    seg2, g2, prev2 = np.zeros(m, np.int8), np.full(m, np.inf), np.full(m, NONE, np.int64)
    heap2, key2 = np.empty(m, np.int64), np.full(m, np.inf)
    slot2, root2 = np.full(m, NONE, np.int64), np.full(m, NONE, np.int64)
    vf2[:n], vi2[:n], seg2[:n], g2[:n], prev2[:n] = vf, vi, seg, g, prev
    heap2[:n], key2[:n], slot2[:n], root2[:n] = heap, key, slot, root
    return vf2, vi2, seg2, g2, prev2, heap2, key2, slot2, root2


@njit(cache=True)
def tangent_search(discs, corner_cells, sx, sy, gx, gy, segs, sides, edge_items, blocks, floor_d, shadows):
    """The shortest path from S to G that keeps ``floor_d`` from every side, over the tangents
    and arcs of the rho-discs at ``centres``.

    Parameters
    ----------
    discs : Discs
        The convex corners (m), each a disc of radius rho, with their cones.
    corner_cells : tuple of ndarray
        ``(c_start, c_items, c_disk)``: the corners by cells (``planning.exact.method.corner_cells``):
        cell q holds the corners ``c_items[c_start[q]:c_start[q + 1]]`` within the disk
        ``c_disk[q] = (cx, cy, radius)``.
    sx, sy, gx, gy : float
        Start and goal (m).
    segs : ndarray, shape (S, 4)
        Obstacle and boundary sides, rows ``x1, y1, x2, y2`` (m).
    sides : CellIndex
        The side grid, covering every disc, and its side lists
        (``planning.interest_points.graph.side_index``): what an arc is tested against.
    edge_items : CellIndex
        What eq. (9) walks for a segment, in the same grid: sides, and the leaf blocks of
        many-sided rings as items ``S + k`` (``planning.interest_points.graph.edge_sources``; the side lists
        themselves when there are no such rings).
    blocks : tuple of ndarray
        ``(b_sides, b_disk)``: the leaf blocks' sides and disks
        (``planning.interest_points.graph.RingGroups``; ``NO_BLOCKS`` when none).
    floor_d : float
        The clearance floor (m), ``planning.tolerance.clearance_floor(rho)``.
    shadows : Shadows
        The large obstacles' convex shadows (``planning.search.shadows``) for the heuristic.

    Returns
    -------
    length : float
        The shortest path's length (m), inf when none.
    path : ndarray of int
        Its vertices (tangent segments), start to goal (empty when none).
    vf, vi : ndarray
        The vertices' fields (``F_*`` and ``I_*`` columns).
    stats : ndarray of int
        Vertices made, vertices closed, segments tested, arcs tested, ways queued.
    """
    centres, arriving, leaving, r = discs
    n_c = centres.shape[0]
    cap = max(4 * n_c + 64, 256)
    vf, vi = np.empty((cap, 9)), np.empty((cap, 4), np.int64)
    seg, g, prev = np.zeros(cap, np.int8), np.full(cap, np.inf), np.full(cap, NONE, np.int64)  # g finite: closed
    heap, key = np.empty(cap, np.int64), np.full(cap, np.inf)
    slot, root = np.full(cap, NONE, np.int64), np.full(cap, NONE, np.int64)
    table_first = np.full(2 * n_c, NONE, np.int64)  # the vertices leaving (disc, sense), made once
    table_end = np.full(2 * n_c, NONE, np.int64)
    w_cap = max(8 * n_c + 64, 256)
    way_via, way_g = np.empty(w_cap, np.int64), np.empty(w_cap)  # a vertex's ways in order of g: they
    # share its heuristic, which may still grow (below)
    child, sibling = np.empty(w_cap, np.int64), np.empty(w_cap, np.int64)
    stamp = np.zeros(segs.shape[0] + blocks[0].shape[0], np.int64)  # one mark per side and block
    scratch = np.empty(segs.shape[0], np.int64)  # the sides near an arc or a disc
    stamp_id = 0
    n_ways, free, size = 0, NONE, 0
    n_closed = tested = arcs = queued = 0
    bound = np.full(TANGENT_BINS, np.inf)  # the visibility bound of the disc whose tangents are made
    f_bound = floor_d * (1.0 - BOUND_RTOL)
    n = _tangents_from(vf, vi, 0, sx, sy, START_END, 1, discs, gx, gy, corner_cells, bound)
    for x in range(n):  # the start's tangents, each a way from the start
        way_via[n_ways], way_g[n_ways] = START_END, vf[x, F_LEN]
        add_way(root, way_g, way_via, child, sibling, x, n_ways)
        size = queue_vertex(heap, key, slot, size, x, way_g[n_ways] + vf[x, F_H])
        n_ways += 1
    queued = n_ways
    found = NONE
    while size > 0:
        x, size = pop_vertex(heap, key, slot, size)
        if vf[x, F_H_FINAL] == 0.0:  # the heuristic, made final only now: the way round the shadows
            vf[x, F_H_FINAL] = 1.0
            h = shadow_distance(vf[x, F_AX], vf[x, F_AY], gx, gy, shadows)
            if h > vf[x, F_H]:  # farther than the straight line said: back in the queue at its true key
                vf[x, F_H] = h
                size = queue_vertex(heap, key, slot, size, x, way_g[root[x]] + h)
                continue
        w, next_g = take_best_way(root, way_g, way_via, child, sibling, x)
        next_f = next_g + vf[x, F_H]
        via = way_via[w]
        sibling[w], free = free, w
        if seg[x] == SEG_UNTESTED:
            stamp_id += 1
            tested += 1
            seg[x] = (
                SEG_BLOCKED
                if edge_blocked(
                    vf[x, F_DX],
                    vf[x, F_DY],
                    vf[x, F_AX],
                    vf[x, F_AY],
                    segs,
                    edge_items,
                    blocks,
                    floor_d,
                    stamp,
                    stamp_id,
                )
                else SEG_CLEAR
            )
        if seg[x] == SEG_BLOCKED:  # every way into x runs along this segment
            free = release_ways(root, child, sibling, x, free)
            continue
        if via != START_END:
            c = vi[x, I_FROM]
            sense = float(vi[x, I_FROM_SENSE])
            a0 = vf[via, F_ARR]
            sweep = arc_sweep(a0, vf[x, F_DEP], sense)
            stamp_id += 1
            arcs += 1
            arc = (centres[c, 0], centres[c, 1], r, a0, sweep, sense)
            if sweep > 0.0 and arc_blocked(arc, segs, sides, floor_d, stamp, stamp_id, scratch):
                if next_f < np.inf:
                    size = queue_vertex(heap, key, slot, size, x, next_f)
                continue
        g[x] = way_g[w]
        prev[x] = via
        n_closed += 1
        free = release_ways(root, child, sibling, x, free)
        if vi[x, I_TO] == GOAL_END:
            found = x
            break
        disc, t_sense = vi[x, I_TO], vi[x, I_TO_SENSE]
        t = 2 * disc + (0 if t_sense > 0 else 1)
        if table_first[t] == NONE:  # the tangents leaving this disc in this sense, made once
            if n + n_c + 1 > vf.shape[0]:
                vf, vi, seg, g, prev, heap, key, slot, root = _grown_vertices(
                    vf, vi, seg, g, prev, heap, key, slot, root, n + n_c + 1
                )
            table_first[t] = n
            if arriving[disc, 0] * leaving[disc, 0] + arriving[disc, 1] * leaving[disc, 1] < NARROW_CONE_COS:
                stamp_id += 1
                tangent_bound(
                    centres[disc, 0],
                    centres[disc, 1],
                    float(t_sense),
                    r,
                    f_bound,
                    segs,
                    sides,
                    stamp,
                    stamp_id,
                    scratch,
                    bound,
                )
            else:  # a corner that turns by less than NARROW_CONE_DEG: a few tangents leave its cone
                bound[:] = np.inf
            n = _tangents_from(
                vf, vi, n, centres[disc, 0], centres[disc, 1], disc, t_sense, discs, gx, gy, corner_cells, bound
            )
            table_end[t] = n
        first, last = table_first[t], table_end[t]
        if n_ways + (last - first) > way_via.shape[0]:
            way_via, way_g, _, child, sibling = grown_ways(
                way_via, way_g, way_g, child, sibling, n_ways + (last - first)
            )
        a0 = vf[x, F_ARR]
        sense = float(t_sense)
        for y in range(first, last):
            if g[y] < np.inf or seg[y] == SEG_BLOCKED:  # closed, or its segment blocked
                continue
            sweep = arc_sweep(a0, vf[y, F_DEP], sense)
            if sweep > math.pi:  # behind: a way round would leave the corner's cone
                continue
            gy_ = g[x] + r * sweep + vf[y, F_LEN]
            if free != NONE:
                wy, free = free, sibling[free]
            else:
                wy = n_ways
                n_ways += 1
            way_via[wy], way_g[wy] = x, gy_
            add_way(root, way_g, way_via, child, sibling, y, wy)
            size = queue_vertex(heap, key, slot, size, y, gy_ + vf[y, F_H])
            queued += 1
    stats = np.array([n, n_closed, tested, arcs, queued], np.int64)
    if found == NONE:
        return np.inf, np.zeros(0, np.int64), vf[:n], vi[:n], stats
    count = 0
    x = found
    while x != START_END:
        count += 1
        x = prev[x]
    path = np.empty(count, np.int64)
    x = found
    for k in range(count - 1, -1, -1):
        path[k] = x
        x = prev[x]
    return g[found], path, vf[:n], vi[:n], stats
