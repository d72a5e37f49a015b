"""A sound bound on how far a vertex can see, per direction, to skip hopeless candidate edges.

From the vertex U being expanded, the obstacles nearby are swept ring of grid cells by ring.
An obstacle grown by r hides an angular cone from U: every ray strictly inside that cone comes
closer than r to one of the obstacle's sides before it has gone ``max |U corner| + r``.
Directions are split into bins; a bin lying wholly inside a cone keeps the smallest such
distance. A candidate P farther than its bin's distance has ``d(UP, side) < r`` for some side,
so the edge fails eq. (9) without an exact test.

- A convex obstacle of up to ``GROUP_CONE_MAX`` sides (a rectangle) counts as one cone: the set
  of points closer than r to it is the convex hull of its corner disks, and a ray from outside
  that enters it passes within r of a side (distance to the obstacle falls continuously from
  >= r to below r while outside). Seen from too close for a cone (half a turn or more), its
  sides count one by one.
- A many-sided ring (``planning.interest_points.graph.RingGroups``: a curved facade, a circle, the mission's
  blocked regions) is a tree of blocks of consecutive sides; the sweep takes the coarsest block
  far enough (``_add_leaf``) as one cone (``_add_block``: a connected chain crosses every ray
  between its end corners' directions, and the end disks widen that), a leaf as one cone too
  from anywhere outside its disk, side by side only from inside it. A vertex pays per block,
  not per side: what makes a many-sided polygon cheap to see past.
- A many-sided ring is swept with its narrow pockets bridged by lids (``planning.geometry.bridged_rings``:
  a lid is within half its length of two real corners, so it bounds like a side with a
  capsule that much thinner, ``shrink``): a star of spikes costs its tips, not its spikes.
- Any other side (small polygons' sides, a non-convex boundary) counts as its own capsule cone.
  A convex boundary bounds nothing (an edge between points rho inside it stays inside) and is
  left out.
- Every corner at distance d also hides its own disk's cone, ``asin(r / d)`` either side, no
  farther than d (``_apply_corner``): tighter than a cone's ``max |U corner| + r`` next to a
  long side or a large obstacle.

A bin that a cone covers only in part keeps ``FINE`` sub-bins of its own (``_apply_fine``),
which the search reads per candidate (``effective_bound``): a ring's tangent cuts through a bin
that holds visible candidates and blocked ones just past them, and a bin alone cannot tell
them apart (the sweep's cell and box tests read the bins only).

Each ring of cells is walked side by side, a side by halves (``_sweep_run``): a part whose box
lies wholly beyond the bounds of its directions is passed over without a look at its cells, and
empty cells are skipped.

Sound, not tight; r is set slightly below the clearance floor, so every bound is a certain
block, never a guess: most candidate edges of a large world are ruled out unseen (the counts,
``edges_pruned`` against ``edges_tested``, in docs/benchmarks.md, "Speed").
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF
from uavplan.planning.geometry.angles import FAST_ATAN2_ERROR, fast_atan2
from uavplan.planning.geometry.segment_distance import norm, point_segment_distance

N_BINS = 720  # half-degree bins
FINE = 4  # sub-bins per bin, kept only where a cone covers a bin in part (its edge: a ring's tangent)
SWEEP_STACK = 256  # _sweep_run's halves: depth log2(cells of a side) + 1
LEAF_CHAIN = 64  # a leaf's ancestors (a tree of BLOCK_SIDES ** 64 sides is deep enough)
BLOCK_SIDES = 8  # consecutive sides of a many-sided ring taken as one block (planning.interest_points.graph.RingGroups)
GROUP_CONE_MAX = 16  # a convex obstacle of more sides is bounded by its blocks, not one cone (its cost)
NO_BOUND = (
    -2
)  # the group of a side that bounds nothing (planning.interest_points.graph.ConvexGroups: a convex boundary)
RUN_SUB = 4  # a ring's side is halved (_sweep_run) down to this many cells, then taken cell by cell
FAR_BLOCK = 4.0  # a block of blocks counts as one cone from this many of its radii (plus r) away
_ANGLE_MARGIN = 4.0 * FAST_ATAN2_ERROR  # rad: a bin must be inside a cone by this much (cone edges are


# differences of fast_atan2 directions; rounding is far below)
class SweptSides(NamedTuple):
    """What the bound sweeps, one kernel argument (``planning.interest_points.graph.BoundWorld``):
    ``segs`` (S, 4), the map's sides then its many-sided rings with their narrow pockets
    bridged, rows ``x1, y1, x2, y2`` (m); ``shrink`` (S,), how much thinner each side's capsule
    is (m: half a lid's length, 0 for a real side); the convex obstacles (``ConvexGroups``):
    side ``s`` belongs to group ``group[s]`` (-1: none), whose sides are
    ``g_sides[g_start[k]:g_start[k + 1]]``; the block tree of the bridged rings
    (``BoundWorld.rings``): block k holds sides ``b_sides[k, 0] .. b_sides[k, 1] - 1`` within
    the disk ``b_disk[k] = (cx, cy, radius)`` (m), ``b_parent[k]`` its parent (-1: a root)."""

    segs: np.ndarray
    shrink: np.ndarray
    group: np.ndarray
    g_start: np.ndarray
    g_sides: np.ndarray
    b_sides: np.ndarray
    b_disk: np.ndarray
    b_parent: np.ndarray


class Occupancy(NamedTuple):
    """Which cells a sweep may pass over, one kernel argument: ``v_start``, the vertex index's
    CSR offsets (a cell with neither sources nor vertices holds nothing to see), and ``rows``,
    ``cols``, the occupied cells' prefix counts along x and y (``occupancy``: a run of empty
    cells is passed over at once)."""

    v_start: np.ndarray
    rows: np.ndarray
    cols: np.ndarray


class SweepScratch(NamedTuple):
    """What a sweep marks and fills, reused across calls, one kernel argument: ``seen``,
    ``g_seen``, ``b_seen``, one mark per side, group and block (a call's ``seen_id`` once
    counted); ``visible``, filled with the flat indices of the cells not hidden; ``stack`` and
    ``chain`` (``SWEEP_STACK`` and ``LEAF_CHAIN`` long), a ring run's halves and a leaf's
    ancestors."""

    seen: np.ndarray
    g_seen: np.ndarray
    b_seen: np.ndarray
    visible: np.ndarray
    stack: np.ndarray
    chain: np.ndarray


_GROW = 1e-9  # relative: a bound is pushed out (a capsule test widened) by this much against rounding
_BUDGET_COS = np.cos(np.maximum(np.arange(N_BINS // 2 + 1) - 2, 0) * (2.0 * math.pi / N_BINS))
"""The cosine of (j - 2) bins' angle (of no angle for j < 2): ``budget_bins``'s angle for a bin j
bins from the goal's."""


@njit(**LEAF)
def _wrap(a):
    if a > math.pi:
        return a - 2.0 * math.pi
    if a <= -math.pi:
        return a + 2.0 * math.pi
    return a


@njit(**LEAF)
def bin_of(b, n_bins):
    """Bin b wrapped into 0 .. n_bins - 1 (b may be any integer: angles wrap).

    Parameters
    ----------
    b : int
        A bin number.
    n_bins : int
        Bins in the full turn.

    Returns
    -------
    int
        ``b`` modulo ``n_bins``.
    """
    k = b % n_bins
    return k + n_bins if k < 0 else k


@njit(**LEAF, inline="always")
def _n_bins(bound):
    """How many direction bins the bound array holds (their sub-bins come after them all)."""
    return bound.shape[0] // (1 + FINE)


@njit(**LEAF)
def _bins_inside(lo, hi, width):
    """First and last (unwrapped) bins lying wholly inside the angle interval [lo, hi] (rad)."""
    b0 = int(math.ceil((lo + _ANGLE_MARGIN + math.pi) / width))
    b1 = int(math.floor((hi - _ANGLE_MARGIN + math.pi) / width)) - 1
    return b0, b1


@njit(**LEAF)
def _apply_cone(phi0, lo, hi, far, bound):
    """Lower the bound of every bin wholly inside ``phi0 + [lo, hi]`` to ``far``, and, in the
    bins it covers only in part, of every sub-bin wholly inside it (``FINE``)."""
    if hi - lo >= math.pi - 1e-6:
        return  # a half-plane or more: no cone
    n_bins = _n_bins(bound)
    q0, q1 = _bins_inside(phi0 + lo, phi0 + hi, 2.0 * math.pi / (n_bins * FINE))  # in sub-bins
    if q1 < q0:
        return
    b0, b1 = -((-q0) // FINE), (q1 + 1) // FINE - 1  # the bins whose every sub-bin is inside
    count = min(b1 - b0 + 1, n_bins)
    if count <= 0:  # no bin wholly inside: the sub-bins only
        _apply_fine(q0, q1, far, bound)
        return
    _apply_fine(q0, b0 * FINE - 1, far, bound)  # the part-covered bins at either end
    _apply_fine((b1 + 1) * FINE, q1, far, bound)
    first = bin_of(b0, n_bins)
    end = min(first + count, n_bins)
    for k in range(first, end):  # two plain runs (the second past the wrap): no modulo a bin
        bound[k] = min(bound[k], far)
    for k in range(count - (end - first)):
        bound[k] = min(bound[k], far)


@njit(**LEAF, inline="always")
def _apply_fine(q0, q1, far, bound):
    """Lower sub-bins ``q0 .. q1`` (unwrapped, at most a few) to ``far``, where that is below
    their bin's bound (the one ``effective_bound`` reads otherwise)."""
    n_bins = _n_bins(bound)
    for q in range(q0, min(q1, q0 + 2 * FINE) + 1):
        b = q // FINE
        k = bin_of(b, n_bins)
        if far < bound[k]:
            i = n_bins + k * FINE + q - b * FINE
            bound[i] = min(bound[i], far)


@njit(**LEAF)
def effective_bound(bound, x, edge):
    """The bound (m) of a direction at ``x`` sub-bins from the first bin's start (a
    ``fast_atan2`` direction): its sub-bin's (the smaller of its bin's and its own), or the
    larger of two where it lies within ``edge`` sub-bins of their common edge (the direction's
    error could put it in either).

    Parameters
    ----------
    bound : ndarray, shape (n_bins * (1 + FINE),)
        The bounds (``visibility_bounds``).
    x : float
        The direction, in sub-bins from -pi.
    edge : float
        The direction's error, in sub-bins.

    Returns
    -------
    float
        The distance beyond which the direction is blocked (m).
    """
    n_sub = _n_bins(bound) * FINE
    q = min(int(x), n_sub - 1)
    limit = _sub_bound(bound, q)
    if x - q < edge:
        limit = max(limit, _sub_bound(bound, q - 1 if q > 0 else n_sub - 1))
    elif q + 1 - x < edge:
        limit = max(limit, _sub_bound(bound, q + 1 if q + 1 < n_sub else 0))
    return limit


@njit(**LEAF)
def _sub_bound(bound, q):
    """Sub-bin q's bound (0 <= q < n_bins * FINE): the smaller of its bin's and its own."""
    return min(bound[q // FINE], bound[_n_bins(bound) + q])


@njit(**LEAF)
def _covered_by_ends(lo, hi, a_1, delta, a_2, n_bins):
    """Whether every bin wholly inside ``[lo, hi]``, the hull of the end disks' cones
    ``[-a_1, a_1]`` and ``delta + [-a_2, a_2]`` (rad, relative), is wholly inside one of them:
    one holds the other, or they overlap by a bin and the margins."""
    if (lo == -a_1 and hi == a_1) or (lo == delta - a_2 and hi == delta + a_2):
        return True
    overlap = min(a_1, delta + a_2) - max(-a_1, delta - a_2)
    return overlap >= 2.0 * math.pi / n_bins + 4.0 * _ANGLE_MARGIN


@njit(**LEAF)
def _add_side(ux, uy, s, segs, r, bound, first_corner, last_corner):
    """The cone of one side's capsule (the hull of its two end disks), its end disks' cones and
    the span of the side itself. ``first_corner`` (``last_corner``) False leaves out the first
    (last) end's disk: the side before (after) it in a chain counts that corner.

    Where the two disks' cones overlap by a bin or more, every bin inside the capsule's cone is
    inside one of theirs, whose bounds (the corners' distances) are lower: the capsule's cone
    adds nothing then and is not applied (a short side seen from nearby: a ring's, a leaf's)."""
    cx, cy = segs[s, 0] - ux, segs[s, 1] - uy
    dx, dy = segs[s, 2] - ux, segs[s, 3] - uy
    if point_segment_distance(0.0, 0.0, cx, cy, dx, dy) <= r * (1.0 + _GROW):
        return  # U on or in the capsule: no cone; leave it to the exact test
    dc, dd = norm(cx, cy), norm(dx, dy)
    phi_c = fast_atan2(cy, cx)
    delta = _wrap(fast_atan2(dy, dx) - phi_c)
    a_c, a_d = math.asin(r / dc), math.asin(r / dd)
    lo, hi = min(-a_c, delta - a_d), max(a_c, delta + a_d)
    if not _covered_by_ends(lo, hi, a_c, delta, a_d, _n_bins(bound)):
        _apply_cone(phi_c, lo, hi, max(dc, dd) + r, bound)
    if first_corner:
        _apply_corner(phi_c, a_c, dc, bound)
    if last_corner:
        _apply_corner(phi_c + delta, a_d, dd, bound)
    _apply_side_span(cx, cy, dx, dy, phi_c, delta, bound)


@njit(**LEAF)
def _apply_corner(phi, a, d, bound):
    """A corner at distance d > r in direction phi: a ray within ``a = asin(r / d)`` of it passes
    within r of it, at ``d cos(angle) <= d`` along the ray; a point beyond d puts the corner
    within r of the edge. (Tighter than the capsule's ``max |U corner| + r`` for a long side or
    a block seen from nearby.)"""
    _apply_cone(phi, -a, a, d * (1.0 + _GROW) + _GROW, bound)


@njit(**LEAF)
def _apply_side_span(cx, cy, dx, dy, phi_c, delta, bound):
    """Tighter bounds where a ray meets the side itself: at ``p / cos(theta - theta_n)``.

    ``p`` is U's distance to the side's line and ``theta_n`` the direction of its foot. That
    distance is convex in theta, so over a bin its maximum is at one of the bin's edges. A
    point beyond it along the ray puts the side across the edge (distance 0). This matters for
    long sides (the boundary), whose far end bounds a bin only loosely.
    """
    ex, ey = dx - cx, dy - cy
    ee = ex * ex + ey * ey
    if ee <= 0.0:
        return  # a side shorter than rounding (unions leave them): its end disks already count
    t = -(cx * ex + cy * ey) / ee
    fx, fy = cx + t * ex, cy + t * ey  # foot of the perpendicular from U on the line
    p = norm(fx, fy)
    if p <= 0.0:
        return
    theta_n = math.atan2(fy, fx)
    n_bins = _n_bins(bound)
    width = 2.0 * math.pi / n_bins
    b0, b1 = _bins_inside(phi_c + min(0.0, delta), phi_c + max(0.0, delta), width)
    if b1 < b0:
        return
    # cos(edge - theta_n) at the bin edges by rotation (one multiply a bin, no trigonometry per
    # bin); its rounding, ~1e-16 a step, is far inside _GROW
    rot_c, rot_s = math.cos(width), math.sin(width)
    e0 = b0 * width - math.pi - theta_n
    c_lo, s_lo = math.cos(e0), math.sin(e0)
    for b in range(b0, b1 + 1):
        c_hi = c_lo * rot_c - s_lo * rot_s
        s_hi = s_lo * rot_c + c_lo * rot_s
        c = min(c_lo, c_hi)
        c_lo, s_lo = c_hi, s_hi
        if c <= 1e-12:
            continue
        k = bin_of(b, n_bins)
        hit = p / c * (1.0 + _GROW) + _GROW
        if hit < bound[k]:
            bound[k] = hit


@njit(**LEAF)
def _add_convex(ux, uy, gid, g_start, g_sides, segs, r, bound):
    """The cone of a convex obstacle grown by r (the hull of its corner disks).

    Returns False when there is none (U within r of it, or the cone half a turn or more: U
    close to a large obstacle); its sides then bound one by one (``_sweep_cell``)."""
    first = g_sides[g_start[gid]]
    bx0, by0, bx1, by1 = np.inf, np.inf, -np.inf, -np.inf  # the corners' box: a side lies in it
    for j in range(g_start[gid], g_start[gid + 1]):
        s = g_sides[j]
        bx0, bx1 = min(bx0, segs[s, 0]), max(bx1, segs[s, 0])
        by0, by1 = min(by0, segs[s, 1]), max(by1, segs[s, 1])
    gx, gy = max(bx0 - ux, 0.0, ux - bx1), max(by0 - uy, 0.0, uy - by1)
    near = gx * gx + gy * gy <= (r * (1.0 + _GROW)) ** 2 * (1.0 + 1e-9)  # else no side is within r
    phi0 = fast_atan2(segs[first, 1] - uy, segs[first, 0] - ux)
    lo, hi, far = np.inf, -np.inf, 0.0
    for j in range(g_start[gid], g_start[gid + 1]):
        s = g_sides[j]
        cx, cy = segs[s, 0] - ux, segs[s, 1] - uy
        if near and point_segment_distance(0.0, 0.0, cx, cy, segs[s, 2] - ux, segs[s, 3] - uy) <= r * (1.0 + _GROW):
            return False
        d = norm(cx, cy)
        a = math.asin(r / d)
        delta = _wrap(fast_atan2(cy, cx) - phi0)
        lo = min(lo, delta - a)
        hi = max(hi, delta + a)
        far = max(far, d)
    if hi - lo >= math.pi - 1e-6:
        return False
    _apply_cone(phi0, lo, hi, far + r, bound)
    return True


@njit(**LEAF)
def _add_block(ux, uy, k, b_sides, b_disk, segs, shrink, r, bound, first_corner, last_corner):
    """One block (sides ``b_sides[k, 0] .. b_sides[k, 1] - 1``, a connected chain in the disk
    ``b_disk[k]``). With U outside the disk and both end corners farther than r: the block
    spans less than half a turn as seen from U, so a ray strictly between the directions of
    the chain's first and last corners crosses it (the line through U separates them and the
    opposite half-line misses the disk), a ray within ``asin(r / d)`` of an end corner at
    distance d passes within r of it, and both happen within the disk, no farther than
    ``|U c| + radius``; a point beyond that puts a side within r of the edge. (Every vertex
    keeps the floor from every side, so a vertex outside the disk always qualifies: a leaf
    seen from a few metres costs one cone, not its sides'.) Otherwise: each side's cones.
    Where the end corners' cones overlap by a bin, every bin of the block's cone lies in one of
    them, at a lower bound: the block's cone adds nothing and is left out (a leaf seen from
    nearby). ``first_corner`` / ``last_corner`` False: the neighbouring leaf counts that corner."""
    cx, cy, rad = b_disk[k, 0] - ux, b_disk[k, 1] - uy, b_disk[k, 2]
    dist = norm(cx, cy)
    first, end = b_sides[k, 0], b_sides[k, 1]
    px, py = segs[first, 0] - ux, segs[first, 1] - uy
    qx, qy = segs[end - 1, 2] - ux, segs[end - 1, 3] - uy
    d_p, d_q = norm(px, py), norm(qx, qy)
    if dist <= rad or d_p <= r * (1.0 + _GROW) or d_q <= r * (1.0 + _GROW):
        for s in range(first, end):  # a chain: a side's first corner is the one before's last
            _add_side(
                ux,
                uy,
                s,
                segs,
                r - shrink[s],
                bound,
                first_corner if s == first else False,
                last_corner if s == end - 1 else True,
            )
        return
    phi_p = fast_atan2(py, px)
    delta = _wrap(fast_atan2(qy, qx) - phi_p)
    a_p, a_q = math.asin(r / d_p), math.asin(r / d_q)
    lo, hi = min(-a_p, delta - a_q), max(a_p, delta + a_q)
    if not _covered_by_ends(lo, hi, a_p, delta, a_q, _n_bins(bound)):
        _apply_cone(phi_p, lo, hi, (dist + rad + r) * (1.0 + _GROW) + _GROW, bound)
    if first_corner:
        _apply_corner(phi_p, a_p, d_p, bound)
    if last_corner:
        _apply_corner(phi_p + delta, a_q, d_q, bound)


@njit(**LEAF)
def _joined_counted(a, b, other, b_sides, segs, b_seen, seen_id):
    """Whether blocks a and b follow each other on one ring (a's last side ends where b's first
    begins) and ``other`` (a or b) already counted in this sweep: it applied the cone of the
    corner they share."""
    if a < 0 or b >= b_sides.shape[0] or b_sides[a, 1] != b_sides[b, 0]:
        return False
    last, first = b_sides[a, 1] - 1, b_sides[b, 0]
    if segs[last, 2] != segs[first, 0] or segs[last, 3] != segs[first, 1]:
        return False
    return b_seen[other] == seen_id


@njit(**LEAF)
def _add_leaf(ux, uy, leaf, world, r, bound, b_seen, seen_id, chain):
    """A leaf block of ``world`` (``SweptSides``) met in the sweep: counted through its
    coarsest ancestor that is far enough (``FAR_BLOCK`` radii plus r away: its looseness, a
    radius, is small beside the distance), unless an ancestor already was. ``b_seen[k]`` is
    ``seen_id`` once block k counted, ``-seen_id`` once it was found too near (its children
    decide); ``chain`` is scratch for the leaf's ancestors."""
    segs, shrink, b_sides, b_disk, b_parent = world.segs, world.shrink, world.b_sides, world.b_disk, world.b_parent
    n = 0
    node = leaf
    while node >= 0:
        chain[n] = node
        n += 1
        node = b_parent[node]
    for i in range(n - 1, -1, -1):
        k = chain[i]
        state = b_seen[k]
        if state == seen_id:
            return
        if state == -seen_id:
            continue
        if i > 0 and norm(b_disk[k, 0] - ux, b_disk[k, 1] - uy) <= FAR_BLOCK * b_disk[k, 2] + r:
            b_seen[k] = -seen_id
            continue
        b_seen[k] = seen_id
        first_corner = last_corner = True
        if i == 0:  # a leaf: its end corners are its neighbours' (same ring) if they counted already
            first_corner = not _joined_counted(k - 1, k, k - 1, b_sides, segs, b_seen, seen_id)
            last_corner = not _joined_counted(k, k + 1, k + 1, b_sides, segs, b_seen, seen_id)
        _add_block(ux, uy, k, b_sides, b_disk, segs, shrink, r, bound, first_corner, last_corner)
        return


@njit(**LEAF)
def cell_hidden(ux, uy, ix, iy, x0, y0, cell, bound):
    """True when every point of cell (ix, iy) lies beyond the bound of its direction bin.

    The cell's points lie in its circumscribed circle, so their directions from U fall in
    ``theta +- alpha``; if even the cell's nearest point is beyond the largest bound of those
    bins, nothing in the cell is visible from U. Only cells at least two cells away are tested,
    so the circle never contains U.

    Parameters
    ----------
    ux, uy : float
        The vertex U (m).
    ix, iy : int
        The cell's column and row.
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).
    bound : ndarray, shape (n_bins * (1 + FINE),)
        Distance bound per direction bin (m), the first n_bins (the sub-bins after them are
        not read).

    Returns
    -------
    bool
        Whether the whole cell lies beyond the bounds.
    """
    cx0, cy0 = x0 + ix * cell, y0 + iy * cell
    ddx = max(cx0 - ux, 0.0, ux - (cx0 + cell))
    ddy = max(cy0 - uy, 0.0, uy - (cy0 + cell))
    near = norm(ddx, ddy)
    if near <= 2.0 * cell:
        return False
    ccx, ccy = cx0 + 0.5 * cell - ux, cy0 + 0.5 * cell - uy
    # asin(x) <= 1.03 x for x <= 0.36 (here x <= 0.354): a slightly wider range, never narrower;
    # wider again by fast_atan2's error
    alpha = 1.03 * 0.70711 * cell / norm(ccx, ccy) + FAST_ATAN2_ERROR
    theta = fast_atan2(ccy, ccx) + math.pi
    n_bins = _n_bins(bound)
    width = 2.0 * math.pi / n_bins
    b0 = int(math.floor((theta - alpha) / width))
    count = min(int(math.floor((theta + alpha) / width)) - b0 + 1, n_bins)
    return _all_below(bound, b0, count, near)


@njit(**LEAF)
def _all_below(bound, b0, count, near):
    """True when the ``count`` bins from bin ``b0`` (any integer: angles wrap) all bound below
    ``near``."""
    n_bins = _n_bins(bound)
    first = bin_of(b0, n_bins)
    end = min(first + count, n_bins)
    for k in range(first, end):  # two plain runs (the second past the wrap)
        if bound[k] >= near:
            return False
    for k in range(count - (end - first)):
        if bound[k] >= near:
            return False
    return True


@njit(**LEAF)
def _sweep_cell(ux, uy, k, start, items, world, r, bound, scratch, seen_id):
    """Count cell k's sources (``start``, ``items``: CSR) into ``bound``: sides of ``world``
    (``SweptSides``), one cone per convex group met first, leaf blocks through ``_add_leaf``."""
    segs, shrink, group, g_start, g_sides = world.segs, world.shrink, world.group, world.g_start, world.g_sides
    seen, g_seen = scratch.seen, scratch.g_seen
    n_segs = segs.shape[0]
    for j in range(start[k], start[k + 1]):
        s = items[j]
        if s >= n_segs:
            _add_leaf(ux, uy, s - n_segs, world, r, bound, scratch.b_seen, seen_id, scratch.chain)
            continue
        if seen[s] == seen_id:
            continue
        seen[s] = seen_id
        gid = group[s]
        if gid >= 0 and g_seen[gid] != seen_id and g_seen[gid] != -seen_id:
            # the group's first side: its one cone, or (none) -seen_id: its sides count on their own
            small = g_start[gid + 1] - g_start[gid] <= GROUP_CONE_MAX
            cone = small and _add_convex(ux, uy, gid, g_start, g_sides, segs, r, bound)
            g_seen[gid] = seen_id if cone else -seen_id
        if gid < 0 or g_seen[gid] == -seen_id:
            _add_side(ux, uy, s, segs, r - shrink[s], bound, True, True)


@njit(**LEAF)
def _box_hidden(ux, uy, bx0, by0, bx1, by1, bound):
    """True when every point of the box (not containing U) lies beyond the bound of its
    direction bin: the box's nearest point is farther than every bin its corners span (one
    bin more on each side, against rounding at the bins' edges)."""
    ddx = max(bx0 - ux, 0.0, ux - bx1)
    ddy = max(by0 - uy, 0.0, uy - by1)
    near = norm(ddx, ddy)
    if near <= 0.0:
        return False
    # the two corners on the box's outline as seen from U (the extreme directions): on the
    # side of U's column (row), the corners of the near side; diagonally, the two off-corners
    if ddx == 0.0:  # U above or below: the near side's ends
        xa, xb = bx0, bx1
        ya = yb = by0 if uy < by0 else by1
    elif ddy == 0.0:  # U left or right
        xa = xb = bx0 if ux < bx0 else bx1
        ya, yb = by0, by1
    elif (ux < bx0) == (uy < by0):  # below-left or above-right: the other diagonal
        xa, ya, xb, yb = bx1, by0, bx0, by1
    else:
        xa, ya, xb, yb = bx0, by0, bx1, by1
    phi = fast_atan2(ya - uy, xa - ux)
    delta = _wrap(fast_atan2(yb - uy, xb - ux) - phi)
    lo, hi = min(0.0, delta), max(0.0, delta)
    if hi - lo >= math.pi - 1e-6:
        return False
    n_bins = _n_bins(bound)
    width = 2.0 * math.pi / n_bins
    b0 = int(math.floor((phi + lo + math.pi) / width)) - 1
    count = min(int(math.floor((phi + hi + math.pi) / width)) + 1 - b0 + 1, n_bins)
    return _all_below(bound, b0, count, near)


@njit(**LEAF)
def _run_hidden(ux, uy, ax, ay, dx, dy, n, x0, y0, cell, bound):
    """``_box_hidden`` for the n cells from (ax, ay) in steps (dx, dy)."""
    bx, by = ax + dx * (n - 1), ay + dy * (n - 1)
    return _box_hidden(ux, uy, x0 + ax * cell, y0 + ay * cell, x0 + (bx + 1) * cell, y0 + (by + 1) * cell, bound)


@njit(cache=True)
def occupancy(start, v_start, nx, ny):
    """Prefix counts of the cells holding a source or a vertex, along each row and each column:
    ``rows[iy, ix]`` occupied cells left of column ix in row iy, ``cols[ix, iy]`` below row iy in
    column ix. A run of the sweep with none is passed over without a look (``_sweep_run``).

    Parameters
    ----------
    start, v_start : ndarray of int
        The sources' and the vertices' CSR offsets by cell.
    nx, ny : int
        The grid's columns and rows.

    Returns
    -------
    rows : ndarray, shape (ny, nx + 1)
        Row prefix counts.
    cols : ndarray, shape (nx, ny + 1)
        Column prefix counts.
    """
    rows = np.zeros((ny, nx + 1), np.int64)
    cols = np.zeros((nx, ny + 1), np.int64)
    for iy in range(ny):
        for ix in range(nx):
            c = iy * nx + ix
            busy = 1 if start[c + 1] > start[c] or v_start[c + 1] > v_start[c] else 0
            rows[iy, ix + 1] = rows[iy, ix] + busy
            cols[ix, iy + 1] = cols[ix, iy] + busy
    return rows, cols


@njit(**LEAF)
def _run_empty(ax, ay, dx, n, rows, cols):
    """Whether the n cells from (ax, ay) along x (dx = 1) or along y hold nothing."""
    if dx == 1:
        return rows[ay, ax + n] == rows[ay, ax]
    return cols[ax, ay + n] == cols[ax, ay]


@njit(**LEAF)
def _sweep_run(ux, uy, run, ring_k, world, sources, occupied, r, bound, scratch, seen_id, n_visible):
    """Sweep the run ``(ix, iy, dx, dy, count)``: ``count`` cells of ring ``ring_k`` from
    (ix, iy) in steps (dx, dy), by halves: a part whose box is
    wholly hidden (``_box_hidden``; from ring 2 on, so it never holds U) is passed over without
    a look at its cells, a part that is not is halved, down to ``RUN_SUB`` cells taken one by
    one. A ring's side far out costs a few box tests per open direction, not one per cell or
    chunk (a vertex with one direction open to the grid's edge walks every ring to it).
    ``scratch.stack`` holds (first, count) pairs. Returns the new number of cells in
    ``scratch.visible``."""
    ix, iy, dx, dy, count = run
    (x0, y0, cell, nx, _), start, items = sources
    v_start, rows, cols = occupied
    stack, visible = scratch.stack, scratch.visible
    stack[0], stack[1] = 0, count
    top = 1
    while top > 0:
        top -= 1
        c0, n = stack[2 * top], stack[2 * top + 1]
        if _run_empty(ix + dx * c0, iy + dy * c0, dx, n, rows, cols):
            continue
        if ring_k >= 2 and n > 1 and _run_hidden(ux, uy, ix + dx * c0, iy + dy * c0, dx, dy, n, x0, y0, cell, bound):
            continue
        if n > RUN_SUB:  # the second half below the first on the stack: the first is swept first
            half = n // 2
            stack[2 * top], stack[2 * top + 1] = c0 + half, n - half
            stack[2 * top + 2], stack[2 * top + 3] = c0, half
            top += 2
            continue
        for t in range(c0, c0 + n):
            cx, cy = ix + dx * t, iy + dy * t
            c = cy * nx + cx
            if start[c + 1] == start[c] and v_start[c + 1] == v_start[c]:
                continue  # empty: nothing to bound with, nothing to see
            if not cell_hidden(ux, uy, cx, cy, x0, y0, cell, bound):
                _sweep_cell(ux, uy, c, start, items, world, r, bound, scratch, seen_id)
                if v_start[c + 1] > v_start[c]:
                    visible[n_visible] = c
                    n_visible += 1
    return n_visible


@njit(**LEAF)
def budget_bins(ux, uy, budget, bound, box):
    """Start every bin's bound at the budget ellipse's reach in its directions (m).

    ``budget = (fx, fy, reach)``: only a point P with ``|UP| + |PF| <= reach`` is wanted (a
    search with an upper bound on the path's length: the way on from P to the goal F is no
    shorter than the straight line). In polar form about the focus U that ellipse ends at
    ``(reach^2 - D^2) / (2 (reach - D cos t))``, D = |UF|, t the angle off the direction to F;
    a bin j bins from the one holding F's direction keeps the value at ``(j - 2)`` bins off it
    (``_BUDGET_COS``; never more than its nearest angle is off, whatever rounding puts F's
    direction in a neighbouring bin), pushed out against rounding. ``reach = inf``: no budget,
    every bin inf; a reach below D wants nothing: 0. An ellipse holding the whole grid (``box =
    (x0, y0, x1, y1)``, m: its four corners inside, the ellipse being convex) would bound
    nothing: the bins stay inf, at no cost.

    Parameters
    ----------
    ux, uy : float
        The vertex U, a focus (m).
    budget : tuple of float
        ``(fx, fy, reach)``: the other focus F (the goal) and the most ``|UP| + |PF|`` (m).
    bound : ndarray, shape (n_bins * (1 + FINE),)
        Its first n_bins set where the ellipse bounds them (left as they are otherwise).
    box : tuple of float
        The grid's extent ``(x0, y0, x1, y1)`` (m).
    """
    fx, fy, reach = budget
    if not math.isfinite(reach):
        return
    n_bins = _n_bins(bound)
    d = norm(fx - ux, fy - uy)
    reach = reach * (1.0 + _GROW) + 1e-9
    x0, y0, x1, y1 = box
    inside = True
    for cx, cy in ((x0, y0), (x1, y0), (x0, y1), (x1, y1)):
        inside = inside and norm(cx - ux, cy - uy) + norm(fx - cx, fy - cy) <= reach
    if inside:
        return
    if reach < d:
        bound[:n_bins] = 0.0
        return
    if n_bins != N_BINS:  # the angles' table is for N_BINS: no budget (inf is always sound)
        return
    k0 = bin_of(int(math.floor((math.atan2(fy - uy, fx - ux) + math.pi) / (2.0 * math.pi / n_bins))), n_bins)
    top = 0.5 * (reach * reach - d * d) * (1.0 + _GROW)
    for j in range(n_bins // 2 + 1):  # j bins either side of F's: at least (j - 2) bins off it
        den = reach - d * _BUDGET_COS[j]
        far = top / den if den > 1e-12 * reach else np.inf
        bound[bin_of(k0 + j, n_bins)] = far
        bound[bin_of(k0 - j, n_bins)] = far


@njit(**LEAF)
def visibility_bounds(ux, uy, world, sources, occupied, r, bound, scratch, seen_id, budget):
    """Fill ``bound`` (one distance per direction bin, m) seen from U; return the number of
    cells written to ``visible``.

    Sweeps rings of cells around U, skipping cells already hidden, until no unseen obstacle
    can lower any bound and every point within the largest bound lies in a swept ring, or the
    grid is exhausted. Cells not hidden when swept are listed in ``visible`` (a cell hidden
    then stays hidden: bounds only shrink), so the caller need look for candidates nowhere else.
    The bounds start at the budget ellipse's reach (``budget_bins``; inf without a budget).

    Parameters
    ----------
    ux, uy : float
        The vertex U (m).
    world : SweptSides
        The sides the bound sweeps, their convex groups and block tree.
    sources : CellIndex
        The grid and the bound's sources by cell (``planning.interest_points.graph.InterestGraph.sources``):
        cell ``c`` lists ``items[start[c]:start[c + 1]]``, a side ``s < S`` or the leaf block
        ``s - S``.
    occupied : Occupancy
        The cells that hold vertices and the prefix counts of occupied cells (same grid).
    r : float
        The cones' radius (m), ``planning.tolerance.bound_radius``.
    bound : ndarray, shape (n_bins * (1 + FINE),)
        Filled: distance bound per direction bin (m) in the first n_bins, then per sub-bin
        (bin k's are ``n_bins + k * FINE ..``) where a cone covers the bin in part
        (``effective_bound`` reads both).
    scratch : SweepScratch
        The marks per side, group and block, and ``visible`` (filled: the flat indices of the
        cells not hidden), reused across calls.
    seen_id : int
        A value not yet in the marks (one per call).
    budget : tuple of float
        ``(fx, fy, reach)`` (m): only points with ``|UP| + |PF| <= reach`` are wanted
        (``budget_bins``); ``reach = inf``: all.

    Returns
    -------
    int
        How many cells were written to ``scratch.visible``.
    """
    x0, y0, cell, nx, ny = sources.geometry
    n_bins = _n_bins(bound)
    bound[:] = np.inf
    budget_bins(ux, uy, budget, bound, (x0, y0, x0 + nx * cell, y0 + ny * cell))
    ci = min(max(int(math.floor((ux - x0) / cell)), 0), nx - 1)
    cj = min(max(int(math.floor((uy - y0) / cell)), 0), ny - 1)
    k = 0
    n_visible = 0
    open_at = 0
    while True:
        if k == 0:
            run = (ci, cj, 1, 0, 1)
            n_visible = _sweep_run(ux, uy, run, 0, world, sources, occupied, r, bound, scratch, seen_id, n_visible)
        else:  # the ring's four sides: bottom and top rows whole, left and right columns between
            ix0, ix1 = max(ci - k, 0), min(ci + k, nx - 1)
            iy0, iy1 = max(cj - k + 1, 0), min(cj + k - 1, ny - 1)
            for iy, ix, dx, dy, count in (
                (cj - k, ix0, 1, 0, ix1 - ix0 + 1),
                (cj + k, ix0, 1, 0, ix1 - ix0 + 1),
                (iy0, ci - k, 0, 1, iy1 - iy0 + 1),
                (iy0, ci + k, 0, 1, iy1 - iy0 + 1),
            ):
                if 0 <= iy < ny and 0 <= ix < nx and count > 0:
                    run = (ix, iy, dx, dy, count)
                    n_visible = _sweep_run(
                        ux, uy, run, k, world, sources, occupied, r, bound, scratch, seen_id, n_visible
                    )
        # done when every bound is within (k - 1) cells: a point within it lies in ring k at most
        limit = (k - 1) * cell
        done = True
        for t in range(n_bins):  # from the bin found open last time: most often still open
            b = open_at + t
            b = b - n_bins if b >= n_bins else b
            if bound[b] > limit:
                done = False
                open_at = b
                break
        if done:
            return n_visible
        if ci - k <= 0 and cj - k <= 0 and ci + k >= nx - 1 and cj + k >= ny - 1:
            return n_visible
        k += 1
