"""The interest points of eq. (13): four per obstacle side, at rho*sqrt(2) and +-45 degrees.

For a side C -> D with unit direction u and left normal n = rot90(u), eq. (13) reads

    C- = C + rho*sqrt(2) * R(+pi/4)(-u) = C - rho*u - rho*n
    C+ = C + rho*sqrt(2) * R(-pi/4)(-u) = C - rho*u + rho*n
    D- = D + rho*sqrt(2) * R(-pi/4)(+u) = D + rho*u - rho*n
    D+ = D + rho*sqrt(2) * R(+pi/4)(+u) = D + rho*u + rho*n

so around a rectangle they are the corners of its square-cornered (mitre) rho offset plus the
points where each side's offset line passes the neighbouring corner. Points closer than rho to
any side are useless (no admissible edge can start there) and are dropped in ``planning.interest_points.graph``.
"""

from __future__ import annotations

import numpy as np


def interest_points(segments: np.ndarray, rho: float) -> np.ndarray:
    """The eq. (13) points of every side, (4S, 2) in the order C-, C+, D-, D+ per side.

    Parameters
    ----------
    segments : ndarray, shape (S, 4)
        Sides ``x1, y1, x2, y2`` (C = (x1, y1), D = (x2, y2)); zero-length sides give no points.
    rho : float
        Safety distance, metres.

    Returns
    -------
    ndarray, shape (4S, 2)
        The points (m); sides of zero length contribute none.

    Examples
    --------
    >>> interest_points(np.array([[0.0, 0.0, 10.0, 0.0]]), 1.0).tolist()
    [[-1.0, -1.0], [-1.0, 1.0], [11.0, -1.0], [11.0, 1.0]]
    """
    s = np.asarray(segments, dtype=float).reshape(-1, 4)
    c, d = s[:, :2], s[:, 2:]
    vec = d - c
    length = np.hypot(vec[:, 0], vec[:, 1])
    keep = length > 0
    c, d, vec, length = c[keep], d[keep], vec[keep], length[keep]
    u = vec / length[:, None]
    n = np.column_stack([-u[:, 1], u[:, 0]])
    ru, rn = rho * u, rho * n
    points = np.stack([c - ru - rn, c - ru + rn, d + ru - rn, d + ru + rn], axis=1)
    return points.reshape(-1, 2)
