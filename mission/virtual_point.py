"""V(t): the virtual point moving along the planned path (paper eqs. 15-17).

The path is parameterised by arc length s. The speed along it is a profile v(s) that never
exceeds the cruise speed v (eq. 1: V moves at a speed no greater than v): it starts from rest
at A and stops at B with a bounded acceleration, and may slow to a given speed at each
vertex. With every vertex speed equal to v this is the paper's constant-speed V(t), ramps at
the two ends aside.

The path may also be given as its pieces, straight segments and circular arcs (the exact
method's shortest path, ``planning.exact.method``): V then moves along the arcs themselves, not along
a polygon round them (``sample_pieces``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.exact.method import piece_length


@dataclass(frozen=True)
class SpeedProfile:
    """v(s) = min(v, min_i sqrt(c_i^2 + 2 a |s - S_i|)) over the stops i (m/s).

    ``vertex_speeds`` holds one speed per path vertex (c_0 = c_last = 0: start and stop at
    rest); ``accel`` (m/s^2) is how hard V speeds up and slows down.
    """

    speed: float
    accel: float
    vertex_speeds: tuple[float, ...]

    def speed_at(self, s: np.ndarray, vertex_s: np.ndarray) -> np.ndarray:
        """V's speed (m/s) at arc lengths ``s``.

        Parameters
        ----------
        s : ndarray
            Arc lengths along the path (m).
        vertex_s : ndarray
            Each vertex's arc length (m).

        Returns
        -------
        ndarray
            The speeds (m/s), shaped as ``s``.
        """
        c = np.asarray(self.vertex_speeds, dtype=float)
        s = np.asarray(s, dtype=float)[..., None]
        reach = np.sqrt(c**2 + 2.0 * self.accel * np.abs(s - vertex_s))
        return np.minimum(self.speed, reach.min(axis=-1))


def constant_speed(path, speed: float, accel: float) -> SpeedProfile:
    """The paper's V(t): cruise at ``speed`` through every vertex, at rest only at A and B.

    Parameters
    ----------
    path : sequence of (x, y)
        The path (m).
    speed : float
        Cruise speed (m/s).
    accel : float
        V's acceleration from and deceleration to rest (m/s^2).

    Returns
    -------
    SpeedProfile
        The profile.
    """
    n = len(path)
    return SpeedProfile(speed, accel, tuple([0.0] + [speed] * (n - 2) + [0.0]) if n > 1 else (0.0,))


def arc_lengths(path) -> np.ndarray:
    """Arc length (m) of each vertex from the start.

    Parameters
    ----------
    path : sequence of (x, y)
        The path (m).

    Returns
    -------
    ndarray, shape (K,)
        0 at the start.
    """
    p = np.asarray(path, dtype=float)
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])


@njit(cache=True)
def _speed(s, vertex_s, c, speed, accel):
    best = speed
    for i in range(vertex_s.shape[0]):
        v = math.sqrt(c[i] * c[i] + 2.0 * accel * abs(s - vertex_s[i]))
        if v < best:
            best = v
    return best


@njit(cache=True)
def _arc_samples(vertex_s, c, speed, accel, dt):
    total = vertex_s[-1]
    out = [0.0]
    s, v = 0.0, 0.0
    min_step = accel * dt * dt / 2.0  # the step from rest: never stalls at v = 0
    while s < total:
        v_next = _speed(min(s + max(v, accel * dt) * dt, total), vertex_s, c, speed, accel)
        s = min(total, s + max(0.5 * (v + v_next) * dt, min_step))
        v = _speed(s, vertex_s, c, speed, accel)
        out.append(s)
    return np.array(out)


def piece_ends(pieces) -> np.ndarray:
    """The start of every piece and the end of the last (K + 1, 2), m.

    Parameters
    ----------
    pieces : sequence
        ``("segment", (x0, y0), (x1, y1))`` or ``("arc", arc)`` with ``arc`` an
        ``planning.exact.method.Arc`` (center, radius, start_deg, end_deg, ccw), in order.

    Returns
    -------
    ndarray, shape (K + 1, 2)
        The pieces' ends (m).
    """
    ends = []
    for p in pieces:
        if p[0] == "segment":
            ends.append(p[1])
            last = p[2]
        else:
            ends.append(p[1].point_at(0.0))
            last = p[1].point_at(p[1].sweep_rad)
    return np.array([*ends, last], dtype=float)


def piece_lengths(pieces) -> np.ndarray:
    """Each piece's length (m): a segment's, or an arc's radius times its sweep.

    Parameters
    ----------
    pieces : sequence
        Segments and arcs, as ``piece_ends`` takes them.

    Returns
    -------
    ndarray, shape (K,)
        The lengths (m).
    """
    return np.array([piece_length(p) for p in pieces], dtype=float)


def sample_pieces(pieces, profile: SpeedProfile, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """V(t) along segments and arcs, as ``sample`` along a polyline: the arc length advances by
    ``profile`` (one speed per piece end), and each sample lies on its piece exactly.

    Parameters
    ----------
    pieces : sequence
        Segments and arcs, as ``piece_ends`` takes them.
    profile : SpeedProfile
        V's speed along the path, one vertex speed per piece end.
    dt : float
        The time step (s).

    Returns
    -------
    t : ndarray, shape (K,)
        Times (s).
    position : ndarray, shape (K, 2)
        V (m), on the segments and arcs.
    velocity : ndarray, shape (K, 2)
        V's velocity (m/s).
    """
    lengths = piece_lengths(pieces)
    vertex_s = np.concatenate([[0.0], np.cumsum(lengths)])
    if vertex_s[-1] == 0.0:
        return np.zeros(1), piece_ends(pieces)[:1], np.zeros((1, 2))
    s_arr = _arc_samples(vertex_s, np.asarray(profile.vertex_speeds, dtype=float), profile.speed, profile.accel, dt)
    which = np.clip(np.searchsorted(vertex_s, s_arr, side="right") - 1, 0, len(pieces) - 1)
    pos = np.empty((len(s_arr), 2))
    for k, (s, i) in enumerate(zip(s_arr, which)):
        piece, into = pieces[i], min(s - vertex_s[i], lengths[i])
        if piece[0] == "segment":
            f = into / lengths[i] if lengths[i] > 0 else 0.0
            a, b = piece[1], piece[2]
            pos[k] = (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
        else:
            pos[k] = piece[1].point_at(into / piece[1].radius)
    return _timed(pos, dt)


def _timed(pos: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, position, velocity) of V's samples ``pos`` taken every ``dt`` s: the velocity by
    central differences, zero where V starts and stops."""
    vel = np.gradient(pos, dt, axis=0) if len(pos) > 1 else np.zeros_like(pos)
    vel[0], vel[-1] = 0.0, 0.0
    return np.arange(len(pos)) * dt, pos, vel


def sample(path, profile: SpeedProfile, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """V(t) at t = 0, dt, 2 dt ... until it rests at B: (t (K,), position (K, 2), velocity (K, 2)).

    The arc length advances by the trapezoid rule on v(s); the last sample is exactly B.

    Parameters
    ----------
    path : sequence of (x, y)
        The path (m).
    profile : SpeedProfile
        V's speed along it.
    dt : float
        The time step (s).

    Returns
    -------
    t : ndarray, shape (K,)
        Times (s).
    position : ndarray, shape (K, 2)
        V (m).
    velocity : ndarray, shape (K, 2)
        V's velocity (m/s).
    """
    p = np.asarray(path, dtype=float)
    vertex_s = arc_lengths(p)
    if vertex_s[-1] == 0.0:
        return np.zeros(1), p[:1].copy(), np.zeros((1, 2))
    s_arr = _arc_samples(vertex_s, np.asarray(profile.vertex_speeds, dtype=float), profile.speed, profile.accel, dt)
    return _timed(np.column_stack([np.interp(s_arr, vertex_s, p[:, 0]), np.interp(s_arr, vertex_s, p[:, 1])]), dt)
