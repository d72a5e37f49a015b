"""A* heuristic that knows the large obstacles: the way round a convex shadow, not straight through.

With the straight-line heuristic, A* round one large obstacle (a curved facade, a circle of
5000 sides, a blocked region of the mission's map) expands both sides of it up to the optimum:
every vertex on the ring has ``g + |v B|`` below the path's length. Here a few large obstacles
each get a **shadow**: a convex polygon K that no admissible path enters, i.e. every point of
its interior is closer than the clearance floor to a side, or inside an obstacle. For such a K,
the shortest way from v to B that avoids K's interior (two tangents and the boundary between,
``geodesic_around``) is a lower bound on every admissible path, and it is consistent (a
shortest-path distance in the plane less K, and every admissible edge lies in that plane), as
is the largest of several. Lengths do not change; only the vertices A* need expand.

K is the convex hull of points on the obstacle's rho-offset (each corner moved by the floor
along its sides' outward normals: within the floor of that corner), decimated to at most
``SHADOW_VERTICES`` (a subset of a convex polygon's vertices spans a polygon inside it). For a
convex obstacle that hull lies in the offset; for a non-convex one (``_ring_shadow``) it, or the
hull of the corners, is kept only when shapely finds it inside the obstacle grown by a little
less than the floor (chords of the buffer's arcs lie inside the true offset): a U or a
courtyard, whose hull holds free space, gets none.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import shapely

from uavplan.mapping.jit import njit
from uavplan.mapping.obstacle_map import ObstacleMap, ring_is_convex
from uavplan.mapping.rectangle import corners_of
from uavplan.planning.compiled import LEAF
from uavplan.planning.geometry.convex_hull import hull_indices, signed_area
from uavplan.planning.geometry.segment_distance import norm

SHADOW_VERTICES = 64  # a shadow's polygon is decimated to at most this many vertices
SHADOW_MAX = 16  # at most this many obstacles get one (the largest by perimeter)
SHADOW_CHECK_MAX = 1000  # a non-convex obstacle of more corners is not checked (shapely's cost): no shadow
SHADOW_MIN_PERIMETER = 40.0  # in rho: an obstacle of a smaller perimeter gets none (no detour worth it)
_INSIDE_RTOL = 1e-9  # relative area of K outside the grown obstacle taken as rounding
_BUFFER_RTOL = 1e-6  # the containment test grows the obstacle by the floor less this (relative)


class Shadows(NamedTuple):
    """Convex shadows in CSR form: shadow k has the counter-clockwise vertices
    ``verts[start[k]:start[k + 1]]`` (m), ``cum`` the boundary length from its first vertex to
    each (m), ``perimeter[k]`` its whole boundary and ``disk[k]`` an enclosing disk
    ``(cx, cy, radius)`` (m). A named tuple: one kernel argument."""

    verts: np.ndarray
    start: np.ndarray
    cum: np.ndarray
    perimeter: np.ndarray
    disk: np.ndarray

    @classmethod
    def none(cls) -> Shadows:
        """No shadow (Dijkstra, or no large obstacle).

        Returns
        -------
        Shadows
            Empty arrays of the right shapes.
        """
        return cls(np.zeros((0, 2)), np.zeros(1, np.int64), np.zeros(0), np.zeros(0), np.zeros((0, 3)))

    @classmethod
    def of_map(cls, obstacle_map: ObstacleMap, floor_d: float) -> Shadows:
        """The shadows of the map's largest obstacles (``SHADOW_MAX`` of perimeter at least
        ``SHADOW_MIN_PERIMETER`` floors), each holding no point of free space.

        Parameters
        ----------
        obstacle_map : ObstacleMap
            The obstacles (m).
        floor_d : float
            The clearance floor (m): admissible paths keep at least this from every side.

        Returns
        -------
        Shadows
            The shadows found (possibly none).
        """
        n_rect = len(obstacle_map.rectangles)
        n_obstacles = n_rect + len(obstacle_map.polygons)
        segs = obstacle_map.segments()
        if n_obstacles == 0 or floor_d <= 0.0 or len(segs) == 0:
            return cls.none()
        length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
        perimeter = np.bincount(obstacle_map.side_owners(), weights=length, minlength=n_obstacles + 1)[:n_obstacles]
        order = [
            int(i)
            for i in np.argsort(-perimeter, kind="stable")[:SHADOW_MAX]
            if perimeter[i] >= SHADOW_MIN_PERIMETER * floor_d
        ]
        rects = [i for i in order if i < n_rect]
        grow = floor_d * (1.0 - 2.0 * _BUFFER_RTOL)
        polys = list(_offset_rings(corners_of([obstacle_map.rectangles[i] for i in rects]), grow))  # all at once
        polys += [
            k
            for k in (
                _ring_shadow(p.exterior, bool(p.holes), p.to_shapely, floor_d)
                for p in (obstacle_map.polygons[i - n_rect] for i in order if i >= n_rect)
            )
            if k is not None
        ]
        return cls.of_polygons(polys) if polys else cls.none()

    @classmethod
    def of_polygons(cls, polys: list) -> Shadows:
        """Shadows from convex polygons (ccw vertices, m).

        Parameters
        ----------
        polys : list of ndarray, shape (m, 2)
            The polygons, counter-clockwise.

        Returns
        -------
        Shadows
            Their CSR arrays, boundary lengths and enclosing disks.
        """
        verts = np.ascontiguousarray(np.vstack(polys), dtype=float)
        start = np.concatenate([[0], np.cumsum([len(p) for p in polys])]).astype(np.int64)
        cum, perimeter, disk = _boundary_lengths(verts, start)
        return cls(verts, start, cum, perimeter, disk)


@njit(cache=True)
def _boundary_lengths(verts, start):
    """Each polygon's boundary length from its first vertex to each vertex, its perimeter and an
    enclosing disk about its vertices' mean (radius widened by 1e-9 against rounding), m."""
    k = start.shape[0] - 1
    cum = np.empty(verts.shape[0])
    perimeter = np.empty(k)
    disk = np.empty((k, 3))
    for p in range(k):
        a, b = start[p], start[p + 1]
        total, cx, cy = 0.0, 0.0, 0.0
        for i in range(a, b):
            j = i + 1 if i + 1 < b else a
            cum[i] = total
            total += norm(verts[j, 0] - verts[i, 0], verts[j, 1] - verts[i, 1])
            cx += verts[i, 0]
            cy += verts[i, 1]
        cx, cy = cx / (b - a), cy / (b - a)
        radius = 0.0
        for i in range(a, b):
            radius = max(radius, norm(verts[i, 0] - cx, verts[i, 1] - cy))
        perimeter[p] = total
        disk[p, 0], disk[p, 1], disk[p, 2] = cx, cy, radius * (1.0 + 1e-9)
    return cum, perimeter, disk


def _decimated(ring: np.ndarray) -> np.ndarray:
    """At most ``SHADOW_VERTICES`` of a convex ring's vertices, evenly taken (in order)."""
    if len(ring) > SHADOW_VERTICES:
        ring = ring[np.linspace(0, len(ring), SHADOW_VERTICES, endpoint=False).astype(int)]
    return np.ascontiguousarray(ring)


def _ccw(ring: np.ndarray) -> np.ndarray:
    """The ring (not closed) counter-clockwise: reversed when its signed area is negative."""
    return ring[::-1] if signed_area(ring) < 0.0 else ring


def _ccw_exterior(shape: shapely.Polygon) -> np.ndarray:
    """The exterior ring's corners, counter-clockwise, not closed."""
    return np.asarray(shapely.geometry.polygon.orient(shape, 1.0).exterior.coords)[:-1]


def _offset_rings(rings: np.ndarray, grow: float) -> np.ndarray:
    """Ccw rings' corners (..., m, 2) each moved by ``grow`` along the outward normal of the side
    before it, then of the side after it (..., 2 m, 2): points within ``grow`` of a corner, in
    ccw order (for a convex ring, a convex polygon inside the ring grown by ``grow``). A side
    of no length has no normal: its corner stays."""
    edge = np.roll(rings, -1, axis=-2) - rings
    length = np.hypot(edge[..., 0], edge[..., 1])[..., None]
    normal = np.stack([edge[..., 1], -edge[..., 0]], axis=-1) / np.where(length > 0, length, 1.0)
    pts = np.empty(rings.shape[:-2] + (2 * rings.shape[-2], 2))
    pts[..., 0::2, :] = rings + grow * np.roll(normal, 1, axis=-2)
    pts[..., 1::2, :] = rings + grow * normal
    return pts


def _offset_ring(ring: np.ndarray, grow: float) -> np.ndarray:
    """``_offset_rings`` of one ccw ring, its repeated corners dropped first, decimated."""
    ring = ring[np.any(np.roll(ring, -1, axis=0) != ring, axis=1)]
    return _decimated(_offset_rings(ring[None], grow)[0])


def _pockets(ring: np.ndarray) -> tuple[float, np.ndarray] | None:
    """The ring's convex hull (indices into ``ring``, ccw) and how far (m) a point of it can be
    from the polygon, when every pocket (the region between a hull edge, the lid, and the part
    of the ring it skips) is a triangle: at most half the longest such lid (a point of the
    triangle lies on a segment from the skipped corner to the lid, along which the distance to
    either side grows at most linearly from 0; at the lid, one of the two sides is within half
    the lid). A pocket whose skipped corners all lie on the lid (straight on) is none. None when
    a pocket skips more than one corner off the lid (a notch, a U: no cheap bound).

    Parameters
    ----------
    ring : ndarray, shape (n, 2)
        The corners, counter-clockwise, not closed, distinct.

    Returns
    -------
    (depth, hull) or None
        The bound (m; 0 for a convex ring) and the hull's corner indices, or None.
    """
    idx = hull_indices(ring, np.lexsort((ring[:, 1], ring[:, 0])))
    if len(idx) < 3:
        return None
    n = len(ring)
    idx = np.roll(idx, -int(np.argmin(idx)))  # the ring's order from its lowest hull corner
    if np.any(np.diff(idx) <= 0):
        return None  # not in the ring's order: not a simple ring
    ends = np.append(idx[1:], idx[0] + n)
    gap = ends - idx
    a, b = ring[idx % n], ring[ends % n]
    lid = b - a
    depth = 0.0
    two = np.flatnonzero(gap == 2)
    if len(two):
        mid = ring[(idx[two] + 1) % n]
        off = np.abs(lid[two, 0] * (mid[:, 1] - a[two, 1]) - lid[two, 1] * (mid[:, 0] - a[two, 0]))
        bent = off > 1e-12 * np.einsum("ij,ij->i", lid[two], lid[two])
        depth = 0.5 * float(np.hypot(lid[two, 0], lid[two, 1])[bent].max(initial=0.0))
    for k in np.flatnonzero(gap > 2).tolist():  # a pocket of more corners: none unless straight on
        skipped = ring[np.arange(idx[k] + 1, ends[k]) % n]
        off = np.abs(lid[k, 0] * (skipped[:, 1] - a[k, 1]) - lid[k, 1] * (skipped[:, 0] - a[k, 0]))
        if np.any(off > 1e-12 * float(lid[k] @ lid[k])):
            return None
    return depth, idx


def _ring_shadow(ring, holes: bool, shape_of, floor_d: float) -> np.ndarray | None:
    """The shadow of an obstacle with the exterior ``ring`` (closed or not, either sense) and,
    if ``holes``, courtyards; ``shape_of()`` gives its shapely polygon, built only for the last
    resort. A convex ring gets its offset corners, which lie in its offset by construction. A
    ring without holes whose pockets are triangles no deeper than the floor (``_pockets``: a
    star, spikes) gets its hull's corners offset by the floor less that depth (every point of
    that grown hull lies within the floor of the polygon). Otherwise, for at most
    ``SHADOW_CHECK_MAX`` corners, the hull of its offset corners or of its corners if shapely
    finds either inside the obstacle grown by a little less than the floor (a U, a courtyard
    get none); a larger one gets none (GEOS's buffer of a star of 5000 sides alone takes
    seconds)."""
    ring = np.asarray(ring, dtype=float)
    if len(ring) > 1 and np.array_equal(ring[0], ring[-1]):
        ring = ring[:-1]
    grow = floor_d * (1.0 - 2.0 * _BUFFER_RTOL)
    ccw = np.ascontiguousarray(_ccw(ring))
    if not holes and ring_is_convex(ring):
        return _offset_ring(ccw, grow)
    if not holes and len(ring) >= 3:
        pockets = _pockets(ccw)
        if pockets is not None and pockets[0] < grow:
            return _offset_ring(ccw[pockets[1]], grow - pockets[0])
    if len(ring) > SHADOW_CHECK_MAX:
        return None
    shape = shape_of()
    grown = shape.buffer(floor_d * (1.0 - _BUFFER_RTOL), quad_segs=8)
    for points in (_offset_ring(ccw, grow), ccw):
        hull = shapely.convex_hull(shapely.multipoints(points))
        if not isinstance(hull, shapely.Polygon):
            continue
        k = shapely.Polygon(_decimated(_ccw_exterior(hull)))
        if k.is_valid and k.area > 0 and k.difference(grown).area <= _INSIDE_RTOL * k.area:
            return _ccw_exterior(k)
    return None


def shadow_of(shape: shapely.Polygon, floor_d: float) -> np.ndarray | None:
    """A convex polygon (ccw vertices, m) whose interior holds no point at least ``floor_d``
    from the obstacle, or None (``_ring_shadow`` says how it is found).

    Parameters
    ----------
    shape : shapely.Polygon
        The obstacle.
    floor_d : float
        The clearance floor (m).

    Returns
    -------
    ndarray, shape (m, 2), or None
        The shadow's vertices, counter-clockwise.
    """
    if shape.is_empty or shape.area <= 0.0:
        return None
    return _ring_shadow(shape.exterior.coords, bool(shape.interiors), lambda: shape, floor_d)


@njit(**LEAF)
def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


@njit(**LEAF)
def _crosses_interior(px, py, gx, gy, verts, first, end):
    """Whether the segment P G passes through the convex polygon's interior (Cyrus-Beck)."""
    dx, dy = gx - px, gy - py
    t0, t1 = 0.0, 1.0
    for i in range(first, end):
        j = i + 1 if i + 1 < end else first
        ex, ey = verts[j, 0] - verts[i, 0], verts[j, 1] - verts[i, 1]
        if ex == 0.0 and ey == 0.0:
            continue  # a repeated corner bounds nothing
        # inside (left of the ccw edge): cross(e, x - v_i) > 0 along x = P + t d
        num = _cross(ex, ey, px - verts[i, 0], py - verts[i, 1])
        den = _cross(ex, ey, dx, dy)
        if den == 0.0:
            if num <= 0.0:
                return False  # parallel and outside (or on) this edge's line
            continue
        t = -num / den
        if den > 0.0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 >= t1:
            return False
    return t1 - t0 > 1e-12


@njit(**LEAF)
def _tangent(px, py, verts, first, end, left):
    """The vertex where the tangent from P touches the polygon with the polygon on the ray's
    left (``left``) or right."""
    best = first
    for i in range(first + 1, end):
        c = _cross(verts[best, 0] - px, verts[best, 1] - py, verts[i, 0] - px, verts[i, 1] - py)
        if (c < 0.0) if left else (c > 0.0):
            best = i
    return best


@njit(**LEAF)
def geodesic_around(px, py, gx, gy, verts, first, end, cum, perimeter):
    """The length (m) of the shortest way from P to G that does not enter the interior of the
    convex polygon ``verts[first:end]`` (counter-clockwise; ``cum`` its boundary lengths from
    ``first``, ``perimeter`` the whole). P and G outside it.

    Parameters
    ----------
    px, py, gx, gy : float
        P and G (m).
    verts : ndarray, shape (M, 2)
        Polygon vertices (m).
    first, end : int
        The polygon's vertices are ``verts[first:end]``.
    cum : ndarray, shape (M,)
        Boundary length from the polygon's first vertex to each (m).
    perimeter : float
        The polygon's boundary length (m).

    Returns
    -------
    float
        ``|P G|`` when the segment misses the interior, else the shorter of the two ways round:
        P's tangent, the boundary, G's tangent.
    """
    straight = norm(gx - px, gy - py)
    if end - first < 3 or not _crosses_interior(px, py, gx, gy, verts, first, end):
        return straight
    best = math.inf
    for ccw in (True, False):
        a = _tangent(px, py, verts, first, end, ccw)  # the polygon on the left: the way goes ccw
        b = _tangent(gx, gy, verts, first, end, not ccw)
        along = cum[b] - cum[a] if ccw else cum[a] - cum[b]
        if along < 0.0:
            along += perimeter
        way = norm(verts[a, 0] - px, verts[a, 1] - py) + along + norm(gx - verts[b, 0], gy - verts[b, 1])
        best = min(best, way)
    return max(best, straight)


@njit(**LEAF)
def shadow_distance(px, py, gx, gy, shadows):
    """The largest ``geodesic_around`` over the shadows whose disk the segment P G meets
    (``|P G|`` when none does): a lower bound (m) on any admissible path from P to G.

    Parameters
    ----------
    px, py, gx, gy : float
        P and G (m).
    shadows : Shadows
        The shadows.

    Returns
    -------
    float
        The bound (m).
    """
    verts, start, cum, perimeter, disk = shadows
    dx, dy = gx - px, gy - py
    dd = dx * dx + dy * dy
    out = norm(dx, dy)
    for k in range(disk.shape[0]):
        cx, cy = disk[k, 0] - px, disk[k, 1] - py
        t = min(max((cx * dx + cy * dy) / dd, 0.0), 1.0) if dd > 0.0 else 0.0
        if norm(cx - t * dx, cy - t * dy) >= disk[k, 2]:
            continue
        out = max(out, geodesic_around(px, py, gx, gy, verts, start[k], start[k + 1], cum, perimeter[k]))
    return out
