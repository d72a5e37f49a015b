"""A sound bound on how far a vertex can see, per direction, to skip hopeless candidate edges.

From the vertex U being expanded, the obstacles nearby are swept ring of grid cells by ring.
An obstacle grown by r hides an angular cone from U: every ray strictly inside that cone comes
closer than r to one of the obstacle's sides before it has gone ``max |U corner| + r``.
Directions are split into bins; a bin lying wholly inside a cone keeps the smallest such
distance. A candidate P farther than its bin's distance has ``d(UP, side) < r`` for some side,
so the edge fails eq. (9) without an exact test.

- A convex obstacle (a rectangle) counts as one cone: the set of points closer than r to it is
  the convex hull of its corner disks, and a ray from outside that enters it passes within r
  of a side (distance to the obstacle falls continuously from >= r to below r while outside).
- Any other side (polygon sides, the boundary) counts as its own capsule cone.
- A ring of more than four sides also bounds, chain by chain, the rays that cross it
  (``_apply_chains``): what makes a many-sided polygon cheap to see past.

Sound, not tight; r is set slightly below the clearance floor, so every bound is a certain
block, never a guess. The planner study (docs/ARCHITECTURE.md, conventions) found this removes over 99 % of
candidate edges.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from planning.segment_distance import point_segment_distance

N_BINS = 720  # half-degree bins
CHAIN_BINS = 6  # a ring's sides are taken in chains spanning at least this many bins (_apply_chains)
_ANGLE_MARGIN = 1e-9  # rad: a bin must be inside a cone by this much
_GROW = 1e-9  # relative: a bound is pushed out (a capsule test widened) by this much against rounding


@njit(cache=True)
def _wrap(a):
    if a > math.pi:
        return a - 2.0 * math.pi
    if a <= -math.pi:
        return a + 2.0 * math.pi
    return a


@njit(cache=True)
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


@njit(cache=True)
def _bins_inside(lo, hi, width):
    """First and last (unwrapped) bins lying wholly inside the angle interval [lo, hi] (rad)."""
    b0 = int(math.ceil((lo + _ANGLE_MARGIN + math.pi) / width))
    b1 = int(math.floor((hi - _ANGLE_MARGIN + math.pi) / width)) - 1
    return b0, b1


@njit(cache=True)
def _apply_cone(phi0, lo, hi, far, bound):
    """Lower the bound of every bin wholly inside ``phi0 + [lo, hi]`` to ``far``."""
    if hi - lo >= math.pi - 1e-6:
        return  # a half-plane or more: no cone
    n_bins = bound.shape[0]
    b0, b1 = _bins_inside(phi0 + lo, phi0 + hi, 2.0 * math.pi / n_bins)
    for b in range(b0, b1 + 1):
        k = bin_of(b, n_bins)
        if far < bound[k]:
            bound[k] = far


@njit(cache=True)
def _add_side(ux, uy, s, segs, r, bound):
    """The cone of one side's capsule (the hull of its two end disks)."""
    cx, cy = segs[s, 0] - ux, segs[s, 1] - uy
    dx, dy = segs[s, 2] - ux, segs[s, 3] - uy
    if point_segment_distance(0.0, 0.0, cx, cy, dx, dy) <= r * (1.0 + _GROW):
        return  # U on or in the capsule: no cone; leave it to the exact test
    dc, dd = math.hypot(cx, cy), math.hypot(dx, dy)
    phi_c = math.atan2(cy, cx)
    delta = _wrap(math.atan2(dy, dx) - phi_c)
    a_c, a_d = math.asin(r / dc), math.asin(r / dd)
    _apply_cone(phi_c, min(-a_c, delta - a_d), max(a_c, delta + a_d), max(dc, dd) + r, bound)
    _apply_side_span(cx, cy, dx, dy, phi_c, delta, bound)


@njit(cache=True)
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
    p = math.hypot(fx, fy)
    if p <= 0.0:
        return
    theta_n = math.atan2(fy, fx)
    n_bins = bound.shape[0]
    width = 2.0 * math.pi / n_bins
    b0, b1 = _bins_inside(phi_c + min(0.0, delta), phi_c + max(0.0, delta), width)
    for b in range(b0, b1 + 1):
        k = bin_of(b, n_bins)
        edge_lo = b * width - math.pi
        c = min(math.cos(edge_lo - theta_n), math.cos(edge_lo + width - theta_n))
        if c <= 1e-12:
            continue
        hit = p / c * (1.0 + _GROW) + _GROW
        if hit < bound[k]:
            bound[k] = hit


@njit(cache=True)
def _add_convex(ux, uy, gid, g_start, g_sides, segs, r, bound):
    """The cone of a convex obstacle grown by r (the hull of its corner disks)."""
    first = g_sides[g_start[gid]]
    phi0 = math.atan2(segs[first, 1] - uy, segs[first, 0] - ux)
    lo, hi, far = np.inf, -np.inf, 0.0
    for j in range(g_start[gid], g_start[gid + 1]):
        s = g_sides[j]
        cx, cy = segs[s, 0] - ux, segs[s, 1] - uy
        if point_segment_distance(0.0, 0.0, cx, cy, segs[s, 2] - ux, segs[s, 3] - uy) <= r * (1.0 + _GROW):
            return
        d = math.hypot(cx, cy)
        a = math.asin(r / d)
        delta = _wrap(math.atan2(cy, cx) - phi0)
        lo = min(lo, delta - a)
        hi = max(hi, delta + a)
        far = max(far, d)
    _apply_cone(phi0, lo, hi, far + r, bound)


@njit(cache=True)
def _apply_chains(ux, uy, first, last, segs, bound):
    """Tighter bounds through an obstacle itself, for many-sided rings (a curved facade, a
    circle, the mission's blocked regions): the ring's sides ``first .. last - 1`` (consecutive,
    each starting where the one before ends) are taken in chains spanning ``CHAIN_BINS`` bins or
    more. A chain is connected, so a ray from U at any angle between its corners' extreme
    angles meets it, no farther than its farthest corner: a point beyond that puts a side
    across the edge (distance 0). A chain whose angles wrap behind U spans half a turn or more
    and is skipped by ``_apply_cone``. (Cones and capsules bound a bin by the farthest corner
    plus r: loose for a large obstacle seen from close by.)"""
    n_bins = bound.shape[0]
    span = CHAIN_BINS * 2.0 * math.pi / n_bins
    phi0 = math.atan2(segs[first, 1] - uy, segs[first, 0] - ux)
    lo = hi = 0.0
    far = math.hypot(segs[first, 0] - ux, segs[first, 1] - uy)
    for s in range(first, last):
        a = _wrap(math.atan2(segs[s, 3] - uy, segs[s, 2] - ux) - phi0)
        d = math.hypot(segs[s, 2] - ux, segs[s, 3] - uy)
        lo, hi, far = min(lo, a), max(hi, a), max(far, d)
        if hi - lo >= span or s == last - 1:
            _apply_cone(phi0, lo, hi, far * (1.0 + _GROW) + _GROW, bound)
            phi0 = phi0 + a
            lo = hi = 0.0
            far = d


@njit(cache=True)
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
    bound : ndarray, shape (n_bins,)
        Distance bound per direction bin (m).

    Returns
    -------
    bool
        Whether the whole cell lies beyond the bounds.
    """
    cx0, cy0 = x0 + ix * cell, y0 + iy * cell
    ddx = max(cx0 - ux, 0.0, ux - (cx0 + cell))
    ddy = max(cy0 - uy, 0.0, uy - (cy0 + cell))
    near = math.hypot(ddx, ddy)
    if near <= 2.0 * cell:
        return False
    ccx, ccy = cx0 + 0.5 * cell - ux, cy0 + 0.5 * cell - uy
    # asin(x) <= 1.03 x for x <= 0.36 (here x <= 0.354): a slightly wider range, never narrower
    alpha = 1.03 * 0.70711 * cell / math.hypot(ccx, ccy)
    theta = math.atan2(ccy, ccx) + math.pi
    n_bins = bound.shape[0]
    width = 2.0 * math.pi / n_bins
    for b in range(int(math.floor((theta - alpha) / width)), int(math.floor((theta + alpha) / width)) + 1):
        if bound[bin_of(b, n_bins)] >= near:
            return False
    return True


@njit(cache=True)
def _sweep_cell(ux, uy, k, segs, start, items, group, g_start, g_sides, ring, r_start, r, bound, seen, g_seen,
                r_seen, seen_id):
    for j in range(start[k], start[k + 1]):
        s = items[j]
        if seen[s] == seen_id:
            continue
        seen[s] = seen_id
        rid = ring[s]
        if rid >= 0 and r_seen[rid] != seen_id and r_start[rid + 1] - r_start[rid] > 4:
            r_seen[rid] = seen_id
            _apply_chains(ux, uy, r_start[rid], r_start[rid + 1], segs, bound)
        gid = group[s]
        if gid < 0:
            _add_side(ux, uy, s, segs, r, bound)
        elif g_seen[gid] != seen_id:
            g_seen[gid] = seen_id
            _add_convex(ux, uy, gid, g_start, g_sides, segs, r, bound)


@njit(cache=True)
def visibility_bounds(ux, uy, segs, x0, y0, cell, nx, ny, start, items, group, g_start, g_sides, ring, r_start, r, bound,
                      seen, g_seen, r_seen, seen_id, visible):
    """Fill ``bound`` (one distance per direction bin, m) seen from U; return the number of
    cells written to ``visible``.

    Sweeps rings of cells around U, skipping cells already hidden, until no unseen obstacle
    can lower any bound and every point within the largest bound lies in a swept ring, or the
    grid is exhausted. Cells not hidden when swept are listed in ``visible`` (a cell hidden
    then stays hidden: bounds only shrink), so the caller need look for candidates nowhere else.

    Parameters
    ----------
    ux, uy : float
        The vertex U (m).
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).
    nx, ny : int
        The grid's columns and rows.
    start, items : ndarray of int
        The side index in CSR form: cell ``c`` lists the sides ``items[start[c]:start[c +
        1]]``.
    group, g_start, g_sides : ndarray of int
        The convex obstacles (``planning.graph.ConvexGroups``): side ``s`` belongs to group
        ``group[s]`` (-1: none), whose sides are ``g_sides[g_start[k]:g_start[k + 1]]``.
    ring, r_start : ndarray of int
        The rings (``planning.graph.RingGroups``): side ``s`` lies on ring ``ring[s]`` (-1:
        the boundary), whose sides are ``r_start[k]`` to ``r_start[k + 1] - 1``.
    r : float
        The cones' radius (m), ``planning.tolerance.bound_radius``.
    bound : ndarray, shape (n_bins,)
        Filled: distance bound per direction bin (m).
    seen, g_seen, r_seen : ndarray of int
        Marks per side, group and ring (reused across calls).
    seen_id : int
        A value not yet in the marks (one per call).
    visible : ndarray of int
        Filled: the flat indices of the cells not hidden.

    Returns
    -------
    int
        How many cells were written to ``visible``.
    """
    n_bins = bound.shape[0]
    for b in range(n_bins):
        bound[b] = np.inf
    ci = min(max(int(math.floor((ux - x0) / cell)), 0), nx - 1)
    cj = min(max(int(math.floor((uy - y0) / cell)), 0), ny - 1)
    k = 0
    n_visible = 0
    while True:
        for iy in range(max(cj - k, 0), min(cj + k, ny - 1) + 1):
            if iy == cj - k or iy == cj + k:  # the ring's top and bottom rows: every cell
                lo, hi, step = max(ci - k, 0), min(ci + k, nx - 1), 1
            else:  # rows in between: only the ring's two end cells
                lo, hi, step = ci - k, ci + k, max(2 * k, 1)
            for ix in range(lo, hi + 1, step):
                if 0 <= ix < nx and not cell_hidden(ux, uy, ix, iy, x0, y0, cell, bound):
                    _sweep_cell(ux, uy, iy * nx + ix, segs, start, items, group, g_start, g_sides, ring, r_start, r,
                                bound, seen, g_seen, r_seen, seen_id)
                    visible[n_visible] = iy * nx + ix
                    n_visible += 1
        worst = 0.0
        for b in range(n_bins):
            if bound[b] > worst:
                worst = bound[b]
        # a point within ``worst`` of U lies in ring floor(worst / cell) + 1 at most
        if worst <= (k - 1) * cell:
            return n_visible
        if ci - k <= 0 and cj - k <= 0 and ci + k >= nx - 1 and cj + k >= ny - 1:
            return n_visible
        k += 1
