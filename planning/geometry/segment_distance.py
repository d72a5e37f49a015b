"""Exact Euclidean distances between points and segments, and between segments.

Eq. (9) admits an edge P1P2 iff ``d(C_i D_i, P1 P2) >= rho`` for every obstacle side. Two forms:

- :func:`segment_distance`, scalar, compiled with numba so that the graph search
  (``planning.search.lazy_search``) calls it per candidate edge; ``segment_distance.py_func`` is the
  same code run as plain Python. One definition serves both.
- :func:`segment_distances`, numpy-vectorised over all pairs of two segment arrays (the loop
  is in C, as shapely 2 does it), for batch work: exhaustive graphs, path clearance.
"""

from __future__ import annotations

import math

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF

_SQUARE_MIN, _SQUARE_MAX = 1e-290, 1e290  # x^2 + y^2 neither underflows nor overflows between these


@njit(cache=True, inline="always")
def norm(x: float, y: float) -> float:
    """``sqrt(x^2 + y^2)``: libm's ``hypot`` (scaled, correctly rounded, some 20 ns) only where
    the squares could underflow or overflow; the plain form elsewhere (within 2 ulp of it,
    far inside every tolerance here, and a fifth of the search's time on many-sided worlds).

    Parameters
    ----------
    x, y : float
        The vector.

    Returns
    -------
    float
        Its length.
    """
    q = x * x + y * y
    if _SQUARE_MIN < q < _SQUARE_MAX:
        return math.sqrt(q)
    return math.hypot(x, y)


@njit(**LEAF)
def point_segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance (m) from point P to segment AB (AB may be a single point).

    Parameters
    ----------
    px, py : float
        The point P (m).
    ax, ay, bx, by : float
        The segment's ends A and B (m).
    """
    vx, vy = bx - ax, by - ay
    wx, wy = px - ax, py - ay
    vv = vx * vx + vy * vy
    t = 0.0 if vv == 0.0 else (wx * vx + wy * vy) / vv
    t = min(1.0, max(0.0, t))
    return norm(wx - t * vx, wy - t * vy)


@njit(**LEAF)
def segment_distance(ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float) -> float:
    """Distance (m) between segments AB and CD: 0 if they cross, else the closest endpoint pair.

    Parameters
    ----------
    ax, ay, bx, by : float
        The first segment's ends (m).
    cx, cy, dx, dy : float
        The second segment's ends (m).

    Examples
    --------
    >>> segment_distance(0, 0, 10, 0, 5, 3, 5, 8)
    3.0
    >>> segment_distance(0, 0, 10, 0, 5, -1, 5, 1)
    0.0
    """
    d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    if ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and ((d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)):
        return 0.0  # proper crossing; touching cases give 0 through the endpoint distances
    return min(
        point_segment_distance(ax, ay, cx, cy, dx, dy),
        point_segment_distance(bx, by, cx, cy, dx, dy),
        point_segment_distance(cx, cy, ax, ay, bx, by),
        point_segment_distance(dx, dy, ax, ay, bx, by),
    )


def point_segment_distances(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distances (m) of every point (K, 2) to every segment (S, 4) -> (K, S).

    Parameters
    ----------
    points : ndarray, shape (K, 2)
        Points (m).
    segments : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).

    Returns
    -------
    ndarray, shape (K, S)
        Distances (m).
    """
    p = np.asarray(points, dtype=float)[:, None, :]
    s = np.asarray(segments, dtype=float)[None, :, :]
    a, b = s[..., :2], s[..., 2:]
    v = b - a
    vv = np.einsum("...i,...i->...", v, v)
    w = p - a
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(vv > 0, np.einsum("...i,...i->...", w, v) / np.where(vv > 0, vv, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(*(w - t[..., None] * v).transpose(2, 0, 1))


def segment_distances(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Distances (m) between every segment of ``first`` (K, 4) and of ``second`` (S, 4) -> (K, S).

    Parameters
    ----------
    first : ndarray, shape (K, 4)
        Segments, rows ``x1, y1, x2, y2`` (m).
    second : ndarray, shape (S, 4)
        Segments, as ``first``.

    Returns
    -------
    ndarray, shape (K, S)
        Distances (m).
    """
    e = np.asarray(first, dtype=float).reshape(-1, 4)
    s = np.asarray(second, dtype=float).reshape(-1, 4)
    ends = np.minimum(
        np.minimum(point_segment_distances(e[:, :2], s), point_segment_distances(e[:, 2:], s)),
        np.minimum(point_segment_distances(s[:, :2], e), point_segment_distances(s[:, 2:], e)).T,
    )
    a, b = e[:, None, :2], e[:, None, 2:]
    c, d = s[None, :, :2], s[None, :, 2:]

    def cross(o, p, q):
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])

    d1, d2 = cross(a, b, c), cross(a, b, d)
    d3, d4 = cross(c, d, a), cross(c, d, b)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    return np.where(crossing, 0.0, ends)


PAIRS_PER_CHUNK = 1_000_000  # segment pairs compared at a time: a few tens of MB of temporaries


def min_distance_to_segments(first: np.ndarray, second: np.ndarray, chunk: int | None = None) -> float:
    """Smallest distance (m) between any segment of ``first`` and any of ``second``.

    Processed in chunks of ``first`` so memory stays at ``chunk * len(second)`` doubles (by
    default ``PAIRS_PER_CHUNK`` pairs: with 4 x 10^5 sides a fixed 256 rows took gigabytes).
    Returns ``inf`` when either array is empty.

    Parameters
    ----------
    first : ndarray, shape (K, 4)
        Segments, rows ``x1, y1, x2, y2`` (m).
    second : ndarray, shape (S, 4)
        Segments, as ``first``.
    chunk : int, optional
        Rows of ``first`` at a time (default: ``PAIRS_PER_CHUNK / S``).

    Returns
    -------
    float
        The distance (m); inf when either is empty.
    """
    e = np.asarray(first, dtype=float).reshape(-1, 4)
    s = np.asarray(second, dtype=float).reshape(-1, 4)
    if len(e) == 0 or len(s) == 0:
        return math.inf
    if chunk is None:
        chunk = max(1, PAIRS_PER_CHUNK // len(s))
    return float(min(segment_distances(e[i : i + chunk], s).min() for i in range(0, len(e), chunk)))


def polyline_segments(points) -> np.ndarray:
    """The consecutive segments (K-1, 4) of a polyline given as (K, 2) points.

    Parameters
    ----------
    points : array_like, shape (K, 2)
        The polyline's vertices (m).

    Returns
    -------
    ndarray, shape (K - 1, 4)
        Its segments.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) == 1:
        return np.hstack([p, p])
    return np.hstack([p[:-1], p[1:]])
