"""Dijkstra (theorem 2) or A* over the interest-point graph, with lazy edge evaluation.

The graph of section IV-B has up to ``V (V - 1) / 2`` edges; building it whole costs a
distance test per edge and side. Here no edge is tested before it could be the best way on:

1. expanding U, every vertex P not yet closed that the visibility bound
   (``planning.search.visibility_bound``) does not prove hidden is queued as the path to U plus the
   untested edge UP, at ``g(U) + |UP| / v`` (plus the A* heuristic, which is consistent);
2. when such an entry comes first out of the queue, the exact test of eq. (9)
   (``planning.interest_points.admissible_edges.edge_blocked``) decides: blocked, it is dropped (P may still
   be reached by another entry); clear, P is closed with that path and expanded.

Entries come out in order of cost, so the first clear entry for P is P's shortest path, as in
Dijkstra on the full graph; the tests check the length against a brute-force graph on
hypothesis-generated worlds.

A vertex on a dense ring is seen by some 150 closed vertices and closed by its fourth way or
so: the rest were made, queued and released for nothing (a circle of 5000 sides: 876 000 ways
for 20 000 tests). So a vertex that holds ``WAY_CAP`` ways drops any new one no better than all
of them, remembering only the best such that the bound does not rule out (its direction is
computed only then). When that dropped way would come first (its time at most that of the best
way held), the vertex is given every way again (``_regenerate``): one from each closed vertex
its own bound does not rule out, less those found blocked. The set of admissible ways it sees
is then the same as with none dropped, so the first clear one is the same shortest time (the
tests force it with a cap of 1). On 1000 random rectangles this tests 2759 edges where testing
every improving edge at expansion tested 47048 (``uavplan bench plan --json`` records the counts).
Weights are travel times ``d / v`` (eq. 10).

With an upper bound on the path's time (``SearchSettings.budget_ratio``), a vertex U being
expanded wants only the points P with ``g(U) + (|UP| + |PB|) / v`` within it: an ellipse
round U and B, which starts the visibility bound (``visibility_bound.budget_bins``), so the
sweep stops at it and what lies beyond is never queued. Every vertex of a path within the
budget lies inside the ellipse of each vertex before it, so such a path is found as before,
and the first found is the shortest; none found says only that none is that short (the
planner then searches again without, ``planning.interest_points.planner.BUDGET_RATIO``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF
from uavplan.planning.geometry.angles import FAST_ATAN2_ERROR, fast_atan2
from uavplan.planning.geometry.segment_distance import norm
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
from uavplan.planning.search.visibility_bound import (
    FINE,
    LEAF_CHAIN,
    SWEEP_STACK,
    Occupancy,
    SweepScratch,
    cell_hidden,
    effective_bound,
    occupancy,
    visibility_bounds,
)


class SearchSettings(NamedTuple):
    """The search's scalars, one kernel argument: ``floor_d``, the clearance floor (m,
    ``planning.tolerance.clearance_floor(rho)``: eq. (9) holds at distances >= it);
    ``r_bound``, the visibility bound's radius (m, ``planning.tolerance.bound_radius``);
    ``inv_speed``, 1 / speed (s/m: costs are travel times); ``use_heuristic``, A* (time to B
    round the shadows) or Dijkstra; ``prune``, skip candidates the visibility bound rules out
    (same result, less work); ``n_bins``, the bound's direction bins; ``way_cap``, the ways a
    vertex keeps before it drops those no better than all it holds (``WAY_CAP``);
    ``budget_ratio``, an upper bound on the path's time as a multiple of the start's lower bound
    (its heuristic, or the straight line under Dijkstra): with pruning, a vertex looks only
    within the ellipse of points that could still be on such a path (``visibility_bound.
    budget_bins``), so a path found is the shortest, and none found says only that none is that
    short (inf: no budget)."""

    floor_d: float
    r_bound: float
    inv_speed: float
    use_heuristic: bool
    prune: bool
    n_bins: int
    way_cap: int
    budget_ratio: float = math.inf


START, GOAL = 0, 1  # vertex indices of the root A and the sink B
WAY_CAP = 8  # ways a vertex holds before it drops those no better than all of them (see lazy_search)


@njit(**LEAF)
def _heuristic(pts, v, gx, gy, shadows, inv_speed, h):
    """A*'s heuristic of vertex v (s), the way round ``shadows`` to (gx, gy), stored in ``h[v]``
    (kept when already there)."""
    if h[v] < 0.0:
        h[v] = shadow_distance(pts[v, 0], pts[v, 1], gx, gy, shadows) * inv_speed
    return h[v]


@njit(cache=True)
def _live_lists(pts, sv_start, sv_items):
    """The open vertices by sub-cell, to be scanned without the closed ones: sub-cell c's open
    vertices are ``live[sv_start[c]:live_end[c]]``, its closed ones the rest up to
    ``sv_start[c + 1]`` (their coordinates ``live_x``, ``live_y`` alongside, so a scan reads
    memory in order); ``pos[v]`` is v's place, ``part[v]`` its sub-cell."""
    n = pts.shape[0]
    live = sv_items.copy()
    live_end = sv_start[1:].copy()
    pos, part = np.empty(n, np.int64), np.empty(n, np.int64)
    live_x, live_y = np.empty(live.shape[0]), np.empty(live.shape[0])
    for c in range(sv_start.shape[0] - 1):
        for j in range(sv_start[c], sv_start[c + 1]):
            v = live[j]
            part[v], pos[v] = c, j
            live_x[j], live_y[j] = pts[v, 0], pts[v, 1]
    return live, live_end, pos, part, live_x, live_y


@njit(**LEAF, inline="always")
def _ruled_out(bound, dx, dy, d, per_rad, edge_subs):
    """Whether the visibility bound rules out a vertex at (dx, dy), d away (m): d beyond the
    bound of its direction (``effective_bound``, ``per_rad`` sub-bins a radian, ``edge_subs``
    the direction's error in sub-bins)."""
    return d > effective_bound(bound, (fast_atan2(dy, dx) + math.pi) * per_rad, edge_subs)


@njit(**LEAF)
def _close_live(u, live, live_end, pos, part, live_x, live_y):
    """Take the closed vertex u out of its sub-cell's open list: swapped with the list's last,
    which then ends before it."""
    c = part[u]
    last = live_end[c] - 1
    here = pos[u]
    w = live[last]
    ux, uy = live_x[here], live_y[here]
    live[here], pos[w], live_x[here], live_y[here] = w, here, live_x[last], live_y[last]
    live[last], pos[u], live_x[last], live_y[last] = u, last, ux, uy
    live_end[c] = last


@njit(**LEAF)
def _cells_seen(ux, uy, prune, world, sources, occupied, r_bound, bound, scratch, seen_id, budget):
    """The cells a vertex at (ux, uy) may see, in ``scratch.visible`` (their number returned),
    and its bound in ``bound`` (``visibility_bounds``, within the ``budget`` ellipse); every
    cell, unbounded, without pruning."""
    if prune:
        return visibility_bounds(ux, uy, world, sources, occupied, r_bound, bound, scratch, seen_id, budget)
    _, _, _, nx, ny = sources.geometry
    visible = scratch.visible
    for k in range(nx * ny):
        visible[k] = k
    return nx * ny


@njit(cache=True)
def _grown_list(via, nxt):
    """The blocked-via list's arrays copied into twice their length."""
    m = 2 * via.shape[0]
    via2, next2 = np.empty(m, np.int64), np.empty(m, np.int64)
    via2[: via.shape[0]], next2[: nxt.shape[0]] = via, nxt
    return via2, next2


@njit(**LEAF)
def _regenerate(u, pts, costs, lists, cells, grid, sight, mark, mark_id, ways, n_ways, free):
    """Give u a way from every closed vertex the bound (seen from u: ``sight = (bound, per_rad,
    edge_subs, prune)``, the cells it may see ``cells``) does not rule out, except those marked
    ``mark_id`` (tested and blocked): what u would hold had no way been dropped (``WAY_CAP``).
    ``costs = (g, h, inv_speed)``, ``lists = (live, live_x, live_y, live_end, sv_start)`` (the
    sub-cells' open and closed vertices, ``_live_lists``), ``grid = (x0, y0, sub, nx, f)`` (the
    sub-cell grid), ``ways = (root, way_via, way_g, way_f, child, sibling)`` (the ways' pairing
    heaps, ``planning.search.search_queue``). Returns ``(n_ways, free)``; the room is made by the
    caller."""
    g, h, inv_speed = costs
    live, live_x, live_y, live_end, sv_start = lists
    x0, y0, sub, nx, f = grid
    bound, per_rad, edge_subs, prune = sight
    root, way_via, way_g, way_f, child, sibling = ways
    ux, uy = pts[u, 0], pts[u, 1]
    for c in range(cells.shape[0]):
        k = cells[c]
        ix, iy = (k % nx) * f, (k // nx) * f
        for q in range(f * f):
            sc = k * f * f + q
            first, last = live_end[sc], sv_start[sc + 1]  # the sub-cell's closed vertices
            if first == last:
                continue
            if prune and cell_hidden(ux, uy, ix + q % f, iy + q // f, x0, y0, sub, bound):
                continue
            for j in range(first, last):
                x = live[j]
                if mark[x] == mark_id:
                    continue
                dx, dy = live_x[j] - ux, live_y[j] - uy
                d = norm(dx, dy)
                if prune and _ruled_out(bound, dx, dy, d, per_rad, edge_subs):
                    continue
                if free != NONE:
                    w, free = free, sibling[free]
                else:
                    w = n_ways
                    n_ways += 1
                gw = g[x] + d * inv_speed
                way_via[w], way_g[w], way_f[w] = x, gw, gw + h[u]
                add_way(root, way_f, way_via, child, sibling, u, w)
    return n_ways, free


@njit(cache=True)
def lazy_search(pts, segs, edge_sides, blocks, sources, v_start, vertex_parts, world, shadows, settings):
    """Shortest travel times from A (vertex 0); stops when B (vertex 1) is settled.

    Returns ``(g, prev, expansions, edges_tested, edges_pruned)``: ``g`` the travel time (s)
    of each settled vertex (``inf`` if not settled), ``prev`` its predecessor.

    Parameters
    ----------
    pts : ndarray, shape (V, 2)
        The vertices (m): A first, B second.
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    edge_sides : CellIndex
        The grid and what eq. (9) tests, by cell (``planning.geometry.spatial_grid``): a side
        ``s < S`` or a ring's leaf block ``s - S``
        (``planning.interest_points.graph.InterestGraph.edge_sides``).
    blocks : tuple of ndarray
        ``(b_sides, b_disk)``: the many-sided rings' blocks (``planning.interest_points.graph.RingGroups``):
        block k holds sides ``b_sides[k, 0] .. b_sides[k, 1] - 1`` within the disk
        ``b_disk[k] = (cx, cy, radius)`` (m), tested by eq. (9) only when the disk comes near.
    sources : CellIndex
        The visibility bound's sources in the same grid (``planning.interest_points.graph.
        InterestGraph.sources``: a side ``s`` of ``world.segs`` or the leaf block
        ``s - len(world.segs)``).
    v_start : ndarray of int
        The vertex index's CSR offsets in the same grid (the sweep passes over empty cells).
    vertex_parts : SubCellIndex
        The vertices by sub-cell (``planning.geometry.spatial_grid.SubCellIndex``): cell ``k``'s
        ``f x f`` sub-cells are ``k * f * f`` on, each tested against the bound on its own.
    world : SweptSides
        What the bound sweeps (``planning.search.visibility_bound``): the map's sides then its
        many-sided rings with narrow pockets bridged (``planning.interest_points.graph.BoundWorld``),
        how much thinner each capsule is, the convex groups and the bridged rings' block tree.
    shadows : Shadows
        The large obstacles' convex shadows (``planning.search.shadows``): A*'s heuristic is
        the way round them to B (``shadow_distance``), not only the straight line.
    settings : SearchSettings
        The clearance floor and bound radius (m), 1 / speed (s/m), A* or Dijkstra, pruning,
        the bound's bins and the ways a vertex keeps.

    Returns
    -------
    g : ndarray, shape (V,)
        Travel time from A (s; inf: unreached).
    prev : ndarray of int
        Each vertex's predecessor (-1: none).
    expansions, edges_tested, edges_pruned : int
        The work done.
    """
    floor_d, r_bound, inv_speed, use_heuristic, prune, n_bins, way_cap, budget_ratio = settings
    x0, y0, cell, nx, ny = edge_sides.geometry
    f, sv_start, sv_items = vertex_parts.f, vertex_parts.start, vertex_parts.items
    n = pts.shape[0]
    g = np.full(n, np.inf)
    prev = np.full(n, -1, np.int64)
    h = np.full(n, -1.0)  # A*'s heuristic, computed when a vertex is first queued (-1: not yet)
    if not use_heuristic:
        h[:] = 0.0
    gx, gy = pts[GOAL, 0], pts[GOAL, 1]
    h[START] = _heuristic(pts, START, gx, gy, shadows, inv_speed, h)
    # the budget (s): no path found may take longer; a vertex's own reach is what it leaves (m)
    floor_s = h[START] if use_heuristic else norm(gx - pts[START, 0], gy - pts[START, 1]) * inv_speed
    budget_s = budget_ratio * floor_s if math.isfinite(budget_ratio) else math.inf
    stamp = np.zeros(segs.shape[0] + blocks[0].shape[0], np.int64)  # one per side and block (eq. 9's walk)
    seen = np.zeros(world.segs.shape[0], np.int64)
    g_seen = np.zeros(max(world.g_start.shape[0] - 1, 1), np.int64)
    b_seen = np.zeros(max(world.b_sides.shape[0], 1), np.int64)
    bound = np.empty(n_bins * (1 + FINE))
    visible = np.empty(nx * ny, np.int64)
    stack, chain = np.empty(SWEEP_STACK, np.int64), np.empty(LEAF_CHAIN, np.int64)
    scratch = SweepScratch(seen, g_seen, b_seen, visible, stack, chain)
    rows, cols = occupancy(sources.start, v_start, nx, ny)
    occupied = Occupancy(v_start, rows, cols)
    per_rad = n_bins * FINE / (2.0 * math.pi)  # sub-bins per radian (a multiply per candidate, not a division)
    edge_subs = FAST_ATAN2_ERROR * per_rad  # a direction this near a sub-bin's edge may lie in the next one
    sub = cell / f
    g[START] = 0.0
    # the queue (planning.search.search_queue): a vertex at most once in the heap, keyed by its best
    # untested way; the ways (from which closed vertex, at what time) in a pairing heap per vertex
    heap, key, slot = np.empty(n, np.int64), np.full(n, np.inf), np.full(n, NONE, np.int64)
    root = np.full(n, NONE, np.int64)
    cap = max(4 * n, 16)  # grown when an expansion could overflow it
    way_via, way_g, way_f = np.empty(cap, np.int64), np.empty(cap), np.empty(cap)
    child, sibling = np.empty(cap, np.int64), np.empty(cap, np.int64)
    n_ways, free, size = 0, NONE, 0
    expansions = tested = pruned = 0
    stamp_id = 0
    sweeps = 0  # visibility_bounds calls: each marks with its own id
    live, live_end, pos, part, live_x, live_y = _live_lists(pts, sv_start, sv_items)
    # ways a vertex drops once it holds way_cap (no better than all it holds): how many it was
    # given, the worst of them, the best dropped (inf: none), and whether it was regenerated
    n_held, worst_held, best_dropped = np.zeros(n, np.int64), np.full(n, -np.inf), np.full(n, np.inf)
    regenerated = np.zeros(n, np.bool_)
    blocked_head = np.full(n, NONE, np.int64)  # per vertex, a list of the vias found blocked
    blocked_via, blocked_next = np.empty(max(n, 16), np.int64), np.empty(max(n, 16), np.int64)
    mark = np.zeros(n, np.int64)
    u = START  # expanded first, with no way to test
    while True:
        if expansions > 0:  # the next way to test: the best of the vertex that comes first
            if size == 0:
                break
            u, size = pop_vertex(heap, key, slot, size)
            if best_dropped[u] < np.inf and (root[u] == NONE or way_g[root[u]] >= best_dropped[u]):
                # a dropped way comes first: give u every way again, less those found blocked
                free = release_ways(root, child, sibling, u, free)
                if n_ways + n > way_via.shape[0]:
                    way_via, way_g, way_f, child, sibling = grown_ways(
                        way_via, way_g, way_f, child, sibling, n_ways + n
                    )
                sweeps += 1
                b = blocked_head[u]
                while b != NONE:
                    mark[blocked_via[b]] = sweeps
                    b = blocked_next[b]
                n_cells = _cells_seen(  # no budget: a way into u is worth what its far end's time makes it
                    pts[u, 0],
                    pts[u, 1],
                    prune,
                    world,
                    sources,
                    occupied,
                    r_bound,
                    bound,
                    scratch,
                    sweeps,
                    (gx, gy, math.inf),
                )
                n_ways, free = _regenerate(
                    u,
                    pts,
                    (g, h, inv_speed),
                    (live, live_x, live_y, live_end, sv_start),
                    visible[:n_cells],
                    (x0, y0, sub, nx, f),
                    (bound, per_rad, edge_subs, prune),
                    mark,
                    sweeps,
                    (root, way_via, way_g, way_f, child, sibling),
                    n_ways,
                    free,
                )
                best_dropped[u] = np.inf
                regenerated[u] = True
                if root[u] != NONE:
                    size = queue_vertex(heap, key, slot, size, u, way_f[root[u]])
                continue
            w, next_f = take_best_way(root, way_f, way_via, child, sibling, u)
            if w == NONE:  # cannot happen: a vertex in the heap holds a way, or a dropped one (above)
                continue
            via = way_via[w]
            sibling[w], free = free, w
            stamp_id += 1
            tested += 1
            if edge_blocked(
                pts[via, 0], pts[via, 1], pts[u, 0], pts[u, 1], segs, edge_sides, blocks, floor_d, stamp, stamp_id
            ):
                if tested > blocked_via.shape[0]:
                    blocked_via, blocked_next = _grown_list(blocked_via, blocked_next)
                blocked_via[tested - 1], blocked_next[tested - 1] = via, blocked_head[u]
                blocked_head[u] = tested - 1
                next_f = min(next_f, best_dropped[u] + h[u])
                if next_f < np.inf:
                    size = queue_vertex(heap, key, slot, size, u, next_f)
                continue
            g[u] = way_g[w]
            prev[u] = via
            free = release_ways(root, child, sibling, u, free)
        _close_live(u, live, live_end, pos, part, live_x, live_y)
        expansions += 1
        if u == GOAL:
            break
        ux, uy = pts[u, 0], pts[u, 1]
        if n_ways + n > way_via.shape[0]:  # room for a way to every vertex (outside the scan: the
            # arrays are not reassigned in its loops, which would cost reference counts there)
            way_via, way_g, way_f, child, sibling = grown_ways(way_via, way_g, way_f, child, sibling, n_ways + n)
        sweeps += 1
        reach = (budget_s - g[u]) / inv_speed if math.isfinite(budget_s) else math.inf
        n_cells = _cells_seen(ux, uy, prune, world, sources, occupied, r_bound, bound, scratch, sweeps, (gx, gy, reach))
        for c in range(n_cells):
            k = visible[c]
            ix, iy = (k % nx) * f, (k // nx) * f  # the cell's first sub-cell, in sub-cells
            for q in range(f * f):
                first, last = sv_start[k * f * f + q], live_end[k * f * f + q]
                if first == last:
                    continue
                if prune and cell_hidden(ux, uy, ix + q % f, iy + q // f, x0, y0, sub, bound):
                    continue
                for j in range(first, last):
                    dx, dy = live_x[j] - ux, live_y[j] - uy
                    d = norm(dx, dy)
                    gv = g[u] + d * inv_speed
                    v = live[j]
                    if n_held[v] >= way_cap and gv >= worst_held[v] and not regenerated[v]:
                        # no better than every way v holds: dropped, only the best such remembered
                        # (the bound is asked only then), so that v comes out no later than it
                        if gv < best_dropped[v] and not (prune and _ruled_out(bound, dx, dy, d, per_rad, edge_subs)):
                            best_dropped[v] = gv
                            size = queue_vertex(heap, key, slot, size, v, gv + h[v])
                        continue
                    if prune and _ruled_out(bound, dx, dy, d, per_rad, edge_subs):
                        pruned += 1
                        continue
                    hv = h[v] if h[v] >= 0.0 else _heuristic(pts, v, gx, gy, shadows, inv_speed, h)
                    n_held[v] += 1
                    worst_held[v] = max(worst_held[v], gv)
                    if free != NONE:
                        w, free = free, sibling[free]
                    else:  # room made before the scan
                        w = n_ways
                        n_ways += 1
                    way_via[w], way_g[w], way_f[w] = u, gv, gv + hv
                    add_way(root, way_f, way_via, child, sibling, v, w)
                    size = queue_vertex(heap, key, slot, size, v, gv + hv)
    return g, prev, expansions, tested, pruned


def path_indices(prev: np.ndarray, goal: int = GOAL) -> list[int]:
    """Vertex indices from A to ``goal`` following ``prev`` (empty if unreached).

    Parameters
    ----------
    prev : ndarray of int
        Each vertex's predecessor (-1: none).
    goal : int
        The vertex to reach.

    Returns
    -------
    list of int
        From A (vertex 0) to ``goal``; empty when it was not reached.
    """
    if goal != START and prev[goal] < 0:
        return []
    out = [goal]
    while out[-1] != START:
        out.append(int(prev[out[-1]]))
    return out[::-1]
