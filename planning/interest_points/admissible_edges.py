"""Eq. (9): an edge P1P2 is admissible iff its segment keeps ``>= rho`` from every side.

Two implementations of the same rule:

- :func:`edge_blocked` (compiled): walks the grid cells the segment crosses, from P1 towards
  P2, and tests the sides registered there with the exact segment distance; it stops at the
  first side closer than rho. Used by the lazy search, one edge at a time.
- :func:`admissible_mask` (numpy): every edge against every side at once; the obvious,
  exhaustive form, used as the benchmark baseline and in tests.

Both compare against ``clearance_floor(rho)`` (``planning.tolerance``).
"""

from __future__ import annotations

import math

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF
from uavplan.planning.geometry.segment_distance import point_segment_distance, segment_distance, segment_distances
from uavplan.planning.geometry.spatial_grid import cell_of_point
from uavplan.planning.tolerance import clearance_floor

_CELL_EPS = 1e-9  # in cells: include the neighbour when the segment runs along a cell border


NO_BLOCK_SIDES = np.zeros((0, 2), np.int64)  # a side index without ring blocks: every item is a side
NO_BLOCK_DISKS = np.zeros((0, 3))
NO_BLOCK_BOXES = np.zeros((0, 4))
NO_BLOCKS = (NO_BLOCK_SIDES, NO_BLOCK_DISKS)  # the (sides, disks) of no ring block, for callers


@njit(**LEAF)
def _cell_min(ax, ay, bx, by, k, segs, index, blocks, best, stop_below, stamp, stamp_id):
    """The smaller of ``best`` and AB's distance to the items of cell k of ``index`` not yet
    stamped; stops at the first below ``stop_below``.

    An item ``s < S`` is a side; ``s >= S`` is the block ``s - S`` of a many-sided ring
    (``blocks = (b_sides, b_disk)``: sides ``b_sides[s - S, 0] .. b_sides[s - S, 1] - 1``
    within the disk ``b_disk[s - S]``), whose
    sides are tested only when the disk comes near enough to matter: nearer than ``best`` (no
    ``stop_below``), or than ``stop_below`` (a side beyond it cannot decide whether one is nearer
    than it)."""
    _, start, items = index
    b_sides, b_disk = blocks
    n_segs = segs.shape[0]
    for j in range(start[k], start[k + 1]):
        s = items[j]
        if stamp[s] == stamp_id:
            continue
        stamp[s] = stamp_id
        if s < n_segs:
            d = segment_distance(ax, ay, bx, by, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
            if d < best:
                best = d
                if best < stop_below:
                    return best
            continue
        b = s - n_segs
        limit = best if stop_below == -np.inf else stop_below
        if point_segment_distance(b_disk[b, 0], b_disk[b, 1], ax, ay, bx, by) - b_disk[b, 2] >= limit:
            continue
        for t in range(b_sides[b, 0], b_sides[b, 1]):
            d = segment_distance(ax, ay, bx, by, segs[t, 0], segs[t, 1], segs[t, 2], segs[t, 3])
            if d < best:
                best = d
                if best < stop_below:
                    return best
    return best


@njit(**LEAF)
def edge_min_distance(ax, ay, bx, by, segs, index, blocks, stop_below, stamp, stamp_id):
    """Segment AB's distance (m) to the nearest side the grid lists in the cells it crosses
    (inf: none), walking from A towards B and stopping at the first closer than ``stop_below``
    (with a finite ``stop_below``, a result at or above it says only that no side is nearer
    than it: a ring block beyond it is not looked into).

    The side index lists every side whose capsule of ``planning.tolerance.cell_reach``
    reaches a cell, so a result below that reach is AB's distance to every side. ``stamp``
    (one int per side) and a fresh ``stamp_id`` per call keep a side that is registered in
    several cells from being tested twice.

    Parameters
    ----------
    ax, ay, bx, by : float
        The segment's ends A and B (m).
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    index : CellIndex
        The side index (``planning.geometry.spatial_grid``): cell ``c`` lists the items
        ``items[start[c]:start[c + 1]]``, a side ``s < S`` or a ring block ``s - S``.
    blocks : tuple of ndarray
        ``(b_sides, b_disk)``: the ring blocks' sides and disks
        (``planning.interest_points.graph.RingGroups``; ``NO_BLOCKS`` for an index of sides only).
    stop_below : float
        Stop as soon as a side is closer than this (m); ``-inf``: never.
    stamp : ndarray of int
        One mark per item, reused across calls.
    stamp_id : int
        A value not yet in ``stamp`` (one per call).

    Returns
    -------
    float
        The smallest distance found (m); inf when no side is listed on the way.
    """
    x0, y0, cell, nx, ny = index.geometry
    best = np.inf
    fx0, fy0 = (ax - x0) / cell, (ay - y0) / cell
    fx1, fy1 = (bx - x0) / cell, (by - y0) / cell
    ix_first = min(max(int(math.floor(min(fx0, fx1) - _CELL_EPS)), 0), nx - 1)
    ix_last = min(max(int(math.floor(max(fx0, fx1) + _CELL_EPS)), 0), nx - 1)
    step = 1
    ix_begin, ix_end = ix_first, ix_last
    if fx1 < fx0:  # walk from A towards B so that near blockers end the walk early
        step = -1
        ix_begin, ix_end = ix_last, ix_first
    ydir = 1 if fy1 >= fy0 else -1
    dxf = fx1 - fx0
    ix = ix_begin
    while True:
        if dxf != 0.0:
            xa = max(min(fx0, fx1), ix - _CELL_EPS)
            xb = min(max(fx0, fx1), ix + 1 + _CELL_EPS)
            ya = fy0 + (xa - fx0) * (fy1 - fy0) / dxf
            yb = fy0 + (xb - fx0) * (fy1 - fy0) / dxf
        else:
            ya, yb = fy0, fy1
        ylo = min(max(int(math.floor(min(ya, yb) - _CELL_EPS)), 0), ny - 1)
        yhi = min(max(int(math.floor(max(ya, yb) + _CELL_EPS)), 0), ny - 1)
        if ydir > 0:
            for iy in range(ylo, yhi + 1):
                best = _cell_min(ax, ay, bx, by, iy * nx + ix, segs, index, blocks, best, stop_below, stamp, stamp_id)
                if best < stop_below:
                    return best
        else:
            for iy in range(yhi, ylo - 1, -1):
                best = _cell_min(ax, ay, bx, by, iy * nx + ix, segs, index, blocks, best, stop_below, stamp, stamp_id)
                if best < stop_below:
                    return best
        if ix == ix_end:
            return best
        ix += step


@njit(**LEAF)
def edge_blocked(ax, ay, bx, by, segs, index, blocks, floor_d, stamp, stamp_id):
    """True when segment AB comes closer than ``floor_d`` to a side (eq. 9 fails): the walk of
    ``edge_min_distance``, stopped at the first such side.

    Parameters
    ----------
    ax, ay, bx, by : float
        The segment's ends A and B (m).
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    index : CellIndex
        The side index: cell ``c`` lists the items ``items[start[c]:start[c + 1]]``, a side
        ``s < S`` or a ring block ``s - S`` (``planning.interest_points.graph.InterestGraph.edge_sides``).
    blocks : tuple of ndarray
        ``(b_sides, b_disk)``: the ring blocks' sides and disks (``NO_BLOCKS``: none).
    floor_d : float
        The clearance floor (m), ``planning.tolerance.clearance_floor(rho)``: eq. (9) holds
        at distances >= it.
    stamp : ndarray of int
        One mark per item, reused across calls.
    stamp_id : int
        A value not yet in ``stamp`` (one per call).

    Returns
    -------
    bool
        True when some side is closer than ``floor_d`` to AB.
    """
    return edge_min_distance(ax, ay, bx, by, segs, index, blocks, floor_d, stamp, stamp_id) < floor_d


@njit(cache=True)
def polyline_clearance(legs, segs, index, reach):
    """The smallest distance (m) from any leg (K, 4) to any side the grid lists (inf: none).

    First over the sides listed on each leg's way (``edge_min_distance``: exact when below
    ``reach``); when every leg keeps more, over the cells within that distance of each leg's
    box (a nearer side's box, and so its cells, lies within it). A side the grid does not list
    at all (the grid covers every side) cannot be missed.

    Parameters
    ----------
    legs : ndarray, shape (K, 4)
        The path's segments (m).
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    index : CellIndex
        The side index.
    reach : float
        How far past a side the index lists it (m), ``planning.tolerance.cell_reach``.

    Returns
    -------
    float
        The smallest distance (m); inf when no side is listed anywhere on the way.
    """
    x0, y0, cell, nx, ny = index.geometry
    stamp = np.zeros(segs.shape[0], np.int64)
    best = np.inf
    stamp_id = 0
    for k in range(legs.shape[0]):
        stamp_id += 1
        d = edge_min_distance(
            legs[k, 0],
            legs[k, 1],
            legs[k, 2],
            legs[k, 3],
            segs,
            index,
            (NO_BLOCK_SIDES, NO_BLOCK_DISKS),
            -np.inf,
            stamp,
            stamp_id,
        )
        best = min(best, d)
    if best < reach or not np.isfinite(best):
        return best  # exact (below the reach), or nothing listed anywhere on the way (inf)
    # every leg keeps more than the reach: a nearer side lies in the cells within ``best`` of a leg
    for k in range(legs.shape[0]):
        stamp_id += 1
        ax, ay, bx, by = legs[k, 0], legs[k, 1], legs[k, 2], legs[k, 3]
        ix0 = min(max(int(math.floor((min(ax, bx) - best - x0) / cell)), 0), nx - 1)
        ix1 = min(max(int(math.floor((max(ax, bx) + best - x0) / cell)), 0), nx - 1)
        iy0 = min(max(int(math.floor((min(ay, by) - best - y0) / cell)), 0), ny - 1)
        iy1 = min(max(int(math.floor((max(ay, by) + best - y0) / cell)), 0), ny - 1)
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                best = _cell_min(
                    ax,
                    ay,
                    bx,
                    by,
                    iy * nx + ix,
                    segs,
                    index,
                    (NO_BLOCK_SIDES, NO_BLOCK_DISKS),
                    best,
                    -np.inf,
                    stamp,
                    stamp_id,
                )
    return best


@njit(cache=True)
def points_clear(points, segs, index, b_sides, b_box, floor_d):
    """Mask of the points at ``>= floor_d`` from every side (their own cell lists the candidates;
    a ring block's sides only when its box comes that near).

    Parameters
    ----------
    points : ndarray, shape (K, 2)
        Points (m).
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    index : CellIndex
        The side index: cell ``c`` lists the items ``items[start[c]:start[c + 1]]``, a side
        ``s < S`` or a ring block ``s - S`` (``planning.interest_points.graph.InterestGraph.edge_sides``).
    b_sides, b_box : ndarray
        The ring blocks' sides and boxes ``(xmin, ymin, xmax, ymax)`` (``planning.interest_points.graph.
        RingGroups``; ``NO_BLOCK_SIDES`` and an empty (0, 4) array: none).
    floor_d : float
        The clearance floor (m), ``planning.tolerance.clearance_floor(rho)``: eq. (9) holds
        at distances >= it.

    Returns
    -------
    ndarray of bool, shape (K,)
        True where the point keeps ``floor_d`` from every side.
    """
    (x0, y0, cell, nx, ny), start, items = index
    out = np.ones(points.shape[0], np.bool_)
    n_segs = segs.shape[0]
    floor2 = floor_d * floor_d
    for i in range(points.shape[0]):
        px, py = points[i, 0], points[i, 1]
        k = cell_of_point(px, py, x0, y0, cell, nx, ny)
        if k < 0:
            continue  # outside the grid: farther than rho from every side by construction
        for j in range(start[k], start[k + 1]):
            s = items[j]
            if s < n_segs:
                if point_segment_distance(px, py, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3]) < floor_d:
                    out[i] = False
                    break
                continue
            b = s - n_segs
            gx = max(b_box[b, 0] - px, 0.0, px - b_box[b, 2])
            gy = max(b_box[b, 1] - py, 0.0, py - b_box[b, 3])
            if gx * gx + gy * gy >= floor2:
                continue  # the block's box keeps the floor: so do its sides
            for t in range(b_sides[b, 0], b_sides[b, 1]):
                if point_segment_distance(px, py, segs[t, 0], segs[t, 1], segs[t, 2], segs[t, 3]) < floor_d:
                    out[i] = False
                    break
            if not out[i]:
                break
    return out


def admissible_mask(edges: np.ndarray, segments: np.ndarray, rho: float, chunk: int = 512) -> np.ndarray:
    """Eq. (9) for every edge (K, 4) against every side (S, 4), exhaustively -> bool (K,).

    Parameters
    ----------
    edges : ndarray, shape (K, 4)
        Candidate edges, rows ``x1, y1, x2, y2`` (m).
    segments : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    rho : float
        The safety distance rho (m).
    chunk : int
        Edges tested at a time (memory: ``chunk * S`` doubles).

    Returns
    -------
    ndarray of bool, shape (K,)
        True where the edge keeps rho from every side (eq. 9).
    """
    e = np.asarray(edges, dtype=float).reshape(-1, 4)
    s = np.asarray(segments, dtype=float).reshape(-1, 4)
    if len(s) == 0:
        return np.ones(len(e), dtype=bool)
    floor_d = clearance_floor(rho)
    out = np.empty(len(e), dtype=bool)
    for i in range(0, len(e), chunk):
        out[i : i + chunk] = segment_distances(e[i : i + chunk], s).min(axis=1) >= floor_d
    return out
