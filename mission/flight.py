"""A multirotor following V(t): the check of the paper's assumption (2), d(V(t), D(t)) < rho.

The model is the one that makes tracking error real, in the horizontal plane at constant
altitude:

- a point mass driven by a tilted thrust vector: holding altitude, a tilt ``phi`` gives a
  horizontal acceleration ``g tan(phi)`` in the tilt direction, minus linear drag
  ``drag * (velocity - wind)``;
- attitude that follows its command with a first-order time constant ``tilt_time_constant``;
  the commanded tilt is limited to ``tilt_limit`` (the paper: roll limit 45 degrees);
- a position controller with feed-forward of V's velocity: ``v_cmd = V'(t) + kp (V - D_hat)``,
  capped at ``max_speed``, then ``a_cmd = kv (v_cmd - v) + drag * v`` (drag compensated
  with the wind unknown);
- optional wind (constant plus Ornstein-Uhlenbeck gusts) and GNSS noise (Ornstein-Uhlenbeck,
  as a receiver's error wanders slowly) on the fed-back position.

Fixed time step, semi-implicit Euler, every random sequence drawn from the given seed:
the same inputs give the same trajectory, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from uavplan.mapping.codec import Codec, is_empty, json_dataclass, json_field
from uavplan.mapping.jit import njit
from uavplan.mapping.obstacle_map import ObstacleMap
from uavplan.mapping.points import xy as point_xy
from uavplan.mission.pose import BOUND_SIGMAS
from uavplan.mission.virtual_point import SpeedProfile, constant_speed, piece_ends, sample, sample_pieces
from uavplan.planning.exact.method import pieces_from_json, pieces_to_json

G = 9.81  # m/s^2


@dataclass(frozen=True)
class Multirotor:
    """Vehicle limits and response (SI units, angles in radians)."""

    tilt_limit: float = math.radians(45.0)
    tilt_time_constant: float = 0.15  # s
    max_speed: float = 20.0  # m/s
    drag: float = 0.25  # 1/s, linear drag per unit mass

    @property
    def max_accel(self) -> float:
        """Largest horizontal acceleration the tilt limit allows (m/s^2)."""
        return G * math.tan(self.tilt_limit)


@dataclass(frozen=True)
class Controller:
    """Cascaded gains: position error -> velocity (kp, 1/s), velocity error -> acceleration (kv, 1/s)."""

    kp: float = 1.2
    kv: float = 3.0


@dataclass(frozen=True)
class Disturbances:
    """Wind (m/s, ENU), gusts (m/s RMS, correlation time s), GNSS noise (m RMS, correlation s).
    ``gnss_start``: the fix's error when the flight begins (m), carried on by the same process;
    None: a draw of its own (the flight's noise apart from the captures')."""

    wind: tuple[float, float] = (0.0, 0.0)
    gust_sigma: float = 0.0
    gust_time: float = 2.0
    gnss_sigma: float = 0.0
    gnss_time: float = 5.0
    seed: int = 0
    gnss_start: tuple[float, float] | None = None


@json_dataclass(frozen=True)
class FlightInput(Codec):
    """Everything one flight needs: the path (m), cruise speed (m/s), V's speed profile."""

    path: tuple[tuple[float, float], ...]
    speed: float
    profile: SpeedProfile | None = None  # None: the paper's constant speed
    vehicle: Multirotor = field(default_factory=Multirotor)
    controller: Controller = field(default_factory=Controller)
    disturbances: Disturbances = field(default_factory=Disturbances)
    dt: float = 0.01  # s
    ramp_accel: float = 2.0  # m/s^2, V's start and stop (constant-speed profile)
    settle_s: float = 3.0  # s of hovering at B after V stops
    start: tuple[float, float] | None = None  # where the UAV really is at take-off (m); None: at A
    # the path as segments and arcs (the exact method's): V follows the arcs themselves; () : the polyline
    pieces: tuple = json_field(encode=pieces_to_json, decode=pieces_from_json, omit=is_empty, default=())


@dataclass(frozen=True)
class Trajectory(Codec):
    """The flight: time (s), UAV position D(t) and V(t) (m, (K, 2)), error |V - D| (m)."""

    t: np.ndarray
    uav: np.ndarray
    virtual: np.ndarray
    error: np.ndarray
    flight_time_s: float  # when V reached B
    gnss_error_end: tuple[float, float] = (0.0, 0.0)  # the fix's error at the last sample (m)

    @property
    def max_error(self) -> float:
        return float(self.error.max())

    def json_extras(self) -> dict:
        """Derived values its JSON carries for a reader: ``max_error_m``.

        Returns
        -------
        dict
            ``{"max_error_m": ...}``.
        """
        return {"max_error_m": self.max_error}


def _ou(rng: np.random.Generator, n: int, sigma: float, tau: float, dt: float, start=None) -> np.ndarray:
    """n samples of a 2D Ornstein-Uhlenbeck process (stationary RMS ``sigma``, correlation ``tau``),
    from a stationary draw; or from ``start`` (m), and then kept within ``BOUND_SIGMAS`` sigma
    (a step beyond is drawn back onto that circle): the captures' error carried on, inside the
    bound their margins are sized for (``mission.pose``)."""
    if sigma <= 0 or n == 0:
        return np.zeros((n, 2)) if start is None else np.repeat(np.asarray(start, dtype=float)[None], n, axis=0)
    decay = math.exp(-dt / tau)
    noise = rng.standard_normal((n, 2))
    bound = math.inf
    if start is not None:
        noise[0] = np.asarray(start, dtype=float) / sigma
        bound = BOUND_SIGMAS * sigma
    return _ou_steps(noise, sigma, decay, sigma * math.sqrt(1 - decay * decay), bound)


@njit(cache=True)
def _ou_steps(noise, sigma, decay, kick, bound):
    """``_ou``'s recursion over the standard normal draws ``noise`` (n, 2), from ``sigma noise[0]``,
    each step scaled back to ``bound`` (m) when it lies beyond."""
    out = np.empty_like(noise)
    out[0, 0], out[0, 1] = sigma * noise[0, 0], sigma * noise[0, 1]
    for k in range(1, noise.shape[0]):
        for j in range(2):
            out[k, j] = decay * out[k - 1, j] + kick * noise[k, j]
        r = math.hypot(out[k, 0], out[k, 1])
        if r > bound:
            out[k, 0], out[k, 1] = out[k, 0] * bound / r, out[k, 1] * bound / r
    return out


def response_of(vehicle: Multirotor, controller: Controller) -> tuple[float, ...]:
    """``_integrate``'s ``response``: the vehicle's limits and the controller's gains as floats.

    Parameters
    ----------
    vehicle : Multirotor
        The vehicle's limits.
    controller : Controller
        The position controller's gains.

    Returns
    -------
    tuple of float
        ``(a_max, tau, v_max, drag, kp, kv)`` (m/s^2, s, m/s, 1/s, 1/s, 1/s).
    """
    v, c = vehicle, controller
    return (
        float(v.max_accel),
        float(v.tilt_time_constant),
        float(v.max_speed),
        float(v.drag),
        float(c.kp),
        float(c.kv),
    )


@njit(cache=True)
def _integrate(ref_pos, ref_vel, dt, p0, v0, response, wind, gnss):
    """The UAV's positions (N, 2) following the reference every ``dt`` s from ``p0``, ``v0``:
    ``response = (a_max, tau, v_max, drag, kp, kv)``, the vehicle's largest acceleration
    (m/s^2), tilt time constant (s), top speed (m/s), drag (1/s) and the controller's gains
    (1/s); ``wind`` (m/s) and ``gnss`` (the fix's error, m) per step."""
    a_max, tau, v_max, drag, kp, kv = response
    n = ref_pos.shape[0]
    pos = np.empty((n, 2))
    px, py, vx, vy = p0[0], p0[1], v0[0], v0[1]
    ax, ay = drag * vx, drag * vy  # steady flight: tilt already balances the drag
    for k in range(n):
        pos[k, 0], pos[k, 1] = px, py
        mx, my = px + gnss[k, 0], py + gnss[k, 1]  # the position the controller believes
        cx = ref_vel[k, 0] + kp * (ref_pos[k, 0] - mx)
        cy = ref_vel[k, 1] + kp * (ref_pos[k, 1] - my)
        c = math.hypot(cx, cy)
        if c > v_max:
            cx, cy = cx * v_max / c, cy * v_max / c
        qx = kv * (cx - vx) + drag * vx
        qy = kv * (cy - vy) + drag * vy
        q = math.hypot(qx, qy)
        if q > a_max:
            qx, qy = qx * a_max / q, qy * a_max / q
        ax += dt / tau * (qx - ax)
        ay += dt / tau * (qy - ay)
        vx += dt * (ax - drag * (vx - wind[k, 0]))
        vy += dt * (ay - drag * (vy - wind[k, 1]))
        px += dt * vx
        py += dt * vy
    return pos


def fly(flight: FlightInput) -> Trajectory:
    """Simulate the UAV following V(t) along ``flight.path`` from rest at A to rest at B.

    Parameters
    ----------
    flight : FlightInput
        The path, cruise speed, V's profile, vehicle, controller, disturbances and step.

    Returns
    -------
    Trajectory
        Times, UAV and V positions, and the tracking error, every ``flight.dt``.
    """
    if flight.pieces:
        ends = piece_ends(flight.pieces)
        profile = flight.profile or constant_speed(ends, flight.speed, flight.ramp_accel)
        t, ref_pos, ref_vel = sample_pieces(flight.pieces, profile, flight.dt)
    else:
        path = np.asarray(flight.path, dtype=float)
        profile = flight.profile or constant_speed(path, flight.speed, flight.ramp_accel)
        t, ref_pos, ref_vel = sample(path, profile, flight.dt)
    extra = int(round(flight.settle_s / flight.dt))
    ref_pos = np.vstack([ref_pos, np.repeat(ref_pos[-1:], extra, axis=0)])
    ref_vel = np.vstack([ref_vel, np.zeros((extra, 2))])
    n = len(ref_pos)
    d = flight.disturbances
    rng = np.random.default_rng(d.seed)
    wind = np.asarray(d.wind, dtype=float) + _ou(rng, n, d.gust_sigma, d.gust_time, flight.dt)
    gnss = _ou(rng, n, d.gnss_sigma, d.gnss_time, flight.dt, d.gnss_start)
    start = ref_pos[0] if flight.start is None else np.asarray(flight.start, dtype=float)
    response = response_of(flight.vehicle, flight.controller)
    uav = _integrate(ref_pos, ref_vel, flight.dt, start, ref_vel[0], response, wind, gnss)
    error = np.hypot(*(ref_pos - uav).T)
    return Trajectory(np.arange(n) * flight.dt, uav, ref_pos, error, float(t[-1]), point_xy(gnss[-1]))


@dataclass(frozen=True)
class Clearance:
    """How close the flown UAV came to the ground-truth obstacles (m); collision if inside one.
    ``closest_sample``: the trajectory sample nearest where it came closest (None without
    obstacles), so a thinned track can keep it."""

    min_distance_m: float
    collision: bool
    first_collision_s: float | None
    closest_sample: int | None = None


def clearance(trajectory: Trajectory, obstacles: ObstacleMap) -> Clearance:
    """The UAV's own distance to the obstacles along its track (never hidden: 0 means inside).

    Parameters
    ----------
    trajectory : Trajectory
        The flight.
    obstacles : ObstacleMap
        The ground-truth obstacles.

    Returns
    -------
    Clearance
        The smallest distance (m), whether the UAV entered an obstacle, and when first.
    """
    geoms = obstacles.obstacle_geometries()
    if len(geoms) == 0:
        return Clearance(math.inf, False, None)
    union = shapely.union_all(geoms)
    track = shapely.LineString(trajectory.uav) if len(trajectory.uav) > 1 else shapely.Point(trajectory.uav[0])
    dist = float(union.distance(track))
    nearest = shapely.get_coordinates(shapely.shortest_line(track, union))[0]
    closest = int(np.argmin(np.hypot(*(trajectory.uav - nearest).T)))
    if dist > 0:
        return Clearance(dist, False, None, closest)
    inside = shapely.intersects_xy(union, trajectory.uav[:, 0], trajectory.uav[:, 1])
    first = float(trajectory.t[np.argmax(inside)]) if inside.any() else float(trajectory.t[0])
    return Clearance(0.0, True, first, closest)


REPORT_EVERY_S = 0.5  # the flight report keeps the UAV's track every half second


@json_dataclass(frozen=True)
class FlightReport(Codec):
    """Where the flight ended and how it went (m): the UAV's track, V(t) and the tracking error
    |V - D| every ``REPORT_EVERY_S``, at the end, and where it came closest to an obstacle (so
    the clearance measured on the track kept is the one reported). ``min_clearance_m`` is
    infinite (null in JSON) when there is no obstacle at all."""

    end: tuple[float, float]
    track: tuple[tuple[float, float], ...]
    length_m: float
    max_error_m: float
    min_clearance_m: float = json_field(infinite_as_null=True)
    collision: bool
    flight_time_s: float
    virtual: tuple[tuple[float, float], ...] = ()
    errors_m: tuple[float, ...] = ()
    gnss_error_end: tuple[float, float] = (0.0, 0.0)  # the fix's error where the flight ended (m)

    @classmethod
    def of(cls, trajectory: Trajectory, obstacles: ObstacleMap) -> FlightReport:
        """The report of a flown ``trajectory``, its clearance measured against ``obstacles``.

        Parameters
        ----------
        trajectory : Trajectory
            The flight.
        obstacles : ObstacleMap
            The ground-truth obstacles.

        Returns
        -------
        FlightReport
            The report, track sampled every ``REPORT_EVERY_S``.
        """
        gap = clearance(trajectory, obstacles)
        dt = float(trajectory.t[1] - trajectory.t[0]) if len(trajectory.t) > 1 else REPORT_EVERY_S
        step = max(1, int(round(REPORT_EVERY_S / dt)))
        kept = np.arange(0, len(trajectory.t), step)
        if gap.closest_sample is not None:  # the closest approach stays in the track, where it is measured
            kept = np.union1d(kept, [gap.closest_sample])
        kept = np.union1d(kept, [len(trajectory.t) - 1])

        def every(a):
            return a[kept]

        length = float(np.hypot(*np.diff(trajectory.uav, axis=0).T).sum())
        return cls(
            point_xy(trajectory.uav[-1]),
            tuple(map(tuple, every(trajectory.uav).tolist())),
            length,
            trajectory.max_error,
            gap.min_distance_m,
            gap.collision,
            trajectory.flight_time_s,
            tuple(map(tuple, every(trajectory.virtual).tolist())),
            tuple(float(e) for e in every(trajectory.error)),
            trajectory.gnss_error_end,
        )
