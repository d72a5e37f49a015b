"""Convex hulls, compiled: a polygon's hull, and whether a point lies in one (O(log n)); a
ring's signed area; and which of many rings are convex.

``planning.search.shadows`` bounds A*'s heuristic by hulls; ``planning.geometry.containment`` passes over the
points outside a many-sided obstacle's hull without walking its sides (a point outside the
hull is outside the obstacle).
"""

from __future__ import annotations

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF


def signed_area(corners: np.ndarray) -> float:
    """The signed area (m^2) a ring of corners (n, 2, not closed) encloses, by the shoelace
    formula: positive counter-clockwise.

    Parameters
    ----------
    corners : ndarray, shape (n, 2)
        The ring's corners (m).

    Returns
    -------
    float
        The area, negative for a clockwise ring (0 for fewer than 3 corners).
    """
    x, y = corners[:, 0], corners[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


@njit(cache=True)
def hull_indices(pts, order):
    """The convex hull's corners as indices into ``pts``, counter-clockwise, collinear points
    left out (Andrew's monotone chain over ``order``, the points sorted by x then y).

    Parameters
    ----------
    pts : ndarray, shape (n, 2)
        The points (m).
    order : ndarray of int
        Their indices sorted by x, then y (``np.lexsort((pts[:, 1], pts[:, 0]))``).

    Returns
    -------
    ndarray of int
        The hull's corners, counter-clockwise.
    """
    n = order.shape[0]
    out = np.empty(2 * n + 1, np.int64)
    k = 0
    for sweep in range(2):  # the lower chain left to right, then the upper one back
        base = k
        for t in range(n):
            i = order[t] if sweep == 0 else order[n - 1 - t]
            while k >= base + 2:
                a, b = out[k - 2], out[k - 1]
                cross = (pts[b, 0] - pts[a, 0]) * (pts[i, 1] - pts[a, 1]) - (pts[b, 1] - pts[a, 1]) * (
                    pts[i, 0] - pts[a, 0]
                )
                if cross > 0.0:
                    break
                k -= 1
            out[k] = i
            k += 1
        k -= 1  # each chain's last point starts the other
    return out[:k].copy()


@njit(**LEAF)
def outside_convex(px, py, hull, a, b):
    """Whether (px, py) lies strictly outside the convex polygon ``hull[a:b]`` (counter-
    clockwise, at least 3 corners): the wedge at ``hull[a]`` holding the point found by
    bisection, then its far side. A point on the boundary is not outside (rounding there may
    go either way; callers test such points in full).

    Parameters
    ----------
    px, py : float
        The point (m).
    hull : ndarray, shape (H, 2)
        Hull corners (m), several hulls one after another.
    a, b : int
        This hull's corners ``a .. b - 1``.

    Returns
    -------
    bool
        True when the point is outside.
    """
    x0, y0 = hull[a, 0], hull[a, 1]
    qx, qy = px - x0, py - y0
    n = b - a
    if (hull[a + 1, 0] - x0) * qy - (hull[a + 1, 1] - y0) * qx < 0.0:
        return True  # right of the first side
    if (hull[b - 1, 0] - x0) * qy - (hull[b - 1, 1] - y0) * qx > 0.0:
        return True  # left of the last corner's ray: beyond the closing side
    lo, hi = 1, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if (hull[a + mid, 0] - x0) * qy - (hull[a + mid, 1] - y0) * qx >= 0.0:
            lo = mid
        else:
            hi = mid
    ux, uy = hull[a + lo, 0], hull[a + lo, 1]
    return (hull[a + hi, 0] - ux) * (py - uy) - (hull[a + hi, 1] - uy) * (px - ux) < 0.0


@njit(**LEAF)
def _shoelace(pts, idx, a, b):
    """Twice the signed area (m^2) of the ring ``pts[idx[a:b]]``, by the shoelace formula."""
    total = 0.0
    for t in range(a, b):
        i, j = idx[t], idx[a + (t - a + 1) % (b - a)]
        total += pts[i, 0] * pts[j, 1] - pts[j, 0] * pts[i, 1]
    return total


@njit(cache=True)
def rings_convex(corners, first, count, rtol):
    """Which rings are convex: ring k is ``corners[first[k] : first[k] + count[k]]`` (not
    closed), and it is convex when its hull's area exceeds its own by at most ``rtol`` of it
    (slightly concave rounding still counts). One compiled pass over every ring, for the maps of
    tens of thousands of polygons that a Python loop per ring took seconds over.

    Parameters
    ----------
    corners : ndarray, shape (M, 2)
        Every ring's corners one after another (m).
    first, count : ndarray of int, shape (K,)
        Where each ring starts in ``corners`` and how many corners it has.
    rtol : float
        The relative tolerance on the area.

    Returns
    -------
    ndarray of bool, shape (K,)
        True for a convex ring.
    """
    out = np.zeros(first.shape[0], np.bool_)
    for k in range(first.shape[0]):
        pts = corners[first[k] : first[k] + count[k]]
        by_y = np.argsort(pts[:, 1], kind="mergesort")
        order = by_y[np.argsort(pts[by_y, 0], kind="mergesort")]  # by x, then y
        hull = hull_indices(pts, order)
        ring = np.arange(pts.shape[0])
        own = abs(_shoelace(pts, ring, 0, pts.shape[0]))
        out[k] = abs(_shoelace(pts, hull, 0, hull.shape[0])) <= own * (1.0 + rtol)
    return out
