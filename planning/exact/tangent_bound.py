"""A sound bound on how far a tangent can leave a rho-disc, per direction: the exact method's
visibility bound (``planning.exact.tangent_search``).

The tangents leaving the disc (centre c, radius r) in the sense s form a family of rays: the
ray of direction theta starts at ``t = c + s r (sin theta, -cos theta)`` and runs along
``u = (cos theta, sin theta)``, the centre at s r on its left. For a point p at distance D
from c in the direction theta_p, the ray's line has p at the signed offset
``side(p) = D sin(theta_p - theta) + s r`` (left positive) and passes p's foot
``D cos(theta_p - theta)`` from t. Two ways a side certainly blocks a direction (the tangent
comes closer than the floor to it; this bound uses a radius ``f`` a little below the floor):

- **a side's end** p, D > r + f: for theta with ``|side(p)| < f`` and p ahead, i.e. theta
  strictly between ``theta_p + s asin((r - f) / D)`` and ``theta_p + s asin((r + f) / D)``,
  the ray passes within f of p before it has gone D (its foot);
- **a side crossed** (ends p1, p2, both farther than r): within the directions where both
  ends are ahead, ``side(p)`` changes sign only at ``theta_p + s asin(r / D)``, so for theta
  strictly between the two ends' such directions (an arc shorter than a quarter turn here),
  the line separates the ends and the ray crosses the side before it has gone the farther
  end's distance.

Directions are split into bins; a bin lying wholly inside such a cone keeps the least
distance. A tangent longer than its bin's distance is blocked, so it is not made at all. Only
the sides listed in the cells near the disc are swept (``NEAR_CELLS``): a sound bound needs
no side, a tight one the near ones.
"""

from __future__ import annotations

import math

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF
from uavplan.planning.geometry.spatial_grid import items_in_box

TANGENT_BINS = 720  # half-degree bins of the travel direction
NEAR_CELLS = 2  # the sides of the cells this many cells round the disc's own are swept
BIN_MARGIN = 1e-9  # rad: a bin must lie inside a cone by this much (directions come from atan2)
QUARTER = 0.5 * math.pi


@njit(**LEAF)
def _mark(bound, lo, hi, dist):
    """Give every bin lying wholly within the directions ``lo .. hi`` (rad, lo < hi, hi - lo <
    pi) at most the distance ``dist`` (m)."""
    n_bins = bound.shape[0]
    w = 2.0 * math.pi / n_bins
    lo += BIN_MARGIN
    hi -= BIN_MARGIN
    if hi <= lo:
        return
    first = int(math.ceil((lo + math.pi) / w))
    last = int(math.floor((hi + math.pi) / w)) - 1  # the last bin whose end is within hi
    for b in range(first, last + 1):
        k = b % n_bins
        if dist < bound[k]:
            bound[k] = dist


@njit(**LEAF)
def _end_cone(bound, px, py, s, r, f, qx, qy):
    """The cone of directions that pass within f of the side's end q (``_mark``)."""
    dx, dy = qx - px, qy - py
    d = math.sqrt(dx * dx + dy * dy)
    if d <= r + f:
        return
    theta = math.atan2(dy, dx)
    a, b = theta + s * math.asin((r - f) / d), theta + s * math.asin((r + f) / d)
    _mark(bound, min(a, b), max(a, b), d)


@njit(**LEAF)
def _crossing_cone(bound, px, py, s, r, x1, y1, x2, y2):
    """The cone of directions whose tangent crosses the side (``_mark``), both ends ahead."""
    d1 = math.sqrt((x1 - px) ** 2 + (y1 - py) ** 2)
    d2 = math.sqrt((x2 - px) ** 2 + (y2 - py) ** 2)
    if d1 <= r or d2 <= r:
        return
    t1, t2 = math.atan2(y1 - py, x1 - px), math.atan2(y2 - py, x2 - px)
    z1, z2 = t1 + s * math.asin(r / d1), t2 + s * math.asin(r / d2)  # where each end's offset is 0
    gap = (z2 - z1 + math.pi) % (2.0 * math.pi) - math.pi  # from z1 to z2 the short way
    if abs(gap) >= QUARTER:
        return
    lo, hi = (z1, z1 + gap) if gap > 0.0 else (z1 + gap, z1)
    for theta_p in (t1, t2):  # both ends ahead over the whole cone: within a quarter turn of both edges
        for edge in (lo, hi):
            if abs((theta_p - edge + math.pi) % (2.0 * math.pi) - math.pi) >= QUARTER:
                return
    _mark(bound, lo, hi, max(d1, d2))


@njit(**LEAF)
def tangent_bound(px, py, s, r, f, segs, sides, stamp, stamp_id, scratch, bound):
    """Fill ``bound`` (one distance per bin of travel direction, m; inf: no bound) for the
    tangents leaving the disc (centre P, radius r) in the sense s, from the sides near it.

    Parameters
    ----------
    px, py, s, r : float
        The disc's centre (m), the sense (+1 counter-clockwise, -1 clockwise), its radius (m).
    f : float
        The radius within which a side certainly blocks (m): a little below the clearance floor.
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    sides : CellIndex
        The side grid and its side lists (``planning.geometry.spatial_grid``).
    stamp : ndarray of int
        One mark per side, reused across calls.
    stamp_id : int
        A value not yet in ``stamp``.
    scratch : ndarray of int
        Room for every side.
    bound : ndarray, shape (B,)
        Written: bin k covers directions ``-pi + k 2 pi / B`` onwards (rad).
    """
    bound[:] = np.inf
    reach = NEAR_CELLS * sides.geometry.cell  # the cells NEAR_CELLS round the disc's own
    for q in range(items_in_box(px - reach, py - reach, px + reach, py + reach, sides, stamp, stamp_id, scratch)):
        e = scratch[q]
        x1, y1, x2, y2 = segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3]
        _end_cone(bound, px, py, s, r, f, x1, y1)
        _end_cone(bound, px, py, s, r, f, x2, y2)
        _crossing_cone(bound, px, py, s, r, x1, y1, x2, y2)


@njit(**LEAF)
def bound_of(bound, ux, uy):
    """The bound (m) for the travel direction u.

    Parameters
    ----------
    bound : ndarray, shape (B,)
        From ``tangent_bound``.
    ux, uy : float
        The direction (unit).

    Returns
    -------
    float
        The distance beyond which a tangent in that direction is certainly blocked (m).
    """
    n_bins = bound.shape[0]
    b = int((math.atan2(uy, ux) + math.pi) / (2.0 * math.pi / n_bins))
    return bound[min(max(b, 0), n_bins - 1)]
